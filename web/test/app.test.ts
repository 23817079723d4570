import { describe, expect, it } from 'vitest';
import { colorOf, cssGradient, DIVERGING_STOPS, UNDEFINED_RGB } from '../src/app/colormap';
import { reduce, type Command } from '../src/app/analysis/commands';
import { fieldKey, fieldSpec, legendRange } from '../src/app/analysis/fields';
import { quantile } from '../src/app/quantile';
import { fittedSphere, orbitFrame } from '../src/app/analysis/geometry';
import { defaultWorkers, parseParams, DEFAULT_NEIGHBOUR_BUDGET } from '../src/app/analysis/params';
import { pathFromRoute, routeFromPath } from '../src/app/routes';
import { boundingSphere } from '../src/app/analysis/scene';
import { initialState, isAnalysed, type AppState, type FragmentInfo, IDENTITY_POSE } from '../src/app/analysis/state';
import { createAnalysisStore } from '../src/app/analysis/commands';

const fragment = (id: string, count = 100): FragmentInfo => ({
  id,
  name: id,
  source: 'demo',
  format: 'demo',
  count,
  pose: IDENTITY_POSE,
  normals: 'exact',
  normalsNote: '',
  hasColors: false,
  center: [0, 0, 0],
  radius: 1,
});

function run(s: AppState, ...cmds: Command[]): AppState {
  return cmds.reduce(reduce, s);
}

const scales = [0.01, 0.02, 0.04, 0.08];
function analysed(): AppState {
  return run(
    initialState(),
    { type: 'content/loaded', fragment: fragment('a') },
    { type: 'analysis/started', fragmentId: 'a', scales, total: 100, workers: 2, neighbourBudget: 1500 },
    { type: 'analysis/progress', done: 50 },
    { type: 'analysis/finished', elapsedMs: 1234 },
  );
}

describe('routes and params', () => {
  it('shows the reassembly workflow at / and every other path, the analysis view at /analyze', () => {
    expect(routeFromPath('/')).toBe('reassemble');
    expect(routeFromPath('')).toBe('reassemble');
    expect(routeFromPath('/something-else')).toBe('reassemble');
    expect(routeFromPath('/analyze')).toBe('analyze');
    expect(routeFromPath('/analyze/')).toBe('analyze');
    expect(routeFromPath('//analyze')).toBe('analyze');
    expect(routeFromPath('/analyzer')).toBe('reassemble');
    expect(routeFromPath('/s/abc123')).toBe('scene');
    expect(routeFromPath('/s/')).toBe('scene');
    expect(pathFromRoute('analyze')).toBe('/analyze');
    expect(pathFromRoute('reassemble')).toBe('/');
    for (const page of ['analyze', 'reassemble'] as const) expect(routeFromPath(pathFromRoute(page))).toBe(page);
  });

  it('reads the URL options with defaults and clamps', () => {
    expect(parseParams('')).toEqual({ demoPoints: 200000, neighbourBudget: DEFAULT_NEIGHBOUR_BUDGET, workers: null, demoFragment: null, backend: 'auto', mode: 'exact' });
    expect(parseParams('?demo=20000&budget=300&workers=0')).toEqual({ demoPoints: 20000, neighbourBudget: 300, workers: 0, demoFragment: null, backend: 'auto', mode: 'exact' });
    // the analysis evaluator: ?backend=cpu|gpu (webgpu and wasm are taken too), anything else: auto
    expect(parseParams('?backend=cpu').backend).toBe('cpu');
    expect(parseParams('?backend=GPU').backend).toBe('gpu');
    expect(parseParams('?backend=webgpu').backend).toBe('gpu');
    expect(parseParams('?backend=wasm').backend).toBe('cpu');
    expect(parseParams('?backend=quantum').backend).toBe('auto');
    // the evaluation mode: ?mode=lod (any case) for level of detail, anything else exact
    expect(parseParams('?mode=lod').mode).toBe('lod');
    expect(parseParams('?mode=LOD ').mode).toBe('lod');
    expect(parseParams('?mode=exact').mode).toBe('exact');
    expect(parseParams('?mode=').mode).toBe('exact');
    expect(parseParams('?mode=fast').mode).toBe('exact');
    expect(parseParams('?demo=8192&backend=cpu&mode=lod')).toMatchObject({ demoPoints: 8192, backend: 'cpu', mode: 'lod' });
    // a fragment of the demo statue (the reassembly page's "GLS" link)
    expect(parseParams('?fragment=fragment-03')).toMatchObject({ demoFragment: 2, demoPoints: 60000 });
    expect(parseParams('?fragment=nope').demoFragment).toBeNull();
    expect(parseParams('?demo=5&budget=abc').demoPoints).toBe(1000);
    expect(defaultWorkers(16)).toBe(6);
    expect(defaultWorkers(undefined)).toBe(2);
    expect(defaultWorkers(1)).toBe(1);
  });
});

