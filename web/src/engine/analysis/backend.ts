// The analysis engine's choice of evaluator, as pure functions (unit-tested in web/test/backend.test.ts;
// worker.ts does the effects): WebGPU (gls-wasm GpuAnalyzer, gls-gpu's WGSL kernels) when the
// browser has it, the wasm CPU workers otherwise or when WebGPU fails, and what to tell the user.
import type { AnalysisBackend, BackendRequest, Notice } from '../../app/analysis/state';

/** What to try first for an analysis. */
export interface BackendPlan {
  /** Create a GpuAnalyzer (it may still fail: no adapter, device lost, …). */
  tryGpu: boolean;
  /** The backend when WebGPU is not tried. */
  cpu: AnalysisBackend;
}

/** `hasWebGpu`: `navigator.gpu` exists in the worker that evaluates. */
export function planBackend(requested: BackendRequest, hasWebGpu: boolean): BackendPlan {
  if (requested === 'cpu') return { tryGpu: false, cpu: { kind: 'cpu', adapter: null, fallback: null, requested } };
  const fallback = hasWebGpu ? null : 'WebGPU is not available in this browser (no navigator.gpu)';
  return { tryGpu: hasWebGpu, cpu: { kind: 'cpu', adapter: null, fallback, requested } };
}

/** The backend once a GpuAnalyzer was created on `adapter`. */
export function gpuBackend(requested: BackendRequest, adapter: string): AnalysisBackend {
  return { kind: 'webgpu', adapter, fallback: null, requested };
}

/** What identifies an adapter: its info (GPUAdapterInfo) and whether the browser calls it a fallback adapter. */
export interface AdapterIdentity {
  vendor?: string;
  architecture?: string;
  device?: string;
  description?: string;
  isFallbackAdapter?: boolean;
}

/**
 * Why `adapter` is not worth using by default, or null: a fallback adapter (the browser's
 * word: `isFallbackAdapter`), or a software renderer by name (SwiftShader, llvmpipe, lavapipe,
 * WARP). On those the WGSL kernels run on the CPU through an emulation, far slower than the
 * wasm workers (the 200k demo: about 245 s against 14 s on this 2-core machine).
 */
export function softwareAdapter(adapter: AdapterIdentity): string | null {
  const name = [adapter.description, adapter.vendor, adapter.architecture, adapter.device]
    .map((x) => (x ?? '').trim())
    .filter((x, i, all) => x !== '' && all.indexOf(x) === i)
    .join(' ');
  if (/swiftshader|llvmpipe|lavapipe|softpipe|\bwarp\b|software/i.test(name)) return `the only WebGPU adapter is a software renderer (${name})`;
  if (adapter.isFallbackAdapter === true) return `the only WebGPU adapter is the browser's fallback adapter${name ? ` (${name})` : ''}`;
  return null;
}

/** The CPU by choice: the adapter is a software one (`?backend=gpu` uses it anyway). */
export function softwareSkipped(requested: BackendRequest, reason: string): AnalysisBackend {
  return { kind: 'cpu', adapter: null, fallback: `${reason}: the CPU workers are faster (?backend=gpu uses it anyway)`, requested };
}

/** The CPU after `GpuAnalyzer.create` rejected (typically: the browser has no WebGPU adapter). */
export function gpuUnavailable(requested: BackendRequest, reason: string): AnalysisBackend {
  return { kind: 'cpu', adapter: null, fallback: `WebGPU could not start: ${reason}`, requested };
}

/** The CPU taking over from `done` of `total` points after a WebGPU evaluation failed. */
export function gpuFailed(gpu: AnalysisBackend, reason: string, done: number, total: number): AnalysisBackend {
  const rest = done > 0 ? `; the CPU evaluates the remaining ${(total - done).toLocaleString('en')} of ${total.toLocaleString('en')} points` : '';
  return { kind: 'cpu', adapter: gpu.adapter, fallback: `WebGPU evaluation failed: ${reason}${rest}`, requested: gpu.requested };
}

/** What the alert region says about the backend: an error when WebGPU was asked for and the CPU
 * runs instead; news when WebGPU began and failed; nothing for the ordinary fallback of a
 * browser without WebGPU (the info panel says it). */
export function backendNotice(b: AnalysisBackend): Notice | null {
  if (b.kind !== 'cpu' || b.fallback === null) return null;
  if (b.requested === 'gpu') return { kind: 'error', message: `WebGPU was asked for (?backend=gpu) but cannot be used: ${b.fallback}. The analysis runs on the CPU.` };
  if (b.adapter !== null) return { kind: 'info', message: `${b.fallback}.` };
  return null;
}

/** The adapter as people know it. wgpu names a browser adapter after `GPUAdapterInfo.description`,
 * which browsers often leave empty ("unnamed adapter (BrowserWebGpu, Cpu)"): then the vendor and
 * architecture that the page's own `requestAdapter` reports stand in (e.g. "google swiftshader"). */
export function adapterName(described: string, info: { vendor?: string; architecture?: string; device?: string; description?: string } | null): string {
  const unnamed = 'unnamed adapter';
  if (!described.startsWith(unnamed) || !info) return described;
  const name = [info.description, info.vendor, info.architecture, info.device]
    .map((x) => (x ?? '').trim())
    .filter((x, i, all) => x !== '' && all.indexOf(x) === i)
    .join(' ');
  return name ? name + described.slice(unnamed.length) : described;
}

/** Points of the first WebGPU range: small, since it also compiles the pipelines. */
export const GPU_FIRST_CHUNK = 256;
/** Bounds of a WebGPU range (the upper one is gls-gpu's largest single submission). */
export const GPU_MIN_CHUNK = 64;
export const GPU_MAX_CHUNK = 16384;
/** Aim of one WebGPU range: progress moves and a cancel lands within about this long. */
export const GPU_TARGET_MS = 400;

/** The next WebGPU range from the last one (`points` in `ms`): aimed at GPU_TARGET_MS, at most
 * doubling, within [GPU_MIN_CHUNK, GPU_MAX_CHUNK]: ranges stay small on a slow (software)
 * adapter and grow to the cap on a fast GPU. */
export function nextGpuChunk(points: number, ms: number): number {
  if (!(points > 0)) return GPU_FIRST_CHUNK;
  const aimed = ms > 0 && Number.isFinite(ms) ? Math.round((points * GPU_TARGET_MS) / ms) : 2 * points;
  return Math.max(GPU_MIN_CHUNK, Math.min(GPU_MAX_CHUNK, 2 * points, aimed));
}
