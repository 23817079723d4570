// The analysis engine's choice of evaluator (engine/backend.ts), its state (app reducer) and its
// words (notice, info panel label): pure, no browser, no wasm.
import { describe, expect, it } from 'vitest';
import { reduce, type Command } from '../src/app/analysis/commands';
import { backendLabel, initialState, modeLabel, type AnalysisBackend, type AppState } from '../src/app/analysis/state';
import {
  adapterName,
  backendNotice,
  gpuBackend,
  gpuFailed,
  gpuUnavailable,
  GPU_FIRST_CHUNK,
  GPU_MAX_CHUNK,
  GPU_MIN_CHUNK,
  GPU_TARGET_MS,
  nextGpuChunk,
  planBackend,
  softwareAdapter,
  softwareSkipped,
} from '../src/engine/analysis/backend';

describe('the choice of evaluator', () => {
  it('passes over a software or fallback WebGPU adapter, and says why', () => {
    // what headless Chromium's SwiftShader reports, and what wgpu's names carry
    expect(softwareAdapter({ vendor: 'google', architecture: 'swiftshader', device: '', description: '' })).toMatch(/software renderer \(google swiftshader\)/);
    expect(softwareAdapter({ description: 'llvmpipe (LLVM 15.0.6, 256 bits)' })).toMatch(/software renderer/);
    expect(softwareAdapter({ vendor: 'intel', architecture: 'gen-12lp', isFallbackAdapter: true })).toMatch(/fallback adapter \(intel gen-12lp\)/);
    // a real GPU is used
    expect(softwareAdapter({ vendor: 'apple', architecture: 'metal-3', isFallbackAdapter: false })).toBeNull();
    expect(softwareAdapter({ vendor: 'nvidia', architecture: 'ada', description: 'NVIDIA GeForce RTX 4060' })).toBeNull();
    expect(softwareAdapter({})).toBeNull();
    const b = softwareSkipped('auto', 'the only WebGPU adapter is a software renderer (google swiftshader)');
    expect(b).toMatchObject({ kind: 'cpu', adapter: null, requested: 'auto' });
    expect(b.fallback).toMatch(/CPU workers are faster/);
    // the info panel says it; no alert for the default choice
    expect(backendNotice(b)).toBeNull();
  });

  it('tries WebGPU by default when the browser has navigator.gpu, else the CPU says why', () => {
    expect(planBackend('auto', true)).toEqual({ tryGpu: true, cpu: { kind: 'cpu', adapter: null, fallback: null, requested: 'auto' } });
    const none = planBackend('auto', false);
    expect(none.tryGpu).toBe(false);
    expect(none.cpu).toMatchObject({ kind: 'cpu', adapter: null, requested: 'auto' });
    expect(none.cpu.fallback).toMatch(/WebGPU is not available/);
    // no notice: the ordinary case of a browser without WebGPU (the info panel says it)
    expect(backendNotice(none.cpu)).toBeNull();
  });

  it('?backend=cpu never tries WebGPU and is no fallback', () => {
    for (const has of [true, false]) {
      const p = planBackend('cpu', has);
      expect(p).toEqual({ tryGpu: false, cpu: { kind: 'cpu', adapter: null, fallback: null, requested: 'cpu' } });
      expect(backendNotice(p.cpu)).toBeNull();
    }
  });

  it('?backend=gpu without WebGPU: the CPU runs, and the page shows an error', () => {
    const p = planBackend('gpu', false);
    expect(p.tryGpu).toBe(false);
    expect(p.cpu.kind).toBe('cpu');
    const n = backendNotice(p.cpu)!;
    expect(n.kind).toBe('error');
    expect(n.message).toMatch(/\?backend=gpu/);
    expect(n.message).toMatch(/runs on the CPU/);
    // navigator.gpu is there but no adapter comes: the same, with the engine's reason
    expect(planBackend('gpu', true).tryGpu).toBe(true);
    const failed = gpuUnavailable('gpu', 'no WebGPU adapter');
    expect(failed).toEqual({ kind: 'cpu', adapter: null, fallback: 'WebGPU could not start: no WebGPU adapter', requested: 'gpu' });
    expect(backendNotice(failed)).toMatchObject({ kind: 'error' });
    // by default a failed start is quiet
    expect(backendNotice(gpuUnavailable('auto', 'no WebGPU adapter'))).toBeNull();
  });

  it('WebGPU that starts names its adapter; a failed evaluation hands the rest to the CPU and says so', () => {
    const g = gpuBackend('auto', 'google swiftshader (BrowserWebGpu, Cpu)');
    expect(g).toEqual({ kind: 'webgpu', adapter: 'google swiftshader (BrowserWebGpu, Cpu)', fallback: null, requested: 'auto' });
    expect(backendNotice(g)).toBeNull();
    const f = gpuFailed(g, 'device lost', 4096, 10000);
    expect(f).toMatchObject({ kind: 'cpu', adapter: g.adapter, requested: 'auto' });
    expect(f.fallback).toBe('WebGPU evaluation failed: device lost; the CPU evaluates the remaining 5,904 of 10,000 points');
    expect(backendNotice(f)).toEqual({ kind: 'info', message: `${f.fallback}.` });
    expect(gpuFailed(g, 'x', 0, 10).fallback).toBe('WebGPU evaluation failed: x');
    expect(backendNotice(gpuFailed(gpuBackend('gpu', 'a'), 'x', 5, 10))!.kind).toBe('error');
  });

  it('names a browser adapter that wgpu leaves unnamed from the page adapter info', () => {
    const unnamed = 'unnamed adapter (BrowserWebGpu, Cpu)';
    expect(adapterName(unnamed, { vendor: 'google', architecture: 'swiftshader', device: '', description: '' })).toBe('google swiftshader (BrowserWebGpu, Cpu)');
    expect(adapterName(unnamed, { vendor: 'nvidia', architecture: 'hopper', description: 'NVIDIA H100' })).toBe('NVIDIA H100 nvidia hopper (BrowserWebGpu, Cpu)');
    expect(adapterName(unnamed, null)).toBe(unnamed);
    expect(adapterName(unnamed, {})).toBe(unnamed);
    expect(adapterName('Some GPU (BrowserWebGpu, DiscreteGpu)', { vendor: 'x' })).toBe('Some GPU (BrowserWebGpu, DiscreteGpu)');
  });

  it('sizes WebGPU ranges to a fraction of a second, at most doubling, within bounds', () => {
    // SwiftShader: about 1 ms per point at 20 scales
    expect(nextGpuChunk(GPU_FIRST_CHUNK, GPU_FIRST_CHUNK * 1.0)).toBe(GPU_TARGET_MS);
    // a fast GPU: doubles up to the cap
    let n = GPU_FIRST_CHUNK;
    for (let k = 0; k < 20; k++) n = nextGpuChunk(n, 5);
    expect(n).toBe(GPU_MAX_CHUNK);
    // a very slow one: shrinks, never below the floor
    expect(nextGpuChunk(1000, 10_000)).toBe(GPU_MIN_CHUNK);
    expect(nextGpuChunk(1000, 0)).toBe(2000);
    expect(nextGpuChunk(0, 10)).toBe(GPU_FIRST_CHUNK);
    expect(nextGpuChunk(1000, Number.NaN)).toBe(2000);
  });
});

