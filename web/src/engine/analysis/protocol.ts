// Messages between the main thread (client.ts) and the engine worker (worker.ts), and between
// the engine worker and its evaluation workers (pool-worker.ts). Typed arrays cross as
// transferables: the sender gives up its buffer, nothing is copied, nothing becomes JSON.
import type { AnalysisBackend, AnalysisMode, BackendRequest } from '../../app/analysis/state';

/** Stored descriptor fields of the engine (gls-core similarity::Field). */
export type FieldIndex = 0 | 1 | 2 | 3;

export type EngineRequest =
  | { id: number; type: 'version' }
  /** The built-in analysis object with `points` points (exact normals). */
  /** `fragment`: the demo statue's fragment (0-based) instead of the analysis demo object. */
  | { id: number; type: 'demo'; points: number; fragment?: number }
  /** A file's bytes: parsed, given normals if it has none; replaces the cloud only on success. */
  | { id: number; type: 'import'; bytes: Uint8Array; name: string }
  /**
   * Analyses the current cloud: every point at every scale (`scales`, or the browser default
   * capped by `neighbourBudget`), on WebGPU in the engine worker or on `workers` evaluation
   * workers (0: in the engine worker), as `backend` asks (engine/backend.ts), in `mode` (exact, or
   * level of detail for coarse scales: every evaluator of the analysis, and the profiles of its
   * points, use it). Replies with `progress` messages, then `analyzed`.
   */
  | { id: number; type: 'analyze'; neighbourBudget: number; workers: number; scales: Float64Array | null; backend: BackendRequest; mode: AnalysisMode }
  /** Stops the running analysis (its reply says `cancelled`). */
  | { id: number; type: 'cancel' }
  | { id: number; type: 'field'; field: FieldIndex; scale: number }
  | { id: number; type: 'feature-values' }
  /** The full profile of one point at every scale, with its pertinence. */
  | { id: number; type: 'profile'; index: number }
  /** D from point `index` to every point, box prior over scale indices lo..=hi. */
  | { id: number; type: 'similarity'; index: number; lo: number; hi: number }
  /** The stored descriptors of some points (a test hook): `values` row-major (index, scale, [τ/t, tκ, φ, v]). */
  | { id: number; type: 'stored-rows'; indices: Uint32Array };

/** A cloud as the main thread receives it. */
export interface CloudReply {
  id: number;
  type: 'cloud';
  count: number;
  positions: Float32Array;
  normals: Float32Array;
  /** RGB bytes, or null. */
  colors: Uint8Array | null;
  format: string;
  normalsSource: 'exact' | 'file' | 'estimated';
  normalsNote: string;
}

export type EngineReply =
  | { type: 'ready'; version: string }
  | { type: 'failed'; error: string }
  /** Intermediate news of a long request (same id); `scales`, `workers`, `backend` and `mode` come
   * with the first of an analysis, `backend` and `workers` again whenever the evaluator changes. */
  | { id: number; type: 'progress'; phase: string; done: number; total: number; scales?: number[]; workers?: number; backend?: AnalysisBackend; mode?: AnalysisMode }
  | { id: number; type: 'version'; version: string }
  | CloudReply
  /** `superseded`: stopped because a new cloud or a new analysis replaced it (not by `cancel`). */
  | { id: number; type: 'analyzed'; scales: number[]; elapsedMs: number; workers: number; cancelled: boolean; superseded: boolean; backend: AnalysisBackend; mode: AnalysisMode }
  | { id: number; type: 'values'; values: Float32Array; computeMs: number }
  | {
      id: number;
      type: 'profile';
      /** Scale-major rows of gls-wasm FULL_FIELDS (14 values per scale). */
      rows: Float64Array;
      scales: Float64Array;
      mu: Float64Array;
      feature: number;
      pertinentIndices: Uint32Array;
      pertinentMu: Float64Array;
    }
  | { id: number; type: 'done' }
  | { id: number; type: 'error'; error: string };

/** Engine worker → evaluation worker (`mode`: the analysis's, so that its rows are the engine's). */
export type PoolRequest =
  | { type: 'init'; module: WebAssembly.Module; positions: Float64Array; normals: Float64Array; scales: Float64Array; mode: AnalysisMode }
  | { type: 'range'; start: number; end: number };

/** Evaluation worker → engine worker: rows are gls-wasm `evaluate_range` output. */
export type PoolReply =
  | { type: 'ready' }
  | { type: 'rows'; start: number; count: number; rows: Float32Array }
  | { type: 'error'; error: string };

/** gls-wasm FULL_FIELDS: the columns of a profile row. */
export const FULL_FIELDS = [
  'tau', 'eta_x', 'eta_y', 'eta_z', 'kappa', 'phi', 'dtau', 'deta_x', 'deta_y', 'deta_z', 'dkappa', 'v', 'n_neighbors', 'status',
] as const;

/** The buffers of a message, to pass as the transfer list of `postMessage`. */
export function transferables(msg: object): ArrayBuffer[] {
  const out: ArrayBuffer[] = [];
  for (const v of Object.values(msg)) {
    if (ArrayBuffer.isView(v) && v.buffer instanceof ArrayBuffer && !out.includes(v.buffer)) out.push(v.buffer);
  }
  return out;
}
