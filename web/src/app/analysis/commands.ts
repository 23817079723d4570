// Every change of state is a command: a plain object reduced by `reduce` (a pure function),
// so that undo/redo and replay can be added without touching the callers.
import { changeRadiance, type RadianceScaling } from '../radiance';
import { createStore, jsonCopy, type Store } from '../store';
import { orbitFrame } from './geometry';
import type {
  AnalysisBackend,
  AnalysisMode,
  AppState,
  ColorBy,
  FragmentInfo,
  LegendState,
  PertinentScale,
  ProfileRow,
  QueryState,
  Route,
  Vec3,
} from './state';
import { currentFragment, initialView } from './state';

export type Command =
  | { type: 'route/set'; route: Route }
  | { type: 'engine/ready'; version: string }
  | { type: 'engine/failed'; error: string }
  | { type: 'content/loading'; name: string; phase: string }
  | { type: 'content/phase'; phase: string }
  /** A new fragment replaces the shown one (the view, pick and query are reset). */
  | { type: 'content/loaded'; fragment: FragmentInfo }
  /** Loading failed: the previous content stays, the message goes to the alert region. */
  | { type: 'content/failed'; message: string }
  | { type: 'notice/show'; kind: 'error' | 'info'; message: string }
  | { type: 'notice/dismiss' }
  /** `mode`: what the engine runs (default 'exact'). */
  | { type: 'analysis/started'; fragmentId: string; scales: number[]; total: number; workers: number; neighbourBudget: number; mode?: AnalysisMode }
  | { type: 'analysis/progress'; done: number }
  /** The running analysis chose (or changed) its evaluator; `workers`: CPU evaluation workers now. */
  | { type: 'analysis/backend'; backend: AnalysisBackend; workers: number }
  | { type: 'analysis/finished'; elapsedMs: number }
  | { type: 'analysis/cancelled' }
  | { type: 'analysis/failed'; error: string }
  | { type: 'view/orbit'; dYaw: number; dPitch: number }
  | { type: 'view/zoom'; factor: number }
  /** Moves the scene by (dx, dy) world units along the camera's right and up (the orbit centre
   * moves the other way): what a drag of so many pixels does. */
  | { type: 'view/pan'; dx: number; dy: number }
  /** Orbit around `target` and move closer (double-tap). */
  | { type: 'view/focus'; target: Vec3 }
  | { type: 'view/color-by'; colorBy: ColorBy }
  | { type: 'view/scale'; index: number }
  | { type: 'view/sphere'; show: boolean }
  /** Radiance Scaling: fields left out keep their value. */
  | ({ type: 'view/radiance' } & Partial<RadianceScaling>)
  /** Eye-dome lighting on or off. */
  | { type: 'view/eye-dome'; on: boolean }
  | { type: 'legend/set'; legend: LegendState }
  | { type: 'pick/set'; fragmentId: string; index: number; position: Vec3 }
  | {
      type: 'pick/profile';
      fragmentId: string;
      index: number;
      profile: ProfileRow[];
      mu: number[];
      feature: number | null;
      pertinent: PertinentScale[];
    }
  | { type: 'pick/failed'; fragmentId: string; index: number; error: string }
  /** Choose one of the picked point's pertinent scales: the slider goes there, the sphere shows. */
  | { type: 'pick/choose-scale'; scaleIndex: number }
  | { type: 'pick/clear' }
  | { type: 'query/start'; fragmentId: string; index: number; position: Vec3 }
  | { type: 'query/range'; lo: number; hi: number }
  | { type: 'query/threshold'; threshold: number }
  | { type: 'query/result'; seq: number; threshold: number | null; highlighted: number; computeMs: number }
  /** From the request to the first frame drawn with its highlight. */
  | { type: 'query/latency'; seq: number; latencyMs: number }
  | { type: 'query/highlighted'; highlighted: number }
  | { type: 'query/failed'; seq: number; error: string }
  | { type: 'query/clear' }
  | { type: 'render/frame' };

const PITCH_LIMIT = Math.PI / 2 - 0.01;
export const MIN_DISTANCE = 0.02;
export const MAX_DISTANCE = 50;

function clampIndex(i: number, s: number): number {
  return Math.max(0, Math.min(Math.max(0, s - 1), Math.round(i)));
}

