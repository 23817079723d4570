// The phone prop of the tangible mode, with three browser contexts on one server: the tablet
// page pairs ("Pair a phone": a code, the phone page's address and its QR code); a phone page
// at /prop/{code} connects, and its orientation readings (dispatched as DeviceOrientationEvents,
// the same handler a real sensor's events reach) turn B on the tablet by the sent rotation,
// about the result view's up axis for a turn about the earth's vertical; the latency from
// reading to drawn frame is reported; holding the phone's screen (the clutch) lets go and
// turning it then does nothing; a second phone turns A, B staying where it is; a page without
// a sensor says so.
import { expect, test, type Browser, type Page } from '@playwright/test';
import { invert, multiply, ReassemblyPage, type Matrix, type Vec3 } from '../pages/reassembly-page';

test.use({ viewport: { width: 1280, height: 800 } });

interface PropState {
  connected: boolean;
  sensor: string;
  hand: number | null;
  held: boolean;
  sent: number;
}

const propState = (p: Page) => p.evaluate(() => (window as unknown as { pharosProp: { state(): PropState } }).pharosProp.state());

async function phone(browser: Browser, baseURL: string, code: string, hand: number): Promise<Page> {
  const ctx = await browser.newContext({ baseURL, viewport: { width: 390, height: 800 }, hasTouch: true });
  const p = await ctx.newPage();
  await p.goto(`/prop/${code}`);
  await expect.poll(async () => (await propState(p)).connected, { timeout: 20_000 }).toBe(true);
  await expect.poll(async () => (await propState(p)).hand).toBe(hand);
  return p;
}

/** Sends a reading through the page's own deviceorientation listener. */
const orient = (p: Page, alpha: number, beta: number, gamma: number) =>
  p.evaluate(([a, b, g]) => window.dispatchEvent(new DeviceOrientationEvent('deviceorientation', { alpha: a, beta: b, gamma: g })), [alpha, beta, gamma]);

/** The rotation part of `m` (row-major 3×3). */
const rot = (m: Matrix) => [m[0], m[1], m[2], m[4], m[5], m[6], m[8], m[9], m[10]];

/** Angle (degrees) and unit axis of the rotation `m`. */
function angleAxis(m: Matrix): { deg: number; axis: Vec3 } {
  const r = rot(m);
  const axis: Vec3 = [r[7] - r[5], r[2] - r[6], r[3] - r[1]];
  const s = Math.hypot(...axis) / 2;
  const c = (r[0] + r[4] + r[8] - 1) / 2;
  return { deg: (Math.atan2(s, c) * 180) / Math.PI, axis: axis.map((v) => v / (2 * s || 1)) as Vec3 };
}

