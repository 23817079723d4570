// The application state: plain JSON data (no typed arrays, no classes), so that a snapshot is
// `JSON.parse(JSON.stringify(state))` and the test API can return it as is. Large buffers
// (positions, descriptor fields, dissimilarities) live in the scene model (scene.ts), by id.
// Numbers that may be undefined (a fit that does not exist) are `null`, never NaN.

import { initialRadiance, type RadianceScaling } from '../radiance';

export type Route = 'analyze';

export type EngineStatus = 'starting' | 'ready' | 'error';

/** What the points are coloured by: a GLS field at the current scale, f_v, or plain shading. */
export type ColorBy = 'kappa_t' | 'v' | 'phi' | 'tau_t' | 'f_v' | 'shading' | 'scan';

/** A rigid pose: unit quaternion (x, y, z, w) and translation. Identity for now. */
export interface Pose {
  rotation: [number, number, number, number];
  translation: [number, number, number];
}

export type Vec3 = [number, number, number];

export interface FragmentInfo {
  id: string;
  name: string;
  /** 'demo' (built in) or 'file' (imported). */
  source: 'demo' | 'file';
  /** 'demo', 'ply', 'obj' or 'text'. */
  format: string;
  count: number;
  pose: Pose;
  /** Where the normals come from: 'exact' (the demo), 'file', or 'estimated' (PCA + MST). */
  normals: 'exact' | 'file' | 'estimated';
  /** Why the normals were estimated ('' when they were not). */
  normalsNote: string;
  hasColors: boolean;
  /** Bounding-sphere centre and radius (the camera frames them). */
  center: Vec3;
  radius: number;
}

export interface ContentState {
  /** 'loading' while a file or the demo is read, parsed and given normals. */
  status: 'empty' | 'loading' | 'ready';
  /** What is being loaded and the current step ('reading', 'parsing', 'normals'). */
  name: string | null;
  phase: string | null;
}

/** Which evaluator the analysis asks for (`?backend=cpu|gpu`; 'auto': WebGPU when the browser has it). */
export type BackendRequest = 'auto' | 'cpu' | 'gpu';

/** How the analysis evaluates (`?mode=exact|lod`): 'exact', every neighbour at every scale;
 * 'lod', level of detail for coarse scales (gls_core::lod: scale t fitted on the pyramid level
 * whose cell is at most t/4, as `pharos analyze --mode lod`). */
export type AnalysisMode = 'exact' | 'lod';

/** Where the analysis computes its descriptors (README "The analysis view"). */
export interface AnalysisBackend {
  /** 'webgpu': gls-gpu's WGSL kernels through the browser's WebGPU; 'cpu': the wasm evaluator. */
  kind: 'webgpu' | 'cpu';
  /** The WebGPU adapter that ran (or began) the evaluation; null when WebGPU did not run. */
  adapter: string | null;
  /** Why the CPU runs instead of WebGPU, or took over part-way; null when nothing fell back. */
  fallback: string | null;
  /** What was asked for. */
  requested: BackendRequest;
}

export interface AnalysisState {
  status: 'idle' | 'running' | 'done' | 'cancelled' | 'error';
  fragmentId: string | null;
  /** The analysed scales t_1 < … < t_S. */
  scales: number[];
  done: number;
  total: number;
  /** Worker threads evaluating (0: the engine worker alone). */
  workers: number;
  /** The neighbour budget that capped the largest scale (README "Scales in the browser"). */
  neighbourBudget: number;
  /** Wall time of the analysis (descriptors of every point at every scale), when done. */
  elapsedMs: number | null;
  error: string | null;
  /** Where the descriptors are computed; null until the running analysis has chosen. */
  backend: AnalysisBackend | null;
  /** How they are computed: the mode the engine ran (stored rows, colours and the picked point's
   * profile all come from it); 'exact' before any analysis. */
  mode: AnalysisMode;
}

export interface ViewState {
  /** Orbit angles of the camera around the target, in radians. */
  yaw: number;
  pitch: number;
  /** Camera distance as a multiple of the fragment radius. */
  distance: number;
  /** The orbit centre in world coordinates (null: the fragment's centre). */
  target: Vec3 | null;
  colorBy: ColorBy;
  /** Index into analysis.scales of the scale the view shows. */
  scaleIndex: number;
  /** Show the picked point's fitted sphere at the current scale. */
  showSphere: boolean;
}

export interface LegendState {
  /** The colouring this legend describes, and the scale index for per-scale fields. */
  colorBy: ColorBy;
  scaleIndex: number;
  label: string;
  palette: 'diverging' | 'sequential' | 'none';
  min: number;
  max: number;
}

