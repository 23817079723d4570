// The user's own fragments on the reassembly page (issue 11), touch only: the two real Pot
// fragments and the two FigurineS4 fragments opened through the file input (they replace the
// demo); the pot pieces in the panes, three pairs tapped at corresponding points of the break
// (found through the pair's known solution, ../shared SOURCE.md, and screenPosition, with a few
// pixels of noise) give a result within 5° and 2 % of the diagonal of the solution; validated;
// an offline reload finds the four fragments, the group and the pose again. Then bad input: a
// truncated PLY among several files is named in the alert region and the others load; STL and
// OBJ imports (small files written here); and the layout at four tablet / phone sizes.
import { expect, test, type Browser, type BrowserContext, type Page } from '@playwright/test';
import { mkdtempSync, readFileSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { fragmentOf, objText, OwnFragmentsPage, realPair, stlBytes, type OwnState } from '../pages/own-fragments-page';
import { correspondences, IDENTITY, invert, multiply, noise, poseError, tapPairs, visiblePairs } from '../pages/reassembly-page';
import { rounded } from '../pages/scene-compare';

test('real fragments opened, reassembled by touch, found again offline', async ({ page }) => {
  test.setTimeout(300_000);
  await page.setViewportSize({ width: 1280, height: 800 });
  const app = new OwnFragmentsPage(page);
  await app.goto();
  await app.ready();
  expect((await app.own()).hasReference).toBe(true);
  await expect(page.getByRole('button', { name: 'Training' })).toBeVisible();

  const pot = realPair('Pot');
  const fig = realPair('FigurineS4');
  const t0 = Date.now();
  await app.open([...pot.files, ...fig.files]);
  let s = await app.untilOwn((x) => x.status === 'ready' && x.fragments.length === 4 && x.fragments.every((f) => f.source === 'file'), 'the four files opened', 120_000);
  console.log(`opened 4 real fragments in ${((Date.now() - t0) / 1000).toFixed(1)} s; per file: ${s.imports.map((i) => `${i.file} ${i.points} pts ${(i.ms / 1000).toFixed(2)} s`).join(', ')}`);
  expect(s.fragments.map((f) => [f.id, f.name, f.count, f.normals])).toEqual([
    ['obj1_challenge', 'obj1_challenge', 50000, 'file'],
    ['obj1_challenge-2', 'obj1_challenge', 30000, 'file'],
    ['obj2_challenge', 'obj2_challenge', 50000, 'file'],
    ['obj2_challenge-2', 'obj2_challenge', 30000, 'file'],
  ]);
  expect(s.hasReference).toBe(false);
  await expect(page.getByRole('button', { name: 'Training' })).toBeHidden();
  await expect(page.getByRole('button', { name: 'Demo' })).toBeVisible();

  const a = fragmentOf('obj1_challenge', pot.files[0], IDENTITY);
  const b = fragmentOf('obj2_challenge', pot.files[1], pot.solution);
  await app.assign(a.id, 'left');
  await app.assign(b.id, 'right');
  const cands = correspondences(a, b, 0.01 * a.diag, 3);
  expect(cands.length, 'points of the break').toBeGreaterThan(30);
  const chosen = await visiblePairs(app, new Map([a, b].map((f) => [f.id, f])), cands, 3);
  s = (await tapPairs(app, chosen, noise(0x0f00d))) as unknown as typeof s;
  // taps report file indices: each tapped point is (near) the chosen file point
  expect(s.pairs.every((p) => p.left?.fragment === a.id && p.right?.fragment === b.id && p.left.point < 50000)).toBe(true);
  const r = s.result as NonNullable<typeof s.result>;
  const err = poseError(r.transform, multiply(invert(a.referencePose), b.referencePose), b.centroid, Math.max(a.diag, b.diag));
  console.log(`Pot from 3 tapped pairs: ${err.rotationDeg.toFixed(3)}°, ${err.translationPct.toFixed(3)} % of the diagonal; rms ${r.rms.toPrecision(3)}, ${r.iterations} it, ${r.ms.toFixed(1)} ms in the worker, latency ${r.latencyMs?.toFixed(0)} ms`);
  expect(err.rotationDeg).toBeLessThan(5);
  expect(err.translationPct).toBeLessThan(2);
  await expect(page.locator('.gauge-text')).toContainText('file units');

  await page.getByRole('button', { name: 'Validate' }).tap();
  s = await app.untilOwn((x) => x.groups.length === 1 && x.device?.state === 'saved' && x.device.groups === 1 && x.device.fragments === 4, 'validated and kept on the device');
  const kept = { groups: s.groups, pose: s.fragments.find((f) => f.id === b.id)?.pose as number[] };

  await expect.poll(() => page.evaluate(async () => (await navigator.serviceWorker.getRegistration())?.active?.state)).toBe('activated');
  await page.context().setOffline(true);
  await page.reload();
  await page.waitForFunction(() => typeof window.pharos?.ready === 'function');
  s = await app.untilOwn((x) => x.status === 'ready' && x.fragments.length === 4, 'the kept session after an offline reload', 120_000);
  expect(s.fragments.map((f) => [f.id, f.count, f.source])).toEqual([
    ['obj1_challenge', 50000, 'file'],
    ['obj1_challenge-2', 30000, 'file'],
    ['obj2_challenge', 50000, 'file'],
    ['obj2_challenge-2', 30000, 'file'],
  ]);
  expect(s.groups).toEqual(kept.groups);
  const pose = s.fragments.find((f) => f.id === b.id)?.pose as number[];
  for (const [k, v] of pose.entries()) expect(v).toBeCloseTo(kept.pose[k], 9);
  await page.context().setOffline(false);
  expect(app.errors.filter((e) => !e.includes('net::'))).toEqual([]);
});

test('a truncated PLY among several files is named, the others open; STL and OBJ', async ({ page }) => {
  test.setTimeout(180_000);
  await page.setViewportSize({ width: 1180, height: 820 });
  const dir = mkdtempSync(join(tmpdir(), 'pharos-own-'));
  const pot = realPair('Pot');
  const whole = readFileSync(pot.files[0]);
  const truncated = join(dir, 'broken_sherd.ply');
  writeFileSync(truncated, whole.subarray(0, Math.floor(whole.length * 0.6)));
  const huge = join(dir, 'liar.ply');
  writeFileSync(huge, 'ply\nformat binary_little_endian 1.0\nelement vertex 900000000\nproperty double x\nproperty double y\nproperty double z\nend_header\n');
  const empty = join(dir, 'empty.xyz');
  writeFileSync(empty, '');
  const stl = join(dir, 'cone.stl');
  writeFileSync(stl, stlBytes(24));
  const obj = join(dir, 'sheet.obj');
  writeFileSync(obj, objText(30));
  const nan = join(dir, 'nans.xyz');
  writeFileSync(nan, '0 0 0\nnan 1 2\n');

  const app = new OwnFragmentsPage(page);
  // a session kept by the first test opens instead of the demo: start from the demo
  await app.goto();
  await app.until((x) => x.status !== 'loading', 'the page loaded', 120_000);
  if ((await app.own()).fragments.some((f) => f.source === 'file')) {
    await page.getByRole('button', { name: 'Demo' }).tap();
    await app.untilOwn((x) => x.status === 'ready' && x.fragments.every((f) => f.source === 'demo'), 'the demo again', 120_000);
  }
  await app.open([truncated, stl, huge, obj, empty, nan]);
  const s = await app.untilOwn((x) => x.status === 'ready' && x.imports.length >= 6, 'six files tried', 120_000);
  const alert = page.getByRole('alert');
  for (const name of ['broken_sherd.ply', 'liar.ply', 'empty.xyz', 'nans.xyz']) await expect(alert).toContainText(name);
  expect(s.fragments.map((f) => [f.id, f.source])).toEqual([
    ['cone', 'file'],
    ['sheet', 'file'],
  ]);
  const cone = s.fragments.find((f) => f.id === 'cone');
  expect(cone?.count, 'welded: apex, base centre and 24 ring vertices').toBe(26);
  expect(cone?.normals).toBe('file');
  const sheet = s.fragments.find((f) => f.id === 'sheet');
  expect([sheet?.count, sheet?.normals]).toEqual([900, 'estimated']);
  await expect(page.locator('[data-fragment="sheet"]')).toContainText('normals estimated');

  // the filter, and Remove fragment (undoable)
  await page.getByRole('searchbox', { name: 'Filter fragments' }).fill('cone');
  await expect(page.locator('[data-fragment="sheet"]')).toBeHidden();
  await page.getByRole('searchbox', { name: 'Filter fragments' }).fill('');
  await app.assign('sheet', 'left');
  await page.getByRole('button', { name: 'Remove fragment' }).tap();
  await app.untilOwn((x) => x.fragments.length === 1 && x.panes.left === null, 'sheet removed');
  await page.getByRole('button', { name: 'Undo' }).tap();
  await app.untilOwn((x) => x.fragments.length === 2 && x.panes.left === 'sheet', 'sheet back');
});

for (const [width, height] of [
  [1280, 800],
  [1180, 820],
  [820, 1180],
  [390, 844],
] as const) {
  test(`layout at ${width}×${height}`, async ({ page }) => {
    await page.setViewportSize({ width, height });
    const app = new OwnFragmentsPage(page);
    await app.goto('?points=2000');
    await app.until((x) => x.status !== 'loading', 'loaded', 120_000);
    const result = await app.rect('result');
    const left = await app.rect('left');
    const right = await app.rect('right');
    const portrait = height > width;
    console.log(`${width}×${height}: result ${result.width.toFixed(0)}×${result.height.toFixed(0)}, left ${left.width.toFixed(0)}×${left.height.toFixed(0)}, right ${right.width.toFixed(0)}×${right.height.toFixed(0)}`);
    if (portrait) {
      expect(result.width).toBeGreaterThan(0.4 * width);
      expect(result.y + result.height).toBeLessThanOrEqual(left.y + 1);
      expect(Math.abs(left.y - right.y)).toBeLessThan(2);
    } else {
      expect(result.width).toBeGreaterThan(0.25 * width);
    }
    for (const p of [left, right]) expect(p.width).toBeGreaterThan(0.3 * width * (portrait ? 1 : 0.8));
    for (const p of [result, left, right]) expect(p.height).toBeGreaterThan(0.18 * height);
    // nothing sticks out of the page
    const overflow = await page.evaluate(() => document.documentElement.scrollWidth - window.innerWidth);
    expect(overflow).toBeLessThanOrEqual(0);
  });
}

// --- sharing imported fragments ------------------------------------------------------------

/** Keys of the state that are per device or per moment (share.spec.ts's, plus the page's file
 * imports and the device's kept session, which a view link has not). */
const PER_DEVICE = new Set(['engine', 'latency', 'latencies', 'superseded', 'stale', 'result', 'resultError', 'canUndo', 'canRedo', 'canValidate', 'similar', 'imports', 'device', 'loaded', 'total', 'demo', 'splatRadii', 'curvatureReady', 'frame']);

function sceneOf(s: OwnState): Record<string, unknown> {
  return rounded(Object.fromEntries(Object.entries(s).filter(([k]) => !PER_DEVICE.has(k)))) as Record<string, unknown>;
}

async function shareStatus(page: Page): Promise<{ state: string; revision: string }> {
  return page.locator('#share').evaluate((e: HTMLElement) => ({ state: e.dataset.state ?? '', revision: e.dataset.revision ?? '' }));
}

async function openLink(browser: Browser, link: string): Promise<{ context: BrowserContext; app: OwnFragmentsPage }> {
  const context = await browser.newContext({ viewport: { width: 1280, height: 800 }, hasTouch: true });
  const app = new OwnFragmentsPage(await context.newPage());
  const u = new URL(link);
  await app.goto(`${u.pathname}${u.hash}`.replace(/^\//, ''));
  await app.untilOwn((x) => x.status === 'ready', `${u.pathname} opened`, 120_000);
  return { context, app };
}

test('imported fragments shared: the view link shows the same fragments, poses, pairs and groups', async ({ browser, request }) => {
  test.setTimeout(300_000);
  const context = await browser.newContext({ viewport: { width: 1280, height: 800 }, hasTouch: true });
  const app = new OwnFragmentsPage(await context.newPage());
  await app.goto();
  await app.ready();
  const pot = realPair('Pot');
  await app.open(pot.files);
  await app.untilOwn((x) => x.status === 'ready' && x.fragments.length === 2 && x.fragments.every((f) => f.source === 'file'), 'the two pot files opened', 120_000);
  const a = fragmentOf('obj1_challenge', pot.files[0], IDENTITY);
  const b = fragmentOf('obj2_challenge', pot.files[1], pot.solution);
  await app.assign(a.id, 'left');
  await app.assign(b.id, 'right');
  const chosen = await visiblePairs(app, new Map([a, b].map((f) => [f.id, f])), correspondences(a, b, 0.01 * a.diag, 3), 3);
  await tapPairs(app, chosen, noise(0x5ea1));

  // shared with three open pairs; every text of the Sharing panel's status is recorded
  await app.page.evaluate(() => {
    const status = document.getElementById('share-status') as HTMLElement;
    const seen: string[] = [];
    (window as unknown as { shareStatusSeen: string[] }).shareStatusSeen = seen;
    new MutationObserver(() => seen.push(status.textContent ?? '')).observe(status, { childList: true, characterData: true, subtree: true });
  });
  const t0 = Date.now();
  await app.page.getByRole('button', { name: 'Share', exact: true }).tap();
  await expect(app.page.locator('#share-view-link')).toHaveText(/\/s\/[A-Za-z0-9_-]+$/);
  const view = (await app.page.locator('#share-view-link').textContent()) as string;
  const edit = (await app.page.locator('#share-edit-link').textContent()) as string;
  const id = new URL(view).pathname.split('/')[2];
  const seen = await app.page.evaluate(() => (window as unknown as { shareStatusSeen: string[] }).shareStatusSeen);
  console.log(`shared 2 fragments in ${((Date.now() - t0) / 1000).toFixed(1)} s; status: ${[...new Set(seen)].join(' | ')}`);
  expect(seen.filter((x, k) => x.startsWith('Uploading') && x !== seen[k - 1])).toEqual([expect.stringMatching(/^Uploading fragment 1 of 2 \(1\.\d MB\)…$/), expect.stringMatching(/^Uploading fragment 2 of 2 /)]);
  const mine = await app.own();
  expect(mine.pairs.length).toBe(3);
  const stored = await (await request.get(`/api/scenes/${id}`)).json();
  expect(stored.scene.fragments.map((f: { id: string; name: string; points: number }) => [f.id, f.name, f.points])).toEqual([
    ['obj1_challenge', 'obj1_challenge', 50000],
    ['obj2_challenge', 'obj2_challenge', 50000],
  ]);

  const v1 = await openLink(browser, view);
  const theirs = await v1.app.own();
  expect(theirs.fragments.map((f) => [f.id, f.name, f.count, f.source, f.normals])).toEqual([
    ['obj1_challenge', 'obj1_challenge', 50000, 'file', 'file'],
    ['obj2_challenge', 'obj2_challenge', 50000, 'file', 'file'],
  ]);
  expect(sceneOf(theirs)).toEqual(sceneOf(mine));
  await expect(v1.app.page.locator('#share-status')).toContainText('View only');

  // validated on the edit link (the sharer's page): saved as revision 2, a group of two
  await app.until((s) => s.canValidate, 'a current result to validate');
  await app.page.getByRole('button', { name: 'Validate' }).tap();
  await app.untilOwn((x) => x.groups.length === 1 && x.groups[0].fragments.length === 2, 'a group of two');
  await expect.poll(() => shareStatus(app.page), { timeout: 60_000 }).toMatchObject({ state: 'synced', revision: '2' });
  const grouped = await app.own();
  const v2 = await openLink(browser, view);
  const again = await v2.app.own();
  expect(again.groups).toEqual(grouped.groups);
  expect(sceneOf(again)).toEqual(sceneOf(grouped));
  const saved = await (await request.get(`/api/scenes/${id}`)).json();
  expect(saved.scene.pairings.map((p: { id: string; validated: boolean; pairs: unknown[] }) => [p.id, p.validated, p.pairs.length])).toEqual([['join-1', true, 3]]);
  // the edit link opens the same too
  const e = await openLink(browser, edit);
  expect(sceneOf(await e.app.own())).toEqual(sceneOf(grouped));
  for (const o of [app, v1.app, v2.app, e.app]) expect(o.errors.filter((x) => !/status of 404|net::/.test(x))).toEqual([]);
  for (const c of [context, v1.context, v2.context, e.context]) await c.close();
});
