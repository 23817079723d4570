// The main-thread side of the engine: starts the worker and turns requests into promises.
import type { AnalysisBackend, AnalysisMode, BackendRequest } from '../../app/analysis/state';
import { transferables, type CloudReply, type EngineReply, type EngineRequest, type FieldIndex } from './protocol';

type Pending = { resolve: (r: EngineReply) => void; reject: (e: Error) => void; progress?: (p: Progress) => void };

/** Distributes `Omit` over a union (keeps each variant's own fields). */
type WithoutId<T> = T extends unknown ? Omit<T, 'id'> : never;

export interface Progress {
  phase: string;
  done: number;
  total: number;
  scales?: number[];
  workers?: number;
  /** With the first progress of an analysis, and whenever the evaluator changes. */
  backend?: AnalysisBackend;
  /** With the first progress of an analysis: the mode it runs in. */
  mode?: AnalysisMode;
}

export type CloudData = Omit<CloudReply, 'id' | 'type'>;

export interface AnalysisResult {
  scales: number[];
  elapsedMs: number;
  workers: number;
  cancelled: boolean;
  /** Stopped because its cloud or the analysis itself was replaced (ignore it). */
  superseded: boolean;
  /** Where the descriptors were computed (the last evaluator, with the reason of a fallback). */
  backend: AnalysisBackend;
  /** How: exact, or level of detail for coarse scales. */
  mode: AnalysisMode;
}

export interface ProfileData {
  scales: Float64Array;
  /** 14 values per scale (protocol.ts FULL_FIELDS). */
  rows: Float64Array;
  mu: Float64Array;
  feature: number;
  pertinentIndices: Uint32Array;
  pertinentMu: Float64Array;
}

export interface Engine {
  /** Resolves with the wasm version once the worker has loaded it; rejects if it failed. */
  readonly ready: Promise<string>;
  version(): Promise<string>;
  /** The analysis demo object, or with `fragment` (0-based) a fragment of the demo statue. */
  loadDemo(points: number, onProgress?: (p: Progress) => void, fragment?: number): Promise<CloudData>;
  /** Parses a file in the worker (the bytes are transferred); the current cloud stays on failure. */
  importFile(bytes: Uint8Array, name: string, onProgress?: (p: Progress) => void): Promise<CloudData>;
  /** `mode`: default 'exact'. */
  analyze(opts: { neighbourBudget: number; workers: number; scales?: Float64Array; backend?: BackendRequest; mode?: AnalysisMode }, onProgress?: (p: Progress) => void): Promise<AnalysisResult>;
  cancel(): Promise<void>;
  field(field: FieldIndex, scale: number): Promise<{ values: Float32Array; computeMs: number }>;
  featureValues(): Promise<{ values: Float32Array; computeMs: number }>;
  profile(index: number): Promise<ProfileData>;
  similarity(index: number, lo: number, hi: number): Promise<{ values: Float32Array; computeMs: number }>;
  /** The stored descriptors of `indices` (test hook): row-major (index, scale, [τ/t, tκ, φ, v]), NaN where undefined. */
  storedRows(indices: number[]): Promise<Float32Array>;
  terminate(): void;
}

function unexpected(r: EngineReply): Error {
  return new Error(`engine: unexpected reply ${r.type}`);
}

export function startEngine(): Engine {
  const worker = new Worker(new URL('./worker.ts', import.meta.url), { type: 'module', name: 'pharos-engine' });
  const pending = new Map<number, Pending>();
  let nextId = 1;
  let settle!: { resolve: (v: string) => void; reject: (e: Error) => void };
  const ready = new Promise<string>((resolve, reject) => (settle = { resolve, reject }));

  worker.onmessage = (ev: MessageEvent<EngineReply>) => {
    const reply = ev.data;
    if (reply.type === 'ready') return settle.resolve(reply.version);
    if (reply.type === 'failed') return settle.reject(new Error(reply.error));
    const p = pending.get(reply.id);
    if (!p) return;
    if (reply.type === 'progress') {
      p.progress?.({ phase: reply.phase, done: reply.done, total: reply.total, scales: reply.scales, workers: reply.workers, backend: reply.backend, mode: reply.mode });
      return;
    }
    pending.delete(reply.id);
    if (reply.type === 'error') p.reject(new Error(reply.error));
    else p.resolve(reply);
  };
  worker.onerror = (ev: ErrorEvent) => {
    const err = new Error(`engine worker: ${ev.message || 'failed to load'}`);
    settle.reject(err);
    for (const p of pending.values()) p.reject(err);
    pending.clear();
  };

  function call(req: WithoutId<EngineRequest>, progress?: (p: Progress) => void): Promise<EngineReply> {
    const msg = { ...req, id: nextId++ } as EngineRequest;
    return new Promise((resolve, reject) => {
      pending.set(msg.id, { resolve, reject, progress });
      worker.postMessage(msg, transferables(msg));
    });
  }

  async function cloud(req: WithoutId<EngineRequest>, progress?: (p: Progress) => void): Promise<CloudData> {
    const r = await call(req, progress);
    if (r.type !== 'cloud') throw unexpected(r);
    const { id: _id, type: _type, ...data } = r;
    return data;
  }

  async function values(req: WithoutId<EngineRequest>): Promise<{ values: Float32Array; computeMs: number }> {
    const r = await call(req);
    if (r.type !== 'values') throw unexpected(r);
    return { values: r.values, computeMs: r.computeMs };
  }

  return {
    ready,
    async version() {
      const r = await call({ type: 'version' });
      if (r.type !== 'version') throw unexpected(r);
      return r.version;
    },
    loadDemo: (points, onProgress, fragment) => cloud(fragment === undefined ? { type: 'demo', points } : { type: 'demo', points, fragment }, onProgress),
    importFile: (bytes, name, onProgress) => cloud({ type: 'import', bytes, name }, onProgress),
    async analyze(opts, onProgress) {
      const req = { type: 'analyze' as const, neighbourBudget: opts.neighbourBudget, workers: opts.workers, scales: opts.scales ?? null, backend: opts.backend ?? 'auto', mode: opts.mode ?? 'exact' };
      const r = await call(req, onProgress);
      if (r.type !== 'analyzed') throw unexpected(r);
      return { scales: r.scales, elapsedMs: r.elapsedMs, workers: r.workers, cancelled: r.cancelled, superseded: r.superseded, backend: r.backend, mode: r.mode };
    },
    async cancel() {
      await call({ type: 'cancel' });
    },
    field: (field, scale) => values({ type: 'field', field, scale }),
    featureValues: () => values({ type: 'feature-values' }),
    async profile(index) {
      const r = await call({ type: 'profile', index });
      if (r.type !== 'profile') throw unexpected(r);
      return r;
    },
    similarity: (index, lo, hi) => values({ type: 'similarity', index, lo, hi }),
    storedRows: async (indices) => (await values({ type: 'stored-rows', indices: Uint32Array.from(indices) })).values,
    terminate: () => worker.terminate(),
  };
}
