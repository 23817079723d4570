// The reassembly workflow's state and commands (thesis chapter 5, ../shared/docs/REASSEMBLY.md):
// fragments in a selection strip, two manipulation panes (left: A, fixed; right: B, moved onto
// A), numbered constraint pairs between them, the live alignment result, and the assembly
// groups that validated matches form. Plain JSON, reduced by a pure function; no DOM, no
// three.js, no wasm.
//
// What is undoable is the record (`Doc`: panes, pairs, poses, groups): every action that
// changes it (assign, add / move / delete a marker, validate, ungroup) pushes the previous
// record on `past`. Cameras, selection, results and toggles are not part of it.
import { createStore, type Store } from '../store';
import { apply, invert, multiply, matrixKey, poseError, type Matrix, type PoseError, type Vec3 } from './math';

export type Side = 'left' | 'right';
export type PaneView = Side | 'result';

/** A point of a fragment, by index in the fragment's point list. */
export interface Anchor {
  fragment: string;
  point: number;
}

/** Constraint pair `id` (the number on both markers); a side is null while it is incomplete. */
export interface Pair {
  id: number;
  left: Anchor | null;
  right: Anchor | null;
}

/** Fragments assembled together (two or more); poses of the members are consistent. */
export interface Group {
  id: string;
  fragments: string[];
}

/** What is known of a fragment without its points. */
export interface FragmentMeta {
  id: string;
  name: string;
  count: number;
  /** Centroid and bounding-box diagonal in the fragment's own coordinates. */
  centroid: Vec3;
  diag: number;
  /** Pose at load time and, for training scenes, in the reference assembly. */
  startPose: Matrix;
  referencePose: Matrix | null;
}

/**
 * What the assembly went through, oldest first (the shared scene's pairings and history):
 * a validated match joins `fragments` (B's object) to `group` with the constraint pairs it was
 * computed from and its transform (B's frame into A's); an ungroup dissolves `group`.
 */
export type AssemblyEvent =
  | { op: 'join'; group: string; fragments: string[]; pairs: Pair[]; transform: Matrix }
  | { op: 'ungroup'; group: string; fragments: string[] };

/** The undoable record. */
export interface Doc {
  /** The fragment each pane was given; a pane shows that fragment's whole group. */
  panes: { left: string | null; right: string | null };
  pairs: Pair[];
  /** Current pose of every fragment (its coordinates to the world). */
  poses: Record<string, Matrix>;
  groups: Group[];
  nextGroup: number;
  /** The pane assigned last (a thumbnail tap goes to the free pane, else this one). */
  lastPane: Side;
  history: AssemblyEvent[];
}

export interface CameraState {
  /** Orbit angles around the target (world z is up), radians. */
  yaw: number;
  pitch: number;
  /** Distance from the target as a multiple of the shown object's radius. */
  distance: number;
  /** The orbit centre in world coordinates. */
  target: Vec3;
}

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
}

/** The request an outcome answers: which input and which pane objects. */
export interface AlignTicket {
  input: number;
  objects: string;
}

export interface ResultState extends AlignOutcome {
  left: string;
  right: string;
  objects: string;
  input: number;
  /** From the change to the frame that showed this result (set once it is drawn). */
  latencyMs: number | null;
}

export interface ReassemblyState {
  status: 'loading' | 'ready' | 'error';
  loaded: number;
  total: number;
  error: string | null;
  fragments: FragmentMeta[];
  doc: Doc;
  past: Doc[];
  future: Doc[];
  selectedPair: number | null;
  /** Bumped at every change of what the alignment depends on (panes, pairs, poses). */
  input: number;
  result: ResultState | null;
  /** Why the latest alignment failed (null when it did not). */
  resultError: string | null;
  cameras: Record<PaneView, CameraState>;
  transparent: boolean;
  training: boolean;
  /** GLS aid: colour the fragments by κ·t at scale `scale` (units of the scene). */
  curvature: { on: boolean; scale: number };
  /** GLS aid: the similarity query across the panes' fragments (a long-press on a surface), or null. */
  similar: SimilarQuery | null;
  /** Result latencies (ms) measured so far, the latest last (at most LATENCY_SAMPLES). */
  latencies: number[];
  /** Alignment requests superseded before they were sent, and results dropped as stale. */
  superseded: number;
  stale: number;
}

