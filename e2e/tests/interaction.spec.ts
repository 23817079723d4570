// Gestures and panels on a small demo (20k points): touch orbit / pinch / two-finger pan /
// double tap, mouse wheel and shift-click, the profile and its pertinent scales, the similarity
// query with its live range and threshold, the colour and scale controls.
import { expect, test } from '@playwright/test';
import { AppPage } from '../pages/app-page';

const SMALL = '/analyze?demo=20000';

async function open(page: import('@playwright/test').Page): Promise<AppPage> {
  const app = new AppPage(page);
  await app.goto(SMALL);
  await app.ready();
  return app;
}

test('one finger orbits, pinch zooms in and out, two fingers pan, double tap focuses', async ({ page }) => {
  const app = await open(page);
  const c = await app.canvasCenter();
  const s0 = await app.state();

  await app.drag({ x: c.x - 60, y: c.y }, { x: c.x + 60, y: c.y });
  const s1 = await app.waitForState((s) => Math.abs(s.view.yaw - s0.view.yaw) > 0.3);
  expect(s1.view.distance).toBe(s0.view.distance);

  await app.twoFingers(c, 80, 240);
  const s2 = await app.waitForState((s) => s.view.distance < s1.view.distance * 0.6);
  await app.twoFingers(c, 240, 120);
  const s3 = await app.waitForState((s) => s.view.distance > s2.view.distance * 1.5);

  await app.twoFingers(c, 150, 150, { x: 80, y: 40 });
  const s4 = await app.waitForState((s) => s.view.target !== null);
  // Fingers that keep their spacing barely zoom.
  expect(Math.abs(s4.view.distance / s3.view.distance - 1)).toBeLessThan(0.15);

  const frag = s4.fragments[0];
  const { index, at } = await app.visiblePoint(frag.id, [0, 1, 2, 3, 4, 5]);
  // a double tap: the second tap 60 ms after the first (a finger's pace; Hammer's interval is 300 ms)
  await app.tap(at);
  await app.gesturePace(60);
  await app.tap(at);
  const s5 = await app.waitForState((s) => s.view.distance < s4.view.distance);
  expect(s5.view.target).not.toEqual(s4.view.target);
  expect(s5.picked, 'a double tap is not a pick').toBeNull();
  void index;
  expect(app.errors).toEqual([]);
});

test('the mouse wheel zooms and a shift-click queries on a desktop', async ({ page }) => {
  const app = await open(page);
  const c = await app.canvasCenter();
  const d0 = (await app.state()).view.distance;
  await page.mouse.move(c.x, c.y);
  await page.mouse.wheel(0, 400);
  await app.waitForState((s) => s.view.distance > d0 * 1.2);
  const frag = (await app.state()).fragments[0];
  const { at } = await app.visiblePoint(frag.id, [0, 10, 20, 30]);
  await page.keyboard.down('Shift');
  await page.mouse.click(at.x, at.y);
  await page.keyboard.up('Shift');
  const s = await app.waitForState((x) => x.query?.status === 'ready');
  expect(s.query!.highlighted).toBeGreaterThan(0);
  expect(s.picked).toBeNull();
});

test('a tapped point shows its profile and pertinent scales; choosing one sets the slider and shows the sphere', async ({ page }) => {
  const app = await open(page);
  const frag = (await app.state()).fragments[0];
  // Points on the letters have a clear stroke-sized pertinent scale; try a few.
  let chosen: { scaleIndex: number } | null = null;
  for (const i of [0, 19, 35, 56, 67, 70, 101, 250]) {
    const at = await app.screenPosition(frag.id, i);
    if (!at) continue;
    await app.tap(at);
    const s = await app.waitForState((x) => x.picked?.status === 'ready');
    expect(s.picked!.profile.map((r) => r.t)).toEqual(s.analysis.scales);
    expect(s.picked!.mu).toHaveLength(s.analysis.scales.length);
    for (const r of s.picked!.profile) expect(Object.keys(r)).toEqual(expect.arrayContaining(['t', 'tau', 'kappa', 'phi', 'v']));
    if (s.picked!.pertinent.length > 0) {
      chosen = s.picked!.pertinent[0];
      break;
    }
  }
  expect(chosen, 'some tapped point has a pertinent scale').not.toBeNull();
  const button = page.locator(`#pertinent-list button[data-scale-index="${chosen!.scaleIndex}"]`);
  await expect(button).toBeVisible();
  await button.tap();
  const s = await app.waitForState((x) => x.view.showSphere && x.view.scaleIndex === chosen!.scaleIndex);
  await expect(page.locator('#scale-slider')).toHaveValue(String(chosen!.scaleIndex));
  expect(s.legend?.colorBy).toBe('kappa_t');
  await expect(button).toHaveAttribute('aria-pressed', 'true');
});

