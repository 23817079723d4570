// Options read from the page URL's query string (pure: the caller passes `location.search`).
//   demo=N      points of the built-in demo (default 200000)
//   budget=N    neighbour budget that caps the largest analysed scale (default below)
//   workers=N   evaluation workers (default: one per core, at most 6; 0 = the engine worker alone)
//   fragment=fragment-NN  open fragment NN of the demo statue (the reassembly page's) instead of
//               the analysis demo, with its 60 000 points (unless demo=N says otherwise)
//   backend=cpu|gpu  the analysis evaluator: the wasm CPU workers, or WebGPU (an error notice and
//               the CPU when the browser has none); default: WebGPU when available, else the CPU
//   mode=exact|lod   exact evaluation (default), or level of detail for coarse scales (gls_core::lod,
//               fraction 1/4, on either backend; `pharos analyze --mode lod`)
import type { AnalysisMode, BackendRequest } from './state';

/** Default neighbour budget of the browser's scale set (README "Scales in the browser"). */
export const DEFAULT_NEIGHBOUR_BUDGET = 1500;
export const DEFAULT_DEMO_POINTS = 200_000;

export interface AppParams {
  demoPoints: number;
  neighbourBudget: number;
  /** null: decide from the number of cores. */
  workers: number | null;
  /** The demo statue's fragment to open (0-based), or null for the analysis demo object. */
  demoFragment: number | null;
  /** `?backend=`: 'auto' unless the URL says cpu or gpu (webgpu is taken for gpu). */
  backend: BackendRequest;
  /** `?mode=`: 'lod' when the URL says lod, else 'exact'. */
  mode: AnalysisMode;
}

/** Points of a demo statue fragment (`pharos demo reassembly`'s default). */
export const DEMO_FRAGMENT_POINTS = 60_000;

function intParam(q: URLSearchParams, name: string, lo: number, hi: number): number | null {
  const raw = q.get(name);
  if (raw === null || raw.trim() === '') return null;
  const v = Number(raw);
  if (!Number.isFinite(v)) return null;
  return Math.min(hi, Math.max(lo, Math.round(v)));
}

export function parseParams(search: string): AppParams {
  const q = new URLSearchParams(search);
  return {
    demoPoints: intParam(q, 'demo', 1000, 2_000_000) ?? (/^fragment-\d{2}$/.test(q.get('fragment') ?? '') ? DEMO_FRAGMENT_POINTS : DEFAULT_DEMO_POINTS),
    neighbourBudget: intParam(q, 'budget', 15, 1_000_000) ?? DEFAULT_NEIGHBOUR_BUDGET,
    workers: intParam(q, 'workers', 0, 16),
    demoFragment: /^fragment-(\d{2})$/.test(q.get('fragment') ?? '') ? Number((q.get('fragment') as string).slice(9)) - 1 : null,
    backend: backendParam(q.get('backend')),
    mode: modeParam(q.get('mode')),
  };
}

function modeParam(raw: string | null): AnalysisMode {
  return (raw ?? '').trim().toLowerCase() === 'lod' ? 'lod' : 'exact';
}

function backendParam(raw: string | null): BackendRequest {
  const v = (raw ?? '').trim().toLowerCase();
  if (v === 'cpu' || v === 'wasm') return 'cpu';
  if (v === 'gpu' || v === 'webgpu') return 'gpu';
  return 'auto';
}

/** Evaluation workers for `cores` logical cores (the browser's hardwareConcurrency). */
export function defaultWorkers(cores: number | undefined): number {
  const c = cores !== undefined && Number.isFinite(cores) && cores > 0 ? Math.floor(cores) : 2;
  return Math.max(1, Math.min(6, c));
}
