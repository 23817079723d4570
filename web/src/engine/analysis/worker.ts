// The engine worker: the only place (with its evaluation workers, pool-worker.ts) that loads the
// wasm package (gls-wasm, built into ./pkg by scripts/build.sh). Posts `ready` (or `failed`)
// once, then answers requests.
//
// It owns the current cloud (gls-wasm PointCloud) and its Analyzer, which stores every point's
// descriptors compactly (f32, scale-major) as the analysis runs. An analysis evaluates point
// ranges on WebGPU when the worker has it (gls-wasm GpuAnalyzer: gls-gpu's WGSL kernels; one
// range in flight, sized to a fraction of a second, so that `cancel` and other requests are
// answered meanwhile), or hands them to a pool of evaluation workers (one wasm instance each, same
// cloud and scales), or with no pool evaluates them itself, yielding between them. If WebGPU
// cannot start or an evaluation fails, the CPU evaluates what remains (backend.ts decides and
// words it); every path stores the same rows (gls-wasm COMPACT_FIELDS).
//
// The analysis's mode (exact, or level of detail for coarse scales: gls_core::lod, fraction 1/4)
// is that of every evaluator: the engine's Analyzer (`Analyzer.from_cloud_with_mode`, which also
// computes the tapped point's profile, `evaluate_full`, so that in LOD mode the profile is the LOD
// fit that the colours show, in f64), each evaluation worker's and the GpuAnalyzer's.
import type { AnalysisBackend, AnalysisMode } from '../../app/analysis/state';
import { adapterName, gpuBackend, gpuFailed, gpuUnavailable, GPU_FIRST_CHUNK, nextGpuChunk, planBackend, softwareAdapter, softwareSkipped, type AdapterIdentity } from './backend';
import init, * as wasm from '../pkg/gls_wasm.js';
import wasmUrl from '../pkg/gls_wasm_bg.wasm?url';
import { transferables, type EngineReply, type EngineRequest, type PoolReply, type PoolRequest } from './protocol';

const scope = self as unknown as DedicatedWorkerGlobalScope;

/** Points per evaluated range: small enough for progress to move and a cancel to land soon. */
const CHUNK = 2048;
/** Normals are estimated from this many nearest neighbours (gls-core normals::DEFAULT_K). */
const NORMAL_K = 16;

function post(reply: EngineReply): void {
  scope.postMessage(reply, transferables(reply));
}

function message(e: unknown): string {
  return e instanceof Error ? e.message : String(e);
}

/** Lets queued messages (cancel, field requests) run before the next chunk. */
function yieldToEvents(): Promise<void> {
  return new Promise((resolve) => {
    const ch = new MessageChannel();
    ch.port1.onmessage = () => resolve();
    ch.port2.postMessage(null);
  });
}

interface Current {
  cloud: wasm.PointCloud;
  /** f64 copies for the evaluation workers. */
  positions: Float64Array;
  normals: Float64Array;
  analyzer: wasm.Analyzer | null;
  scales: Float64Array | null;
  /** The analysis is complete (every point stored). */
  analysed: boolean;
  featureValues: Float32Array | null;
}

let module: WebAssembly.Module | null = null;
let current: Current | null = null;
/** The running analysis, if any. */
let running: { cancelled: boolean; superseded: boolean; stop: () => void } | null = null;

function replaceCloud(cloud: wasm.PointCloud): Current {
  stopAnalysis(true);
  if (current) {
    current.analyzer?.free();
    current.cloud.free();
  }
  current = {
    cloud,
    positions: cloud.positions,
    normals: cloud.normals,
    analyzer: null,
    scales: null,
    analysed: false,
    featureValues: null,
  };
  return current;
}

/** Stops the running analysis; `superseded` when its cloud is being replaced. */
function stopAnalysis(superseded = false): void {
  if (running) {
    running.cancelled = true;
    running.superseded = superseded;
    running.stop();
    running = null;
  }
}

function cloudReply(id: number, c: Current): EngineReply {
  const colors = c.cloud.colors;
  return {
    id,
    type: 'cloud',
    count: c.cloud.len,
    positions: Float32Array.from(c.positions),
    normals: Float32Array.from(c.normals),
    colors: colors.length > 0 ? colors : null,
    format: c.cloud.format,
    normalsSource: c.cloud.normals_source as 'exact' | 'file' | 'estimated',
    normalsNote: c.cloud.note,
  };
}