test('a long press highlights similar points; moving the range or the threshold updates them live', async ({ page }) => {
  const app = await open(page);
  const frag = (await app.state()).fragments[0];
  const { at } = await app.visiblePoint(frag.id, [19, 35, 56, 0]);
  const before = await app.highlightPixels();
  await app.longPress(at);
  let s = await app.waitForState((x) => x.query?.status === 'ready');
  expect(s.picked, 'a long press is not a tap').toBeNull();
  const q0 = s.query!;
  expect(q0.autoThreshold).toBe(true);
  expect(q0.highlighted).toBeGreaterThan(0);
  expect(q0.highlighted).toBeLessThan(frag.count * 0.2);
  await expect(page.locator('#query')).toBeVisible();
  await expect.poll(() => app.highlightPixels()).toBeGreaterThan(before + 20);

  // The prior's lower thumb moves up by 10 scales: a new query, live.
  await page.locator('#prior-lo').focus();
  for (let k = 0; k < 10; k++) await page.keyboard.press('ArrowRight');
  s = await app.waitForState((x) => x.query?.status === 'ready' && x.query.lo === 10 && x.query.seq > q0.seq);
  expect(s.query!.hi).toBe(19);

  // The threshold: up by a decade highlights more points, and sticks.
  const h1 = s.query!.highlighted!;
  await page.locator('#threshold').focus();
  for (let k = 0; k < 20; k++) await page.keyboard.press('ArrowRight');
  s = await app.waitForState((x) => x.query !== null && !x.query.autoThreshold && x.query.highlighted! > h1);
  await expect(page.locator('#query-status')).toContainText('highlighted');
  expect(app.errors).toEqual([]);
});

test('the colour control and the scale slider recolour the view with a matching legend', async ({ page }) => {
  const app = await open(page);
  await page.selectOption('#color-by', 'v');
  await app.waitForState((s) => s.legend?.colorBy === 'v');
  await page.locator('#scale-slider').focus();
  await page.keyboard.press('End');
  const s = await app.waitForState((x) => x.view.scaleIndex === 19);
  await app.ready();
  expect((await app.state()).legend).toMatchObject({ colorBy: 'v', scaleIndex: 19 });
  await page.selectOption('#color-by', 'f_v');
  await app.waitForState((x) => x.legend?.colorBy === 'f_v');
  await expect(page.locator('#legend-title')).toContainText('f_v');
  void s;
});

test('the view stays responsive during the analysis, which can be cancelled and run again', async ({ page }) => {
  test.setTimeout(120_000);
  const app = new AppPage(page);
  // Long enough an analysis to drag and cancel during it (about 10 s here; 60k points at the
  // default budget now finish in under 2 s).
  await app.goto('/analyze?demo=200000&budget=3000');
  const running = await app.waitForState((s) => s.analysis.status === 'running' && s.analysis.done > 0);
  await expect(page.locator('#progress')).toBeVisible();
  // The main thread answers gestures while the workers compute.
  const c = await app.canvasCenter();
  await app.drag({ x: c.x - 50, y: c.y }, { x: c.x + 50, y: c.y });
  const s = await app.waitForState((x) => Math.abs(x.view.yaw - running.view.yaw) > 0.2);
  expect(s.analysis.status).toBe('running');
  await page.locator('#cancel-analysis').click();
  const cancelled = await app.waitForState((x) => x.analysis.status === 'cancelled');
  expect(cancelled.analysis.done).toBeLessThan(cancelled.analysis.total);
  await expect(page.locator('#progress')).toBeHidden();
  expect(await page.evaluate(() => window.pharos.ready().then(() => 'resolved', (e: Error) => e.message))).toContain('cancelled');
  await page.getByRole('button', { name: 'Analyse again' }).click();
  await app.waitForState((x) => x.analysis.status === 'done', 100_000);
  await app.ready();
  expect(app.errors).toEqual([]);
});
