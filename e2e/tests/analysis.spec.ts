// The analysis and where it runs. The real default demo (200k points, default browser scales) on
// the CPU pool (?backend=cpu): it loads and is analysed, the canvas shows it, a tapped point's
// profile equals `pharos analyze` on the same point and scales (wasm vs native, both f64: 1e-9
// relative on τ, κ, φ and v at every scale), and a long-press similarity query with live range
// moves is timed. Level of detail (?mode=lod, on the CPU pool): the state and the page say so,
// its rows are `pharos analyze --mode lod`'s and within the LOD target of the exact run, and the
// tapped profile is the LOD fit (its stored rows, and `--mode lod` at 1e-9). Then WebGPU
// (SwiftShader, a browser launched with an adapter): the default run picks it, the state and the
// page say so, the tapped profile is `pharos analyze`'s at 1e-9, its rows agree with
// `pharos analyze` and with ?backend=cpu within gls-gpu's GPU-vs-CPU tolerance table, and it can
// be cancelled. SwiftShader's compute is a CPU emulation (about 20x slower than the CPU pool
// here), so the WebGPU tests use a small demo. Last, a browser without an adapter: the CPU runs,
// and ?backend=gpu says it could not have WebGPU.
import { expect, test, type Page } from '@playwright/test';
import { join } from 'node:path';
import { AppPage, type ProfileRow } from '../pages/app-page';
import { BASE_ARGS, CHROMIUM, WEBGPU_ARGS } from '../pages/browser';
import { analyzePoint, analyzePoints, pharos, scratch } from '../pages/cli';

/** crates/gls-gpu/README.md, tolerance table (GPU f32 vs CPU f64): `|a − b| / max(1, |b|)` on
 * τ/t, t·κ, φ (1e-4) and v (1e-3) for stable rows; 5e-2 on every quantity for unstable rows. */
const STABLE_TOL = [1e-4, 1e-4, 1e-4, 1e-3];
const UNSTABLE_TOL = 5e-2;
const FIELDS = ['tau/t', 't*kappa', 'phi', 'v'];

type Row = (number | null)[];

/** A `pharos analyze` CSV row as the engine stores it: [τ/t, t·κ, φ, v] (null where undefined). */
function storedForm(n: Record<string, string>): Row {
  const t = Number(n.t);
  const f = (x: number) => (Number.isFinite(x) ? x : null);
  return [f(Number(n.tau) / t), f(Number(n.kappa) * t), f(Number(n.phi)), f(Number(n.v))];
}

/** Holds rows `a` to reference rows `b` (same points and scales) with the tolerance table;
 * `status`: the reference fit's status per row. Returns the worst error per field. */
function expectWithinTable(a: Row[], b: Row[], status: string[], what: string): number[] {
  expect(a.length).toBe(b.length);
  const worst = [0, 0, 0, 0];
  for (let r = 0; r < a.length; r++) {
    for (let f = 0; f < 4; f++) {
      const x = a[r][f];
      const y = b[r][f];
      expect(x === null, `${what}: row ${r} ${FIELDS[f]} defined on one side only (${x} vs ${y})`).toBe(y === null);
      if (x === null || y === null) continue;
      const e = Math.abs(x - y) / Math.max(1, Math.abs(y));
      const tol = status[r] === 'stable' ? STABLE_TOL[f] : UNSTABLE_TOL;
      expect(e, `${what}: row ${r} ${FIELDS[f]} (${status[r]}): ${x} vs ${y}`).toBeLessThanOrEqual(tol);
      if (status[r] === 'stable') worst[f] = Math.max(worst[f], e);
    }
  }
  return worst;
}

const fmtWorst = (w: number[]) => w.map((e, f) => `${FIELDS[f]} ${e.toExponential(1)}`).join(', ');

