// The user's own fragments at scale (issue 11 "Real sizes" and "The fragment strip at scale"),
// touch only, with PLY files generated here (binary little endian, noisy spheres with normals,
// in the test's scratch folder):
// - a fragment of 2,000,000 points opens and orbits by one-finger drags; the frame time during
//   the orbit (requestAnimationFrame intervals, SwiftShader here: a figure, not a pass/fail
//   timing) and what the fragment costs in the page (measured) are printed;
// - a session of 32 fragments: the strip scrolls by touch and by the wheel, and filters by name;
// - the page's memory with 30 large fragments (PHAROS_SCALE_POINTS points each, 200,000 unless
//   set: 30 × 1,000,000 takes the 2-core test machine too long) is printed.
// Memory: performance.measureUserAgentSpecificMemory() (the page is cross-origin isolated: the
// server's COOP/COEP headers), which counts the page and its workers (the parsers' and the
// aligner's wasm memory); launched with ForceEagerMeasureMemory so it answers at once.
import { expect, test } from '@playwright/test';
import { existsSync, mkdtempSync, readFileSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { BASE_ARGS, CHROMIUM } from '../pages/browser';
import { OwnFragmentsPage } from '../pages/own-fragments-page';

test.use({ launchOptions: { executablePath: CHROMIUM, args: [...BASE_ARGS, '--enable-blink-features=ForceEagerMeasureMemory'] } });

const scratch = mkdtempSync(join(tmpdir(), 'pharos-scale-'));

/** A binary little-endian PLY of `n` points on a noisy sphere (float xyz, float normals). */
function spherePly(name: string, n: number, seed: number, radius = 1): string {
  const header = Buffer.from(`ply\nformat binary_little_endian 1.0\ncomment pharos e2e: noisy sphere\nelement vertex ${n}\nproperty float x\nproperty float y\nproperty float z\nproperty float nx\nproperty float ny\nproperty float nz\nend_header\n`);
  const body = Buffer.alloc(24 * n);
  let s = seed >>> 0 || 1;
  const rnd = () => {
    s ^= s << 13;
    s >>>= 0;
    s ^= s >>> 17;
    s ^= s << 5;
    s >>>= 0;
    return s / 2 ** 32;
  };
  for (let i = 0; i < n; i++) {
    // uniform on the sphere, radius with 1 % of noise
    const z = 2 * rnd() - 1;
    const a = 2 * Math.PI * rnd();
    const r = Math.sqrt(1 - z * z);
    const nrm = [r * Math.cos(a), r * Math.sin(a), z];
    const rad = radius * (1 + 0.01 * (rnd() - 0.5));
    const o = 24 * i;
    for (let k = 0; k < 3; k++) {
      body.writeFloatLE(rad * nrm[k], o + 4 * k);
      body.writeFloatLE(nrm[k], o + 12 + 4 * k);
    }
  }
  const file = join(scratch, `${name}.ply`);
  writeFileSync(file, Buffer.concat([header, body]));
  return file;
}

interface Memory {
  total: number;
  byScope: Record<string, number>;
  /** Resident memory of the browser's processes by type (renderer, gpu-process, …), from /proc. */
  rss: Record<string, number>;
}

/** Resident memory of this browser's processes (CDP SystemInfo.getProcessInfo, then /proc), by type. */
async function processRss(app: OwnFragmentsPage): Promise<Record<string, number>> {
  const browser = app.page.context().browser();
  if (!browser) return {};
  const cdp = await browser.newBrowserCDPSession();
  const info = (await cdp.send('SystemInfo.getProcessInfo')) as { processInfo: { type: string; id: number }[] };
  await cdp.detach();
  const out: Record<string, number> = {};
  for (const p of info.processInfo) {
    const file = `/proc/${p.id}/status`;
    if (!existsSync(file)) continue;
    const kb = Number(/VmRSS:\s+(\d+)/.exec(readFileSync(file, 'utf8'))?.[1] ?? 0);
    out[p.type] = (out[p.type] ?? 0) + 1024 * kb;
  }
  return out;
}

/** The page's memory (its window and workers: measureUserAgentSpecificMemory), and the processes' resident memory, in bytes. */
async function memory(app: OwnFragmentsPage): Promise<Memory> {
  const m = await app.page.evaluate(async () => {
    const p = performance as unknown as { measureUserAgentSpecificMemory?: () => Promise<{ bytes: number; breakdown: { bytes: number; types: string[]; attribution: { scope: string }[] }[] }> };
    if (!crossOriginIsolated || !p.measureUserAgentSpecificMemory) throw new Error('measureUserAgentSpecificMemory needs a cross-origin isolated page');
    const m = await p.measureUserAgentSpecificMemory();
    const byScope: Record<string, number> = {};
    for (const b of m.breakdown) {
      const scope = b.attribution[0]?.scope ?? (b.types.join('+') || 'shared');
      byScope[scope] = (byScope[scope] ?? 0) + b.bytes;
    }
    return { total: m.bytes, byScope };
  });
  return { ...m, rss: await processRss(app) };
}

const mib = (b: number) => `${(b / 2 ** 20).toFixed(0)} MiB`;
const show = (m: Memory) =>
  `${mib(m.total)} (${Object.entries(m.byScope)
    .filter(([, v]) => v >= 2 ** 20)
    .map(([k, v]) => `${k} ${mib(v)}`)
    .join(', ')}; resident: ${Object.entries(m.rss)
    .map(([k, v]) => `${k} ${mib(v)}`)
    .join(', ')})`;

/** rAF intervals (ms) in the page while `during` runs: the frame time as the page draws. */
async function frameTimes(app: OwnFragmentsPage, during: () => Promise<void>): Promise<number[]> {
  await app.page.evaluate(() => {
    const w = window as unknown as { frameLog: number[]; frameLogOn: boolean };
    w.frameLog = [];
    w.frameLogOn = true;
    const step = (t: number) => {
      w.frameLog.push(t);
      if (w.frameLogOn) requestAnimationFrame(step);
    };
    requestAnimationFrame(step);
  });
  await during();
  const t = await app.page.evaluate(() => {
    const w = window as unknown as { frameLog: number[]; frameLogOn: boolean };
    w.frameLogOn = false;
    return w.frameLog;
  });
  return t.slice(1).map((x, k) => x - t[k]);
}

function quantile(v: number[], q: number): number {
  const s = [...v].sort((a, b) => a - b);
  return s[Math.min(s.length - 1, Math.floor(q * s.length))];
}

/** Starts from a session of one small fragment (the demo replaced), whose memory is the baseline. */
async function smallSession(app: OwnFragmentsPage): Promise<void> {
  await app.goto('?points=500');
  await app.ready();
  await app.open([spherePly('pebble', 1000, 7)]);
  await app.untilOwn((x) => x.status === 'ready' && x.fragments.length === 1 && x.fragments[0].id === 'pebble', 'a one-fragment session', 60_000);
}

test('a fragment of 2,000,000 points opens and orbits; its frame time and memory are printed', async ({ page }) => {
  test.setTimeout(300_000);
  await page.setViewportSize({ width: 1280, height: 800 });
  const app = new OwnFragmentsPage(page);
  const file = spherePly('sphere-2m', 2_000_000, 42);
  await smallSession(app);
  const before = await memory(app);
  const t0 = Date.now();
  await app.open([file]);
  let s = await app.untilOwn((x) => x.status === 'ready' && x.fragments.some((f) => f.id === 'sphere-2m'), 'the 2M-point fragment opened', 240_000);
  const opened = (Date.now() - t0) / 1000;
  const f = s.fragments.find((x) => x.id === 'sphere-2m');
  expect([f?.count, f?.normals, f?.source]).toEqual([2_000_000, 'file', 'file']);
  await app.assign('sphere-2m', 'left');
  const after = await memory(app);
  console.log(`2M points: opened in ${opened.toFixed(1)} s (${s.imports.map((i) => `${i.file} ${(i.ms / 1000).toFixed(1)} s`).join(', ')}); budget ${s.budget} points drawn per pane`);
  console.log(`memory: ${show(before)} with one 1000-point fragment, ${show(after)} with the 2M-point one too: the 2M-point fragment costs ${mib(after.total - before.total)}`);

  // at rest the pane draws its budget of the fragment's points, no more
  s = await app.untilOwn((x) => x.frame.drawn.left > 0, 'the 2M-point fragment drawn');
  expect(s.frame.drawn.left).toBe(Math.min(s.budget, 2_000_000));
  const lighterBefore = s.frame.lighter;

  // orbit: four one-finger drags across the pane
  const r = await app.rect('left');
  const cam0 = s.cameras.left;
  const times = await frameTimes(app, async () => {
    for (const dx of [0.5, -0.5, 0.5, -0.5]) {
      const from = { x: r.x + r.width * (0.5 - dx / 2), y: r.y + r.height / 2 };
      await app.drag([{ from, to: { x: from.x + dx * r.width, y: from.y + 0.1 * r.height } }], 20, 16);
    }
  });
  s = await app.untilOwn((x) => Math.abs(x.cameras.left.pitch - cam0.pitch) > 0.1, 'the left pane orbited');
  expect(times.length).toBeGreaterThan(10);
  const total = times.reduce((x, y) => x + y, 0);
  // frames that drew (longer than two vsyncs) apart from the idle ones between touch moves
  const drawn = times.filter((t) => t > 34);
  console.log(
    `orbit of the 2M-point fragment (${Math.min(s.budget, 2_000_000).toLocaleString('en')} points drawn, SwiftShader on 2 CPU cores): ${times.length} frames in ${(total / 1000).toFixed(1)} s, frame time mean ${(total / times.length).toFixed(1)} ms, median ${quantile(times, 0.5).toFixed(1)} ms, p95 ${quantile(times, 0.95).toFixed(1)} ms, max ${Math.max(...times).toFixed(0)} ms; ${drawn.length} frames over 34 ms, median ${drawn.length ? quantile(drawn, 0.5).toFixed(0) : '-'} ms`,
  );
  // while it moved, the pane drew lighter frames (a uniform prefix of 60,000 points); once it
  // stopped, one at its whole budget again
  expect(s.frame.lighter).toBeGreaterThan(lighterBefore);
  s = await app.untilOwn((x) => x.frame.drawn.left === Math.min(x.budget, 2_000_000), 'the still frame at the whole budget');
  console.log(`orbit frames (state().frame, frame times of the last 5 s): p50 ${s.frame.p50Ms?.toFixed(1)} ms, p95 ${s.frame.p95Ms?.toFixed(1)} ms; ${s.frame.lighter - lighterBefore} lighter draws`);
  expect(app.errors).toEqual([]);
});

test('the point budget holds per pane, all its fragments together', async ({ page }) => {
  test.setTimeout(120_000);
  await page.setViewportSize({ width: 1280, height: 800 });
  const app = new OwnFragmentsPage(page);
  // the demo's fragments (60,000 points each) at a budget of 20,000 points per pane
  await app.goto('?budget=20000');
  await app.ready();
  const s = await app.own();
  expect(s.budget).toBe(20_000);
  await app.assignByTap(s.fragments[0].id, s.fragments[1].id);
  // Direct shows B in the result pane beside A (12,000 points each there: over the budget together)
  await page.getByRole('button', { name: 'Direct' }).click();
  await app.until((x) => x.direct.on && x.direct.handPose !== null, 'B held in the result pane');
  // each manipulation pane draws its fragment's 20,000; the result pane A and B within 20,000
  await app.until((x) => x.frame.drawn.left === 20_000 && x.frame.drawn.right === 20_000 && x.frame.drawn.result > 12_000, 'the panes drawn');
  await app.frames(3);
  const f = (await app.state()).frame;
  console.log(`budget 20,000 per pane: drawn left ${f.drawn.left}, right ${f.drawn.right}, result ${f.drawn.result} (A and B)`);
  expect(f.drawn.result).toBeLessThanOrEqual(20_000);
  expect(f.drawn.result).toBeGreaterThan(19_000);
  expect(app.errors).toEqual([]);
});

/** The strip's thumbnails shown (not filtered out) and the strip's scroll position. */
function stripNow(app: OwnFragmentsPage): Promise<{ scrollLeft: number; scrollable: number; shown: string[]; inView: string[] }> {
  return app.page.evaluate(() => {
    const strip = document.querySelector('[data-view="selection"]') as HTMLElement;
    const box = strip.getBoundingClientRect();
    const thumbs = Array.from(strip.querySelectorAll<HTMLElement>('[data-fragment]')).filter((t) => t.checkVisibility());
    const inView = thumbs.filter((t) => {
      const r = t.getBoundingClientRect();
      return r.left + r.width / 2 > box.left && r.left + r.width / 2 < box.right;
    });
    return { scrollLeft: strip.scrollLeft, scrollable: strip.scrollWidth - strip.clientWidth, shown: thumbs.map((t) => t.dataset.fragment as string), inView: inView.map((t) => t.dataset.fragment as string) };
  });
}

test('a session of 32 fragments: the strip scrolls by touch and by the wheel, and filters by name', async ({ page }) => {
  test.setTimeout(240_000);
  await page.setViewportSize({ width: 1180, height: 820 });
  const app = new OwnFragmentsPage(page);
  const names = [...Array.from({ length: 24 }, (_, k) => `sherd-${String(k + 1).padStart(2, '0')}`), ...Array.from({ length: 8 }, (_, k) => `rim-${k + 1}`)];
  const files = names.map((n, k) => spherePly(n, 2000, 100 + k, 0.05 * (1 + k / 8)));
  await app.goto('?points=500');
  await app.ready();
  const t0 = Date.now();
  await app.open(files);
  const s = await app.untilOwn((x) => x.status === 'ready' && x.fragments.length === 32, '32 fragments opened', 180_000);
  console.log(`32 fragments of 2000 points opened in ${((Date.now() - t0) / 1000).toFixed(1)} s`);
  expect(s.fragments.every((f) => f.source === 'file' && f.count === 2000)).toBe(true);
  const start = await stripNow(app);
  expect(start.shown.length).toBe(32);
  expect(start.scrollable, 'the strip is wider than the page').toBeGreaterThan(500);
  expect(start.inView.length).toBeLessThan(32);
  await expect(page.locator('[data-fragment="sherd-01"]')).toContainText('2,000 points');

  // touch: a sideways one-finger drag on the thumbnails scrolls the strip
  const box = await app.rect('selection');
  const y = box.y + box.height / 2;
  await app.drag([{ from: { x: box.x + box.width * 0.8, y }, to: { x: box.x + box.width * 0.2, y } }], 16, 16);
  await expect.poll(async () => (await stripNow(app)).scrollLeft, { message: 'the strip scrolled by touch' }).toBeGreaterThan(0.4 * box.width);
  const touched = await stripNow(app);
  expect(touched.inView).not.toEqual(start.inView);
  // no fragment went into a pane: the drag was a scroll, not a tap
  expect((await app.own()).panes).toEqual(s.panes);

  // the wheel (vertical, as a mouse has it) scrolls it sideways, to the end
  await page.mouse.move(box.x + box.width / 2, y);
  for (let k = 0; k < 10; k++) await page.mouse.wheel(0, 600);
  await expect.poll(async () => (await stripNow(app)).scrollLeft, { message: 'the strip scrolled to its end by the wheel' }).toBeGreaterThanOrEqual(touched.scrollable - 1);
  expect((await stripNow(app)).inView).toContain('sherd-24');

  // filter by name: only the rims, then one of them; cleared, all again
  const filter = page.getByRole('searchbox', { name: 'Filter fragments' });
  await filter.fill('rim');
  await expect.poll(async () => (await stripNow(app)).shown).toEqual(names.filter((n) => n.startsWith('rim')));
  // the strip shows the matches from the first, though it was scrolled to its end
  await expect.poll(async () => (await stripNow(app)).inView[0]).toBe('rim-1');
  await filter.fill('sherd-1');
  await expect.poll(async () => (await stripNow(app)).shown).toEqual(names.filter((n) => n.startsWith('sherd-1')));
  // a filtered thumbnail still goes into a pane by a tap
  await app.assign('sherd-12', 'left');
  await filter.fill('');
  await expect.poll(async () => (await stripNow(app)).shown.length).toBe(32);

  // the curvature scale is relative to the fragments' size (spheres of radius 0.05 to 0.24: the
  // median bounding-box diagonal, sherd-17's, is about 2√3 · 0.15 = 0.52): 3.35 % by default,
  // 20 % at the slider's end, whatever the files' unit
  const size = 2 * Math.sqrt(3) * 0.05 * (1 + 16 / 8);
  await page.getByRole('button', { name: 'Curvature' }).tap();
  await expect(page.locator('.curvature-text')).toHaveText(/^t = 0\.017$/, { timeout: 60_000 });
  expect((await app.own()).curvature.scale / size).toBeCloseTo(0.0335, 2);
  const slider = page.getByRole('slider', { name: 'Curvature scale' });
  await expect(slider).toHaveAttribute('aria-valuetext', /^3\.[34] % of the fragments' size/);
  await slider.fill('40');
  await app.untilOwn((x) => Math.abs(x.curvature.scale / size - 0.2) < 0.01, 'the largest scale: a fifth of the size');
  await expect(page.locator('.curvature-text')).toHaveText(/^t = 0\.1$/, { timeout: 60_000 });
  expect(app.errors).toEqual([]);
});

const SCALE_POINTS = Number(process.env.PHAROS_SCALE_POINTS ?? 200_000);

test(`the page's memory with 30 fragments of ${SCALE_POINTS.toLocaleString('en')} points`, async ({ page }) => {
  test.setTimeout(600_000);
  await page.setViewportSize({ width: 1280, height: 800 });
  const app = new OwnFragmentsPage(page);
  await smallSession(app);
  const before = await memory(app);
  const files = Array.from({ length: 30 }, (_, k) => spherePly(`big-${String(k + 1).padStart(2, '0')}`, SCALE_POINTS, 1000 + k));
  const t0 = Date.now();
  await app.open(files);
  const s = await app.untilOwn((x) => x.status === 'ready' && x.fragments.length === 31, `30 fragments of ${SCALE_POINTS} points opened`, 540_000);
  const opened = (Date.now() - t0) / 1000;
  expect(s.fragments.filter((f) => f.count === SCALE_POINTS).length).toBe(30);
  await app.assign('big-01', 'left');
  await app.assign('big-02', 'right');
  const after = await memory(app);
  const per = (after.total - before.total) / 30;
  console.log(`30 × ${SCALE_POINTS.toLocaleString('en')} points opened in ${opened.toFixed(0)} s (median ${quantile(s.imports.slice(1).map((i) => i.ms), 0.5).toFixed(0)} ms per file)`);
  console.log(`memory: ${show(before)} with one 1000-point fragment; ${show(after)} with the 30 more: ${mib(per)} per fragment, ${(per / SCALE_POINTS).toFixed(1)} bytes per point; 30 × 1,000,000 points would take about ${(((before.total + per * (1_000_000 / SCALE_POINTS) * 30) / 2 ** 30)).toFixed(2)} GiB`);
  expect(app.errors).toEqual([]);
});
