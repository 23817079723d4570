// Every change of the reassembly state is a command: a plain object reduced by
// `reduceReassembly` (a pure function), and the page's store that dispatches them.
import { changeRadiance, type RadianceScaling } from '../radiance';
import { createStore, type Store } from '../store';
import { removeFragment, ungroup, validate } from './assembly';
import { frameView, PITCH_LIMIT, pan, withCamera } from './camera';
import { acceptSnap, followRecord, moveHand, releaseHand, snapArrived, toggleDirect } from './direct';
import { alignable, objectsKey, type Anchor, type Doc } from './doc';
import { fromHistory, record } from './history';
import { clearMarks, stroke, type MarkMode } from './marks';
import { clamp, type Matrix, type Vec3 } from './math';
import { deleteMarker, moveMarker, tap } from './pairs';
import { assign, freePane } from './panes';
import { restore, type RestoredView } from './restore';
import { showHypothesis, withHypotheses, type AlignOutcome, type AlignTicket, type ResultHypotheses, type ResultState } from './result';
import type { SimilarQuery } from './similar';
import { reassemblySnapshot, type ReassemblySnapshot } from './snapshot';
import { curvatureBounds, fitCurvature, initialReassembly, LATENCY_SAMPLES, type FragmentMeta, type PaneView, type ReassemblyState, type Side } from './state';

export type ReassemblyCommand =
  | { type: 'scene/loading'; total: number }
  /** More fragments are being opened into the current session (`count` of them). */
  | { type: 'scene/adding'; count: number }
  /** One of the fragments being opened could not be loaded (it will not come). */
  | { type: 'scene/skipped' }
  | { type: 'fragment/remove'; fragment: string }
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
  /** "Draw line" / "Mark skin" on (or null: off): what a one-finger drag in a manipulation pane paints. */
  | { type: 'marks/mode'; mode: MarkMode | null }
  /** A paint stroke's points since its last event (marks.ts `stroke`): `start` until the record changes (one undo step), then `move`. */
  | { type: 'marks/stroke'; side: Side; mode: MarkMode; anchors: Anchor[]; phase: 'start' | 'move' }
  /** "Clear marks": the marks of the fragments in both panes (one undo step). */
  | { type: 'marks/clear' }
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
  /** The alternatives of the result for `ticket` (several starts, verified). */
  | { type: 'result/hypotheses'; ticket: AlignTicket; hypotheses: Omit<ResultHypotheses, 'shown'> }
  /** "Next alternative": the result shows the next of its alternatives. */
  | { type: 'result/next-alternative' }
  | { type: 'engine/superseded' }
  | { type: 'view/transparent'; on: boolean }
  | { type: 'view/training'; on: boolean }
  | { type: 'view/curvature'; on?: boolean; scale?: number }
  | { type: 'view/similar'; similar: SimilarQuery | null }
  /** Radiance Scaling: fields left out keep their value. */
  | ({ type: 'view/radiance' } & Partial<RadianceScaling>)
  | { type: 'view/eye-dome'; on: boolean }
  /** The tangible mode (direct.ts): on or off; a move of B by a world rigid motion; the clutch; let go; the magnet's answer; "Accept snap". */
  | { type: 'direct/toggle'; on: boolean }
  /** `hand` 1: the second hand turns A (default 0: B moves). */
  | { type: 'direct/move'; world: Matrix; hand?: 0 | 1 }
  | { type: 'direct/clutch'; engaged: boolean }
  | { type: 'direct/release' }
  | { type: 'direct/snapped'; seq: number; objects: string; outcome: { transform: Matrix; rms: number; support: number; snapped: boolean; dT?: number } }
  | { type: 'direct/accept' };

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
    case 'scene/adding':
      return { ...state, status: 'loading', total: Math.max(state.total, state.loaded) + cmd.count, error: null };
    case 'scene/skipped':
      return { ...state, total: Math.max(state.loaded, state.total - 1) };
    case 'fragment/remove':
      return removeFragment(state, cmd.fragment);
    case 'scene/ready':
      return { ...state, status: 'ready', total: state.loaded, curvature: fitCurvature(state) };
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
    case 'marks/mode':
      return cmd.mode === state.markMode ? state : { ...state, markMode: cmd.mode };
    case 'marks/stroke':
      return stroke(state, cmd.side, cmd.mode, cmd.anchors, cmd.phase);
    case 'marks/clear':
      return clearMarks(state);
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
      return withCamera(state, cmd.view, (c) => ({ ...c, yaw: c.yaw + cmd.dYaw, pitch: clamp(c.pitch + cmd.dPitch, -PITCH_LIMIT, PITCH_LIMIT) }));
    case 'camera/zoom':
      if (!(cmd.factor > 0) || !Number.isFinite(cmd.factor)) return state;
      return withCamera(state, cmd.view, (c) => ({ ...c, distance: clamp(c.distance / cmd.factor, 0.05, 40) }));
    case 'camera/pan':
      return pan(state, cmd.view, cmd.fx, cmd.fy);
    case 'camera/focus':
      if (!cmd.target.every(Number.isFinite)) return state;
      return withCamera(state, cmd.view, (c) => ({ ...c, target: [...cmd.target] as Vec3, distance: Math.max(0.3, c.distance * 0.6) }));
    case 'camera/reset':
      return withCamera(state, cmd.view, () => frameView(state, cmd.view, state.doc));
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
        aligned: cmd.outcome.transform,
        hypotheses: null,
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
    case 'result/hypotheses': {
      const r = state.result;
      if (!r || r.input !== cmd.ticket.input || r.objects !== cmd.ticket.objects || cmd.ticket.input !== state.input) return { ...state, stale: state.stale + 1 };
      return { ...state, result: withHypotheses(r, cmd.hypotheses) };
    }
    case 'result/next-alternative': {
      const r = state.result;
      if (!r?.hypotheses || r.hypotheses.poses.length < 2) return state;
      return { ...state, result: showHypothesis(r, r.hypotheses.shown + 1) };
    }
    case 'engine/superseded':
      return { ...state, superseded: state.superseded + 1 };
    case 'view/transparent':
      return { ...state, transparent: cmd.on };
    case 'view/training':
      return { ...state, training: cmd.on };
    case 'view/curvature': {
      const given = cmd.scale !== undefined && Number.isFinite(cmd.scale);
      const scale = given ? clamp(cmd.scale as number, ...curvatureBounds(state)) : state.curvature.scale;
      const on = cmd.on ?? state.curvature.on;
      const chosen = given || state.curvature.chosen === true;
      if (on === state.curvature.on && scale === state.curvature.scale && chosen === (state.curvature.chosen === true)) return state;
      return { ...state, curvature: { on, scale, chosen } };
    }
    case 'view/similar':
      return cmd.similar === state.similar ? state : { ...state, similar: cmd.similar };
    case 'view/eye-dome':
      return cmd.on === state.eyeDome ? state : { ...state, eyeDome: cmd.on };
    case 'view/radiance': {
      const radianceScaling = changeRadiance(state.radianceScaling, cmd);
      return radianceScaling === state.radianceScaling ? state : { ...state, radianceScaling };
    }
    case 'direct/toggle':
      return toggleDirect(state, cmd.on);
    case 'direct/move':
      return moveHand(state, cmd.world, cmd.hand ?? 0);
    case 'direct/clutch':
      return cmd.engaged === state.direct.clutch || !state.direct.on ? state : { ...state, direct: { ...state.direct, clutch: cmd.engaged } };
    case 'direct/release':
      return releaseHand(state);
    case 'direct/snapped':
      return snapArrived(state, cmd.seq, cmd.objects, cmd.outcome);
    case 'direct/accept':
      return acceptSnap(state);
  }
}

