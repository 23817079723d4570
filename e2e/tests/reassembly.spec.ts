// The reassembly workflow at / on the demo statue, driven by emulated touch only: fragments
// assigned from their thumbnails; three pairs tapped at corresponding points (found through
// the reference assembly and screenPosition, plus a few pixels of noise) give a result within
// 2° and 1 % of the diagonal of the reference; a tap off the fragment adds no marker (it
// deselects the selected pair: the sign that it was handled); one
// marker in each pane dragged at the same time (two fingers, CDP touch events); undo and redo;
// validation; a third fragment joined to the group; export. One page for the whole workflow
// (the demo is generated once). The result latency (change → result drawn) is measured and
// reported, not asserted.
import { expect, test, type TestInfo } from '@playwright/test';
import { writeFileSync } from 'node:fs';
import { PNG } from 'pngjs';
import {
  correspondences,
  tapPairs,
  visiblePairs,
  demoScene,
  invert,
  multiply,
  noise,
  poseError,
  ReassemblyPage,
  type Correspondence,
  type DemoFragment,
  type ReassemblyState,
} from '../pages/reassembly-page';

test.use({ viewport: { width: 1280, height: 800 }, hasTouch: true });
test.describe.configure({ mode: 'serial' });

function referenceError(s: ReassemblyState, demo: Map<string, DemoFragment>) {
  const r = s.result;
  if (!r) throw new Error('no result');
  const a = demo.get(r.left) as DemoFragment;
  const b = demo.get(r.right) as DemoFragment;
  return poseError(r.transform, multiply(invert(a.referencePose), b.referencePose), b.centroid, Math.max(a.diag, b.diag));
}

function report(info: TestInfo, s: ReassemblyState): void {
  const sorted = [...s.latencies].sort((x, y) => x - y);
  const q = (p: number) => sorted[Math.min(sorted.length - 1, Math.ceil(p * sorted.length) - 1)];
  const figures = { samples: sorted.length, p50: q(0.5), p95: q(0.95), max: sorted[sorted.length - 1], superseded: s.superseded, stale: s.stale };
  const parts = Object.entries(s.latency.parts)
    .map(([k, v]) => `${k} ${v === null ? '-' : v.toFixed(1)}`)
    .join(', ');
  const line = `result latency (change → result drawn), ${figures.samples} results: p50 ${figures.p50?.toFixed(1)} ms, p95 ${figures.p95?.toFixed(1)} ms, max ${figures.max?.toFixed(1)} ms (medians: ${parts}); ${figures.superseded} requests superseded, ${figures.stale} stale results dropped`;
  console.log(line);
  info.annotations.push({ type: 'latency', description: line });
  writeFileSync(info.outputPath('latency.json'), JSON.stringify({ ...figures, parts: s.latency.parts, latencies: s.latencies }, null, 2));
}