/** A tapped point's profile against `pharos analyze` of that point: both are gls-core in f64 on
 * the same f64 input. The profile is gls-wasm `evaluate_full` (f64 rows, Float64Array through the
 * engine worker, web/src/controller.ts profileRows: never the stored f32 rows); the CSV prints
 * every f64 with its shortest round-trip digits (crates/pharos-cli/src/analyze.rs `num`, `{:e}`);
 * the demo PLY holds doubles; the scales go to the CLI as JS's shortest round-trip digits. So the
 * two agree to rounding (wasm and native may round libm calls differently): 1e-9 relative. */
const PROFILE_REL = 1e-9;
/** The floor of the relative error's denominator, `max(|native|, PROFILE_FLOOR · unit)`, in each
 * field's natural unit at scale t: t for τ (an offset at the scale of the neighbourhood), 1/t for
 * κ (a curvature of radius ~t), 1 for φ (the Pratt norm, ≈ 1) and v (dimension-less). A value
 * below a millionth of its unit is a cancellation of O(1) terms (τ on a plane, κ on a flat part),
 * whose absolute rounding is a few ulps of those terms, not of the tiny result; 1e-9 of the floor
 * is 1e-15 in the unit, i.e. about 5 ulps of 1. */
const PROFILE_FLOOR = 1e-6;
const PROFILE_FIELDS = ['tau', 'kappa', 'phi', 'v'] as const;

/** Holds `profile` (every scale) to the native rows of the same point: t exactly, the status, and
 * τ, κ, φ, v to PROFILE_REL (undefined on both sides or neither). Returns the worst error per field. */
function expectProfileMatchesNative(profile: ProfileRow[], native: Record<string, string>[], what: string): number[] {
  expect(profile, `${what}: one row per scale`).toHaveLength(native.length);
  const worst = [0, 0, 0, 0];
  for (let j = 0; j < native.length; j++) {
    const p = profile[j];
    const n = native[j];
    const t = Number(n.t);
    expect(p.t, `${what}: t at scale ${j}`).toBe(t);
    expect(p.status, `${what}: status at scale ${j} (t = ${t})`).toBe(n.status);
    const unit = [t, 1 / t, 1, 1];
    PROFILE_FIELDS.forEach((name, f) => {
      const a = p[name];
      const b = Number(n[name]);
      expect(a === null, `${what}: ${name} at scale ${j} (t = ${t}) defined on one side only (${a} vs ${n[name]})`).toBe(!Number.isFinite(b));
      if (a === null || !Number.isFinite(b)) return;
      const e = Math.abs(a - b) / Math.max(Math.abs(b), PROFILE_FLOOR * unit[f]);
      expect(e, `${what}: ${name} at scale ${j} (t = ${t}): ${a} vs native ${n[name]}`).toBeLessThanOrEqual(PROFILE_REL);
      worst[f] = Math.max(worst[f], e);
    });
  }
  return worst;
}

const fmtProfileWorst = (w: number[]) => w.map((e, f) => `${PROFILE_FIELDS[f]} ${e.toExponential(1)}`).join(', ');

async function open(page: Page, path: string, timeout = 60_000): Promise<AppPage> {
  const app = new AppPage(page);
  await app.goto(path);
  await app.waitForState((s) => s.analysis.status === 'done', timeout);
  await app.ready();
  return app;
}

// This file's browser has a WebGPU adapter (SwiftShader); the configuration's has none.
test.use({ launchOptions: { executablePath: CHROMIUM, args: WEBGPU_ARGS } });