/** One analysed scale of the picked point's profile. */
export interface ProfileRow {
  t: number;
  tau: number | null;
  kappa: number | null;
  phi: number | null;
  v: number | null;
  eta: Vec3 | null;
  status: 'stable' | 'unstable' | 'undefined';
}

export interface PertinentScale {
  scaleIndex: number;
  t: number;
  mu: number;
}

export interface PickedState {
  fragmentId: string;
  index: number;
  position: Vec3;
  status: 'loading' | 'ready' | 'error';
  profile: ProfileRow[];
  /** μ(t) at each analysed scale. */
  mu: number[];
  /** f_v of the point. */
  feature: number | null;
  /** Strongest first. */
  pertinent: PertinentScale[];
}

export interface QueryState {
  fragmentId: string;
  index: number;
  position: Vec3;
  /** The box prior: scale indices lo..=hi. */
  lo: number;
  hi: number;
  /** Points with D ≤ threshold are highlighted. */
  threshold: number;
  /** While true, each new result sets the threshold to its 5% quantile (until the user moves it). */
  autoThreshold: boolean;
  status: 'running' | 'ready' | 'error';
  /** Bumped by every change of point or range: results of older requests are dropped. */
  seq: number;
  /** Points highlighted (D ≤ threshold), when ready. */
  highlighted: number | null;
  /** Time of D in the engine (wasm) and from request to colours updated, for the last result. */
  computeMs: number | null;
  latencyMs: number | null;
  error: string | null;
}

export interface Notice {
  kind: 'error' | 'info';
  message: string;
}

export interface AppState {
  version: 2;
  route: Route;
  engine: { status: EngineStatus; version: string | null; error: string | null };
  content: ContentState;
  fragments: FragmentInfo[];
  analysis: AnalysisState;
  view: ViewState;
  legend: LegendState | null;
  picked: PickedState | null;
  query: QueryState | null;
  /** The message shown in the page's alert region (role="alert"). */
  notice: Notice | null;
  /** Detail enhancement of the shading (app/radiance.ts); 'object' mode reads κ·t at the view's
   * scale. */
  radianceScaling: RadianceScaling;
  /** Eye-dome lighting: edges outlined by depth in the view (render/radiance-pass.ts). */
  eyeDome: boolean;
  /** Frames drawn by the renderer. */
  frames: number;
}

export const IDENTITY_POSE: Pose = { rotation: [0, 0, 0, 1], translation: [0, 0, 0] };

export function initialView(): ViewState {
  return { yaw: 0, pitch: 0.4, distance: 2.5, target: null, colorBy: 'kappa_t', scaleIndex: 0, showSphere: false };
}

export function initialState(route: Route = 'analyze'): AppState {
  return {
    version: 2,
    route,
    engine: { status: 'starting', version: null, error: null },
    content: { status: 'empty', name: null, phase: null },
    fragments: [],
    analysis: {
      status: 'idle',
      fragmentId: null,
      scales: [],
      done: 0,
      total: 0,
      workers: 0,
      neighbourBudget: 0,
      elapsedMs: null,
      error: null,
      backend: null,
      mode: 'exact',
    },
    view: initialView(),
    legend: null,
    picked: null,
    query: null,
    notice: null,
    radianceScaling: initialRadiance(),
    eyeDome: false,
    frames: 0,
  };
}

/** The fragment the analysis view shows (the last one loaded). */
export function currentFragment(s: AppState): FragmentInfo | null {
  return s.fragments.length > 0 ? s.fragments[s.fragments.length - 1] : null;
}

/** True when the current content is loaded and its analysis is complete. */
export function isAnalysed(s: AppState): boolean {
  const f = currentFragment(s);
  return f !== null && s.content.status === 'ready' && s.analysis.status === 'done' && s.analysis.fragmentId === f.id;
}

/** How the page names where a finished analysis ran ("GLS on WebGPU (adapter)", "GLS on the CPU
 * (wasm, 2 workers)"); `workers`: the CPU evaluation workers (0: the engine worker alone). */
export function backendLabel(b: AnalysisBackend | null, workers: number): string {
  if (!b) return '';
  if (b.kind === 'webgpu') return `GLS on WebGPU (${b.adapter ?? 'unnamed adapter'})`;
  const w = workers > 0 ? `${workers} worker${workers > 1 ? 's' : ''}` : 'the engine worker';
  return `GLS on the CPU (wasm, ${w})`;
}

/** What the page adds to `backendLabel` for the mode: nothing for exact evaluation. */
export function modeLabel(mode: AnalysisMode): string {
  return mode === 'lod' ? ' · level of detail for coarse scales' : '';
}
