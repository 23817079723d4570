// Import: a real scan from ../shared/data through the page's file input (a binary PLY without
// normals, which the core estimates), and broken files, which show an alert and keep the scene.
import { expect, test } from '@playwright/test';
import { readFileSync, writeFileSync } from 'node:fs';
import { join } from 'node:path';
import { AppPage } from '../pages/app-page';
import { SHARED, scratch } from '../pages/cli';

const SMALL = '/analyze?demo=20000';

test('a real scan without normals imports, gets estimated normals, and is analysed', async ({ page }) => {
  test.setTimeout(120_000);
  const app = new AppPage(page);
  await app.goto(SMALL);
  await app.ready();
  const file = join(SHARED, 'data/lithic_blade_fumane_neurolithic/test_annotated_mesh.ply');
  await page.locator('#file-input').setInputFiles(file);
  const s = await app.waitForState((x) => x.fragments[0]?.name === 'test_annotated_mesh.ply' && x.analysis.status === 'done', 90_000);
  expect(s.fragments).toHaveLength(1);
  expect(s.fragments[0]).toMatchObject({ source: 'file', format: 'ply', count: 27874, normals: 'estimated', hasColors: false });
  await app.ready();
  await expect(page.locator('#fragment-summary')).toContainText('normals estimated');
  const { nonBackground, total } = await app.canvasCoverage();
  expect(nonBackground).toBeGreaterThan(total * 0.02);
  expect(s.notice).toBeNull();
  expect(app.errors).toEqual([]);
});

test('a truncated PLY or an unsupported file shows the error in the page and keeps the scene', async ({ page }) => {
  const app = new AppPage(page);
  await app.goto(SMALL);
  await app.ready();
  const before = await app.state();
  const dir = scratch('import');
  const whole = readFileSync(join(SHARED, 'data/libigl_scans/fertility_normals.ply'));
  const truncated = join(dir, 'fertility_truncated.ply');
  writeFileSync(truncated, whole.subarray(0, Math.floor(whole.length * 0.6)));
  await page.locator('#file-input').setInputFiles(truncated);
  const alert = page.getByRole('alert');
  await expect(alert).toContainText('fertility_truncated.ply');
  const s = await app.waitForState((x) => x.notice !== null && x.content.status === 'ready');
  expect(s.notice!.kind).toBe('error');
  expect(s.fragments).toEqual(before.fragments);
  expect(s.analysis.status).toBe('done');
  await app.ready();

  const dxf = join(dir, 'part.dxf');
  writeFileSync(dxf, '0\nSECTION\n0\nEOF\n');
  await page.locator('#file-input').setInputFiles(dxf);
  await expect(alert).toContainText('unsupported file type .dxf');
  expect((await app.state()).fragments).toEqual(before.fragments);
  const { nonBackground, total } = await app.canvasCoverage();
  expect(nonBackground).toBeGreaterThan(total * 0.05);
});

test('a dropped XYZ text file without normals imports with estimated normals', async ({ page }) => {
  const app = new AppPage(page);
  await app.goto(SMALL);
  await app.ready();
  // 3000 points of a unit sphere (Fibonacci lattice), positions only.
  const lines: string[] = [];
  for (let i = 0; i < 3000; i++) {
    const z = 1 - (2 * (i + 0.5)) / 3000;
    const r = Math.sqrt(1 - z * z);
    const a = i * Math.PI * (3 - Math.sqrt(5));
    lines.push(`${r * Math.cos(a)} ${r * Math.sin(a)} ${z}`);
  }
  const text = `${lines.join('\n')}\n`;
  // A drop as the browser delivers it from the desktop: a DataTransfer holding a File.
  const data = await page.evaluateHandle((t) => {
    const dt = new DataTransfer();
    dt.items.add(new File([t], 'sphere.xyz', { type: 'text/plain' }));
    return dt;
  }, text);
  await page.dispatchEvent('#view', 'dragenter', { dataTransfer: data });
  await expect(page.locator('#drop-hint')).toBeVisible();
  await page.dispatchEvent('#view', 'drop', { dataTransfer: data });
  const s = await app.waitForState((x) => x.fragments[0]?.name === 'sphere.xyz' && x.analysis.status === 'done');
  expect(s.fragments[0]).toMatchObject({ format: 'text', count: 3000, normals: 'estimated' });
  await expect(page.locator('#drop-hint')).toBeHidden();
  await app.ready();
  // Estimated and oriented outwards (MST from the top point): κ·t > 0 on the sphere.
  const { at } = await app.visiblePoint(s.fragments[0].id, [0, 100, 1500, 2999]);
  await app.tap(at);
  const p = (await app.waitForState((x) => x.picked?.status === 'ready')).picked!;
  const k = p.profile[Math.floor(p.profile.length / 2)];
  expect(k.kappa! * k.t).toBeGreaterThan(0);
  expect(Math.abs(k.kappa! - 1)).toBeLessThan(0.1);
});