test.describe('the real default demo on the CPU', () => {
  test('?backend=cpu analyses the 200k demo on the CPU pool; a tapped profile equals pharos analyze; queries are live', async ({ page }, info) => {
    test.setTimeout(300_000);
    const app = new AppPage(page);
    await app.goto('/analyze?backend=cpu');
    await app.ready();

    const s = await app.state();
    expect(s.fragments).toHaveLength(1);
    const demo = s.fragments[0];
    expect(demo).toMatchObject({ source: 'demo', count: 200000, normals: 'exact' });
    expect(s.analysis).toMatchObject({ status: 'done', done: 200000, total: 200000 });
    expect(s.analysis.scales).toHaveLength(20);
    // The CPU, as asked, although this browser has WebGPU: no fallback, no notice.
    expect(s.analysis.backend).toEqual({ kind: 'cpu', adapter: null, fallback: null, requested: 'cpu' });
    expect(s.analysis.workers).toBeGreaterThan(0);
    expect(s.notice).toBeNull();
    await expect(page.locator('#analysis-backend')).toHaveText(`GLS on the CPU (wasm, ${s.analysis.workers} worker${s.analysis.workers > 1 ? 's' : ''})`);
    const analysisS = s.analysis.elapsedMs! / 1000;
    console.log(`demo analysis in the browser: ${analysisS.toFixed(1)} s on the CPU, ${s.analysis.workers} evaluation workers, scales ${s.analysis.scales[0]} .. ${s.analysis.scales[19]}`);
    info.annotations.push({ type: 'analysis time', description: `${analysisS.toFixed(1)} s on ${s.analysis.workers} CPU workers` });

    const { nonBackground, total } = await app.canvasCoverage();
    expect(nonBackground).toBeGreaterThan(total * 0.15);
    expect(nonBackground).toBeLessThan(total * 0.95);

    // Tap a point: point 0 lies at the middle of the tablet (the R2 sequence starts at (½, ½)).
    const candidates = Array.from({ length: 50 }, (_, k) => (k * 7919) % 200000);
    const { at } = await app.visiblePoint(demo.id, candidates);
    await app.tap(at);
    const picked = (await app.waitForState((x) => x.picked?.status === 'ready')).picked!;
    expect(picked.profile).toHaveLength(20);
    await expect(page.locator('#profile-plot')).toBeVisible();

    // The same point at the same scales natively.
    const dir = scratch('analysis');
    const ply = join(dir, 'demo.ply');
    pharos(['demo', 'analysis', '--out', ply]);
    const native = analyzePoint(ply, s.analysis.scales, picked.index, dir);
    expect(native).toHaveLength(20);
    const worstProfile = expectProfileMatchesNative(picked.profile, native, `point ${picked.index}, browser profile vs pharos analyze`);
    const k = 10;
    console.log(
      `point ${picked.index}: profile vs pharos analyze at 20 scales, worst relative error ${fmtProfileWorst(worstProfile)}; ` +
        `at t = ${picked.profile[k].t}: kappa ${picked.profile[k].kappa} (native ${native[k].kappa}), v ${picked.profile[k].v} (native ${native[k].v})`,
    );
    info.annotations.push({ type: 'profile vs native', description: `worst relative error ${fmtProfileWorst(worstProfile)}` });

    // Long-press: a similarity query over every scale; then the prior moved step by step.
    await app.longPress(at);
    let q = (await app.waitForState((x) => x.query?.status === 'ready' && x.query.latencyMs !== null)).query!;
    expect(q.highlighted).toBeGreaterThan(0);
    expect(q.highlighted).toBeLessThan(200000);
    const compute: number[] = [q.computeMs!];
    const latency: number[] = [q.latencyMs!];
    await page.locator('#prior-hi').focus();
    for (let step = 0; step < 6; step++) {
      const seq = q.seq;
      await page.keyboard.press('ArrowLeft');
      q = (await app.waitForState((x) => x.query !== null && x.query.seq > seq && x.query.status === 'ready' && x.query.latencyMs !== null)).query!;
      compute.push(q.computeMs!);
      latency.push(q.latencyMs!);
    }
    expect(q.hi).toBe(13);
    const median = (xs: number[]) => [...xs].sort((a, b) => a - b)[Math.floor(xs.length / 2)];
    console.log(`similarity query on 200k points: D in ${median(compute).toFixed(1)} ms (median of ${compute.length}), range change to highlight drawn ${median(latency).toFixed(1)} ms; all: ${latency.map((x) => x.toFixed(0)).join(', ')} ms`);
    info.annotations.push({ type: 'similarity latency', description: `compute ${median(compute).toFixed(1)} ms, end to end ${median(latency).toFixed(1)} ms (median)` });
    expect(await app.highlightPixels()).toBeGreaterThan(20);
    expect(app.errors).toEqual([]);
  });
});