describe('the backend in the state and the page', () => {
  const started: Command = { type: 'analysis/started', fragmentId: 'a', scales: [0.1, 0.2], total: 10, workers: 0, neighbourBudget: 1500 };
  const running = (): AppState => reduce(initialState(), started);

  it('starts unknown, is recorded while running, and survives the end of the analysis', () => {
    expect(initialState().analysis.backend).toBeNull();
    expect(running().analysis.backend).toBeNull();
    const b: AnalysisBackend = gpuBackend('auto', 'gpu0');
    let s = reduce(running(), { type: 'analysis/backend', backend: b, workers: 0 });
    expect(s.analysis.backend).toEqual(b);
    s = reduce(s, { type: 'analysis/backend', backend: gpuFailed(b, 'lost', 4, 10), workers: 2 });
    expect(s.analysis).toMatchObject({ workers: 2, backend: { kind: 'cpu', adapter: 'gpu0' } });
    s = reduce(s, { type: 'analysis/finished', elapsedMs: 10 });
    expect(s.analysis).toMatchObject({ status: 'done', backend: { kind: 'cpu' } });
    // news of an analysis that is over is dropped; a new analysis starts unknown again
    expect(reduce(s, { type: 'analysis/backend', backend: b, workers: 0 })).toBe(s);
    expect(reduce(s, started).analysis.backend).toBeNull();
    // plain JSON
    expect(JSON.parse(JSON.stringify(s))).toEqual(s);
  });

  it('records the mode the engine ran, and labels it', () => {
    expect(initialState().analysis.mode).toBe('exact');
    expect(running().analysis.mode).toBe('exact');
    const lod = reduce(initialState(), { ...started, mode: 'lod' } as Command);
    expect(lod.analysis.mode).toBe('lod');
    const done = reduce(lod, { type: 'analysis/finished', elapsedMs: 10 });
    expect(done.analysis).toMatchObject({ status: 'done', mode: 'lod' });
    // the next analysis says its own mode
    expect(reduce(done, started).analysis.mode).toBe('exact');
    expect(modeLabel('exact')).toBe('');
    expect(backendLabel(planBackend('cpu', true).cpu, 2) + modeLabel('lod')).toBe('GLS on the CPU (wasm, 2 workers) · level of detail for coarse scales');
  });

  it('labels where it ran', () => {
    expect(backendLabel(null, 2)).toBe('');
    expect(backendLabel(gpuBackend('auto', 'google swiftshader (BrowserWebGpu, Cpu)'), 0)).toBe('GLS on WebGPU (google swiftshader (BrowserWebGpu, Cpu))');
    expect(backendLabel(planBackend('cpu', true).cpu, 2)).toBe('GLS on the CPU (wasm, 2 workers)');
    expect(backendLabel(planBackend('cpu', true).cpu, 1)).toBe('GLS on the CPU (wasm, 1 worker)');
    expect(backendLabel(planBackend('cpu', true).cpu, 0)).toBe('GLS on the CPU (wasm, the engine worker)');
  });
});
