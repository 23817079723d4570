// The analysis page's shell: /analyze (with or without a trailing slash) shows the analysis view,
// the engine worker starts the wasm module, the page is cross-origin isolated, and the state
// snapshot is a copy. (The reassembly workflow at / has its own specs.)
import { expect, test } from '@playwright/test';
import { AppPage } from '../pages/app-page';

/** A small demo keeps these quick; analysis.spec.ts loads the real default one. */
const SMALL = '?demo=20000';

for (const path of ['/analyze', '/analyze/']) {
  test(`${path} shows the analysis view with the demo object`, async ({ page }) => {
    const app = new AppPage(page);
    await app.goto(path + SMALL);
    await app.ready();
    await expect(page.locator('h1')).toHaveText('Pharos');
    expect(new URL(page.url()).pathname).toBe('/analyze');
    const state = await app.state();
    expect(state.route).toBe('analyze');
    expect(state.engine).toEqual({ status: 'ready', version: expect.stringMatching(/^\d+\.\d+\.\d+/), error: null });
    expect(state.fragments.map((f) => [f.source, f.count])).toEqual([['demo', 20000]]);
    expect(state.fragments[0].pose).toEqual({ rotation: [0, 0, 0, 1], translation: [0, 0, 0] });
    expect(await page.locator('[data-view="analysis"]').count()).toBe(1);
    expect(app.errors).toEqual([]);
  });
}

test('the page is cross-origin isolated (COOP/COEP from pharos serve)', async ({ page }) => {
  const app = new AppPage(page);
  await app.goto(`/analyze${SMALL}`);
  expect(await page.evaluate(() => self.crossOriginIsolated)).toBe(true);
});

test('the state snapshot is a detached copy', async ({ page }) => {
  const app = new AppPage(page);
  await app.goto(`/analyze${SMALL}`);
  await app.ready();
  const changed = await page.evaluate(() => {
    const s = window.pharos.state() as { route: string };
    s.route = 'changed';
    return (window.pharos.state() as { route: string }).route;
  });
  expect(changed).toBe('analyze');
});
