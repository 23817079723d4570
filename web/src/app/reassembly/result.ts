// The alignment result: what the engine answers, the request it answers (a result is for the
// input and the pane objects it was asked for), the poses it puts B's group at, its error
// against the reference assembly (training scenes), and whether it can be validated.
import { posesAt } from './direct';
import { alignable, objectsKey } from './doc';
import { invert, multiply, poseError, type Matrix, type PoseError } from './math';
import type { ReassemblyState } from './state';

/** What the engine answers for one alignment. */
export interface AlignOutcome {
  transform: Matrix;
  rms: number;
  iterations: number;
  pairsUsed: number;
  method: string;
  /** Time of the alignment in the worker. */
  ms: number;
  dT: number;
  /** Share of B's points touching A (within dT, normals opposed): pharos_registration::verify. */
  contact: number;
  /** Share of B's points inside A's solid by more than dT, seen from A's normals. */
  penetration: number;
  /** The continuity path's figures (marks on both panes: pharos_registration::continuity);
   * absent or null when the pose came from the taps and the ICP. */
  continuity?: ContinuityFigures | null;
}

/** What the continuity solver leaves at its pose: RMS of each term and the break faces' mean gap
 * and its variation, in units of the larger bounding-box diagonal of the two objects; the marks
 * it used (a line side needs 3 points, a skin side 4). */
export interface ContinuityFigures {
  tapRms: number;
  skinRms: number;
  lineRms: number;
  faceGap: number;
  faceRms: number;
  facePairs: number;
  marksUsed: number;
}

/** The request an outcome answers: which input and which pane objects. */
export interface AlignTicket {
  input: number;
  objects: string;
}

/** One refined, verified pose among the alternatives (several starts). */
export interface AlignHypothesis {
  transform: Matrix;
  contact: number;
  penetration: number;
  /** The choice score (pharos_registration::hypotheses): contact weighted by the taps' agreement, minus penetration. */
  score: number;
}

/** The alternatives of a result, computed once its input has settled: the winner first. */
export interface ResultHypotheses {
  poses: AlignHypothesis[];
  /** A distinct alternative scores nearly as well as the winner, or better. */
  uncertain: boolean;
  starts: number;
  ms: number;
  /** The pose shown (an index in `poses`). */
  shown: number;
}

export interface ResultState extends AlignOutcome {
  left: string;
  right: string;
  objects: string;
  input: number;
  /** From the change to the frame that showed this result (set once it is drawn). */
  latencyMs: number | null;
  /** The transform the alignment answered (the contact surface is drawn for it). */
  aligned: Matrix;
  /** Null until the alternatives are computed. */
  hypotheses: ResultHypotheses | null;
}

/** The result with the alternatives of its input: the winner shown (it may replace the tap pose). */
export function withHypotheses(r: ResultState, h: Omit<ResultHypotheses, 'shown'>): ResultState {
  if (h.poses.length === 0) return r;
  return showHypothesis({ ...r, hypotheses: { ...h, shown: 0 } }, 0);
}

/** The result showing alternative `k` (wrapping around). */
export function showHypothesis(r: ResultState, k: number): ResultState {
  const h = r.hypotheses;
  if (!h || h.poses.length === 0) return r;
  const shown = ((k % h.poses.length) + h.poses.length) % h.poses.length;
  const p = h.poses[shown];
  return { ...r, transform: p.transform, contact: p.contact, penetration: p.penetration, hypotheses: { ...h, shown } };
}

/** The pose at which the result pane shows member `m` of B's group: `P_a T P_b⁻¹ P_m`. */
export function resultPoses(state: ReassemblyState): Record<string, Matrix> | null {
  return state.result ? posesAt(state.doc, state.result.transform) : null;
}

/** The error of the result against the reference assembly, when both fragments have one. */
export function resultError(state: ReassemblyState): PoseError | null {
  const r = state.result;
  if (!r) return null;
  const a = state.fragments.find((f) => f.id === r.left);
  const b = state.fragments.find((f) => f.id === r.right);
  if (!a?.referencePose || !b?.referencePose) return null;
  const truth = multiply(invert(a.referencePose), b.referencePose);
  return poseError(r.transform, truth, b.centroid, Math.max(a.diag, b.diag));
}

export interface FragmentError extends PoseError {
  /** The group member the error is measured relative to (its first one). */
  relativeTo: string;
}

/**
 * Training mode: the error of every validated fragment (a member of a group) against the
 * reference assembly, relative to the group's first member: the rotation between
 * `P_g⁻¹ P_f` and `R_g⁻¹ R_f`, and the distance between the images of f's centroid, also in
 * percent of f's bounding-box diagonal. The first member's error is 0 by construction.
 */
export function fragmentErrors(state: ReassemblyState): Record<string, FragmentError> {
  const out: Record<string, FragmentError> = {};
  const meta = (id: string) => state.fragments.find((f) => f.id === id);
  for (const g of state.doc.groups) {
    const first = meta(g.fragments[0]);
    if (!first?.referencePose) continue;
    for (const id of g.fragments) {
      const f = meta(id);
      if (!f?.referencePose) continue;
      const est = multiply(invert(state.doc.poses[first.id]), state.doc.poses[id]);
      const truth = multiply(invert(first.referencePose), f.referencePose);
      out[id] = { ...poseError(est, truth, f.centroid, f.diag), relativeTo: first.id };
    }
  }
  return out;
}

export function canValidate(state: ReassemblyState): boolean {
  const r = state.result;
  return r !== null && r.input === state.input && r.objects === objectsKey(state.doc) && alignable(state.doc);
}