function requireAnalyzer(): { c: Current; a: wasm.Analyzer } {
  if (!current?.analyzer) throw new Error('no analysis has been started for the current cloud');
  return { c: current, a: current.analyzer };
}

/** Evaluates `from..n` on a pool of evaluation workers, storing the rows as they arrive. */
function runPool(
  c: Current,
  a: wasm.Analyzer,
  scales: Float64Array,
  mode: AnalysisMode,
  workers: number,
  from: number,
  token: { cancelled: boolean },
  onStored: (count: number) => void,
): { done: Promise<void>; stop: () => void } {
  const n = c.cloud.len;
  const pool: Worker[] = [];
  let next = from;
  let finished = 0;
  const chunks = Math.ceil((n - from) / CHUNK);
  let settle!: { resolve: () => void; reject: (e: Error) => void };
  const done = new Promise<void>((resolve, reject) => (settle = { resolve, reject }));
  const stop = () => {
    for (const w of pool) w.terminate();
    pool.length = 0;
    settle.resolve();
  };
  const give = (w: Worker) => {
    if (next >= n) return;
    const req: PoolRequest = { type: 'range', start: next, end: Math.min(n, next + CHUNK) };
    next = req.end;
    w.postMessage(req);
  };
  for (let k = 0; k < workers; k++) {
    const w = new Worker(new URL('./pool-worker.ts', import.meta.url), { type: 'module', name: `pharos-eval-${k}` });
    pool.push(w);
    w.onmessage = (ev: MessageEvent<PoolReply>) => {
      if (token.cancelled) return;
      const r = ev.data;
      if (r.type === 'error') {
        stop();
        settle.reject(new Error(`evaluation worker: ${r.error}`));
        return;
      }
      if (r.type === 'rows') {
        onStored(a.store_compact(r.start, r.rows));
        finished++;
        if (finished === chunks) {
          stop();
          return;
        }
      }
      give(w);
    };
    w.onerror = (ev) => {
      stop();
      settle.reject(new Error(`evaluation worker: ${ev.message || 'failed to start'}`));
    };
    // Each worker gets its own copies (the engine keeps its own for the next analysis).
    const init: PoolRequest = { type: 'init', module: module as WebAssembly.Module, positions: c.positions.slice(), normals: c.normals.slice(), scales: scales.slice(), mode };
    w.postMessage(init, transferables(init));
  }
  return { done, stop };
}

/** `navigator.gpu` of this worker (WebGPU is exposed to dedicated workers), with the adapter
 * info that names it; the types are local (the DOM lib of TypeScript has no WebGPU). */
type AdapterInfo = { vendor?: string; architecture?: string; device?: string; description?: string; isFallbackAdapter?: boolean };
type Adapter = { info?: AdapterInfo; isFallbackAdapter?: boolean };
function webGpu(): { requestAdapter(): Promise<Adapter | null> } | null {
  const gpu = (navigator as unknown as { gpu?: { requestAdapter(): Promise<Adapter | null> } }).gpu;
  return gpu ?? null;
}

/** The adapter's info (with `isFallbackAdapter`, on the info in newer browsers, on the adapter
 * in older ones), or why there is none (`requestAdapter` resolves to null without one). */
async function probeAdapter(): Promise<{ info: AdapterIdentity } | { error: string }> {
  try {
    const adapter = await webGpu()?.requestAdapter();
    if (!adapter) return { error: 'the browser offers no WebGPU adapter' };
    const info = adapter.info ?? {};
    return { info: { vendor: info.vendor, architecture: info.architecture, device: info.device, description: info.description, isFallbackAdapter: info.isFallbackAdapter ?? adapter.isFallbackAdapter } };
  } catch (e) {
    return { error: `requestAdapter failed: ${message(e)}` };
  }
}

