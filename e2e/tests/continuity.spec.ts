// Continuity marks for eroded fragments (issue 14, item 5) on the demo statue: three pairs
// tapped between fragments 01 and 02, then "Draw line" and a stroke across each manipulation
// pane (touch) along the same curve of the shared break on both fragments, then, the panes
// turned to the statue's outer surface by the break's edge, "Mark skin" and a stroke on each
// (the mouse) along the edge on either side. The corresponding points come from the reference
// assembly, so the marks are consistent with the reference pose: the result, now from the
// continuity path (`result.continuity`), must stay near it (the demo's pieces touch). A paint
// stroke does not orbit the pane's camera; Undo takes the last stroke back; "Clear marks" takes
// them all and the result goes back to the taps and the ICP. Pictures of the marks drawn go into
// the test's output folder.
import { expect, test } from '@playwright/test';
import { writeFileSync } from 'node:fs';
import { apply, correspondences, demoScene, ReferenceGrid, face, invert, multiply, noise, poseError, ReassemblyPage, rotate, tapPairs, visiblePairs, type Correspondence, type DemoFragment, type ReassemblyState, type Vec3 } from '../pages/reassembly-page';

test.use({ viewport: { width: 1280, height: 800 }, hasTouch: true });

type Point = { x: number; y: number };

/**
 * The outer surface by the shared edge: points of `a` (every `stride`-th) with the nearest point
 * of `b` whose normal agrees, within `radius` in the reference assembly (the skin on both sides
 * of the break's edge, where it continues across), `a`'s world normal there.
 */
function skinAcross(a: DemoFragment, b: DemoFragment, radius: number, stride = 3): Correspondence[] {
  const grid = new ReferenceGrid(b, radius);
  const out: Correspondence[] = [];
  for (let i = 0; i < a.positions.length / 3; i += stride) {
    const w = apply(a.referencePose, a.positions, 3 * i);
    const na = rotate(a.referencePose, a.normals, 3 * i);
    const hit = grid.nearest(w, (j) => dot3(na, grid.normal(j)) >= 0.9);
    if (hit !== null) out.push({ a: { fragment: a.id, point: i }, b: { fragment: b.id, point: hit.j }, world: w, normal: na });
  }
  return out;
}

const dot3 = (u: Vec3, v: Vec3): number => u[0] * v[0] + u[1] * v[1] + u[2] * v[2];

/**
 * The skin of `f` a little away from the edge it shares with `other`: its points (every
 * `stride`-th) whose nearest point of `other` with an agreeing normal is `lo` to `hi` away in
 * the reference assembly (a band along the edge, off the break face, which a brush along the
 * edge itself would graze).
 */
function skinBand(f: DemoFragment, other: DemoFragment, lo: number, hi: number, stride = 3): { point: number; world: Vec3 }[] {
  const grid = new ReferenceGrid(other, hi);
  const out: { point: number; world: Vec3 }[] = [];
  for (let i = 0; i < f.positions.length / 3; i += stride) {
    const w = apply(f.referencePose, f.positions, 3 * i);
    const n = rotate(f.referencePose, f.normals, 3 * i);
    const hit = grid.nearest(w, (j) => dot3(n, grid.normal(j)) >= 0.9);
    if (hit !== null && hit.d >= lo) out.push({ point: i, world: w });
  }
  return out;
}

/** The screen path in `view` of the band's points nearest `n` points along the middle of `p`–`q` (reference assembly; those hidden left out). */
async function bandPath(app: ReassemblyPage, view: 'left' | 'right', fragment: string, band: { point: number; world: Vec3 }[], p: Vec3, q: Vec3, n: number): Promise<Point[]> {
  const chosen = nearestAlong(band, p, q, n, 0.1).map((b) => b.point);
  const seen = (await app.screenPositions(view, chosen.map((point) => ({ fragment, point })))).filter((x) => x !== null) as Point[];
  expect(seen.length, `the skin stroke's points seen in the ${view} pane`).toBeGreaterThanOrEqual(3);
  return seen;
}

