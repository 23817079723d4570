// Radiance Scaling on both pages: the button "Radiance scaling" turns it on
// (`state().radianceScaling`), it changes the picture, more with a larger strength, not at all at
// strength 0 (σ = 1), in object space (GLS κ·t) and in screen space; turned off, the picture is
// the one before. Eye-dome lighting on both pages (`state().eyeDome`) likewise darkens edges (and
// nothing else) and comes off.
// The pictures are written into the test's output folder.
import { expect, test, type Locator, type Page } from '@playwright/test';
import { writeFileSync } from 'node:fs';
import { PNG } from 'pngjs';
import { AppPage } from '../pages/app-page';
import { ReassemblyPage } from '../pages/reassembly-page';

test.use({ viewport: { width: 1280, height: 800 }, hasTouch: true });

interface Radiance {
  on: boolean;
  strength: number;
  mode: 'object' | 'screen';
}

/** Mean absolute difference per pixel (RGB summed, 0..765) of two pictures of one size. */
function difference(a: PNG, b: PNG): number {
  expect(a.width).toBe(b.width);
  expect(a.height).toBe(b.height);
  let sum = 0;
  for (let i = 0; i < a.data.length; i += 4) sum += Math.abs(a.data[i] - b.data[i]) + Math.abs(a.data[i + 1] - b.data[i + 1]) + Math.abs(a.data[i + 2] - b.data[i + 2]);
  return sum / (a.width * a.height);
}

/** Pixels of `on` clearly darker than in `off` (RGB sum lower by more than 30), and those
 * brighter at all (by more than 3: a pixel or two may round the other way). */
function shades(on: PNG, off: PNG): { darker: number; brighter: number } {
  let brighter = 0;
  let darker = 0;
  for (let i = 0; i < on.data.length; i += 4) {
    const d = on.data[i] + on.data[i + 1] + on.data[i + 2] - (off.data[i] + off.data[i + 1] + off.data[i + 2]);
    if (d > 3) brighter++;
    if (d < -30) darker++;
  }
  return { darker, brighter };
}

async function picture(target: Locator): Promise<PNG> {
  return PNG.sync.read(await target.screenshot());
}

async function setStrength(page: Page, strength: number): Promise<void> {
  await page.getByLabel('Radiance scaling strength').fill(String(strength));
}

/**
 * The page's pictures off, then on at strengths 1, 3 and 0 in `mode`, then off again; `settle`
 * returns once the page has drawn what its state asks for.
 */
async function strengths(page: Page, target: Locator, mode: Radiance['mode'], radiance: () => Promise<Radiance>, settle: () => Promise<void>, save: (name: string, png: PNG) => void): Promise<void> {
  const button = page.getByRole('button', { name: 'Radiance scaling' });
  const off = await picture(target);
  save('off', off);
  await button.click();
  await expect(button).toHaveAttribute('aria-pressed', 'true');
  await page.getByLabel('Radiance scaling mode').selectOption(mode);
  await setStrength(page, 1);
  expect(await radiance()).toEqual({ on: true, strength: 1, mode });
  await settle();
  const one = await picture(target);
  save(`${mode}-1`, one);
  await setStrength(page, 3);
  await expect.poll(async () => (await radiance()).strength).toBe(3);
  await settle();
  const three = await picture(target);
  save(`${mode}-3`, three);
  await setStrength(page, 0);
  await expect.poll(async () => (await radiance()).strength).toBe(0);
  await settle();
  const zero = await picture(target);
  const d1 = difference(one, off);
  const d3 = difference(three, off);
  const d0 = difference(zero, off);
  console.log(`${mode}: mean |Δ| per pixel against off: strength 1 ${d1.toFixed(2)}, 3 ${d3.toFixed(2)}, 0 ${d0.toFixed(3)}`);
  expect(d1).toBeGreaterThan(1);
  expect(d3).toBeGreaterThan(1.3 * d1);
  expect(d0).toBeLessThan(0.05);
  await button.click();
  await expect(button).toHaveAttribute('aria-pressed', 'false');
  expect((await radiance()).on).toBe(false);
  await settle();
  expect(difference(await picture(target), off)).toBeLessThan(0.05);
}

/** The demo with its first two fragments in the panes, drawn with their splat radii, the pane
 * labels hidden (pictures of the left pane follow). */
async function demoPair(page: Page): Promise<{ app: ReassemblyPage; a: string; b: string }> {
  const app = new ReassemblyPage(page);
  await app.goto();
  await app.ready();
  const s = await app.state();
  const [a, b] = [s.fragments[0].id, s.fragments[1].id];
  await app.assignByTap(a, b);
  await app.until((x) => x.splatRadii.includes(a) && x.splatRadii.includes(b), 'the splat radii', 60_000);
  await page.addStyleTag({ content: '.pane-label, .pane-hint { visibility: hidden; }' });
  await app.frames(3);
  return { app, a, b };
}

