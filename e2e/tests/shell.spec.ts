// The app shell: both entry routes load, the engine worker starts the wasm module, and the
// WebGL view draws the placeholder point set.
import { expect, test } from '@playwright/test';
import { AppPage } from '../pages/app-page';

for (const [path, route] of [
  ['/', 'home'],
  ['/analyze', 'analyze'],
] as const) {
  test(`${path} shows the title, starts the engine and draws points`, async ({ page }) => {
    const app = new AppPage(page);
    await app.goto(path);
    await app.ready();

    await expect(page.locator('h1')).toHaveText('Pharos');
    const state = await app.state();
    expect(state.route).toBe(route);
    expect(state.engine).toEqual({ status: 'ready', version: expect.stringMatching(/^\d+\.\d+\.\d+/), error: null });
    expect(state.clouds.map((c) => c.id)).toEqual(['placeholder']);
    expect(state.frames).toBeGreaterThan(0);

    const { nonBackground, total } = await app.canvasCoverage();
    // The placeholder sphere covers a disc in the middle: clearly some, clearly not all.
    expect(nonBackground).toBeGreaterThan(total * 0.03);
    expect(nonBackground).toBeLessThan(total * 0.9);
    expect(app.errors).toEqual([]);
  });
}

test('the page is cross-origin isolated (COOP/COEP from pharos serve)', async ({ page }) => {
  const app = new AppPage(page);
  await app.goto('/');
  expect(await page.evaluate(() => self.crossOriginIsolated)).toBe(true);
});

test('the state snapshot is a detached copy', async ({ page }) => {
  const app = new AppPage(page);
  await app.goto('/analyze');
  await app.ready();
  const changed = await page.evaluate(() => {
    const s = window.pharos.state() as { route: string };
    s.route = 'changed';
    return (window.pharos.state() as { route: string }).route;
  });
  expect(changed).toBe('analyze');
});