test('reassembling the demo statue with touch alone', async ({ page }, info) => {
  test.setTimeout(330_000);
  const demo = demoScene();
  const app = new ReassemblyPage(page);
  await app.goto();
  await app.ready();
  let s = await app.state();
  expect(s.route).toBe('reassemble');
  expect(s.status).toBe('ready');
  expect(s.fragments.map((f) => [f.id, f.count])).toEqual([...demo.values()].map((f) => [f.id, 60000]));
  for (const f of s.fragments) {
    expect(f.referencePose).toEqual((demo.get(f.id) as DemoFragment).referencePose.map((v) => expect.closeTo(v, 9)));
    expect(f.placed).toBe(false);
  }
  for (const v of ['left', 'right', 'result', 'selection']) await expect(page.locator(`[data-view="${v}"]`)).toHaveCount(1);

  // assign two fragments from their thumbnails
  for (const [id, side] of [
    ['fragment-01', 'left'],
    ['fragment-02', 'right'],
  ] as const) {
    const t = await app.screenPosition('selection', id, 0);
    expect(t).not.toBeNull();
    await app.tap(t!.x, t!.y);
    await app.until((x) => x.panes[side] === id, `${id} in the ${side} pane`);
  }

  // three pairs at corresponding points
  const rnd = noise(0x5eed);
  const a = demo.get('fragment-01') as DemoFragment;
  const b = demo.get('fragment-02') as DemoFragment;
  const chosen = await visiblePairs(app, demo, correspondences(a, b), 3);
  s = await tapPairs(app, chosen, rnd);
  expect(s.pairs.map((p) => p.id)).toEqual([1, 2, 3]);
  expect(s.pairs.every((p) => p.left?.fragment === 'fragment-01' && p.right?.fragment === 'fragment-02')).toBe(true);
  const err = referenceError(s, demo);
  console.log(`pair 01-02 from 3 tapped pairs: ${err.rotationDeg.toFixed(3)}°, ${err.translationPct.toFixed(3)} % of the diagonal; rms ${s.result?.rms.toFixed(3)}, ${s.result?.iterations} iterations, ${s.result?.ms.toFixed(1)} ms in the worker`);
  expect(err.rotationDeg).toBeLessThan(2);
  expect(err.translationPct).toBeLessThan(1);
  expect(s.result?.error?.rotationDeg).toBeCloseTo(err.rotationDeg, 6);
  // the verification of the pose: B touches A on its break, and does not sink into it
  expect(s.result?.contact, 'a share of B touches A').toBeGreaterThan(0.01);
  expect(s.result?.penetration, 'B is not inside A').toBeLessThan(0.01);
  await expect(page.locator('.gauge-text')).toContainText(`contact ${(100 * (s.result?.contact ?? 0)).toFixed(1)} %`);

  // once the input settles, the alternatives: 7 starts refined and verified; the winner shown
  // (here the taps' pose, within 2° and 1 %), the score on the gauge; "Next alternative" cycles
  s = await app.until((x) => x.result?.verified === true, 'the alternatives verified');
  const v = s.result!;
  console.log(`alternatives: ${v.alternatives.length} distinct poses, scores ${v.alternatives.map((h) => h.score.toFixed(3)).join(', ')}; uncertain ${v.uncertain}`);
  expect(v.alternative).toBe(0);
  expect(v.score).toBe(v.alternatives[0].score);
  expect(v.transform).toEqual(v.alternatives[0].transform);
  expect(referenceError(s, demo).rotationDeg).toBeLessThan(2);
  await expect(page.locator('.gauge-text')).toContainText(`score ${v.alternatives[0].score.toFixed(3)}`);
  await expect(page.locator('.uncertain-badge')).toBeHidden();
  const next = page.getByRole('button', { name: 'Next alternative' });
  if (v.alternatives.length > 1) {
    await next.click();
    s = await app.until((x) => x.result?.alternative === 1, 'the next alternative shown');
    expect(s.result!.transform).toEqual(v.alternatives[1].transform);
    for (let k = 2; k <= v.alternatives.length; k++) await next.click();
    s = await app.until((x) => x.result?.alternative === 0, 'back to the winner');
    expect(s.result!.transform).toEqual(v.alternatives[0].transform);
  } else await expect(next).toBeDisabled();

  // a tap on the background (a corner of the pane) adds no marker: it deselects the pair (a tap
  // is held back DOUBLE_TAP_MS for a second one; the deselection says it has been handled)
  const lr = await app.rect('left');
  const tapped = s.pairs;
  expect(s.selectedPair, 'the last tapped pair is selected').toBe(3);
  await app.tap(lr.x + 12, lr.y + lr.height - 12);
  s = await app.until((x) => x.selectedPair === null, 'the tap off the fragment handled (the pair deselected)');
  expect(s.pairs, 'a tap off the fragment adds no marker').toEqual(tapped);
  expect(s.result?.current, 'the result is still current').toBe(true);

  // one marker in each pane dragged at the same time (one finger per pane)
  const before = s.pairs;
  const from = {
    left: (await app.screenPosition('left', before[0].left!.fragment, before[0].left!.point))!,
    right: (await app.screenPosition('right', before[1].right!.fragment, before[1].right!.point))!,
  };
  expect(from.left).not.toBeNull();
  expect(from.right).not.toBeNull();
  const rr = await app.rect('right');
  const toward = (p: { x: number; y: number }, r: { x: number; y: number; width: number; height: number }) => {
    const c = { x: r.x + r.width / 2, y: r.y + r.height / 2 };
    const d = Math.hypot(c.x - p.x, c.y - p.y) || 1;
    return { x: p.x + ((c.x - p.x) / d) * 18, y: p.y + ((c.y - p.y) / d) * 18 };
  };
  const inputs = s.latencies.length;
  await app.drag(
    [
      { from: from.left, to: toward(from.left, lr) },
      { from: from.right, to: toward(from.right, rr) },
    ],
    24,
    30,
  );
  s = await app.until((x) => x.result?.current === true && x.result.latencyMs !== null, 'the result after the drag');
  expect(s.pairs[0].left).not.toEqual(before[0].left);
  expect(s.pairs[1].right).not.toEqual(before[1].right);
  expect(s.pairs[0].right).toEqual(before[0].right);
  expect(s.pairs[1].left).toEqual(before[1].left);
  expect(s.latencies.length, 'the result followed the drag').toBeGreaterThan(inputs + 2);
  const dragged = s.pairs;

  // undo both drags, then redo them
  const undo = page.getByRole('button', { name: 'Undo' });
  const redo = page.getByRole('button', { name: 'Redo' });
  await undo.tap();
  await undo.tap();
  s = await app.until((x) => JSON.stringify(x.pairs) === JSON.stringify(before), 'the pairs before the drags');
  await redo.tap();
  await redo.tap();
  s = await app.until((x) => JSON.stringify(x.pairs) === JSON.stringify(dragged), 'the dragged pairs again');
  // undo the last tapped marker and redo it
  await undo.tap();
  await undo.tap();
  await undo.tap();
  s = await app.until((x) => x.pairs.length === 3 && x.pairs[2].right === null && JSON.stringify(x.pairs.slice(0, 2)) === JSON.stringify(before.slice(0, 2)), 'pair 3 incomplete, the drags undone');
  await redo.tap();
  await redo.tap();
  await redo.tap();
  s = await app.until((x) => JSON.stringify(x.pairs) === JSON.stringify(dragged) && x.result !== null && x.result.current, 'all pairs back');

  // validate: fragment-02 joins fragment-01's group
  const validate = page.getByRole('button', { name: 'Validate' });
  await expect(validate).toBeEnabled();
  await validate.tap();
  s = await app.until((x) => x.groups.length === 1, 'a group');
  expect(s.groups[0].fragments).toEqual(['fragment-01', 'fragment-02']);
  expect(s.panes).toEqual({ left: 'fragment-01', right: null });
  expect(s.fragments.filter((f) => f.placed).map((f) => f.id)).toEqual(['fragment-01', 'fragment-02']);
  const e2 = s.fragments.find((f) => f.id === 'fragment-02')?.error;
  expect(e2?.rotationDeg).toBeLessThan(2);
  expect(e2?.translationPct).toBeLessThan(1);

  // a third fragment: the one with the largest shared face with the group
  const members = ['fragment-01', 'fragment-02'];
  let best: Correspondence[] = [];
  for (const f of demo.values()) {
    if (members.includes(f.id)) continue;
    for (const m of members) {
      const c = correspondences(demo.get(m) as DemoFragment, f);
      if (c.length > best.length) best = c;
    }
  }
  const third = best[0].b.fragment;
  const t3 = (await app.screenPosition('selection', third, 0))!;
  await app.tap(t3.x, t3.y);
  await app.until((x) => x.panes.right === third, `${third} in the right pane`);
  const chosen3 = await visiblePairs(app, demo, best, 3);
  s = await tapPairs(app, chosen3, rnd);
  await validate.tap();
  s = await app.until((x) => x.groups.length === 1 && x.groups[0].fragments.length === 3, 'a group of three');
  expect(s.groups[0].fragments).toEqual([...members, third]);
  for (const f of s.fragments.filter((x) => x.placed && x.id !== 'fragment-01')) {
    console.log(`${f.id} against the reference (relative to ${f.error?.relativeTo}): ${f.error?.rotationDeg.toFixed(3)}°, ${f.error?.translationPct.toFixed(3)} % of its diagonal`);
    expect(f.error?.rotationDeg).toBeLessThan(2);
    expect(f.error?.translationPct).toBeLessThan(1);
  }
  // the pairing and the validation are undoable too
  await page.getByRole('button', { name: 'Undo' }).tap();
  s = await app.until((x) => x.groups[0].fragments.length === 2 && x.panes.right === third, 'the validation undone');
  await page.getByRole('button', { name: 'Redo' }).tap();
  s = await app.until((x) => x.groups[0].fragments.length === 3, 'the validation redone');

  // dragging a thumbnail onto a pane puts the fragment there (and is undoable)
  const t4 = (await app.screenPosition('selection', 'fragment-04', 0))!;
  const rp = await app.rect('right');
  // (downwards first: sideways, the strip scrolls)
  await app.dragAlong([t4, { x: t4.x, y: t4.y + 120 }, { x: rp.x + rp.width / 2, y: rp.y + rp.height / 2 }], 6, 20);
  await app.until((x) => x.panes.right === 'fragment-04', 'fragment-04 dropped on the right pane');
  // the drop is final: the drag's end handled (its ghost gone) and two frames run, so every event
  // of the gesture has been dispatched (a trailing click would put the fragment elsewhere)
  await expect(page.locator('.thumb-ghost')).toHaveCount(0);
  await app.frames();
  expect((await app.state()).panes.right).toBe('fragment-04');
  await page.getByRole('button', { name: 'Undo' }).tap();
  s = await app.until((x) => x.panes.right === null && x.groups[0].fragments.length === 3, 'the drop undone');

  // GLS aid: colour by curvature (κ·t) at a scale; the left pane turns orange and blue
  await page.getByRole('button', { name: 'Curvature' }).tap();
  await expect(page.locator('.curvature-text')).toHaveText(/^t = [\d.]+$/, { timeout: 60_000 });
  const curvaturePixels = async () => {
    const png = PNG.sync.read(await page.locator('[data-view="left"] canvas').screenshot());
    let orange = 0;
    let blue = 0;
    for (let i = 0; i < png.data.length; i += 4) {
      const [r, g, b] = [png.data[i], png.data[i + 1], png.data[i + 2]];
      if (r > 150 && r > 1.6 * g && g > 1.4 * b) orange++;
      if (b > 120 && b > 1.5 * r) blue++;
    }
    return { orange, blue };
  };
  // until the pane is drawn in the curvature colours (the next frames after the values arrive)
  let colours = { orange: 0, blue: 0 };
  await expect
    .poll(async () => {
      colours = await curvaturePixels();
      return Math.min(colours.orange, colours.blue);
    }, { message: 'the left pane drawn in concave (orange) and convex (blue) colours' })
    .toBeGreaterThan(200);
  expect(colours.orange, 'concave (orange) points').toBeGreaterThan(200);
  expect(colours.blue, 'convex (blue) points').toBeGreaterThan(200);
  expect((await app.state()).canUndo).toBe(true);
  await page.getByRole('button', { name: 'Curvature' }).tap();

  // similarity query across fragments: a long-press on fragment-04's surface (right pane)
  // highlights the points like it on both panes' fragments; "Clear similar" clears them
  const t5 = (await app.screenPosition('selection', 'fragment-04', 0))!;
  await app.tap(t5.x, t5.y);
  const pairs4 = (await app.until((x) => x.panes.right === 'fragment-04', 'fragment-04 in the right pane')).pairs;
  // fragment-04 drawn in the right pane (the magenta baseline below is a screenshot of it)
  await app.frames();
  const rr4 = await app.rect('right');
  const centre = { x: rr4.x + rr4.width / 2, y: rr4.y + rr4.height / 2 };
  const candidates = await app.screenPositions('right', Array.from({ length: 60 }, (_, k) => ({ fragment: 'fragment-04', point: k * 997 })));
  const onSurface = candidates
    .filter((p): p is { x: number; y: number } => p !== null && Math.abs(p.x - centre.x) < rr4.width / 3 && Math.abs(p.y - centre.y) < rr4.height / 3)
    .sort((p, q) => Math.hypot(p.x - centre.x, p.y - centre.y) - Math.hypot(q.x - centre.x, q.y - centre.y))[0];
  expect(onSurface, 'a point of fragment-04 near the pane centre').toBeDefined();
  const magenta = async (v: string) => {
    const shot = PNG.sync.read(await page.locator(`[data-view="${v}"] canvas`).screenshot());
    let n = 0;
    for (let i = 0; i < shot.data.length; i += 4) if (shot.data[i] > 120 && shot.data[i + 2] > 110 && shot.data[i + 1] < 0.45 * shot.data[i]) n++;
    return n;
  };
  const magentaBefore = { left: await magenta('left'), right: await magenta('right') };
  await app.longPress(onSurface.x, onSurface.y);
  const similar = (await app.until((x) => x.similar?.status === 'done', 'the similarity query', 120_000)).similar!;
  console.log(`similarity query from ${similar.fragment}#${similar.point}: ${similar.count?.left} points highlighted on the left pane, ${similar.count?.right} on the right (D ≤ ${similar.threshold?.toExponential(2)}), ${similar.ms?.toFixed(0)} ms in the worker`);
  expect(similar.pane).toBe('right');
  expect(similar.fragment).toBe('fragment-04');
  expect((await app.state()).pairs, 'a long-press on the surface adds no marker').toEqual(pairs4);
  expect(similar.count!.left, 'similar points on the other pane').toBeGreaterThan(100);
  expect(similar.count!.right, 'similar points on the pressed fragment').toBeGreaterThan(100);
  // drawn in magenta on both panes (by the frames that follow the query's result)
  for (const v of ['left', 'right'] as const) await expect.poll(() => magenta(v), { message: `highlighted (magenta) pixels in the ${v} pane` }).toBeGreaterThan(magentaBefore[v] + 100);
  await page.getByRole('button', { name: 'Clear similar' }).tap();
  await app.until((x) => x.similar === null, 'the similar points cleared');
  await expect(page.getByRole('button', { name: 'Clear similar' })).toBeHidden();
  await page.getByRole('button', { name: 'Undo' }).tap();
  await app.until((x) => x.panes.right === null, 'fragment-04 out of the right pane again');

  // export: one 4×4 text per fragment, the JSON, the merged PLY
  const [download] = await Promise.all([page.waitForEvent('download'), page.getByRole('button', { name: 'Export' }).tap()]);
  const zip = await download.path();
  const { unzip } = await import('../pages/zip');
  const files = unzip(zip);
  expect(files.map((f) => f.name)).toEqual([...s.fragments.map((f) => `${f.id}.txt`), 'assembly.json', 'assembly.ply']);
  for (const f of s.fragments) {
    const rows = files.find((x) => x.name === `${f.id}.txt`)!.data.toString('utf8').trim().split('\n').map((l) => l.trim().split(/\s+/).map(Number));
    expect(rows.length).toBe(4);
    expect(rows.flat()).toEqual(f.pose.map((v) => expect.closeTo(v, 9)));
  }
  const json = JSON.parse(files.find((x) => x.name === 'assembly.json')!.data.toString('utf8')) as { fragments: { id: string; pose: number[] }[]; groups: unknown };
  expect(json.fragments.map((f) => f.id)).toEqual(s.fragments.map((f) => f.id));
  expect(json.groups).toEqual(s.groups);
  expect(files.find((x) => x.name === 'assembly.ply')!.data.subarray(0, 1000).toString('latin1')).toContain(`element vertex ${6 * 60000}`);

  report(info, s);
  expect(app.errors).toEqual([]);

  // any fragment opens in the analysis view in one tap (its thumbnail's GLS link)
  await page.getByRole('link', { name: 'Analyze fragment-04' }).tap();
  await page.waitForURL(/\/analyze\?fragment=fragment-04$/);
  await page.waitForFunction(() => (window.pharos?.state() as { fragments?: { name: string; count: number }[] } | undefined)?.fragments?.length === 1, undefined, { timeout: 60_000 });
  const analysed = (await page.evaluate(() => window.pharos.state())) as { route: string; fragments: { name: string; count: number }[] };
  expect(analysed.route).toBe('analyze');
  expect(analysed.fragments.map((f) => [f.name, f.count])).toEqual([['Demo statue: fragment-04', 60000]]);
});