export type ReassemblyCommand =
  | { type: 'scene/loading'; total: number }
  | { type: 'scene/fragment'; fragment: FragmentMeta }
  | { type: 'scene/ready' }
  /** Replaces the record and the view settings (a shared scene opened); the undo history starts empty. */
  | { type: 'scene/restore'; doc: Doc; view: RestoredView }
  | { type: 'scene/failed'; error: string }
  | { type: 'pane/assign'; side: Side; fragment: string }
  | { type: 'pane/assign-free'; fragment: string }
  | { type: 'marker/tap'; side: Side; anchor: Anchor }
  | { type: 'marker/move'; pair: number; side: Side; anchor: Anchor; phase: 'start' | 'move' | 'end' }
  | { type: 'marker/delete'; pair: number; side: Side }
  | { type: 'pair/delete'; pair: number }
  | { type: 'pair/select'; pair: number | null }
  | { type: 'assembly/validate' }
  | { type: 'assembly/ungroup'; fragment: string }
  | { type: 'history/undo' }
  | { type: 'history/redo' }
  | { type: 'camera/orbit'; view: PaneView; dYaw: number; dPitch: number }
  | { type: 'camera/zoom'; view: PaneView; factor: number }
  /** `fx`, `fy`: the drag as fractions of the view's height (right and down positive). */
  | { type: 'camera/pan'; view: PaneView; fx: number; fy: number }
  | { type: 'camera/focus'; view: PaneView; target: Vec3 }
  | { type: 'camera/reset'; view: PaneView }
  | { type: 'result/arrived'; ticket: AlignTicket; outcome: AlignOutcome }
  | { type: 'result/failed'; ticket: AlignTicket; error: string }
  | { type: 'result/shown'; input: number; latencyMs: number }
  | { type: 'engine/superseded' }
  | { type: 'view/transparent'; on: boolean }
  | { type: 'view/training'; on: boolean }
  | { type: 'view/curvature'; on?: boolean; scale?: number }
  | { type: 'view/similar'; similar: SimilarQuery | null };

/** The view settings a shared scene carries for this page. */
export interface RestoredView {
  selectedPair: number | null;
  cameras: Record<PaneView, CameraState> | null;
  transparent: boolean;
  training: boolean;
  curvature: { on: boolean; scale: number };
}

/** A similarity query from a pressed point: computing, then how many points are highlighted per pane. */
export interface SimilarQuery {
  pane: Side;
  fragment: string;
  point: number;
  status: 'computing' | 'done' | 'failed';
  /** Highlighted points in each pane (null until done). */
  count: Record<Side, number> | null;
  /** The threshold on D (the SIMILAR_FRACTION quantile), null until done. */
  threshold: number | null;
  /** Time in the worker (descriptors of the fragments not yet evaluated at these scales, then D), null until done. */
  ms: number | null;
}

export const LATENCY_SAMPLES = 1000;
/** The curvature colouring's scales: geometric from MIN to MAX (scene units; the demo statue is about 100 across). */
export const CURVATURE_SCALE_MIN = 0.4;
export const CURVATURE_SCALE_MAX = 8;
export const DEFAULT_CURVATURE_SCALE = 1.5;
export const HISTORY_LIMIT = 500;
/** The panes' vertical field of view, degrees (render uses the same). */
export const FOV_DEG = 40;
const PITCH_LIMIT = Math.PI / 2 - 0.02;

export function defaultCamera(target: Vec3 = [0, 0, 0]): CameraState {
  return { yaw: -Math.PI / 2, pitch: 0.3, distance: 2.8, target };
}

export function initialReassembly(): ReassemblyState {
  return {
    status: 'loading',
    loaded: 0,
    total: 0,
    error: null,
    fragments: [],
    doc: { panes: { left: null, right: null }, pairs: [], poses: {}, groups: [], nextGroup: 1, lastPane: 'left', history: [] },
    past: [],
    future: [],
    selectedPair: null,
    input: 0,
    result: null,
    resultError: null,
    cameras: { left: defaultCamera(), right: defaultCamera(), result: defaultCamera() },
    transparent: false,
    training: true,
    curvature: { on: false, scale: DEFAULT_CURVATURE_SCALE },
    similar: null,
    latencies: [],
    superseded: 0,
    stale: 0,
  };
}