test.describe('level of detail (?mode=lod)', () => {
  /** The project's LOD target (README "Level of detail and GPU", crates/gls-gpu/README.md):
   * |Δ(τ/t)|, |Δ(tκ)| ≤ 1% of max(1, |exact|) and |Δφ| ≤ 0.01 on stable rows, for 95% of them. */
  const LOD_REL = 0.01;
  const LOD_SHARE = 0.95;

  test('?mode=lod says so, completes on the CPU, matches pharos analyze --mode lod, and stays within the LOD target of exact', async ({ page }, info) => {
    test.setTimeout(180_000);
    const M = 8192;
    const sample = Array.from({ length: 40 }, (_, k) => (k * 2719 + 11) % M);

    let app = await open(page, `/analyze?demo=${M}&backend=cpu`);
    const e = await app.state();
    expect(e.analysis.mode).toBe('exact');
    expect(await page.locator('#analysis-backend').getAttribute('data-mode')).toBe('exact');
    const exactRows = (await app.storedRows(sample)).flat();

    app = await open(page, `/analyze?demo=${M}&backend=cpu&mode=lod`);
    const s = await app.state();
    expect(s.analysis).toMatchObject({ status: 'done', done: M, total: M, mode: 'lod' });
    expect(s.analysis.backend).toEqual({ kind: 'cpu', adapter: null, fallback: null, requested: 'cpu' });
    expect(s.analysis.workers).toBeGreaterThan(0);
    expect(s.analysis.scales).toEqual(e.analysis.scales);
    await expect(page.locator('#analysis-backend')).toHaveText(/^GLS on the CPU \(wasm, \d+ workers?\) · level of detail for coarse scales$/);
    await expect(page.locator('#analysis-backend')).toHaveAttribute('data-mode', 'lod');
    const lodRows = (await app.storedRows(sample)).flat();

    // The browser's LOD rows are gls_core::lod's: pharos analyze --mode lod, with the tolerance table.
    const dir = scratch('analysis-lod');
    const ply = join(dir, 'demo.ply');
    pharos(['demo', 'analysis', '--points', String(M), '--out', ply]);
    const nativeLod = analyzePoints(ply, s.analysis.scales, sample, dir, ['--mode', 'lod']);
    expect(nativeLod).toHaveLength(sample.length * 20);
    const twin = expectWithinTable(lodRows, nativeLod.map(storedForm), nativeLod.map((n) => n.status), 'browser LOD vs pharos analyze --mode lod');

    // Against exact evaluation of the same demo, on the rows the exact fit calls stable.
    const nativeExact = analyzePoints(ply, s.analysis.scales, sample, dir);
    const status = nativeExact.map((n) => n.status);
    let stable = 0;
    let within = 0;
    let differ = 0;
    const worst = [0, 0, 0];
    for (let r = 0; r < status.length; r++) {
      const x = lodRows[r];
      const y = exactRows[r];
      if (x.some((v, f) => v !== y[f])) differ++;
      if (status[r] !== 'stable') continue;
      stable++;
      if (x.slice(0, 3).some((v) => v === null) || y.slice(0, 3).some((v) => v === null)) continue;
      const err = [0, 1, 2].map((f) => Math.abs(x[f]! - y[f]!) / (f < 2 ? Math.max(1, Math.abs(y[f]!)) : 1));
      err.forEach((v, f) => {
        worst[f] = Math.max(worst[f], v);
      });
      if (err.every((v) => v <= LOD_REL)) within++;
    }
    // The mode took effect (the coarse scales are fitted on merged levels) …
    expect(differ).toBeGreaterThan(0);
    // … and keeps the target.
    expect(stable).toBeGreaterThan(status.length / 2);
    expect(within / stable).toBeGreaterThanOrEqual(LOD_SHARE);

    // The tapped point's profile is the LOD fit too (in f64; the stored rows are its f32).
    const { at } = await app.visiblePoint(s.fragments[0].id, sample);
    await app.tap(at);
    const picked = (await app.waitForState((x) => x.picked?.status === 'ready')).picked!;
    const [stored] = await app.storedRows([picked.index]);
    for (let k = 0; k < 20; k++) {
      const p = picked.profile[k];
      if (stored[k][1] === null) continue;
      expect(Math.abs(p.t * p.kappa! - stored[k][1]!), `profile t*kappa at scale ${k}`).toBeLessThanOrEqual(1e-5 * Math.max(1, Math.abs(stored[k][1]!)));
      expect(Math.abs(p.phi! - stored[k][2]!), `profile phi at scale ${k}`).toBeLessThanOrEqual(1e-5);
    }
    // … and in f64 it is pharos analyze --mode lod's row of that point (the native LOD pyramid).
    const at0 = 20 * sample.indexOf(picked.index);
    expect(at0).toBeGreaterThanOrEqual(0);
    const nativeRows = nativeLod.slice(at0, at0 + 20);
    expect(nativeRows.every((n) => Number(n.idx) === picked.index)).toBe(true);
    const worstProfile = expectProfileMatchesNative(picked.profile, nativeRows, `point ${picked.index}, LOD profile vs pharos analyze --mode lod`);

    const pct = ((100 * within) / stable).toFixed(2);
    const lodS = s.analysis.elapsedMs! / 1000;
    const exactS = e.analysis.elapsedMs! / 1000;
    console.log(
      `demo (${M} points), ${status.length} rows (${stable} stable, ${differ} differ from exact): LOD within the target on ${within} of ${stable} stable rows (${pct}%), ` +
        `worst |Δ| tau/t ${worst[0].toExponential(2)}, t*kappa ${worst[1].toExponential(2)}, phi ${worst[2].toExponential(2)}; ` +
        `vs pharos analyze --mode lod worst stable: ${fmtWorst(twin)}; point ${picked.index}'s profile vs native LOD worst relative error ${fmtProfileWorst(worstProfile)}; time exact ${exactS.toFixed(1)} s, LOD ${lodS.toFixed(1)} s on ${s.analysis.workers} workers`,
    );
    info.annotations.push({ type: 'LOD vs exact', description: `${pct}% of ${stable} stable rows within 1%; worst tau/t ${worst[0].toExponential(1)}, t*kappa ${worst[1].toExponential(1)}, phi ${worst[2].toExponential(1)}` });
    expect(app.errors).toEqual([]);
  });
});

