// A fragment opened from a mesh file (a real scan with faces: the Stanford bunny's PLY, 8,171
// vertices and 16,301 triangles) is drawn as its shaded triangles: `state().meshes` lists it,
// the pane shows a closed surface (no background inside the silhouette), a tap on it picks one
// of its points, as on splats, and shared, it reaches the view link as a mesh (the uploaded PLY
// carries its faces).
import { expect, test } from '@playwright/test';
import { writeFileSync } from 'node:fs';
import { join } from 'node:path';
import { PNG } from 'pngjs';
import { OwnFragmentsPage, SHARED } from '../pages/own-fragments-page';
import { silhouetteHoles } from '../pages/silhouette';

test.use({ viewport: { width: 1280, height: 800 }, hasTouch: true });

/** The reassembly panes' clear colour (web/src/render/reassembly/colors.ts). */
const PANE_BACKGROUND = { r: 0x10, g: 0x16, b: 0x1e };
const BUNNY = join(SHARED, 'data', 'stanford_bunny', 'reconstruction', 'bun_zipper_res2.ply');

test('a mesh file is drawn as its triangles, closed, can be tapped and shared as a mesh', async ({ page, browser }, info) => {
  test.setTimeout(180_000);
  const app = new OwnFragmentsPage(page);
  await app.goto();
  await app.ready();
  await app.open([BUNNY]);
  const s = await app.untilOwn((x) => x.status === 'ready' && x.fragments.length === 1 && x.fragments[0].source === 'file', 'the bunny opened', 120_000);
  const id = s.fragments[0].id;
  expect(s.fragments[0].count).toBe(8171);
  expect(s.meshes).toEqual([id]);
  // a mesh needs no splat radii
  expect(s.splatRadii).toEqual([]);
  await app.assign(id, 'left');
  await page.addStyleTag({ content: '.pane-label, .pane-hint { visibility: hidden; }' });
  await app.frames(3);
  const png = PNG.sync.read(await page.locator('[data-view="left"] canvas').screenshot());
  writeFileSync(info.outputPath('left-pane.png'), PNG.sync.write(png));
  const h = silhouetteHoles(png, PANE_BACKGROUND);
  console.log(`bunny mesh in the left pane: ${h.silhouette} silhouette pixels, ${h.holes} background inside`);
  expect(h.silhouette).toBeGreaterThan(0.05 * png.width * png.height);
  expect(h.holes).toBe(0);
  expect((await app.state()).frame.drawn.left).toBe(8171);

  // a tap on the surface starts a pair at one of the bunny's points, where the pane draws it
  const r = await app.rect('left');
  await app.tap(r.x + r.width / 2, r.y + r.height / 2);
  const t = await app.until((x) => x.pairs.length === 1 && x.pairs[0].left !== null, 'a pair started on the mesh');
  const anchor = t.pairs[0].left as { fragment: string; point: number };
  expect(anchor.fragment).toBe(id);
  expect(anchor.point).toBeGreaterThanOrEqual(0);
  expect(anchor.point).toBeLessThan(8171);
  const at = await app.screenPosition('left', id, anchor.point);
  expect(at).not.toBeNull();
  expect(Math.hypot((at?.x ?? 0) - (r.x + r.width / 2), (at?.y ?? 0) - (r.y + r.height / 2))).toBeLessThan(12);
  expect(app.errors).toEqual([]);

  // (sharing asks the server which fragment files it has: its 404s are expected)
  await page.getByRole('button', { name: 'Share', exact: true }).tap();
  await expect(page.locator('#share-view-link')).toHaveText(/\/s\/[A-Za-z0-9_-]+$/);
  const link = new URL((await page.locator('#share-view-link').textContent()) as string);
  const context = await browser.newContext({ viewport: { width: 1280, height: 800 }, hasTouch: true });
  const viewer = new OwnFragmentsPage(await context.newPage());
  await viewer.goto(link.pathname.replace(/^\//, ''));
  const theirs = await viewer.untilOwn((x) => x.status === 'ready' && x.fragments.length === 1, 'the view link opened', 120_000);
  expect([theirs.fragments[0].id, theirs.fragments[0].count]).toEqual([id, 8171]);
  expect(theirs.meshes).toEqual([id]);
  await context.close();
});