// ---------------------------------------------------------------------------------------
// queries

export function other(side: Side): Side {
  return side === 'left' ? 'right' : 'left';
}

export function groupOf(doc: Doc, fragment: string): Group | null {
  return doc.groups.find((g) => g.fragments.includes(fragment)) ?? null;
}

/** The fragments a pane given `fragment` shows: its group, or itself. */
export function membersOf(doc: Doc, fragment: string): string[] {
  return groupOf(doc, fragment)?.fragments ?? [fragment];
}

export function isComplete(p: Pair): p is Pair & { left: Anchor; right: Anchor } {
  return p.left !== null && p.right !== null;
}

/**
 * The object a pane shows, in the frame of the pane's fragment: its members and each member's
 * transform into that frame (`P_frame⁻¹ P_member`). `key` names it for the engine's cache.
 */
export interface PaneObject {
  frame: string;
  members: string[];
  toFrame: Matrix[];
  key: string;
}

export function paneObject(doc: Doc, side: Side): PaneObject | null {
  const frame = doc.panes[side];
  if (frame === null) return null;
  const members = membersOf(doc, frame);
  if (members.length === 1) return { frame, members, toFrame: [[1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1]], key: frame };
  const inv = invert(doc.poses[frame]);
  const toFrame = members.map((m) => multiply(inv, doc.poses[m]));
  const key = `${frame}|${members.map((m, k) => `${m}:${matrixKey(toFrame[k])}`).join('|')}`;
  return { frame, members, toFrame, key };
}

/** Names both pane objects (a result is for these objects only). */
export function objectsKey(doc: Doc): string {
  return `${paneObject(doc, 'left')?.key ?? '-'}#${paneObject(doc, 'right')?.key ?? '-'}`;
}

/** Both panes hold objects and at least one pair is complete: the engine can align. */
export function alignable(doc: Doc): boolean {
  return doc.panes.left !== null && doc.panes.right !== null && doc.pairs.some(isComplete);
}

/** Centre (world) and radius of the fragments `members` at their current poses. */
export function bounds(state: ReassemblyState, members: string[], poses: Record<string, Matrix> = state.doc.poses): { center: Vec3; radius: number } {
  const metas = members.map((m) => state.fragments.find((f) => f.id === m)).filter((f): f is FragmentMeta => f !== undefined);
  if (metas.length === 0) return { center: [0, 0, 0], radius: 1 };
  const centres = metas.map((f) => apply(poses[f.id] ?? f.startPose, f.centroid));
  let total = 0;
  const c: Vec3 = [0, 0, 0];
  metas.forEach((f, k) => {
    for (let i = 0; i < 3; i++) c[i] += centres[k][i] * f.count;
    total += f.count;
  });
  for (let i = 0; i < 3; i++) c[i] /= Math.max(total, 1);
  let radius = 0;
  metas.forEach((f, k) => (radius = Math.max(radius, Math.hypot(centres[k][0] - c[0], centres[k][1] - c[1], centres[k][2] - c[2]) + f.diag / 2)));
  return { center: c, radius: Math.max(radius, 1e-6) };
}