test('a phone turns B on the tablet, a second phone turns A', async ({ page, browser, baseURL }) => {
  test.setTimeout(240_000);
  const app = new ReassemblyPage(page);
  await app.goto();
  await app.ready();
  for (const [id, side] of [
    ['fragment-01', 'left'],
    ['fragment-03', 'right'],
  ] as const) {
    await page.locator(`[data-fragment="${id}"]`).click();
    await app.until((x) => x.panes[side] === id, `${id} in the ${side} pane`);
  }
  await page.getByRole('button', { name: 'Pair a phone' }).click();
  let s = await app.until((x) => x.prop.session !== null, 'a prop session');
  const code = s.prop.session as string;
  expect(code).toMatch(/^[a-z0-9]{6}$/);
  await expect(page.locator('.prop-code')).toHaveText(`Code ${code}`);
  const qr = page.locator('img.prop-qr');
  await expect(qr).toHaveAttribute('src', new RegExp(`/api/prop/${code}/qr.svg`));
  await expect.poll(() => qr.evaluate((img: HTMLImageElement) => img.complete && img.naturalWidth > 0)).toBe(true);

  const p1 = await phone(browser, baseURL as string, code, 0);
  await app.until((x) => x.prop.phones === 1, 'the tablet sees the phone');
  expect((await propState(p1)).sensor).not.toBe('active');

  // turn the phone 30° about the vertical
  await orient(p1, 10, 0, 0);
  s = await app.until((x) => x.direct.on && x.direct.handPose !== null, 'Direct on at the first reading');
  const before = s.direct.handPose as Matrix;
  for (let k = 1; k <= 12; k++) {
    await orient(p1, 10 + 2.5 * k, 0, 0);
    await app.until((x) => x.prop.readings >= k, `reading ${k} applied`);
  }
  s = await app.until((x) => x.prop.samples >= 12, 'the readings drawn');
  expect((await propState(p1)).sensor).toBe('active');
  // the relative turn in A's frame: 30° about the view's up axis (seen in A's frame)
  const turn = angleAxis(multiply(s.direct.handPose as Matrix, invert(before)));
  const cam = s.cameras.result;
  const upWorld: Vec3 = [-Math.sin(cam.pitch) * Math.cos(cam.yaw), -Math.sin(cam.pitch) * Math.sin(cam.yaw), Math.cos(cam.pitch)];
  const pa = rot(s.fragments.find((f) => f.id === 'fragment-01')!.pose);
  const upA = [0, 1, 2].map((i) => pa[i] * upWorld[0] + pa[3 + i] * upWorld[1] + pa[6 + i] * upWorld[2]);
  console.log(`prop: B turned ${turn.deg.toFixed(3)}° about [${turn.axis.map((v) => v.toFixed(3))}] (view up in A: [${upA.map((v) => v.toFixed(3))}]); latency p50 ${s.prop.latencyMs.p50?.toFixed(1)} ms, p95 ${s.prop.latencyMs.p95?.toFixed(1)} ms over ${s.prop.samples} readings (medians: relay ${s.prop.parts.relayMs?.toFixed(1)} ms, to the frame ${s.prop.parts.drawMs?.toFixed(1)} ms)`);
  expect(turn.deg).toBeCloseTo(30, 1);
  expect(turn.axis[0] * upA[0] + turn.axis[1] * upA[1] + turn.axis[2] * upA[2]).toBeGreaterThan(0.999);
  expect(s.prop.latencyMs.p50).not.toBeNull();
  expect(s.prop.latencyMs.p50 as number).toBeGreaterThan(0);
  await expect(page.locator('.prop-phones')).toContainText('latency p50');

  // holding the phone's screen lets go: B stays turned (recorded), and turning the phone then
  // sends nothing; lifting the finger grips again from where the phone is
  const box = (await p1.locator('.prop-hold').boundingBox())!;
  await p1.mouse.move(box.x + box.width / 2, box.y + box.height / 2);
  await p1.mouse.down();
  // (canUndo is true already from the panes: wait for the record to hold the hand's pose)
  const recorded = (x: typeof s) => multiply(invert(x.fragments.find((f) => f.id === 'fragment-01')!.pose), x.fragments.find((f) => f.id === 'fragment-03')!.pose);
  s = await app.until((x) => x.direct.handPose !== null && recorded(x).every((v, k) => Math.abs(v - (x.direct.handPose as Matrix)[k]) < 1e-7), 'let go: the pose recorded');
  const held = s.direct.handPose;
  const readings = s.prop.readings;
  const sent = (await propState(p1)).sent;
  await orient(p1, 80, 0, 0);
  expect((await propState(p1)).sent, 'nothing sent while held').toBe(sent);
  await p1.mouse.up();
  await orient(p1, 85, 0, 0);
  s = await app.until((x) => x.prop.readings === readings + 1, 'gripped again: the next reading turns B');
  expect(angleAxis(multiply(s.direct.handPose as Matrix, invert(held as Matrix))).deg).toBeCloseTo(5, 1);

  // a second phone turns A: 20° about the vertical; B stays where it is in the pane
  const p2 = await phone(browser, baseURL as string, code, 1);
  await app.until((x) => x.prop.phones === 2, 'two phones');
  const world = (x: typeof s) => multiply(multiply(x.direct.aTurn, x.fragments.find((f) => f.id === 'fragment-01')!.pose), x.direct.handPose as Matrix);
  const bWorld = world(s);
  await orient(p2, 0, 0, 0);
  await orient(p2, 20, 0, 0);
  s = await app.until((x) => angleAxis(x.direct.aTurn).deg > 19, 'A turned by the second phone');
  expect(angleAxis(s.direct.aTurn).deg).toBeCloseTo(20, 1);
  for (const [k, v] of world(s).entries()) expect(v).toBeCloseTo(bWorld[k], 6);
  expect(app.errors).toEqual([]);
});

test('the phone page says when there is no orientation sensor', async ({ browser, baseURL }) => {
  const ctx = await browser.newContext({ baseURL });
  const p = await ctx.newPage();
  await p.goto('/prop/nosensor1');
  // headless Chromium has no orientation sensor (it sends one reading of nulls)
  await expect(p.locator('.prop-sensor')).toContainText('no orientation sensor', { timeout: 10_000 });
  await expect(p.getByRole('button', { name: 'Enable motion sensor' })).toBeHidden();
  expect((await propState(p)).sensor).toBe('missing');
});