/** The reducer: a command's effect, with the alignment input bumped when its inputs changed. */
export function reduceReassembly(state: ReassemblyState, cmd: ReassemblyCommand): ReassemblyState {
  const inner = reduceInner(state, cmd);
  if (inner === state) return state;
  const next = cmd.type.startsWith('direct/') ? inner : followRecord(state, inner);
  const a = state.doc;
  const b = next.doc;
  if (a.panes !== b.panes || a.pairs !== b.pairs || a.poses !== b.poses || a.groups !== b.groups || a.removed !== b.removed || a.marks !== b.marks) {
    const objectsChanged = objectsKey(a) !== objectsKey(b);
    return {
      ...next,
      input: next.input + 1,
      // A result is kept while only the pairs or the marks change (it is replaced by the next
      // one); it goes with the objects it was computed for.
      result: objectsChanged || !alignable(b) ? null : next.result,
      resultError: objectsChanged || !alignable(b) ? null : next.resultError,
      // the highlighted points go with the fragments they were computed on
      similar: objectsChanged ? null : next.similar,
    };
  }
  return next;
}

/** The reassembly page's store: its state reduced by `reduceReassembly`; the snapshot is what
 * the test interface's `state()` shows of the workflow. */
export type ReassemblyStore = Store<ReassemblyState, ReassemblyCommand, ReassemblySnapshot>;

export function createReassemblyStore(initial: ReassemblyState = initialReassembly()): ReassemblyStore {
  return createStore(initial, reduceReassembly, reassemblySnapshot);
}