/** A world normal of `f`'s points at its current pose in the page. */
function normalNow(s: ReassemblyState, f: DemoFragment, points: number[]): Vec3 {
  const pose = s.fragments.find((x) => x.id === f.id)?.pose as number[];
  const c: Vec3 = [0, 0, 0];
  for (const p of points) {
    const n = rotate(pose, f.normals, 3 * p);
    for (let k = 0; k < 3; k++) c[k] += n[k];
  }
  const len = Math.hypot(...c) || 1;
  return c.map((v) => v / len) as Vec3;
}

/** The items nearest `n` points evenly along the segment `p`–`q` (reference assembly), from
 * `margin` to `1 − margin` of it, in order, each once. */
function nearestAlong<T extends { world: Vec3 }>(items: T[], p: Vec3, q: Vec3, n: number, margin: number): T[] {
  const out: T[] = [];
  for (let k = 0; k < n; k++) {
    const t = margin + ((1 - 2 * margin) * k) / (n - 1);
    const target = p.map((v, i) => v + (q[i] - v) * t);
    let best = items[0];
    let bestD = Infinity;
    for (const c of items) {
      const d = Math.hypot(c.world[0] - target[0], c.world[1] - target[1], c.world[2] - target[2]);
      if (d < bestD) {
        bestD = d;
        best = c;
      }
    }
    if (!out.includes(best)) out.push(best);
  }
  return out;
}

/** The screen paths of `path` in both panes (points hidden in either left out). */
async function paths(app: ReassemblyPage, path: Correspondence[]): Promise<{ left: Point[]; right: Point[] }> {
  const left = await app.screenPositions('left', path.map((c) => c.a));
  const right = await app.screenPositions('right', path.map((c) => c.b));
  const keep = path.map((_, k) => left[k] !== null && right[k] !== null);
  const out = { left: left.filter((_, k) => keep[k]) as Point[], right: right.filter((_, k) => keep[k]) as Point[] };
  expect(out.left.length, 'the stroke has points visible in both panes').toBeGreaterThanOrEqual(3);
  return out;
}

/** A mouse drag along a polyline (`steps` moves per segment). */
async function mouseAlong(app: ReassemblyPage, points: Point[], steps = 8): Promise<void> {
  const mouse = app.page.mouse;
  await mouse.move(points[0].x, points[0].y);
  await mouse.down();
  for (const p of points.slice(1)) await mouse.move(p.x, p.y, { steps });
  await mouse.up();
}

function referenceError(s: ReassemblyState, a: DemoFragment, b: DemoFragment) {
  const r = s.result;
  if (!r) throw new Error('no result');
  return poseError(r.transform, multiply(invert(a.referencePose), b.referencePose), b.centroid, Math.max(a.diag, b.diag));
}

/** The skin strokes' length along the edge (the demo's units: its fragments' diagonals are about 45). */
const STRETCH = 14;
const ROTATION_DEG = 3;
const TRANSLATION_PCT = 3;