async function analyze(req: Extract<EngineRequest, { type: 'analyze' }>): Promise<EngineReply> {
  if (!current) throw new Error('no point cloud is loaded');
  stopAnalysis(true);
  const c = current;
  const t0 = performance.now();
  const scales = req.scales && req.scales.length > 0 ? req.scales : wasm.browser_default_scales(c.positions, req.neighbourBudget);
  c.analyzer?.free();
  c.analyzer = null;
  c.analysed = false;
  c.featureValues = null;
  const mode: AnalysisMode = req.mode === 'lod' ? 'lod' : 'exact';
  const lod = mode === 'lod';
  const a = wasm.Analyzer.from_cloud_with_mode(c.cloud, scales, lod);
  c.analyzer = a;
  c.scales = scales;
  const n = a.len;
  const cpuWorkers = n >= 4 * CHUNK && module ? Math.max(0, Math.floor(req.workers)) : 0;
  const token = { cancelled: false, superseded: false, stop: (): void => undefined };
  running = token;
  const scaleList = Array.from(scales);
  const reply = (backend: AnalysisBackend, workers: number): EngineReply => ({
    id: req.id,
    type: 'analyzed',
    scales: scaleList,
    elapsedMs: performance.now() - t0,
    workers,
    cancelled: token.cancelled || stored < n,
    superseded: token.superseded,
    backend,
    mode,
  });
  let stored = 0;

  // The evaluator: WebGPU first unless the CPU is asked for or there is no navigator.gpu.
  const plan = planBackend(req.backend, webGpu() !== null);
  let backend = plan.cpu;
  let gpu: wasm.GpuAnalyzer | null = null;
  if (plan.tryGpu) {
    const probe = await probeAdapter();
    const software = 'info' in probe && req.backend !== 'gpu' ? softwareAdapter(probe.info) : null;
    if ('error' in probe) {
      backend = gpuUnavailable(req.backend, probe.error);
    } else if (software !== null) {
      backend = softwareSkipped(req.backend, software);
    } else if (!token.cancelled) {
      try {
        gpu = await wasm.GpuAnalyzer.create(c.positions, c.normals, scales, lod);
        backend = gpuBackend(req.backend, adapterName(gpu.adapter, probe.info));
      } catch (e) {
        backend = gpuUnavailable(req.backend, message(e));
      }
    }
    if (token.cancelled) {
      gpu?.free();
      if (running === token) running = null;
      return reply(backend, 0);
    }
  }

  let workers = gpu ? 0 : cpuWorkers;
  post({ id: req.id, type: 'progress', phase: 'analysing', done: 0, total: n, scales: scaleList, workers, backend, mode });
  let lastPost = 0;
  const onStored = (count: number) => {
    stored += count;
    const now = performance.now();
    if (now - lastPost > 50 || stored === n) {
      lastPost = now;
      post({ id: req.id, type: 'progress', phase: 'analysing', done: stored, total: n });
    }
  };

  // WebGPU: one range in flight, each sized from the last one's time (backend.ts nextGpuChunk).
  let next = 0;
  if (gpu) {
    let size = GPU_FIRST_CHUNK;
    try {
      while (next < n && !token.cancelled) {
        const end = Math.min(n, next + size);
        const t = performance.now();
        const rows = (await gpu.evaluateRange(next, end)) as Float32Array;
        if (token.cancelled) break;
        onStored(a.store_compact(next, rows));
        size = nextGpuChunk(end - next, performance.now() - t);
        next = end;
      }
    } catch (e) {
      if (!token.cancelled) {
        backend = gpuFailed(backend, message(e), next, n);
        workers = cpuWorkers;
        post({ id: req.id, type: 'progress', phase: 'analysing', done: stored, total: n, workers, backend });
      }
    } finally {
      gpu.free();
    }
  }

  // The CPU: what WebGPU did not evaluate (everything, on the CPU path).
  if (next < n && !token.cancelled) {
    if (workers > 0) {
      const pool = runPool(c, a, scales, mode, workers, next, token, onStored);
      token.stop = pool.stop;
      await pool.done;
    } else {
      for (let start = next; start < n && !token.cancelled; start += CHUNK) {
        onStored(a.store_range(start, start + CHUNK));
        await yieldToEvents();
      }
    }
  }
  if (running === token) running = null;
  const cancelled = token.cancelled || stored < n;
  if (!cancelled && current === c && c.analyzer === a) {
    c.analysed = true;
    c.featureValues = a.feature_values();
    // The engine's own evaluator (profiles) is built once the rows are in, after this reply.
    if (workers > 0) setTimeout(() => c.analyzer === a && a.prepare(), 0);
  }
  return reply(backend, workers);
}

