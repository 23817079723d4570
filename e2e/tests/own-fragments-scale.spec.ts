// The user's own fragments at scale (issue 11 "Real sizes" and "The fragment strip at scale"),
// touch only, with PLY files generated here (binary little endian, noisy spheres with normals,
// in the test's scratch folder):
// - a fragment of 2,000,000 points opens and orbits by one-finger drags; the frame time during
//   the orbit (requestAnimationFrame intervals, SwiftShader here: a figure, not a pass/fail
//   timing) and what the fragment costs in the page (measured) are printed;
// - a session of 32 fragments: the strip scrolls by touch and by the wheel, and filters by name;
// - a scene of 30 fragments in one pane (a group, opened from a shared scene): after a zoom some
//   fragments leave the view; they draw nothing and the pane stays within its budget, the
//   visible ones taking the points (view-dependent budgets, render/reassembly/view-budget.ts);
// - with PHAROS_BENCH=1, a benchmark (not a test: figures printed, nothing timed asserted) of
//   orbits of the 30-fragment scene, zoomed in and whole, and of the 2M-point fragment, on
//   whichever build PHAROS_E2E_DIST serves (only the fields every build has);
// - the page's memory with 30 large fragments (PHAROS_SCALE_POINTS points each, 200,000 unless
//   set: 30 × 1,000,000 takes the 2-core test machine too long) is printed.
// Memory: performance.measureUserAgentSpecificMemory() (the page is cross-origin isolated: the
// server's COOP/COEP headers), which counts the page and its workers (the parsers' and the
// aligner's wasm memory); launched with ForceEagerMeasureMemory so it answers at once.
import { type APIRequestContext, expect, test } from '@playwright/test';
import { existsSync, mkdtempSync, readFileSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { BASE_ARGS, CHROMIUM } from '../pages/browser';
import { OwnFragmentsPage, type OwnState } from '../pages/own-fragments-page';

test.use({ launchOptions: { executablePath: CHROMIUM, args: [...BASE_ARGS, '--enable-blink-features=ForceEagerMeasureMemory'] } });

const scratch = mkdtempSync(join(tmpdir(), 'pharos-scale-'));

/** A binary little-endian PLY of `n` points on a noisy sphere (float xyz, float normals). */
function spherePly(name: string, n: number, seed: number, radius = 1, center: [number, number, number] = [0, 0, 0]): string {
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
      body.writeFloatLE(center[k] + rad * nrm[k], o + 4 * k);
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

/** The grid of the 30-fragment scene: unit spheres 3 apart, 6 along x, 5 along y, centred on 0. */
const GRID = Array.from({ length: 30 }, (_, k) => ({ id: `ball-${String(k + 1).padStart(2, '0')}`, center: [((k % 6) - 2.5) * 3, (Math.floor(k / 6) - 2) * 3, 0] as [number, number, number] }));

/** The 30 spheres as a shared scene (uploaded to the server), all in one group shown in the left
 * pane; `left`: the left pane's camera (distance in the group's radii), default framing without. */
async function thirtyScene(request: APIRequestContext, points: number, left?: { yaw: number; pitch: number; distance: number; target: number[] }): Promise<string> {
  const fragments = [];
  for (const [k, g] of GRID.entries()) {
    const file = spherePly(`${g.id}-${points}`, points, 5000 + k, 1, g.center);
    const res = await request.post('/api/fragments', { data: readFileSync(file), headers: { 'Content-Type': 'application/octet-stream' } });
    expect(res.ok(), `uploaded ${g.id}`).toBe(true);
    const hash = String((await res.json()).id);
    fragments.push({ id: g.id, hash, name: g.id, points, hasColor: false, hasNormals: true, pose: [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1] });
  }
  const ids = GRID.map((g) => g.id);
  const still = { yaw: -Math.PI / 2, pitch: 0.3, distance: 2.8, target: [0, 0, 0] };
  const doc = {
    formatVersion: 2,
    title: '30 spheres',
    fragments,
    pairings: [],
    groups: [{ id: 'group-1', fragments: ids }],
    history: [],
    analysis: { scales: [] },
    view: {
      page: 'reassemble',
      panes: { left: ids[0], right: null },
      lastPane: 'left',
      ...(left ? { cameras: { left, right: still, result: still } } : {}),
      sources: Object.fromEntries(ids.map((i) => [i, 'file'])),
      normals: Object.fromEntries(ids.map((i) => [i, 'file'])),
    },
  };
  const res = await request.post('/api/scenes', { data: JSON.stringify(doc), headers: { 'Content-Type': 'application/json' } });
  expect(res.ok(), `scene created: ${await res.text()}`).toBe(true);
  return String((await res.json()).id);
}

/** Opens a shared scene of the 30 spheres and waits until the left pane has drawn them. */
async function openThirty(app: OwnFragmentsPage, id: string, budget: number, points: number): Promise<OwnState> {
  await app.page.goto(`/s/${id}?budget=${budget}`);
  await app.page.waitForFunction(() => typeof window.pharos?.ready === 'function');
  return app.untilOwn((x) => x.status === 'ready' && x.fragments.filter((f) => f.count === points).length === 30 && x.groups[0]?.fragments.length === 30 && x.frame.drawn.left > 0, 'the 30-fragment scene drawn', 240_000);
}

/**
 * Where each sphere of the grid is in the left pane's view, from the camera state alone (the
 * page's orbit camera, app/reassembly/camera.ts: FOV 40°, distance in units of the group's
 * radius, which for this grid is the corner's centre distance plus half a sphere's bounding-box
 * diagonal): "out" wholly outside the frustum by a margin, "in" wholly inside it, else "edge".
 */
function placeInView(cam: { yaw: number; pitch: number; distance: number; target: number[] }, aspect: number): Record<string, 'in' | 'out' | 'edge'> {
  const radius = Math.hypot(7.5, 6) + Math.sqrt(3) * 1.005;
  const d = cam.distance * radius;
  const dir = [Math.cos(cam.pitch) * Math.cos(cam.yaw), Math.cos(cam.pitch) * Math.sin(cam.yaw), Math.sin(cam.pitch)];
  const eye = cam.target.map((t, i) => t + d * dir[i]);
  const fwd = dir.map((x) => -x);
  // right = fwd × z, up = right × fwd
  const right = [fwd[1], -fwd[0], 0].map((x, _, a) => x / Math.hypot(...a));
  const up = [right[1] * fwd[2] - right[2] * fwd[1], right[2] * fwd[0] - right[0] * fwd[2], right[0] * fwd[1] - right[1] * fwd[0]];
  const hy = (20 * Math.PI) / 180;
  const hx = Math.atan(Math.tan(hy) * aspect);
  const out: Record<string, 'in' | 'out' | 'edge'> = {};
  for (const g of GRID) {
    const v = g.center.map((c, i) => c - eye[i]);
    const dot = (a: number[]) => a[0] * v[0] + a[1] * v[1] + a[2] * v[2];
    const [x, y, z] = [dot(right), dot(up), dot(fwd)];
    // signed distances to the four side planes and the camera's plane (positive: outside)
    const planes = [x * Math.cos(hx) - z * Math.sin(hx), -x * Math.cos(hx) - z * Math.sin(hx), y * Math.cos(hy) - z * Math.sin(hy), -y * Math.cos(hy) - z * Math.sin(hy), -z];
    const r = 1.01;
    out[g.id] = planes.some((p) => p > r + 0.3) ? 'out' : planes.every((p) => p < -r - 0.3) ? 'in' : 'edge';
  }
  return out;
}

test('a scene of 30 fragments: after a zoom the fragments out of the view draw nothing, the pane keeps its budget', async ({ page, request }) => {
  test.setTimeout(300_000);
  await page.setViewportSize({ width: 1280, height: 800 });
  const app = new OwnFragmentsPage(page);
  const points = 20_000;
  const budget = 200_000;
  const id = await thirtyScene(request, points);
  let s = await openThirty(app, id, budget, points);
  expect(s.panes.left).toBe('ball-01');
  // framed whole: every fragment shows; 600,000 points over the budget, so the pane draws it exactly
  s = await app.untilOwn((x) => x.frame.drawn.left === budget, 'the whole scene drawn at the budget');
  const whole = s.frame.drawnByFragment.left;
  expect(Object.keys(whole).sort()).toEqual(GRID.map((g) => g.id));
  expect(Object.values(whole).every((n) => n > 0)).toBe(true);
  console.log(`30 fragments × ${points.toLocaleString('en')} points, budget ${budget.toLocaleString('en')}, framed whole: per fragment ${Math.min(...Object.values(whole))}–${Math.max(...Object.values(whole))} points`);

  // zoom in with the wheel over the left pane: the outer fragments leave the view
  const r = await app.rect('left');
  await page.mouse.move(r.x + r.width / 2, r.y + r.height / 2);
  const lighter0 = s.frame.lighter;
  for (let k = 0; k < 4; k++) await page.mouse.wheel(0, -220);
  s = await app.untilOwn((x) => x.cameras.left.distance < 1.0, 'zoomed in');
  // every frame from now on is at the final camera: the still frame once it stopped (more than
  // the 60,000 points of a moving frame), after lighter ones while it moved
  const cam = s.cameras.left;
  const count = s.frame.count;
  s = await app.untilOwn((x) => x.frame.count > count && x.frame.drawn.left > 60_000, 'the still frame after the zoom', 30_000);
  expect(s.cameras.left).toEqual(cam);
  expect(s.frame.lighter).toBeGreaterThan(lighter0);
  const byFragment = s.frame.drawnByFragment.left;
  const where = placeInView(s.cameras.left, r.width / r.height);
  const out = GRID.filter((g) => where[g.id] === 'out').map((g) => g.id);
  const inside = GRID.filter((g) => where[g.id] === 'in').map((g) => g.id);
  console.log(`zoomed to ${cam.distance.toFixed(2)}: ${inside.length} fragments wholly in the view, ${out.length} out of it; drawn ${s.frame.drawn.left} (${Object.entries(byFragment).map(([f, n]) => `${f.slice(5)} ${n}`).join(', ')})`);
  expect(out.length, 'some fragments out of the view').toBeGreaterThanOrEqual(5);
  expect(inside.length, 'some wholly in it').toBeGreaterThanOrEqual(1);
  // the pane stays within its budget, and spends it all (the visible fragments have that many points)
  expect(s.frame.drawn.left).toBeLessThanOrEqual(budget);
  expect(Object.values(byFragment).reduce((a, b) => a + b, 0)).toBe(s.frame.drawn.left);
  // the fragments out of the view draw nothing; those in it more than their share framed whole
  for (const f of out) expect(byFragment[f], `${f} is out of the view`).toBe(0);
  for (const f of inside) expect(byFragment[f], `${f} is in the view`).toBeGreaterThan(whole[f]);
  // all of the budget spent, or every fragment that shows draws all its points
  const shown = Object.entries(byFragment).filter(([, n]) => n > 0);
  expect(s.frame.drawn.left === budget || shown.every(([, n]) => n === points), `the budget spent: ${s.frame.drawn.left}`).toBe(true);
  expect(app.errors).toEqual([]);
});

test('benchmark: orbits of the 30-fragment scene and of a 2M-point fragment (PHAROS_BENCH=1)', async ({ page, request }) => {
  test.skip(!process.env.PHAROS_BENCH, 'a benchmark: PHAROS_BENCH=1');
  test.setTimeout(600_000);
  await page.setViewportSize({ width: 1280, height: 800 });
  const app = new OwnFragmentsPage(page);
  const points = Number(process.env.PHAROS_BENCH_POINTS ?? 20_000);
  /** Four one-finger drags across the left pane; the rAF intervals and state().frame after. */
  const orbit = async (what: string) => {
    const r = await app.rect('left');
    const before = await app.own();
    const times = await frameTimes(app, async () => {
      for (const dx of [0.5, -0.5, 0.5, -0.5]) {
        const from = { x: r.x + r.width * (0.5 - dx / 2), y: r.y + r.height / 2 };
        await app.drag([{ from, to: { x: from.x + dx * r.width, y: from.y + 0.1 * r.height } }], 20, 16);
      }
    });
    const moving = (await app.own()).frame.drawn.left;
    const s = await app.untilOwn((x) => x.frame.count > before.frame.count && x.frame.drawn.left > Math.min(60_000, before.frame.drawn.left - 1), 'the still frame after the orbit', 30_000);
    const total = times.reduce((a, b) => a + b, 0);
    const drawing = times.filter((t) => t > 34);
    // the still frame alone: a nudge of the wheel (a moving frame, then the still one); the
    // longest rAF interval until the still frame is drawn, five times
    await page.mouse.move(r.x + r.width / 2, r.y + r.height / 2);
    const still: number[] = [];
    for (let k = 0; k < 5; k++) {
      const c = (await app.own()).frame.count;
      const t = await frameTimes(app, async () => {
        await page.mouse.wheel(0, k % 2 === 0 ? -1 : 1);
        await app.untilOwn((x) => x.frame.count >= c + 2 && x.frame.drawn.left > Math.min(60_000, s.frame.drawn.left - 1), 'the still frame after a nudge', 30_000);
        await app.frames(2);
      });
      still.push(Math.max(...t));
    }
    // points spent on the fragments of the 30-sphere grid wholly out of the view (by the camera;
    // a build without per-fragment counts shares in proportion to the points: equal shares)
    const end = await app.own();
    let wasted = '';
    if (end.fragments.length === 30) {
      const where = placeInView(end.cameras.left, r.width / r.height);
      const out = GRID.filter((g) => where[g.id] === 'out').map((g) => g.id);
      const by = end.frame.drawnByFragment?.left;
      const n = by ? out.reduce((a, f) => a + (by[f] ?? 0), 0) : Math.round((end.frame.drawn.left * out.length) / 30);
      wasted = `; ${out.length} fragments out of the view, ${n} of the still frame's points on them`;
    }
    console.log(
      `BENCH ${process.env.PHAROS_BENCH_LABEL ?? ''} ${what}: ${times.length} frames in ${(total / 1000).toFixed(1)} s; rAF p50 ${quantile(times, 0.5).toFixed(1)} ms, p95 ${quantile(times, 0.95).toFixed(1)} ms; drawing frames median ${drawing.length ? quantile(drawing, 0.5).toFixed(0) : '-'} ms; state().frame p50 ${s.frame.p50Ms?.toFixed(1)} p95 ${s.frame.p95Ms?.toFixed(1)} ms; drawn still ${before.frame.drawn.left} → ${s.frame.drawn.left}, last moving ${moving}; still frame ${quantile(still, 0.5).toFixed(0)} ms (median of 5: ${still.map((x) => x.toFixed(0)).join(', ')})${wasted}`,
    );
  };
  // zoomed in (the camera in the scene, the same for every build), then framed whole
  const zoomed = await thirtyScene(request, points, { yaw: -Math.PI / 2, pitch: 0.3, distance: 0.8, target: [0, 0, 0] });
  await openThirty(app, zoomed, 300_000, points);
  await app.frames(3);
  await orbit(`30 × ${points} zoomed in (0.8)`);
  const framed = await thirtyScene(request, points);
  await openThirty(app, framed, 300_000, points);
  await app.frames(3);
  await orbit(`30 × ${points} framed whole`);
  // the 2M-point fragment, alone in the left pane
  await smallSession(app);
  await app.open([spherePly('sphere-2m', 2_000_000, 42)]);
  await app.untilOwn((x) => x.status === 'ready' && x.fragments.some((f) => f.id === 'sphere-2m'), 'the 2M-point fragment opened', 240_000);
  await app.assign('sphere-2m', 'left');
  await app.untilOwn((x) => x.frame.drawn.left === Math.min(x.budget, 2_000_000), 'the 2M-point fragment drawn');
  await orbit('2M-point fragment');
  expect(app.errors).toEqual([]);
});