test('lines and skin marked on both fragments align by continuity, undo and clear', async ({ page }, info) => {
  test.setTimeout(300_000);
  const demo = demoScene();
  const a = demo.get('fragment-01') as DemoFragment;
  const b = demo.get('fragment-02') as DemoFragment;
  const app = new ReassemblyPage(page);
  await app.goto();
  await app.ready();
  await app.assignByTap(a.id, b.id);
  const cands = correspondences(a, b);
  const chosen = await visiblePairs(app, demo, cands, 3);
  let s = await tapPairs(app, chosen, noise(0xc017));
  expect(s.result?.continuity).toBeNull();
  expect(s.marks).toEqual({ mode: null, left: { lines: 0, skinPoints: 0 }, right: { lines: 0, skinPoints: 0 } });
  const plain = referenceError(s, a, b);
  console.log(`taps and ICP: ${plain.rotationDeg.toFixed(3)}°, ${plain.translationPct.toFixed(3)} % of the diagonal`);

  // "Draw line": one stroke across each pane, along the same curve of the break on both
  const drawLine = page.getByRole('button', { name: 'Draw line' });
  const markSkin = page.getByRole('button', { name: 'Mark skin' });
  const clear = page.getByRole('button', { name: 'Clear marks' });
  await expect(clear).toBeDisabled();
  await drawLine.click();
  await expect(drawLine).toHaveAttribute('aria-pressed', 'true');
  await expect(page.locator('[data-view="left"]')).toHaveAttribute('data-paint', 'line');
  s = await app.until((x) => x.marks.mode === 'line', 'the line mode on');
  const cameras = s.cameras;
  const line = await paths(app, nearestAlong(cands, chosen[0].c.world, chosen[1].c.world, 9, 0.15));
  await app.dragAlong(line.left, 6, 16);
  s = await app.until((x) => x.marks.left.lines === 1, 'a line on the left fragment');
  await app.dragAlong(line.right, 6, 16);
  s = await app.until((x) => x.marks.right.lines === 1, 'a line on the right fragment');
  // painting does not orbit
  expect(s.cameras.left).toEqual(cameras.left);
  expect(s.cameras.right).toEqual(cameras.right);
  expect(s.pairs.length).toBe(3);
  s = await app.until((x) => x.result?.current === true && x.result.continuity !== null, 'the continuity result of the lines', 60_000);
  const lines = s.result!;
  const lineErr = referenceError(s, a, b);
  console.log(
    `lines: ${lineErr.rotationDeg.toFixed(3)}°, ${lineErr.translationPct.toFixed(3)} % of the diagonal; continuity ${JSON.stringify(lines.continuity)}; ${lines.iterations} iterations, ${lines.ms.toFixed(0)} ms in the worker`,
  );
  await app.frames(3);
  writeFileSync(info.outputPath('lines.png'), await page.screenshot());
  expect(lines.method).toBe('continuity');
  expect(lines.continuity!.marksUsed).toBeGreaterThanOrEqual(1);
  await expect(page.locator('.gauge-text')).toContainText('continuity: skin');
  await expect(clear).toBeEnabled();

  // "Mark skin": the panes turned to the outer surface by the edge (the mode off: drags orbit),
  // then a stroke on each pane (the mouse) along the edge, on either side of it
  await drawLine.click();
  await app.until((x) => x.marks.mode === null, 'the line mode off');
  const across = skinAcross(a, b, 1.5);
  expect(across.length, 'skin points across the edge').toBeGreaterThan(20);
  s = await app.state();
  await face(app, 'left', normalNow(s, a, across.map((c) => c.a.point)));
  await face(app, 'right', normalNow(s, b, across.map((c) => c.b.point)));
  await markSkin.click();
  await expect(markSkin).toHaveAttribute('aria-pressed', 'true');
  await expect(drawLine).toHaveAttribute('aria-pressed', 'false');
  s = await app.until((x) => x.marks.mode === 'skin', 'the skin mode on');
  const turned = s.cameras;
  const lv = await app.screenPositions('left', across.map((c) => c.a));
  const rv = await app.screenPositions('right', across.map((c) => c.b));
  const seen = across.filter((_, k) => lv[k] !== null && rv[k] !== null);
  expect(seen.length, 'skin points across the edge seen in both panes').toBeGreaterThan(10);
  // a short stretch of the edge (the skin is one sphere only locally: a band along the whole
  // edge is not), its middle near the middle of what is seen, about STRETCH long
  const mid = seen.map((c) => c.world).reduce((m, w) => m.map((v, i) => v + w[i] / seen.length) as Vec3, [0, 0, 0] as Vec3);
  const dist = (p: Vec3, q: Vec3) => Math.hypot(p[0] - q[0], p[1] - q[1], p[2] - q[2]);
  const c0 = seen.reduce((best, c) => (dist(c.world, mid) < dist(best.world, mid) ? c : best));
  const c1 = seen.reduce((best, c) => (Math.abs(dist(c.world, c0.world) - STRETCH) < Math.abs(dist(best.world, c0.world) - STRETCH) ? c : best));
  const [from, to] = [c0.world, c1.world];
  // the strokes along that stretch, a little inside each fragment's skin
  await mouseAlong(app, await bandPath(app, 'left', a.id, skinBand(a, b, 1, 2.5), from, to, 6));
  s = await app.until((x) => x.marks.left.skinPoints > 0, 'skin on the left fragment');
  await mouseAlong(app, await bandPath(app, 'right', b.id, skinBand(b, a, 1, 2.5), from, to, 6));
  s = await app.until((x) => x.marks.right.skinPoints > 0 && x.result?.current === true && x.result.continuity !== null, 'the continuity result of lines and skin', 60_000);
  expect(s.cameras.left).toEqual(turned.left);
  expect(s.cameras.right).toEqual(turned.right);
  expect(s.marks.mode).toBe('skin');
  expect(s.marks.left.lines).toBe(1);
  expect(s.marks.right.lines).toBe(1);
  const both = s.result!;
  await app.frames(3);
  writeFileSync(info.outputPath('skin.png'), await page.screenshot());
  const err = referenceError(s, a, b);
  console.log(
    `lines and skin (${s.marks.left.skinPoints} and ${s.marks.right.skinPoints} skin points): ${err.rotationDeg.toFixed(3)}°, ${err.translationPct.toFixed(3)} % of the diagonal; continuity ${JSON.stringify(both.continuity)}; ${both.iterations} iterations, ${both.ms.toFixed(0)} ms in the worker`,
  );
  expect(both.continuity!.marksUsed).toBeGreaterThanOrEqual(2);
  expect(err.rotationDeg).toBeLessThan(ROTATION_DEG);
  expect(err.translationPct).toBeLessThan(TRANSLATION_PCT);
  expect(lineErr.rotationDeg).toBeLessThan(ROTATION_DEG);
  expect(lineErr.translationPct).toBeLessThan(TRANSLATION_PCT);
  // (the same figures as the test interface's, in % of the diagonal)
  await expect(page.locator('.gauge-text')).toContainText(`gap ${Number((100 * both.continuity!.faceGap).toPrecision(2))} %`);

  // Undo takes the last stroke (the right fragment's skin) back; the lines still pair up
  const skinLeft = s.marks.left.skinPoints;
  await page.getByRole('button', { name: 'Undo' }).click();
  s = await app.until((x) => x.marks.right.skinPoints === 0, 'the last stroke undone');
  expect(s.marks.left).toEqual({ lines: 1, skinPoints: skinLeft });
  expect(s.marks.right.lines).toBe(1);
  s = await app.until((x) => x.result?.current === true && x.result.continuity !== null, 'the continuity result after the undo', 60_000);

  // "Clear marks": every mark of the two fragments goes, the result is the taps' and the ICP's again
  await clear.click();
  s = await app.until((x) => x.marks.left.lines + x.marks.left.skinPoints + x.marks.right.lines + x.marks.right.skinPoints === 0, 'the marks cleared');
  s = await app.until((x) => x.result?.current === true && x.result.continuity === null, 'the plain result again', 60_000);
  expect(s.result!.method).not.toBe('continuity');
  expect(s.pairs.length).toBe(3);
  await expect(clear).toBeDisabled();
  // one undo step: Undo brings the marks back, Redo clears them again
  await page.getByRole('button', { name: 'Undo' }).click();
  s = await app.until((x) => x.marks.left.lines === 1 && x.marks.right.lines === 1, 'the marks back');
  await page.getByRole('button', { name: 'Redo' }).click();
  s = await app.until((x) => x.marks.left.lines === 0 && x.marks.right.lines === 0, 'the marks cleared again');

  // the mode off: a drag orbits again
  await markSkin.click();
  s = await app.until((x) => x.marks.mode === null, 'the mode off');
  await expect(page.locator('[data-view="left"]')).toHaveAttribute('data-paint', '');
  const r = await app.rect('left');
  await app.drag([{ from: { x: r.x + r.width / 2 - 60, y: r.y + r.height / 2 }, to: { x: r.x + r.width / 2 + 60, y: r.y + r.height / 2 } }], 10, 16);
  s = await app.until((x) => x.cameras.left.yaw !== turned.left.yaw, 'the left pane orbited');
  expect(s.marks.left).toEqual({ lines: 0, skinPoints: 0 });
  expect(app.errors).toEqual([]);
});
