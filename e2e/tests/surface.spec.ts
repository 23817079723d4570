// The surface of a real fragment reads as closed: in a pane showing the pot sherd of the real
// fracture pairs (framed whole), the background shows through at most 0.2 % of the fragment's
// silhouette (its holes filled and counted, e2e/pages/silhouette.ts). Before per-point splat
// radii: about 0.6 %, and the sherd's inner wall showed through as a dark speckle.
import { expect, test } from '@playwright/test';
import { writeFileSync } from 'node:fs';
import { PNG } from 'pngjs';
import { OwnFragmentsPage, realPair } from '../pages/own-fragments-page';
import { silhouetteHoles } from '../pages/silhouette';

test.use({ viewport: { width: 1280, height: 800 }, hasTouch: true });

/** The reassembly panes' clear colour (web/src/render/reassembly/colors.ts). */
const PANE_BACKGROUND = { r: 0x10, g: 0x16, b: 0x1e };

test('a real fragment is drawn as a closed surface', async ({ page }, info) => {
  test.setTimeout(180_000);
  const app = new OwnFragmentsPage(page);
  await app.goto();
  await app.ready();
  const pot = realPair('Pot');
  await app.open([pot.files[0]]);
  await app.untilOwn((x) => x.status === 'ready' && x.fragments.length === 1 && x.fragments[0].source === 'file', 'the pot sherd opened', 120_000);
  const id = (await app.own()).fragments[0].id;
  await app.assign(id, 'left');
  // drawn with each point's own splat radius (computed in a worker after the fragment opened)
  await app.until((x) => x.splatRadii.includes(id), 'the splat radii', 60_000);
  // the pane's label (its letters' counters would count as holes) hidden for the picture
  await page.addStyleTag({ content: '.pane-label { visibility: hidden; }' });
  await app.frames(3);
  const png = PNG.sync.read(await page.locator('[data-view="left"] canvas').screenshot());
  const h = silhouetteHoles(png, PANE_BACKGROUND);
  const share = h.holes / h.silhouette;
  const line = `pot sherd in the left pane: ${h.silhouette} silhouette pixels, ${h.holes} background inside (${(100 * share).toFixed(3)} %)`;
  console.log(line);
  info.annotations.push({ type: 'holes', description: line });
  writeFileSync(info.outputPath('left-pane.png'), PNG.sync.write(png));
  expect(h.silhouette).toBeGreaterThan(0.05 * png.width * png.height);
  expect(share).toBeLessThanOrEqual(0.002);
});