describe('commands', () => {
  it('clamps the orbit pitch and the zoom distance', () => {
    let s = initialState();
    s = reduce(s, { type: 'view/orbit', dYaw: 0.5, dPitch: 10 });
    expect(s.view.pitch).toBeLessThan(Math.PI / 2);
    expect(s.view.yaw).toBeCloseTo(0.5);
    expect(reduce(s, { type: 'view/zoom', factor: 1e9 }).view.distance).toBe(0.02);
    expect(reduce(s, { type: 'view/zoom', factor: -1 })).toBe(s);
    expect(reduce(s, { type: 'view/zoom', factor: Number.NaN })).toBe(s);
  });

  it('pans the orbit centre in the view plane and focuses on a point', () => {
    let s = run(initialState(), { type: 'content/loaded', fragment: fragment('a') });
    s = reduce(s, { type: 'view/orbit', dYaw: 0, dPitch: -s.view.pitch });
    s = reduce(s, { type: 'view/pan', dx: 0.1, dy: 0 });
    // Looking along −z with the right vector +x: dragging right moves the target left (−x).
    expect(s.view.target![0]).toBeCloseTo(-0.1);
    expect(s.view.target![1]).toBeCloseTo(0);
    const f = reduce(s, { type: 'view/focus', target: [1, 2, 3] });
    expect(f.view.target).toEqual([1, 2, 3]);
    expect(f.view.distance).toBeLessThan(s.view.distance);
  });

  it('records the engine state', () => {
    const s = reduce(initialState(), { type: 'engine/ready', version: '0.1.0' });
    expect(s.engine).toEqual({ status: 'ready', version: '0.1.0', error: null });
    expect(reduce(s, { type: 'engine/failed', error: 'x' }).engine.status).toBe('error');
  });

  it('loads content, runs the analysis, and keeps the content when a later load fails', () => {
    let s = analysed();
    expect(isAnalysed(s)).toBe(true);
    expect(s.analysis).toMatchObject({ status: 'done', done: 100, elapsedMs: 1234, workers: 2 });
    s = run(s, { type: 'content/loading', name: 'bad.ply', phase: 'reading' }, { type: 'content/failed', message: 'bad.ply: truncated' });
    expect(s.fragments.map((f) => f.id)).toEqual(['a']);
    expect(s.content.status).toBe('ready');
    expect(s.notice).toEqual({ kind: 'error', message: 'bad.ply: truncated' });
    expect(isAnalysed(s)).toBe(true);
    s = run(s, { type: 'content/loaded', fragment: fragment('b') });
    expect(s.fragments.map((f) => f.id)).toEqual(['b']);
    expect(isAnalysed(s)).toBe(false);
    expect(s.picked).toBeNull();
  });

  it('ignores progress once an analysis is over, and late results of another pick', () => {
    const s = analysed();
    expect(reduce(s, { type: 'analysis/progress', done: 3 })).toBe(s);
    const p = run(s, { type: 'pick/set', fragmentId: 'a', index: 7, position: [0, 0, 0] });
    const late = reduce(p, { type: 'pick/profile', fragmentId: 'a', index: 8, profile: [], mu: [], feature: 0, pertinent: [] });
    expect(late).toBe(p);
  });

  it('chooses a pertinent scale: slider there, sphere shown', () => {
    const s = run(analysed(), { type: 'pick/set', fragmentId: 'a', index: 7, position: [0, 0, 0] }, { type: 'pick/choose-scale', scaleIndex: 2 });
    expect(s.view).toMatchObject({ scaleIndex: 2, showSphere: true });
    expect(reduce(s, { type: 'view/scale', index: 99 }).view.scaleIndex).toBe(3);
  });

  it('runs a query: the range bumps the sequence, stale results are dropped, the threshold sticks once moved', () => {
    let s = run(analysed(), { type: 'query/start', fragmentId: 'a', index: 3, position: [0, 0, 0] });
    expect(s.query).toMatchObject({ lo: 0, hi: 3, status: 'running', seq: 1, autoThreshold: true });
    s = reduce(s, { type: 'query/range', lo: 3, hi: 1 });
    expect(s.query).toMatchObject({ lo: 1, hi: 3, seq: 2 });
    expect(reduce(s, { type: 'query/result', seq: 1, threshold: 0.1, highlighted: 5, computeMs: 1 })).toBe(s);
    s = reduce(s, { type: 'query/result', seq: 2, threshold: 0.1, highlighted: 5, computeMs: 1 });
    expect(s.query).toMatchObject({ status: 'ready', threshold: 0.1, highlighted: 5 });
    s = reduce(s, { type: 'query/latency', seq: 2, latencyMs: 12 });
    expect(s.query!.latencyMs).toBe(12);
    s = reduce(s, { type: 'query/threshold', threshold: 0.01 });
    expect(s.query).toMatchObject({ threshold: 0.01, autoThreshold: false });
    // A new query keeps the range and the user's threshold.
    s = reduce(s, { type: 'query/start', fragmentId: 'a', index: 9, position: [0, 0, 0] });
    expect(s.query).toMatchObject({ index: 9, lo: 1, hi: 3, threshold: 0.01, autoThreshold: false, seq: 3 });
  });
});