/** The pose at which the result pane shows member `m` of B's group: `P_a T P_b⁻¹ P_m`. */
export function resultPoses(state: ReassemblyState): Record<string, Matrix> | null {
  const r = state.result;
  const { doc } = state;
  if (!r || doc.panes.left === null || doc.panes.right === null) return null;
  const move = multiply(multiply(doc.poses[doc.panes.left], r.transform), invert(doc.poses[doc.panes.right]));
  const out: Record<string, Matrix> = {};
  for (const m of membersOf(doc, doc.panes.right)) out[m] = multiply(move, doc.poses[m]);
  return out;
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

// ---------------------------------------------------------------------------------------
// the reducer

function record(state: ReassemblyState, doc: Doc): ReassemblyState {
  return { ...state, doc, past: [...state.past, state.doc].slice(-HISTORY_LIMIT), future: [] };
}

function clamp(v: number, lo: number, hi: number): number {
  return Math.max(lo, Math.min(hi, v));
}

/** The camera framing a pane's object: target on its centre. */
function frame(state: ReassemblyState, view: PaneView, doc: Doc): CameraState {
  const side: Side = view === 'result' ? 'left' : view;
  const f = doc.panes[side];
  const prev = state.cameras[view];
  if (f === null) return prev;
  return { ...defaultCamera(bounds(state, membersOf(doc, f), doc.poses).center), yaw: prev.yaw, pitch: prev.pitch };
}

function assign(state: ReassemblyState, side: Side, fragment: string): ReassemblyState {
  const { doc } = state;
  if (!state.fragments.some((f) => f.id === fragment)) return state;
  if (doc.panes[side] === fragment) return state;
  const members = membersOf(doc, fragment);
  const panes = { ...doc.panes, [side]: fragment };
  // The same object cannot be on both sides: it moves.
  const o = other(side);
  if (panes[o] !== null && members.includes(panes[o] as string)) panes[o] = null;
  const next: Doc = { ...doc, panes, pairs: [], lastPane: side };
  let s = record(state, next);
  s = { ...s, selectedPair: null, cameras: { ...s.cameras, [side]: frame(s, side, next) } };
  if (side === 'left' || panes.left === null) s = { ...s, cameras: { ...s.cameras, result: frame(s, 'result', next) } };
  return s;
}

function freePane(doc: Doc): Side {
  if (doc.panes.left === null) return 'left';
  if (doc.panes.right === null) return 'right';
  return doc.lastPane;
}

function tap(state: ReassemblyState, side: Side, anchor: Anchor): ReassemblyState {
  const { doc } = state;
  const shown = doc.panes[side];
  if (shown === null || !membersOf(doc, shown).includes(anchor.fragment)) return state;
  const o = other(side);
  // Complete the oldest pair opened in the other pane; else open a new one.
  const open = doc.pairs.find((p) => p[side] === null && p[o] !== null);
  if (open) {
    const pairs = doc.pairs.map((p) => (p === open ? { ...p, [side]: anchor } : p));
    return { ...record(state, { ...doc, pairs }), selectedPair: open.id };
  }
  const id = doc.pairs.reduce((m, p) => Math.max(m, p.id), 0) + 1;
  const pair: Pair = { id, left: null, right: null, [side]: anchor };
  return { ...record(state, { ...doc, pairs: [...doc.pairs, pair] }), selectedPair: id };
}

function moveMarker(state: ReassemblyState, cmd: Extract<ReassemblyCommand, { type: 'marker/move' }>): ReassemblyState {
  const { doc } = state;
  const pair = doc.pairs.find((p) => p.id === cmd.pair);
  const shown = doc.panes[cmd.side];
  if (!pair || pair[cmd.side] === null || shown === null || !membersOf(doc, shown).includes(cmd.anchor.fragment)) return state;
  const cur = pair[cmd.side] as Anchor;
  const same = cur.fragment === cmd.anchor.fragment && cur.point === cmd.anchor.point;
  const pairs = same ? doc.pairs : doc.pairs.map((p) => (p === pair ? { ...p, [cmd.side]: cmd.anchor } : p));
  const next = same ? doc : { ...doc, pairs };
  // A drag is one undo step: the record before it is recorded at its start.
  if (cmd.phase === 'start') return { ...record(state, next), selectedPair: cmd.pair };
  return next === doc ? state : { ...state, doc: next };
}

function deleteMarker(state: ReassemblyState, id: number, side: Side): ReassemblyState {
  const { doc } = state;
  const pair = doc.pairs.find((p) => p.id === id);
  if (!pair || pair[side] === null) return state;
  const rest: Pair = { ...pair, [side]: null };
  const pairs = rest.left === null && rest.right === null ? doc.pairs.filter((p) => p !== pair) : doc.pairs.map((p) => (p === pair ? rest : p));
  return { ...record(state, { ...doc, pairs }), selectedPair: pairs.some((p) => p.id === id) ? id : null };
}

function validate(state: ReassemblyState): ReassemblyState {
  if (!canValidate(state)) return state;
  const { doc } = state;
  const a = doc.panes.left as string;
  const poses = { ...doc.poses, ...resultPoses(state) };
  const ga = groupOf(doc, a);
  const bMembers = membersOf(doc, doc.panes.right as string);
  const gb = groupOf(doc, doc.panes.right as string);
  let groups = doc.groups.filter((g) => g !== ga && g !== gb);
  let nextGroup = doc.nextGroup;
  if (ga) groups = [...groups, { id: ga.id, fragments: [...ga.fragments, ...bMembers] }];
  else groups = [...groups, { id: `group-${nextGroup++}`, fragments: [a, ...bMembers] }];
  // Keep the groups in creation order.
  groups.sort((x, y) => Number(x.id.split('-')[1]) - Number(y.id.split('-')[1]));
  const joined = groups.find((g) => g.fragments.includes(a)) as Group;
  const event: AssemblyEvent = { op: 'join', group: joined.id, fragments: bMembers, pairs: doc.pairs.filter(isComplete), transform: (state.result as ResultState).transform };
  const history = [...doc.history, event];
  const next: Doc = { ...doc, poses, groups, nextGroup, pairs: [], panes: { left: a, right: null }, lastPane: 'right', history };
  const s = record(state, next);
  return { ...s, result: null, selectedPair: null, cameras: { ...s.cameras, left: frame(s, 'left', next), result: frame(s, 'result', next) } };
}

function ungroup(state: ReassemblyState, fragment: string): ReassemblyState {
  const { doc } = state;
  const g = groupOf(doc, fragment);
  if (!g) return state;
  const groups = doc.groups.filter((x) => x !== g);
  const history: AssemblyEvent[] = [...doc.history, { op: 'ungroup', group: g.id, fragments: g.fragments }];
  return { ...record(state, { ...doc, groups, pairs: [], history }), selectedPair: null };
}

function fromHistory(state: ReassemblyState, doc: Doc, past: Doc[], future: Doc[]): ReassemblyState {
  const panesChanged = doc.panes.left !== state.doc.panes.left || doc.panes.right !== state.doc.panes.right;
  let s: ReassemblyState = { ...state, doc, past, future, selectedPair: doc.pairs.some((p) => p.id === state.selectedPair) ? state.selectedPair : null };
  if (panesChanged) {
    s = { ...s, cameras: { left: frame(s, 'left', doc), right: frame(s, 'right', doc), result: frame(s, 'result', doc) } };
  }
  return s;
}

/**
 * A shared scene's record and view, checked against the fragments loaded (what names a missing
 * fragment or point is dropped, never trusted): the record replaces the current one with an
 * empty undo history.
 */
function restore(state: ReassemblyState, doc: Doc, view: RestoredView): ReassemblyState {
  const count = new Map(state.fragments.map((f) => [f.id, f.count]));
  const known = (id: string | null) => (id !== null && count.has(id) ? id : null);
  const anchorOk = (a: Anchor | null) => a === null || (count.has(a.fragment) && Number.isInteger(a.point) && a.point >= 0 && a.point < (count.get(a.fragment) as number));
  const seen = new Set<string>();
  const groups = doc.groups
    .map((g) => ({ id: g.id, fragments: g.fragments.filter((f) => count.has(f) && !seen.has(f) && (seen.add(f), true)) }))
    .filter((g) => g.fragments.length >= 2);
  const poses = { ...state.doc.poses };
  for (const [id, m] of Object.entries(doc.poses)) if (count.has(id) && m.length === 16 && m.every(Number.isFinite)) poses[id] = m;
  const groupNumbers = [...groups.map((g) => g.id), ...doc.history.map((h) => h.group)].map((id) => Number(/^group-(\d+)$/.exec(id)?.[1] ?? 0));
  let next: Doc = {
    panes: { left: known(doc.panes.left), right: known(doc.panes.right) },
    pairs: doc.pairs.filter((p) => (p.left !== null || p.right !== null) && anchorOk(p.left) && anchorOk(p.right)),
    poses,
    groups,
    nextGroup: Math.max(doc.nextGroup, 1 + Math.max(0, ...groupNumbers)),
    lastPane: doc.lastPane === 'right' ? 'right' : 'left',
    history: doc.history,
  };
  // One object per pane: B cannot be a member of A's group.
  if (next.panes.left !== null && next.panes.right !== null && membersOf(next, next.panes.left).includes(next.panes.right)) next = { ...next, panes: { ...next.panes, right: null }, pairs: [] };
  let s: ReassemblyState = {
    ...state,
    doc: next,
    past: [],
    future: [],
    result: null,
    resultError: null,
    similar: null,
    selectedPair: next.pairs.some((p) => p.id === view.selectedPair) ? view.selectedPair : null,
    transparent: view.transparent,
    training: view.training,
    curvature: { on: view.curvature.on, scale: clamp(view.curvature.scale, CURVATURE_SCALE_MIN, CURVATURE_SCALE_MAX) },
  };
  const cameras = view.cameras;
  s = { ...s, cameras: cameras ?? { left: frame(s, 'left', next), right: frame(s, 'right', next), result: frame(s, 'result', next) } };
  return s;
}

function camera(state: ReassemblyState, view: PaneView, f: (c: CameraState) => CameraState): ReassemblyState {
  return { ...state, cameras: { ...state.cameras, [view]: f(state.cameras[view]) } };
}

/** The radius of the object a view shows (what camera distances are multiples of). */
export function viewRadius(state: ReassemblyState, view: PaneView): number {
  const side: Side = view === 'result' ? 'left' : view;
  const f = state.doc.panes[side];
  if (f === null) return 1;
  return bounds(state, membersOf(state.doc, f)).radius;
}

function pan(state: ReassemblyState, view: PaneView, fx: number, fy: number): ReassemblyState {
  if (!Number.isFinite(fx) || !Number.isFinite(fy)) return state;
  const radius = viewRadius(state, view);
  return camera(state, view, (c) => {
    const h = 2 * c.distance * radius * Math.tan((FOV_DEG * Math.PI) / 360);
    const right: Vec3 = [-Math.sin(c.yaw), Math.cos(c.yaw), 0];
    const up: Vec3 = [-Math.sin(c.pitch) * Math.cos(c.yaw), -Math.sin(c.pitch) * Math.sin(c.yaw), Math.cos(c.pitch)];
    // Content follows the finger: the target moves the other way.
    const t: Vec3 = [0, 1, 2].map((i) => c.target[i] - fx * h * right[i] + fy * h * up[i]) as Vec3;
    return { ...c, target: t };
  });
}

function reduceInner(state: ReassemblyState, cmd: ReassemblyCommand): ReassemblyState {
  switch (cmd.type) {
    case 'scene/loading':
      return { ...initialReassembly(), total: cmd.total, training: state.training, transparent: state.transparent };
    case 'scene/fragment': {
      const f = cmd.fragment;
      const fragments = [...state.fragments.filter((x) => x.id !== f.id), f];
      fragments.sort((x, y) => x.id.localeCompare(y.id, 'en', { numeric: true }));
      return { ...state, fragments, loaded: fragments.length, doc: { ...state.doc, poses: { ...state.doc.poses, [f.id]: f.startPose } } };
    }
    case 'scene/ready':
      return { ...state, status: 'ready' };
    case 'scene/failed':
      return { ...state, status: 'error', error: cmd.error };
    case 'scene/restore':
      return restore(state, cmd.doc, cmd.view);
    case 'pane/assign':
      return assign(state, cmd.side, cmd.fragment);
    case 'pane/assign-free':
      return assign(state, freePane(state.doc), cmd.fragment);
    case 'marker/tap':
      return tap(state, cmd.side, cmd.anchor);
    case 'marker/move':
      return moveMarker(state, cmd);
    case 'marker/delete':
      return deleteMarker(state, cmd.pair, cmd.side);
    case 'pair/delete': {
      const { doc } = state;
      if (!doc.pairs.some((p) => p.id === cmd.pair)) return state;
      return { ...record(state, { ...doc, pairs: doc.pairs.filter((p) => p.id !== cmd.pair) }), selectedPair: null };
    }
    case 'pair/select':
      return { ...state, selectedPair: cmd.pair !== null && state.doc.pairs.some((p) => p.id === cmd.pair) ? cmd.pair : null };
    case 'assembly/validate':
      return validate(state);
    case 'assembly/ungroup':
      return ungroup(state, cmd.fragment);
    case 'history/undo': {
      if (state.past.length === 0) return state;
      const doc = state.past[state.past.length - 1];
      return fromHistory(state, doc, state.past.slice(0, -1), [state.doc, ...state.future]);
    }
    case 'history/redo': {
      if (state.future.length === 0) return state;
      const [doc, ...future] = state.future;
      return fromHistory(state, doc, [...state.past, state.doc], future);
    }
    case 'camera/orbit':
      if (!Number.isFinite(cmd.dYaw) || !Number.isFinite(cmd.dPitch)) return state;
      return camera(state, cmd.view, (c) => ({ ...c, yaw: c.yaw + cmd.dYaw, pitch: clamp(c.pitch + cmd.dPitch, -PITCH_LIMIT, PITCH_LIMIT) }));
    case 'camera/zoom':
      if (!(cmd.factor > 0) || !Number.isFinite(cmd.factor)) return state;
      return camera(state, cmd.view, (c) => ({ ...c, distance: clamp(c.distance / cmd.factor, 0.05, 40) }));
    case 'camera/pan':
      return pan(state, cmd.view, cmd.fx, cmd.fy);
    case 'camera/focus':
      if (!cmd.target.every(Number.isFinite)) return state;
      return camera(state, cmd.view, (c) => ({ ...c, target: [...cmd.target] as Vec3, distance: Math.max(0.3, c.distance * 0.6) }));
    case 'camera/reset':
      return camera(state, cmd.view, () => frame(state, cmd.view, state.doc));
    case 'result/arrived': {
      // A result for other pane objects (the panes changed since it was asked) is stale; so is
      // one older than the result shown. Otherwise it is shown, even if newer input is on its
      // way (its own result follows): during a drag the pane keeps following.
      if (cmd.ticket.objects !== objectsKey(state.doc) || !alignable(state.doc) || (state.result && state.result.input > cmd.ticket.input)) {
        return { ...state, stale: state.stale + 1 };
      }
      const result: ResultState = {
        ...cmd.outcome,
        left: state.doc.panes.left as string,
        right: state.doc.panes.right as string,
        objects: cmd.ticket.objects,
        input: cmd.ticket.input,
        latencyMs: null,
      };
      return { ...state, result, resultError: null };
    }
    case 'result/failed':
      if (cmd.ticket.objects !== objectsKey(state.doc)) return { ...state, stale: state.stale + 1 };
      return { ...state, resultError: cmd.error };
    case 'result/shown': {
      const r = state.result;
      if (!r || r.input !== cmd.input || r.latencyMs !== null) return state;
      return { ...state, result: { ...r, latencyMs: cmd.latencyMs }, latencies: [...state.latencies, cmd.latencyMs].slice(-LATENCY_SAMPLES) };
    }
    case 'engine/superseded':
      return { ...state, superseded: state.superseded + 1 };
    case 'view/transparent':
      return { ...state, transparent: cmd.on };
    case 'view/training':
      return { ...state, training: cmd.on };
    case 'view/curvature': {
      const scale = cmd.scale === undefined || !Number.isFinite(cmd.scale) ? state.curvature.scale : clamp(cmd.scale, CURVATURE_SCALE_MIN, CURVATURE_SCALE_MAX);
      const on = cmd.on ?? state.curvature.on;
      if (on === state.curvature.on && scale === state.curvature.scale) return state;
      return { ...state, curvature: { on, scale } };
    }
    case 'view/similar':
      return cmd.similar === state.similar ? state : { ...state, similar: cmd.similar };
  }
}

/** The reducer: a command's effect, with the alignment input bumped when its inputs changed. */
export function reduceReassembly(state: ReassemblyState, cmd: ReassemblyCommand): ReassemblyState {
  const next = reduceInner(state, cmd);
  if (next === state) return state;
  const a = state.doc;
  const b = next.doc;
  if (a.panes !== b.panes || a.pairs !== b.pairs || a.poses !== b.poses || a.groups !== b.groups) {
    const objectsChanged = objectsKey(a) !== objectsKey(b);
    return {
      ...next,
      input: next.input + 1,
      // A result is kept while only the pairs change (it is replaced by the next one); it goes
      // with the objects it was computed for.
      result: objectsChanged || !alignable(b) ? null : next.result,
      resultError: objectsChanged || !alignable(b) ? null : next.resultError,
      // the highlighted points go with the fragments they were computed on
      similar: objectsChanged ? null : next.similar,
    };
  }
  return next;
}

// ---------------------------------------------------------------------------------------
// the snapshot the test interface returns

export interface ReassemblySnapshot {
  status: ReassemblyState['status'];
  loaded: number;
  total: number;
  error: string | null;
  panes: Doc['panes'];
  pairs: Pair[];
  selectedPair: number | null;
  /** The transform of B (the right pane's fragment) into A's frame, row-major 4×4. */
  result:
    | (Omit<ResultState, 'objects' | 'input'> & {
        /** False while newer input is being aligned. */
        current: boolean;
        /** Against the reference assembly (training scenes). */
        error: PoseError | null;
      })
    | null;
  resultError: string | null;
  groups: Group[];
  fragments: {
    id: string;
    name: string;
    count: number;
    placed: boolean;
    group: string | null;
    pose: Matrix;
    referencePose: Matrix | null;
    error: FragmentError | null;
  }[];
  canUndo: boolean;
  canRedo: boolean;
  canValidate: boolean;
  transparent: boolean;
  training: boolean;
  curvature: { on: boolean; scale: number };
  similar: SimilarQuery | null;
  cameras: Record<PaneView, CameraState>;
  latencies: number[];
  superseded: number;
  stale: number;
}

export function reassemblySnapshot(state: ReassemblyState): ReassemblySnapshot {
  const errors = fragmentErrors(state);
  const r = state.result;
  const copy = <T>(v: T): T => JSON.parse(JSON.stringify(v)) as T;
  return copy({
    status: state.status,
    loaded: state.loaded,
    total: state.total,
    error: state.error,
    panes: state.doc.panes,
    pairs: state.doc.pairs,
    selectedPair: state.selectedPair,
    result: r
      ? {
          left: r.left,
          right: r.right,
          transform: r.transform,
          rms: r.rms,
          iterations: r.iterations,
          ms: r.ms,
          pairsUsed: r.pairsUsed,
          method: r.method,
          dT: r.dT,
          latencyMs: r.latencyMs,
          current: r.input === state.input,
          error: resultError(state),
        }
      : null,
    resultError: state.resultError,
    groups: state.doc.groups,
    fragments: state.fragments.map((f) => {
      const g = groupOf(state.doc, f.id);
      return {
        id: f.id,
        name: f.name,
        count: f.count,
        placed: g !== null,
        group: g?.id ?? null,
        pose: state.doc.poses[f.id] ?? f.startPose,
        referencePose: f.referencePose,
        error: errors[f.id] ?? null,
      };
    }),
    canUndo: state.past.length > 0,
    canRedo: state.future.length > 0,
    canValidate: canValidate(state),
    transparent: state.transparent,
    training: state.training,
    curvature: state.curvature,
    similar: state.similar,
    cameras: state.cameras,
    latencies: state.latencies,
    superseded: state.superseded,
    stale: state.stale,
  });
}

/** The p-quantile (0..1) of `values` (nearest rank), NaN for none. */
export function quantile(values: number[], p: number): number {
  if (values.length === 0) return NaN;
  const s = [...values].sort((a, b) => a - b);
  return s[Math.min(s.length - 1, Math.max(0, Math.ceil(p * s.length) - 1))];
}

/** The reassembly page's store: its state reduced by `reduceReassembly`; the snapshot is what
 * the test interface's `state()` shows of the workflow. */
export type ReassemblyStore = Store<ReassemblyState, ReassemblyCommand, ReassemblySnapshot>;

export function createReassemblyStore(initial: ReassemblyState = initialReassembly()): ReassemblyStore {
  return createStore(initial, reduceReassembly, reassemblySnapshot);
}
