// The tangible mode in the result pane ("Direct"; thesis chapter 5, "Tangible system"): the
// user holds B and moves it relative to A with six degrees of freedom; at every move the
// engine runs the ICP from the hand pose (the magnet, pharos_registration::snap) and, when it
// reaches a pose with enough contact within reach, that pose is the preview (a
// semi-transparent B). Letting go, or "Accept snap", makes the preview B's pose (undoable); let
// go without a preview, B stays where the hand put it. The clutch released, moves do nothing
// (the hand re-grips). Plain data and pure functions, reduced by commands.ts.
import { membersOf, objectsKey, type Doc } from './doc';
import { record } from './history';
import { IDENTITY, invert, multiply, type Matrix } from './math';
import type { ReassemblyState } from './state';

/** The magnet's answer for one hand pose, when it snapped. */
export interface SnapPreview {
  /** B into A's frame, row-major 4×4. */
  transform: Matrix;
  rms: number;
  /** Share of B's points touching A there. */
  support: number;
  /** The ICP's final threshold (the gauge's scale; 0 when unknown). */
  dT: number;
  /** The hand pose (its `seq`) it answers. */
  seq: number;
}

export interface DirectState {
  on: boolean;
  /** Engaged: moves drive B; released: they do not (the hand re-grips). */
  clutch: boolean;
  /** B into A's frame where the hand holds it (null: the panes hold no two objects). */
  handPose: Matrix | null;
  /** The pane objects the hand pose is for (objectsKey). */
  objects: string | null;
  /** Numbers the hand poses: bumped at every move. */
  seq: number;
  /** The latest hand pose the magnet answered. */
  answered: number;
  preview: SnapPreview | null;
  /** The hand let go before the answer for its last pose came: decide when it comes (or
   * at the next move, without it). */
  releasing: boolean;
  /** Moves made while the clutch was released (they did not move B). */
  ignored: number;
  /** A world rotation of the result pane's content: the second hand turns A (and B with it
   * stays where the first hand holds it), like turning the camera; the record does not change. */
  aTurn: Matrix;
}

export function initialDirect(): DirectState {
  return { on: false, clutch: true, handPose: null, objects: null, seq: 0, answered: 0, preview: null, releasing: false, ignored: 0, aTurn: IDENTITY };
}

/** B's pose into A's frame in the record (the panes' fragments' frames), or null. */
export function recordedRelative(doc: Doc): Matrix | null {
  const { left, right } = doc.panes;
  if (left === null || right === null || !doc.poses[left] || !doc.poses[right]) return null;
  return multiply(invert(doc.poses[left]), doc.poses[right]);
}

/** Where every member of B's group is put when B is at `transform` (B into A): `P_a T P_b⁻¹ P_m`. */
export function posesAt(doc: Doc, transform: Matrix): Record<string, Matrix> | null {
  const { left, right } = doc.panes;
  if (left === null || right === null) return null;
  const move = multiply(multiply(doc.poses[left], transform), invert(doc.poses[right]));
  const out: Record<string, Matrix> = {};
  for (const m of membersOf(doc, right)) out[m] = multiply(move, doc.poses[m]);
  return out;
}

/** Direct on (starting where the result pane shows B: the result, else the record) or off. */
export function toggleDirect(state: ReassemblyState, on: boolean): ReassemblyState {
  if (on === state.direct.on) return state;
  if (!on) return { ...state, direct: initialDirect() };
  const objects = objectsKey(state.doc);
  const r = state.result;
  const handPose = r && r.objects === objects ? r.transform : recordedRelative(state.doc);
  return { ...state, direct: { ...initialDirect(), on: true, handPose, objects } };
}

/** A's frame as the result pane shows it (A's pose, turned by the second hand). */
function frameA(state: ReassemblyState): Matrix | null {
  const left = state.doc.panes.left;
  return left === null ? null : multiply(state.direct.aTurn, state.doc.poses[left]);
}

/**
 * Applies a rigid motion given in world coordinates (as the result pane shows it) to B's hand
 * pose (`hand` 0), or turns A by it (`hand` 1: B stays where it is in the pane, so its pose
 * relative to A changes by the inverse); with the clutch released nothing moves.
 */
