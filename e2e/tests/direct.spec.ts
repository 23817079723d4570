// The tangible mode on the demo statue (Direct, web/src/app/reassembly/direct.ts), by emulated
// touch: after three tapped pairs, Direct on; B dragged a little away with one finger, then
// twisted with two, each time a snap preview within 2° and 1 % of the reference while the
// fingers are down, and B put there when they lift; B dragged far away: no preview; with the
// clutch released (the button, and a finger held on the pane's margin), moves do not move B.
import { expect, test } from '@playwright/test';
import { correspondences, demoScene, invert, multiply, noise, poseError, ReassemblyPage, tapPairs, visiblePairs, type DemoFragment, type Matrix, type ReassemblyState } from '../pages/reassembly-page';

test.use({ viewport: { width: 1280, height: 800 }, hasTouch: true });

test('Direct: B moved by hand snaps into place, far away it does not, the clutch holds it', async ({ page }) => {
  test.setTimeout(300_000);
  const demo = demoScene();
  const a = demo.get('fragment-01') as DemoFragment;
  const b = demo.get('fragment-02') as DemoFragment;
  const truth = multiply(invert(a.referencePose), b.referencePose);
  const errorOf = (m: Matrix) => poseError(m, truth, b.centroid, Math.max(a.diag, b.diag));
  const app = new ReassemblyPage(page);
  await app.goto();
  await app.ready();
  await app.assignByTap('fragment-01', 'fragment-02');
  let s = await tapPairs(app, await visiblePairs(app, demo, correspondences(a, b), 3), noise(0xd1ec7));
  expect(errorOf(s.result!.transform).rotationDeg).toBeLessThan(2);

  await page.getByRole('button', { name: 'Direct' }).click();
  s = await app.until((x) => x.direct.on && x.direct.handPose !== null, 'Direct on');
  expect(s.direct.clutch).toBe(true);
  expect(s.direct.handPose).toEqual(s.result!.transform);
  const r = await app.rect('result');
  const c = { x: r.x + r.width / 2, y: r.y + r.height / 2 };
  const answered = (x: ReassemblyState) => x.direct.moves > 0 && x.direct.answered === x.direct.moves;

  // one finger drags B a little away: the preview is the reference pose, B takes it at the lift
  const before = s.direct.moves;
  await app.press([c]);
  await app.moveFingers([c], [{ x: c.x + 22, y: c.y - 14 }]);
  s = await app.until((x) => x.direct.moves > before + 3 && answered(x) && x.direct.preview !== null, 'a snap preview while the finger is down');
  const hand = errorOf(s.direct.handPose!);
  const snap = errorOf(s.direct.preview!.transform);
  console.log(`drag: hand ${hand.rotationDeg.toFixed(2)}° ${hand.translationPct.toFixed(2)} % → preview ${snap.rotationDeg.toFixed(3)}° ${snap.translationPct.toFixed(3)} %, support ${(100 * s.direct.preview!.support).toFixed(1)} %`);
  expect(hand.translationPct, 'the drag moved B away').toBeGreaterThan(1);
  expect(snap.rotationDeg).toBeLessThan(2);
  expect(snap.translationPct).toBeLessThan(1);
  expect(s.direct.preview!.behind).toBe(0);
  await expect(page.getByRole('button', { name: 'Accept snap' })).toBeEnabled();
  // the RMS gauge shows the snap's
  await expect(page.locator('.gauge-text')).toContainText(`contact ${(100 * s.direct.preview!.support).toFixed(1)} %`);
  await expect(page.locator('.gauge-text')).toContainText('snap · RMS');
  const poses = s.fragments.length;
  await app.lift();
  s = await app.until((x) => x.direct.preview === null && errorOf(x.direct.handPose!).translationPct < 1, 'B takes the snapped pose at the lift');
  expect(s.fragments).toHaveLength(poses);
  const recorded = multiply(invert(s.fragments.find((f) => f.id === 'fragment-01')!.pose), s.fragments.find((f) => f.id === 'fragment-02')!.pose);
  expect(errorOf(recorded).rotationDeg, 'the record holds B at the snap').toBeLessThan(2);
  expect(s.canUndo).toBe(true);

  // a two-finger twist: a preview again, and B takes it
  const twist = (deg: number) => {
    const t = (deg * Math.PI) / 180;
    return [-1, 1].map((k) => ({ x: c.x + k * 60 * Math.cos(t), y: c.y + k * 60 * Math.sin(t) }));
  };
  const moves = s.direct.moves;
  await app.press(twist(0));
  await app.moveFingers(twist(0), twist(9), 12);
  s = await app.until((x) => x.direct.moves > moves + 3 && answered(x), 'the magnet answered the twist');
  const twisted = errorOf(s.direct.handPose!);
  expect(twisted.rotationDeg, 'the twist turned B').toBeGreaterThan(4);
  expect(s.direct.preview, 'a preview after the twist').not.toBeNull();
  expect(errorOf(s.direct.preview!.transform).rotationDeg).toBeLessThan(2);
  await app.lift();
  s = await app.until((x) => x.direct.preview === null && errorOf(x.direct.handPose!).rotationDeg < 2, 'B takes the snap after the twist');

  // dragged far away: no preview, and B stays where the hand put it
  const far = s.direct.moves;
  await app.press([c]);
  await app.moveFingers([c], [{ x: c.x + 260, y: c.y + 40 }], 14);
  s = await app.until((x) => x.direct.moves > far + 3 && answered(x), 'the magnet answered the far pose');
  expect(s.direct.preview, 'no snap far from the break').toBeNull();
  expect(errorOf(s.direct.handPose!).translationPct).toBeGreaterThan(10);
  await app.lift();
  const away = await app.until((x) => x.direct.preview === null && x.canUndo, 'let go far away');

  // the clutch released (the button): moves are ignored, B does not move
  await page.getByRole('button', { name: 'Clutch' }).click();
  s = await app.until((x) => !x.direct.clutch, 'clutch released');
  await app.press([c]);
  await app.moveFingers([c], [{ x: c.x - 80, y: c.y }]);
  await app.lift();
  s = await app.until((x) => x.direct.ignored > 3, 'the moves were seen and ignored');
  expect(s.direct.handPose).toEqual(away.direct.handPose);
  await page.getByRole('button', { name: 'Clutch' }).click();
  await app.until((x) => x.direct.clutch, 'clutch engaged');

  // a finger held on the pane's margin releases the clutch while the other hand moves
  const margin = page.locator('.clutch-margin-left');
  const mb = (await margin.boundingBox())!;
  const m = { x: mb.x + mb.width / 2, y: mb.y + mb.height / 2 };
  const ignored = s.direct.ignored;
  await app.press([m]);
  await app.until((x) => !x.direct.clutch, 'the margin hold releases the clutch');
  await app.press([m, c]);
  await app.moveFingers([m, c], [m, { x: c.x + 60, y: c.y - 30 }]);
  s = await app.until((x) => x.direct.ignored > ignored + 3, 'moves during the hold ignored');
  expect(s.direct.handPose).toEqual(away.direct.handPose);
  await app.lift();
  s = await app.until((x) => x.direct.clutch, 'the clutch engaged again at the lift');

  // the mouse: the wheel moves B in depth, towards the viewer for a wheel up; a pause lets go
  const depthFrom = s.direct.handPose as Matrix;
  const moved = s.direct.moves;
  await page.mouse.move(c.x, c.y);
  await page.mouse.wheel(0, -240);
  s = await app.until((x) => x.direct.moves > moved, 'the wheel moved B');
  const pa = s.fragments.find((f) => f.id === 'fragment-01')!.pose;
  const cam = s.cameras.result;
  const back = [Math.cos(cam.pitch) * Math.cos(cam.yaw), Math.cos(cam.pitch) * Math.sin(cam.yaw), Math.sin(cam.pitch)];
  const centre = (m: Matrix) => {
    const w = multiply(pa, m);
    return [0, 1, 2].map((i) => w[4 * i] * b.centroid[0] + w[4 * i + 1] * b.centroid[1] + w[4 * i + 2] * b.centroid[2] + w[4 * i + 3]);
  };
  const d = [0, 1, 2].map((i) => centre(s.direct.handPose as Matrix)[i] - centre(depthFrom)[i]);
  const along = d[0] * back[0] + d[1] * back[1] + d[2] * back[2];
  expect(along, 'towards the viewer').toBeGreaterThan(0);
  expect(Math.abs(along), 'along the view axis only').toBeCloseTo(Math.hypot(...d), 6);
  // let go after the pause: the record holds B where the wheel put it (or at its snap)
  const recordedAt = (x: ReassemblyState) => multiply(invert(x.fragments.find((f) => f.id === 'fragment-01')!.pose), x.fragments.find((f) => f.id === 'fragment-02')!.pose);
  s = await app.until((x) => x.direct.handPose !== null && recordedAt(x).every((v, k) => Math.abs(v - (x.direct.handPose as Matrix)[k]) < 1e-6), 'the wheel pause lets go');
  expect(s.canUndo).toBe(true);

  // an alt-drag twists B about the view axis (the mouse's sixth degree of freedom)
  const twistFrom = s.direct.handPose as Matrix;
  const twistMoves = s.direct.moves;
  await page.keyboard.down('Alt');
  await page.mouse.move(c.x, c.y);
  await page.mouse.down();
  await page.mouse.move(c.x + 40, c.y, { steps: 8 });
  // measured while the button is down (the release may snap)
  s = await app.until((x) => x.direct.moves > twistMoves + 2, 'the alt-drag twisted B');
  await page.mouse.up();
  await page.keyboard.up('Alt');
  const twistR = multiply(s.direct.handPose as Matrix, invert(twistFrom));
  const axis = [twistR[9] - twistR[6], twistR[2] - twistR[8], twistR[4] - twistR[1]];
  const backA = [0, 1, 2].map((i) => pa[i] * back[0] + pa[4 + i] * back[1] + pa[8 + i] * back[2]);
  expect(Math.abs(axis[0] * backA[0] + axis[1] * backA[1] + axis[2] * backA[2]) / Math.hypot(...axis), 'about the view axis').toBeGreaterThan(0.999);
  const twistDeg = (Math.atan2(Math.hypot(...axis) / 2, (twistR[0] + twistR[5] + twistR[10] - 1) / 2) * 180) / Math.PI;
  expect(twistDeg, 'half a turn per pane height').toBeGreaterThan(5);

  expect(app.errors).toEqual([]);
});