export function reduce(state: AppState, cmd: Command): AppState {
  switch (cmd.type) {
    case 'route/set':
      return { ...state, route: cmd.route };
    case 'engine/ready':
      return { ...state, engine: { status: 'ready', version: cmd.version, error: null } };
    case 'engine/failed':
      return { ...state, engine: { status: 'error', version: state.engine.version, error: cmd.error } };
    case 'content/loading':
      return { ...state, content: { ...state.content, status: 'loading', name: cmd.name, phase: cmd.phase } };
    case 'content/phase':
      return { ...state, content: { ...state.content, phase: cmd.phase } };
    case 'content/loaded': {
      const view = { ...initialView(), colorBy: state.view.colorBy === 'scan' && !cmd.fragment.hasColors ? 'kappa_t' : state.view.colorBy };
      return {
        ...state,
        content: { status: 'ready', name: cmd.fragment.name, phase: null },
        fragments: [cmd.fragment],
        analysis: { ...state.analysis, status: 'idle', fragmentId: null, scales: [], done: 0, total: 0, elapsedMs: null, error: null },
        view,
        legend: null,
        picked: null,
        query: null,
      };
    }
    case 'content/failed':
      return {
        ...state,
        content: { status: state.fragments.length > 0 ? 'ready' : 'empty', name: currentFragment(state)?.name ?? null, phase: null },
        notice: { kind: 'error', message: cmd.message },
      };
    case 'notice/show':
      return { ...state, notice: { kind: cmd.kind, message: cmd.message } };
    case 'notice/dismiss':
      return state.notice === null ? state : { ...state, notice: null };
    case 'analysis/started':
      return {
        ...state,
        analysis: {
          status: 'running',
          fragmentId: cmd.fragmentId,
          scales: cmd.scales,
          done: 0,
          total: cmd.total,
          workers: cmd.workers,
          neighbourBudget: cmd.neighbourBudget,
          elapsedMs: null,
          error: null,
          backend: null,
          mode: cmd.mode ?? 'exact',
        },
        view: { ...state.view, scaleIndex: clampIndex(state.view.scaleIndex, cmd.scales.length) },
      };
    case 'analysis/progress':
      if (state.analysis.status !== 'running') return state;
      return { ...state, analysis: { ...state.analysis, done: Math.min(cmd.done, state.analysis.total) } };
    case 'analysis/backend':
      if (state.analysis.status !== 'running') return state;
      return { ...state, analysis: { ...state.analysis, backend: cmd.backend, workers: cmd.workers } };
    case 'analysis/finished':
      if (state.analysis.status !== 'running') return state;
      return { ...state, analysis: { ...state.analysis, status: 'done', done: state.analysis.total, elapsedMs: cmd.elapsedMs } };
    case 'analysis/cancelled':
      if (state.analysis.status !== 'running') return state;
      return { ...state, analysis: { ...state.analysis, status: 'cancelled' } };
    case 'analysis/failed':
      return { ...state, analysis: { ...state.analysis, status: 'error', error: cmd.error }, notice: { kind: 'error', message: `Analysis failed: ${cmd.error}` } };
    case 'view/orbit': {
      const pitch = Math.max(-PITCH_LIMIT, Math.min(PITCH_LIMIT, state.view.pitch + cmd.dPitch));
      return { ...state, view: { ...state.view, yaw: state.view.yaw + cmd.dYaw, pitch } };
    }
    case 'view/zoom': {
      if (!(cmd.factor > 0) || !Number.isFinite(cmd.factor)) return state;
      const distance = Math.max(MIN_DISTANCE, Math.min(MAX_DISTANCE, state.view.distance / cmd.factor));
      return { ...state, view: { ...state.view, distance } };
    }
    case 'view/pan': {
      const f = currentFragment(state);
      if (!f || !Number.isFinite(cmd.dx) || !Number.isFinite(cmd.dy)) return state;
      const { right, up } = orbitFrame(state.view.yaw, state.view.pitch);
      const t = state.view.target ?? f.center;
      const target: Vec3 = [0, 1, 2].map((k) => t[k] - cmd.dx * right[k] + cmd.dy * up[k]) as Vec3;
      return { ...state, view: { ...state.view, target } };
    }
    case 'view/focus':
      return {
        ...state,
        view: { ...state.view, target: cmd.target, distance: Math.max(MIN_DISTANCE, Math.min(state.view.distance, 0.6 * state.view.distance)) },
      };
    case 'view/color-by':
      return { ...state, view: { ...state.view, colorBy: cmd.colorBy } };
    case 'view/scale': {
      const scaleIndex = clampIndex(cmd.index, state.analysis.scales.length);
      return scaleIndex === state.view.scaleIndex ? state : { ...state, view: { ...state.view, scaleIndex } };
    }
    case 'view/sphere':
      return { ...state, view: { ...state.view, showSphere: cmd.show } };
    case 'view/radiance': {
      const radianceScaling = changeRadiance(state.radianceScaling, cmd);
      return radianceScaling === state.radianceScaling ? state : { ...state, radianceScaling };
    }
    case 'view/eye-dome':
      return cmd.on === state.eyeDome ? state : { ...state, eyeDome: cmd.on };
    case 'legend/set':
      return { ...state, legend: cmd.legend };
    case 'pick/set':
      return {
        ...state,
        picked: {
          fragmentId: cmd.fragmentId,
          index: cmd.index,
          position: cmd.position,
          status: 'loading',
          profile: [],
          mu: [],
          feature: null,
          pertinent: [],
        },
      };
    case 'pick/profile': {
      const p = state.picked;
      if (!p || p.fragmentId !== cmd.fragmentId || p.index !== cmd.index) return state;
      return { ...state, picked: { ...p, status: 'ready', profile: cmd.profile, mu: cmd.mu, feature: cmd.feature, pertinent: cmd.pertinent } };
    }
    case 'pick/failed': {
      const p = state.picked;
      if (!p || p.fragmentId !== cmd.fragmentId || p.index !== cmd.index) return state;
      return { ...state, picked: { ...p, status: 'error' }, notice: { kind: 'error', message: cmd.error } };
    }
    case 'pick/choose-scale':
      return {
        ...state,
        view: { ...state.view, scaleIndex: clampIndex(cmd.scaleIndex, state.analysis.scales.length), showSphere: true },
      };
    case 'pick/clear':
      return { ...state, picked: null, view: { ...state.view, showSphere: false } };
    case 'query/start': {
      const s = state.analysis.scales.length;
      const prev = state.query;
      const q: QueryState = {
        fragmentId: cmd.fragmentId,
        index: cmd.index,
        position: cmd.position,
        lo: prev ? prev.lo : 0,
        hi: prev ? prev.hi : Math.max(0, s - 1),
        threshold: prev ? prev.threshold : 0,
        autoThreshold: prev ? prev.autoThreshold : true,
        status: 'running',
        seq: (prev?.seq ?? 0) + 1,
        highlighted: null,
        computeMs: prev?.computeMs ?? null,
        latencyMs: prev?.latencyMs ?? null,
        error: null,
      };
      return { ...state, query: q };
    }
    case 'query/range': {
      const q = state.query;
      if (!q) return state;
      const s = state.analysis.scales.length;
      let lo = clampIndex(cmd.lo, s);
      let hi = clampIndex(cmd.hi, s);
      if (lo > hi) [lo, hi] = [hi, lo];
      if (lo === q.lo && hi === q.hi) return state;
      return { ...state, query: { ...q, lo, hi, status: 'running', seq: q.seq + 1 } };
    }
    case 'query/threshold': {
      const q = state.query;
      if (!q || !(cmd.threshold >= 0)) return state;
      return { ...state, query: { ...q, threshold: cmd.threshold, autoThreshold: false } };
    }
    case 'query/result': {
      const q = state.query;
      if (!q || q.seq !== cmd.seq) return state;
      return {
        ...state,
        query: {
          ...q,
          status: 'ready',
          threshold: cmd.threshold ?? q.threshold,
          highlighted: cmd.highlighted,
          computeMs: cmd.computeMs,
          error: null,
        },
      };
    }
    case 'query/latency': {
      const q = state.query;
      if (!q || q.seq !== cmd.seq || !Number.isFinite(cmd.latencyMs)) return state;
      return { ...state, query: { ...q, latencyMs: cmd.latencyMs } };
    }
    case 'query/highlighted': {
      const q = state.query;
      if (!q || q.highlighted === cmd.highlighted) return state;
      return { ...state, query: { ...q, highlighted: cmd.highlighted } };
    }
    case 'query/failed': {
      const q = state.query;
      if (!q || q.seq !== cmd.seq) return state;
      return { ...state, query: { ...q, status: 'error', error: cmd.error }, notice: { kind: 'error', message: cmd.error } };
    }
    case 'query/clear':
      return { ...state, query: null };
    case 'render/frame':
      return { ...state, frames: state.frames + 1 };
  }
}

/** The analysis page's store: its state reduced by `reduce`; the snapshot is a JSON copy. */
export type AnalysisStore = Store<AppState, Command>;

export function createAnalysisStore(initial: AppState): AnalysisStore {
  return createStore(initial, reduce, jsonCopy);
}