test.describe('WebGPU (SwiftShader)', () => {  /** Small: WebGPU on SwiftShader costs about 2 ms per point here (20 scales). */
  const N = 10000;

  test('the default run passes over the software adapter and says why; ?backend=gpu runs on it and its rows of a tapped point agree with pharos analyze', async ({ page }, info) => {
    test.setTimeout(240_000);
    // SwiftShader is a software renderer: by default the CPU workers run, and the panel says why
    let app = await open(page, `/analyze?demo=${N}`, 150_000);
    const auto = await app.state();
    expect(auto.analysis.backend).toMatchObject({ kind: 'cpu', adapter: null, requested: 'auto' });
    expect(auto.analysis.backend!.fallback).toMatch(/software renderer \(.*swiftshader.*\).*CPU workers are faster/i);
    expect(auto.analysis.workers).toBeGreaterThan(0);
    expect(auto.notice).toBeNull();
    await expect(page.locator('#analysis-fallback')).toContainText('software renderer');
    const cpuS = auto.analysis.elapsedMs! / 1000;

    app = await open(page, `/analyze?demo=${N}&backend=gpu`, 150_000);
    const s = await app.state();
    expect(s.analysis).toMatchObject({ status: 'done', done: N, total: N, workers: 0 });
    expect(s.analysis.backend).toEqual({ kind: 'webgpu', adapter: expect.stringMatching(/swiftshader/i), fallback: null, requested: 'gpu' });
    expect(s.notice).toBeNull();
    await expect(page.locator('#analysis-backend')).toHaveText(`GLS on WebGPU (${s.analysis.backend!.adapter})`);
    await expect(page.locator('#analysis-fallback')).toHaveCount(0);
    const gpuS = s.analysis.elapsedMs! / 1000;
    console.log(`demo (${N} points) analysis on WebGPU: ${gpuS.toFixed(1)} s, adapter ${s.analysis.backend!.adapter}; by default on the CPU workers: ${cpuS.toFixed(1)} s`);
    info.annotations.push({ type: 'WebGPU analysis time', description: `${gpuS.toFixed(1)} s for ${N} points on ${s.analysis.backend!.adapter}` });

    // A tapped point: its profile (the f64 evaluation of that point) and the stored WebGPU rows
    // (f32 kernels: what the colours and the similarity query read) against the native f64 run.
    const demo = s.fragments[0];
    const { at } = await app.visiblePoint(demo.id, Array.from({ length: 50 }, (_, k) => (k * 7919) % N));
    await app.tap(at);
    const picked = (await app.waitForState((x) => x.picked?.status === 'ready')).picked!;
    const dir = scratch('analysis-webgpu');
    const ply = join(dir, 'demo.ply');
    pharos(['demo', 'analysis', '--points', String(N), '--out', ply]);
    const native = analyzePoint(ply, s.analysis.scales, picked.index, dir);
    expect(native).toHaveLength(20);
    const worstProfile = expectProfileMatchesNative(picked.profile, native, `point ${picked.index}, profile (WebGPU run) vs pharos analyze`);
    console.log(`point ${picked.index}: profile vs pharos analyze, worst relative error ${fmtProfileWorst(worstProfile)}`);
    const [gpuRows] = await app.storedRows([picked.index]);
    const worst = expectWithinTable(gpuRows, native.map(storedForm), native.map((n) => n.status), `point ${picked.index}, WebGPU vs pharos analyze`);
    console.log(`point ${picked.index}, 20 scales, WebGPU rows vs pharos analyze (f64), worst stable: ${fmtWorst(worst)}`);
    expect(app.errors).toEqual([]);
  });

  test('?backend=cpu runs on the CPU, and agrees with the WebGPU run of the same demo', async ({ page }, info) => {
    test.setTimeout(180_000);
    const M = 8192; // the smallest demo the CPU pool takes (4 ranges of 2,048)
    const sample = Array.from({ length: 30 }, (_, k) => (k * 2719 + 11) % M);

    let app = await open(page, `/analyze?demo=${M}&backend=gpu`, 150_000);
    const g = await app.state();
    expect(g.analysis.backend?.kind).toBe('webgpu');
    const gpuRows = await app.storedRows(sample);

    app = await open(page, `/analyze?demo=${M}&backend=cpu`);
    const c = await app.state();
    expect(c.analysis.backend).toEqual({ kind: 'cpu', adapter: null, fallback: null, requested: 'cpu' });
    expect(c.analysis.workers).toBeGreaterThan(0);
    await expect(page.locator('#analysis-backend')).toHaveText(/^GLS on the CPU \(wasm, \d+ workers?\)$/);
    expect(c.analysis.scales).toEqual(g.analysis.scales);
    const cpuRows = await app.storedRows(sample);

    // Row by row (600 rows), stable or not as the native run says.
    const dir = scratch('analysis-backends');
    const ply = join(dir, 'demo.ply');
    pharos(['demo', 'analysis', '--points', String(M), '--out', ply]);
    const native = analyzePoints(ply, c.analysis.scales, sample, dir);
    const status = sample.flatMap((i) => native.filter((n) => Number(n.idx) === i).map((n) => n.status));
    expect(status).toHaveLength(sample.length * 20);
    const worst = expectWithinTable(gpuRows.flat(), cpuRows.flat(), status, 'WebGPU vs CPU');
    const unstable = status.filter((x) => x !== 'stable').length;
    const gpuS = g.analysis.elapsedMs! / 1000;
    const cpuS = c.analysis.elapsedMs! / 1000;
    console.log(
      `demo (${M} points): WebGPU ${gpuS.toFixed(1)} s, CPU ${cpuS.toFixed(1)} s on ${c.analysis.workers} workers; ` +
        `${status.length} rows (${unstable} not stable), WebGPU vs CPU worst stable: ${fmtWorst(worst)}`,
    );
    info.annotations.push({ type: 'WebGPU vs CPU', description: `${M} points: ${gpuS.toFixed(1)} s vs ${cpuS.toFixed(1)} s; worst ${fmtWorst(worst)}` });
    expect(app.errors).toEqual([]);
  });

  test('a WebGPU analysis shows progress and stops at once when cancelled', async ({ page }) => {
    test.setTimeout(120_000);
    const app = new AppPage(page);
    await app.goto(`/analyze?demo=${N}&backend=gpu`);
    const first = await app.waitForState((s) => s.analysis.status === 'running' && s.analysis.backend?.kind === 'webgpu' && s.analysis.done > 0, 60_000);
    await app.waitForState((s) => s.analysis.done > first.analysis.done);
    await expect(page.locator('#progress')).toBeVisible();
    const t0 = Date.now();
    await page.locator('#cancel-analysis').click();
    const cancelled = await app.waitForState((s) => s.analysis.status === 'cancelled');
    const ms = Date.now() - t0;
    expect(cancelled.analysis.done).toBeLessThan(N);
    // One WebGPU range is in flight at a time, sized to about 0.4 s.
    expect(ms).toBeLessThan(5000);
    console.log(`WebGPU analysis cancelled at ${cancelled.analysis.done} of ${N} points, ${ms} ms after the click`);
    expect(app.errors).toEqual([]);
  });
});