export function moveHand(prior: ReassemblyState, world: Matrix, hand: 0 | 1 = 0): ReassemblyState {
  const fa = frameA(prior);
  if (!prior.direct.on || prior.direct.handPose === null || fa === null || !world.every(Number.isFinite)) return prior;
  if (!prior.direct.clutch) return { ...prior, direct: { ...prior.direct, ignored: prior.direct.ignored + 1 } };
  // a let-go still waiting for the magnet's answer is decided now, without it: the hand has
  // gripped again, so B stays where it was let go (recorded) and moves on from there
  const state = prior.direct.releasing ? commitHand(prior) : prior;
  const d = state.direct;
  if (d.handPose === null) return prior;
  if (hand === 1) {
    // B fixed in the pane: (W F_a)⁻¹ (F_a H)
    const handPose = multiply(multiply(invert(multiply(world, fa)), fa), d.handPose);
    return { ...state, direct: { ...d, aTurn: multiply(world, d.aTurn), handPose, seq: d.seq + 1 } };
  }
  const motion = multiply(multiply(invert(fa), world), fa);
  return { ...state, direct: { ...d, handPose: multiply(motion, d.handPose), seq: d.seq + 1 } };
}

/** The record with B at `transform` (undoable), the hand there too. */
function commit(state: ReassemblyState, transform: Matrix): ReassemblyState {
  const poses = posesAt(state.doc, transform);
  if (!poses) return state;
  const next = record(state, { ...state.doc, poses: { ...state.doc.poses, ...poses } });
  return { ...next, direct: { ...state.direct, handPose: transform, preview: null, releasing: false, objects: objectsKey(next.doc) } };
}

/** "Accept snap": the preview becomes B's pose. */
export function acceptSnap(state: ReassemblyState): ReassemblyState {
  const p = state.direct.preview;
  return state.direct.on && p ? commit(state, p.transform) : state;
}

/** The hand let go: the preview of its last pose is accepted; without one, B stays where it is. */
export function releaseHand(state: ReassemblyState): ReassemblyState {
  const d = state.direct;
  if (!d.on || d.handPose === null) return state;
  if (d.answered < d.seq) return { ...state, direct: { ...d, releasing: true } };
  if (d.preview && d.preview.seq === d.seq) return commit(state, d.preview.transform);
  return commitHand(state);
}

/** The record with B where the hand holds it (no step when it is there already). */
function commitHand(state: ReassemblyState): ReassemblyState {
  const d = state.direct;
  const recorded = recordedRelative(state.doc);
  if (d.handPose === null || recorded?.every((v, k) => v === (d.handPose as Matrix)[k])) return d.releasing ? { ...state, direct: { ...d, releasing: false } } : state;
  return commit(state, d.handPose);
}

/** The magnet's answer for hand pose `seq`: the preview (or none), then a pending release. */
export function snapArrived(state: ReassemblyState, seq: number, objects: string, outcome: { transform: Matrix; rms: number; support: number; snapped: boolean; dT?: number }): ReassemblyState {
  const d = state.direct;
  if (!d.on || objects !== d.objects || seq < d.answered) return { ...state, stale: state.stale + 1 };
  const preview = outcome.snapped ? { transform: outcome.transform, rms: outcome.rms, support: outcome.support, dT: outcome.dT ?? 0, seq } : null;
  const next = { ...state, direct: { ...d, answered: seq, preview } };
  return d.releasing && seq === d.seq ? releaseHand({ ...next, direct: { ...next.direct, releasing: false } }) : next;
}

/** After any other command: a hand pose for other objects, or a record changed under it (undo), follows the record. */
export function followRecord(prev: ReassemblyState, next: ReassemblyState): ReassemblyState {
  const d = next.direct;
  if (!d.on) return next;
  const objects = objectsKey(next.doc);
  if (objects === d.objects && next.doc.poses === prev.doc.poses) return next;
  return { ...next, direct: { ...d, handPose: recordedRelative(next.doc), objects, preview: null, releasing: false, seq: d.seq + 1, answered: d.seq + 1 } };
}

/** B's centre in the world where the hand holds it (what the hand's rotations turn about). */
export function handCentre(state: ReassemblyState): [number, number, number] | null {
  const { left, right } = state.doc.panes;
  const h = state.direct.handPose;
  const meta = state.fragments.find((f) => f.id === right);
  const fa = frameA(state);
  if (left === null || h === null || !meta || fa === null) return null;
  const m = multiply(fa, h);
  const c = meta.centroid;
  return [0, 1, 2].map((i) => m[4 * i] * c[0] + m[4 * i + 1] * c[1] + m[4 * i + 2] * c[2] + m[4 * i + 3]) as [number, number, number];
}

/** A's centre in the world as the result pane shows it (what the second hand turns A about). */
export function frameCentre(state: ReassemblyState): [number, number, number] | null {
  const left = state.doc.panes.left;
  const meta = state.fragments.find((f) => f.id === left);
  const fa = frameA(state);
  if (!meta || fa === null) return null;
  const c = meta.centroid;
  return [0, 1, 2].map((i) => fa[4 * i] * c[0] + fa[4 * i + 1] * c[1] + fa[4 * i + 2] * c[2] + fa[4 * i + 3]) as [number, number, number];
}