async function handle(req: EngineRequest): Promise<EngineReply> {
  switch (req.type) {
    case 'version':
      return { id: req.id, type: 'version', version: wasm.version() };
    case 'demo': {
      post({ id: req.id, type: 'progress', phase: 'generating', done: 0, total: 1 });
      return cloudReply(req.id, replaceCloud(req.fragment === undefined ? wasm.demo_analysis_object(req.points) : wasm.demo_reassembly_cloud(req.fragment, req.points)));
    }
    case 'import': {
      post({ id: req.id, type: 'progress', phase: 'parsing', done: 0, total: 1 });
      await yieldToEvents();
      const cloud = wasm.parse_point_cloud(req.bytes, req.name);
      try {
        if (cloud.normals_source === 'none') {
          post({ id: req.id, type: 'progress', phase: 'normals', done: 0, total: 1 });
          await yieldToEvents();
          cloud.estimate_normals(NORMAL_K);
        }
      } catch (e) {
        cloud.free();
        throw e;
      }
      return cloudReply(req.id, replaceCloud(cloud));
    }
    case 'analyze':
      return analyze(req);
    case 'cancel':
      stopAnalysis();
      return { id: req.id, type: 'done' };
    case 'field': {
      const { a } = requireAnalyzer();
      const t0 = performance.now();
      const values = a.field(req.field, req.scale);
      return { id: req.id, type: 'values', values, computeMs: performance.now() - t0 };
    }
    case 'feature-values': {
      const { c, a } = requireAnalyzer();
      const t0 = performance.now();
      const values = c.featureValues ? c.featureValues.slice() : a.feature_values();
      return { id: req.id, type: 'values', values, computeMs: performance.now() - t0 };
    }
    case 'profile': {
      const { c, a } = requireAnalyzer();
      const rows = new Float64Array(a.evaluate_full(req.index));
      const scales = c.scales as Float64Array;
      const v = new Float64Array(scales.length);
      for (let k = 0; k < scales.length; k++) v[k] = rows[k * 14 + 11];
      const p = wasm.pertinence_of(scales, v);
      const reply: EngineReply = {
        id: req.id,
        type: 'profile',
        rows,
        scales: scales.slice(),
        mu: new Float64Array(p.mu),
        feature: p.feature,
        pertinentIndices: new Uint32Array(p.indices),
        pertinentMu: new Float64Array(p.values),
      };
      p.free();
      return reply;
    }
    case 'similarity': {
      const { c, a } = requireAnalyzer();
      if (!c.analysed) throw new Error('the analysis is not complete: similarity needs every point');
      const t0 = performance.now();
      const values = a.similarity(req.index, req.lo, req.hi);
      return { id: req.id, type: 'values', values, computeMs: performance.now() - t0 };
    }
    case 'stored-rows': {
      const { a } = requireAnalyzer();
      const t0 = performance.now();
      const values = a.stored_rows(req.indices);
      return { id: req.id, type: 'values', values, computeMs: performance.now() - t0 };
    }
  }
}

async function start(): Promise<boolean> {
  try {
    const response = await fetch(wasmUrl);
    if (!response.ok) throw new Error(`${wasmUrl}: HTTP ${response.status}`);
    module = await WebAssembly.compile(await response.arrayBuffer());
    await init({ module_or_path: module });
    post({ type: 'ready', version: wasm.version() });
    return true;
  } catch (e) {
    post({ type: 'failed', error: `wasm: ${message(e)}` });
    return false;
  }
}

const started = start();

scope.onmessage = async (ev: MessageEvent<EngineRequest>) => {
  const req = ev.data;
  if (!(await started)) {
    post({ id: req.id, type: 'error', error: 'engine failed to start' });
    return;
  }
  try {
    post(await handle(req));
  } catch (e) {
    post({ id: req.id, type: 'error', error: message(e) });
  }
};