test.describe('a browser without a WebGPU adapter', () => {
  test('the CPU runs; ?backend=gpu says that WebGPU could not be had', async ({ playwright, baseURL }) => {
    // The configuration's launch (no --enable-unsafe-webgpu): navigator.gpu offers no adapter.
    const browser = await playwright.chromium.launch({ executablePath: CHROMIUM, args: BASE_ARGS });
    try {
      const page = await (await browser.newContext({ baseURL, viewport: { width: 800, height: 600 }, hasTouch: true })).newPage();
      let app = await open(page, '/analyze?demo=10000');
      let s = await app.state();
      expect(s.analysis.backend).toMatchObject({ kind: 'cpu', adapter: null, requested: 'auto', fallback: expect.stringMatching(/no WebGPU adapter/) });
      expect(s.notice).toBeNull();
      await expect(page.locator('#analysis-fallback')).toContainText('no WebGPU adapter');

      app = await open(page, '/analyze?demo=10000&backend=gpu');
      s = await app.state();
      expect(s.analysis).toMatchObject({ status: 'done', done: 10000 });
      expect(s.analysis.backend).toMatchObject({ kind: 'cpu', adapter: null, requested: 'gpu', fallback: expect.stringMatching(/no WebGPU adapter/) });
      expect(s.notice).toMatchObject({ kind: 'error', message: expect.stringMatching(/\?backend=gpu.*runs on the CPU/) });
      await expect(page.getByRole('alert')).toContainText('backend=gpu');
      await expect(page.locator('#analysis-backend')).toHaveText(/^GLS on the CPU \(wasm, /);
      expect(app.errors).toEqual([]);
    } finally {
      await browser.close();
    }
  });
});
