// The real default demo (200k points, default browser scales): it loads and is analysed, the
// canvas shows it, a tapped point's profile equals `pharos analyze` on the same point and scales
// (wasm vs native), and a long-press similarity query with live range moves is timed.
import { expect, test } from '@playwright/test';
import { join } from 'node:path';
import { AppPage } from '../pages/app-page';
import { analyzePoint, pharos, scratch } from '../pages/cli';

test('the default demo is analysed; a tapped profile equals pharos analyze; queries are live', async ({ page }, info) => {
  test.setTimeout(300_000);
  const app = new AppPage(page);
  await app.goto('/analyze');
  await app.ready();

  const s = await app.state();
  expect(s.fragments).toHaveLength(1);
  const demo = s.fragments[0];
  expect(demo).toMatchObject({ source: 'demo', count: 200000, normals: 'exact' });
  expect(s.analysis).toMatchObject({ status: 'done', done: 200000, total: 200000 });
  expect(s.analysis.scales).toHaveLength(20);
  const analysisS = s.analysis.elapsedMs! / 1000;
  console.log(`demo analysis in the browser: ${analysisS.toFixed(1)} s, ${s.analysis.workers} evaluation workers, scales ${s.analysis.scales[0]} .. ${s.analysis.scales[19]}`);
  info.annotations.push({ type: 'analysis time', description: `${analysisS.toFixed(1)} s on ${s.analysis.workers} workers` });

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
  const rel = (a: number, b: number, floor: number) => Math.abs(a - b) / Math.max(Math.abs(b), floor);
  const k = 10;
  const row = picked.profile[k];
  const kappa = Number(native[k].kappa);
  const v = Number(native[k].v);
  expect(Number(native[k].t)).toBe(row.t);
  expect(rel(row.kappa!, kappa, 0)).toBeLessThan(1e-4);
  expect(rel(row.v!, v, 0)).toBeLessThan(1e-4);
  for (let j = 0; j < 20; j++) {
    const n = native[j];
    const t = Number(n.t);
    expect(rel(picked.profile[j].kappa!, Number(n.kappa), 1e-3 / t), `kappa at scale ${j}`).toBeLessThan(1e-4);
    expect(rel(picked.profile[j].v!, Number(n.v), 1e-6), `v at scale ${j}`).toBeLessThan(1e-4);
  }
  console.log(`point ${picked.index} at t = ${row.t}: kappa ${row.kappa} (native ${kappa}), v ${row.v} (native ${v})`);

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