describe('store', () => {
  it('notifies listeners and hands out detached JSON snapshots', () => {
    const store = createAnalysisStore(initialState());
    const seen: number[] = [];
    const off = store.subscribe((s) => seen.push(s.frames));
    store.dispatch({ type: 'render/frame' });
    off();
    store.dispatch({ type: 'render/frame' });
    expect(seen).toEqual([1]);
    const snap = store.snapshot();
    expect(JSON.parse(JSON.stringify(snap))).toEqual(snap);
    snap.frames = 99;
    expect(store.getState().frames).toBe(2);
  });
});

describe('fields and colours', () => {
  it('keys per-scale fields by scale and the others not', () => {
    expect(fieldKey('kappa_t', 3)).toBe('kappa_t@3');
    expect(fieldKey('f_v', 3)).toBe('f_v');
    expect(fieldSpec('v').source).toBe(3);
  });

  it('takes quantiles of the finite values and symmetric diverging ranges', () => {
    const v = Float32Array.from({ length: 1001 }, (_, i) => i / 1000);
    expect(quantile(v, 0.5)).toBeCloseTo(0.5, 3);
    expect(quantile([Number.NaN, 2, Number.NaN], 0.5)).toBe(2);
    expect(Number.isNaN(quantile([Number.NaN], 0.5))).toBe(true);
    const d = legendRange(Float32Array.from({ length: 1000 }, (_, i) => (i % 2 ? 1 : -0.5) * (i / 1000)), 'diverging');
    expect(d.min).toBeCloseTo(-d.max);
    expect(d.max).toBeGreaterThan(0.9);
    const q = legendRange(v, 'sequential');
    expect(q.min).toBeCloseTo(0.01, 2);
    expect(q.max).toBeCloseTo(0.99, 2);
  });

  it('maps values to the palette ends, the middle, and undefined', () => {
    expect(colorOf(-1, -1, 1, 'diverging')).toEqual([...DIVERGING_STOPS[0]]);
    for (const [k, c] of colorOf(1, -1, 1, 'diverging').entries()) expect(c).toBeCloseTo(DIVERGING_STOPS[4][k], 12);
    expect(colorOf(0, -1, 1, 'diverging')).toEqual([...DIVERGING_STOPS[2]]);
    expect(colorOf(Number.NaN, 0, 1, 'sequential')).toEqual([...UNDEFINED_RGB]);
    // Orange for concave (negative), blue for convex (positive).
    const [r1, , b1] = colorOf(-0.8, -1, 1, 'diverging');
    const [r2, , b2] = colorOf(0.8, -1, 1, 'diverging');
    expect(r1).toBeGreaterThan(b1);
    expect(b2).toBeGreaterThan(r2);
    expect(cssGradient('sequential')).toMatch(/^linear-gradient\(to right, rgb\(/);
  });
});

describe('geometry', () => {
  it('gives an orthonormal orbit frame', () => {
    const { back, right, up } = orbitFrame(0.7, 0.3);
    const dot = (a: number[], b: number[]) => a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
    expect(dot(back, right)).toBeCloseTo(0);
    expect(dot(back, up)).toBeCloseTo(0);
    expect(dot(up, up)).toBeCloseTo(1);
    expect(up[1]).toBeGreaterThan(0);
  });

  it('places the fitted sphere from τ, η, κ', () => {
    // p 0.1 outside a unit sphere (outward normal +z): τ = d(1 + d/2r) = 0.105, κ = 1.
    const row = { t: 0.5, tau: 0.105, kappa: 1, phi: 1, v: 0, eta: [0, 0, 1] as [number, number, number], status: 'stable' as const };
    const s = fittedSphere([0, 0, 1.1], row)!;
    expect(s.radius).toBeCloseTo(1);
    expect(s.sign).toBe(1);
    expect(s.foot[2]).toBeCloseTo(1, 10);
    // A plane: the foot is p − τ η.
    const plane = fittedSphere([0, 0, 0.2], { ...row, tau: 0.2, kappa: 0 })!;
    expect(plane.radius).toBe(Infinity);
    expect(plane.foot[2]).toBeCloseTo(0);
    expect(fittedSphere([0, 0, 0], { ...row, tau: null, status: 'undefined' })).toBeNull();
  });

  it('bounds a point set', () => {
    const b = boundingSphere(Float32Array.from([0, 0, 0, 2, 0, 0, 1, 1, 0]));
    expect(b.center).toEqual([1, 0.5, 0]);
    expect(b.radius).toBeCloseTo(Math.hypot(1, 0.5));
  });
});