for (const mode of ['object', 'screen'] as const) {
  test(`Radiance scaling on the reassembly page (${mode} space)`, async ({ page }, info) => {
    test.setTimeout(180_000);
    const { app, a } = await demoPair(page);
    // the views draw in the animation frame after a change
    const settle = async () => {
      const x = await app.state();
      if (x.radianceScaling.on && x.radianceScaling.mode === 'object') await app.until((y) => y.curvatureReady.includes(a), 'κ·t of the left fragment', 60_000);
      await app.frames(3);
    };
    await strengths(page, page.locator('[data-view="left"] canvas'), mode, async () => (await app.state()).radianceScaling, settle, (name, png) => writeFileSync(info.outputPath(`left-${name}.png`), PNG.sync.write(png)));
    expect(app.errors).toEqual([]);
  });
}

for (const mode of ['object', 'screen'] as const) {
  test(`Radiance scaling on the analysis page (${mode} space)`, async ({ page }, info) => {
    test.setTimeout(180_000);
    const app = new AppPage(page);
    await app.goto('/analyze?demo=20000&backend=cpu');
    await app.ready();
    const state = () => app.state() as unknown as Promise<{ radianceScaling: Radiance }>;
    expect((await state()).radianceScaling).toEqual({ on: false, strength: 0.6, mode: 'object' });
    const canvas = page.locator('#view');
    let before: PNG | null = null;
    // the view draws in the animation frame after a change
    const settle = async () => {
      await page.evaluate(() => new Promise<void>((r) => requestAnimationFrame(() => requestAnimationFrame(() => requestAnimationFrame(() => r())))));
      // object space waits for κ·t at the view's scale to come from the engine: the picture changes
      const rs = (await state()).radianceScaling;
      if (rs.on && rs.mode === 'object' && rs.strength > 0 && before) {
        const off = before;
        await expect.poll(async () => difference(await picture(canvas), off), { timeout: 30_000 }).toBeGreaterThan(1);
      }
    };
    before = await picture(canvas);
    await strengths(page, canvas, mode, async () => (await state()).radianceScaling, settle, (name, png) => writeFileSync(info.outputPath(`analysis-${name}.png`), PNG.sync.write(png)));
  });
}

test('Eye-dome lighting on the reassembly page outlines edges by depth', async ({ page }, info) => {
  test.setTimeout(180_000);
  const { app } = await demoPair(page);
  const pane = page.locator('[data-view="left"] canvas');
  const off = await picture(pane);
  const button = page.getByRole('button', { name: 'Eye-dome lighting' });
  await button.click();
  await expect(button).toHaveAttribute('aria-pressed', 'true');
  expect((await app.state()).eyeDome).toBe(true);
  await app.frames(3);
  const on = await picture(pane);
  writeFileSync(info.outputPath('left-eye-dome.png'), PNG.sync.write(on));
  // it only darkens (a pixel or two may round the other way), and the edges darker
  const { darker, brighter } = shades(on, off);
  console.log(`eye-dome lighting: mean |Δ| per pixel ${difference(on, off).toFixed(2)}, ${darker} pixels clearly darker, ${brighter} brighter`);
  expect(difference(on, off)).toBeGreaterThan(0.5);
  expect(darker).toBeGreaterThan(200);
  expect(brighter).toBeLessThan(0.0005 * (on.width * on.height));
  await button.click();
  expect((await app.state()).eyeDome).toBe(false);
  await app.frames(3);
  expect(difference(await picture(pane), off)).toBeLessThan(0.05);
  expect(app.errors).toEqual([]);
});

test('Eye-dome lighting on the analysis page outlines edges by depth', async ({ page }, info) => {
  test.setTimeout(180_000);
  const app = new AppPage(page);
  await app.goto('/analyze?demo=20000&backend=cpu');
  await app.ready();
  expect((await app.state()).eyeDome).toBe(false);
  const canvas = page.locator('#view');
  const button = page.getByRole('button', { name: 'Eye-dome lighting' });
  // press the button, then wait for the state and a frame drawn after the press (the renderer
  // requests one on the change; a frame reads the state when it runs)
  const toggle = async (on: boolean) => {
    const before = (await app.state()).frames;
    await button.click();
    await expect(button).toHaveAttribute('aria-pressed', String(on));
    await app.waitForState((x) => x.eyeDome === on && x.frames > before);
  };
  const off = await picture(canvas);
  await expect(button).toHaveAttribute('aria-pressed', 'false');
  await toggle(true);
  expect((await app.state()).radianceScaling).toMatchObject({ on: false });
  const on = await picture(canvas);
  writeFileSync(info.outputPath('analysis-eye-dome.png'), PNG.sync.write(on));
  const { darker, brighter } = shades(on, off);
  console.log(`eye-dome lighting (analysis): mean |Δ| per pixel ${difference(on, off).toFixed(2)}, ${darker} pixels clearly darker, ${brighter} brighter`);
  expect(difference(on, off)).toBeGreaterThan(0.5);
  expect(darker).toBeGreaterThan(1000);
  expect(brighter).toBeLessThan(0.0005 * (on.width * on.height));
  await toggle(false);
  const back = difference(await picture(canvas), off);
  console.log(`eye-dome lighting (analysis) off again: mean |Δ| per pixel ${back.toFixed(3)}`);
  expect(back).toBeLessThan(0.05);
  expect(app.errors).toEqual([]);
});
