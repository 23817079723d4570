// Sharing by URL and offline use, end to end against `pharos serve` (with a temporary data
// directory, playwright.config.ts): share in one browser context; open the view link in a fresh
// context and compare `window.pharos.state()`; open the edit link, change the view and save; go
// offline, reload (the service worker serves the app, IndexedDB the scene), keep working, come
// back online and see the edit synced; a conflicting edit is shown with both versions kept.
//
// The comparison is generic: the whole state minus what is per device or per moment (engine,
// frames, progress, picks), and minus the provenance of each fragment (a shared fragment arrives
// as a PLY file, not as the built-in demo). New state the app gains is compared automatically.
import { expect, test, type Browser, type BrowserContext, type Page } from '@playwright/test';
import { AppPage } from '../pages/app-page';
import { ReassemblyPage, type ReassemblyState } from '../pages/reassembly-page';
import { rounded } from '../pages/scene-compare';

const SMALL = '/analyze?demo=20000';

/** Keys of the state that are not part of a scene. */
const VOLATILE = new Set(['engine', 'frames', 'content', 'notice', 'picked', 'query', 'legend', 'latency']);
const ANALYSIS_VOLATILE = new Set(['status', 'done', 'total', 'elapsedMs', 'workers', 'error']);
const FRAGMENT_PROVENANCE = new Set(['id', 'source', 'format', 'normals', 'normalsNote']);

/** What a shared scene must reproduce of a state. */
function sceneOf(state: unknown): Record<string, unknown> {
  const s = state as Record<string, unknown>;
  const out: Record<string, unknown> = {};
  for (const [k, v] of Object.entries(s)) {
    if (VOLATILE.has(k)) continue;
    if (k === 'analysis' && v && typeof v === 'object') {
      out[k] = Object.fromEntries(Object.entries(v).filter(([a]) => !ANALYSIS_VOLATILE.has(a) && a !== 'fragmentId'));
    } else if (k === 'fragments' && Array.isArray(v)) {
      out[k] = v.map((f: Record<string, unknown>) => Object.fromEntries(Object.entries(f).filter(([a]) => !FRAGMENT_PROVENANCE.has(a))));
    } else {
      out[k] = v;
    }
  }
  return rounded(out) as Record<string, unknown>;
}

/** Console errors other than the failed requests the protocol makes on purpose: offline, 409,
 * and the 404 of `HEAD /api/fragments/{hash}` asking whether the server lacks a fragment. */
function unexpected(errors: string[]): string[] {
  return errors.filter((e) => !/Failed to load resource: (net::ERR_INTERNET_DISCONNECTED|the server responded with a status of (404|409))/.test(e));
}

interface Opened {
  context: BrowserContext;
  page: Page;
  app: AppPage;
}

async function open(browser: Browser, path: string): Promise<Opened> {
  const context = await browser.newContext();
  const page = await context.newPage();
  const app = new AppPage(page);
  await app.goto(path);
  await app.ready();
  return { context, page, app };
}

async function shareState(page: Page): Promise<{ state: string; revision: string; mode: string }> {
  return page.locator('#share').evaluate((e: HTMLElement) => ({ state: e.dataset.state ?? '', revision: e.dataset.revision ?? '', mode: e.dataset.mode ?? '' }));
}

/** A real change of the scene: the mouse wheel over the view zooms. */
async function zoom(page: Page, dy: number): Promise<void> {
  const box = (await page.locator('#view').boundingBox())!;
  await page.mouse.move(box.x + box.width / 2, box.y + box.height / 2);
  await page.mouse.wheel(0, dy);
}

async function links(page: Page): Promise<{ view: string; edit: string; id: string }> {
  const view = (await page.locator('#share-view-link').textContent()) ?? '';
  const edit = (await page.locator('#share-edit-link').textContent()) ?? '';
  const id = new URL(view).pathname.split('/')[2];
  return { view, edit, id };
}

async function share(o: Opened): Promise<{ view: string; edit: string; id: string }> {
  await o.page.getByRole('button', { name: 'Share', exact: true }).click();
  await expect(o.page.locator('#share-view-link')).toHaveText(/^http:\/\/127\.0\.0\.1:\d+\/s\/[A-Za-z0-9_-]+$/);
  await expect(o.page.locator('#share-edit-link')).toHaveText(/^http:\/\/127\.0\.0\.1:\d+\/s\/[A-Za-z0-9_-]+#edit=[A-Za-z0-9_-]+$/);
  return links(o.page);
}

test.describe.configure({ timeout: 240_000 });

test('a shared scene opens the same in another browser; the view link cannot save; the edit link saves', async ({ browser, request }) => {
  const a = await open(browser, SMALL);
  const l = await share(a);
  // The page now shows its edit link; the key is in the fragment, never sent to the server.
  expect(new URL(a.page.url()).hash).toMatch(/^#edit=/);
  const stateA = await a.app.state();

  const b = await open(browser, new URL(l.view).pathname);
  expect(sceneOf(await b.app.state())).toEqual(sceneOf(stateA));
  await expect(b.page.locator('#share-status')).toContainText('View only');
  await expect(b.page.getByRole('button', { name: 'Save', exact: true })).toBeHidden();
  await expect(b.page.getByRole('button', { name: 'Save a copy' })).toBeVisible();
  // A change on a view link stays in the page; "save a copy" makes a new scene of it.
  await zoom(b.page, -400);
  await b.app.waitForState((s) => s.view.distance < stateA.view.distance * 0.95);
  await expect(b.page.locator('#share-status')).toContainText('cannot save');
  expect((await (await request.get(`/api/scenes/${l.id}`)).json()).revision).toBe(1);
  await b.page.getByRole('button', { name: 'Save a copy' }).click();
  await expect(b.page.locator('#share-edit-link')).toHaveText(/#edit=/);
  const copy = await links(b.page);
  expect(copy.id).not.toBe(l.id);
  const copied = await (await request.get(`/api/scenes/${copy.id}`)).json();
  expect(copied.scene.view.distance).toBeCloseTo((await b.app.state()).view.distance, 6);

  const c = await open(browser, new URL(l.edit).pathname + new URL(l.edit).hash);
  expect(sceneOf(await c.app.state())).toEqual(sceneOf(stateA));
  await expect(c.page.getByRole('button', { name: 'Save', exact: true })).toBeVisible();
  await zoom(c.page, 300);
  const moved = await c.app.waitForState((s) => s.view.distance > stateA.view.distance * 1.05);
  await c.page.getByRole('button', { name: 'Save', exact: true }).click();
  await expect.poll(() => shareState(c.page)).toMatchObject({ state: 'synced', revision: '2' });
  const saved = await (await request.get(`/api/scenes/${l.id}`)).json();
  expect(saved.revision).toBe(2);
  expect(saved.scene.view.distance).toBeCloseTo((await c.app.state()).view.distance, 6);
  expect(saved.scene.view.distance).toBeGreaterThan(stateA.view.distance);
  expect(moved.view.distance).toBeGreaterThan(stateA.view.distance);
  // Every revision is kept.
  const revs = await (await request.get(`/api/scenes/${l.id}/revisions`)).json();
  expect(revs.revisions.map((r: { revision: number }) => r.revision)).toEqual([1, 2]);

  // The other browser opening the view link again sees the saved revision.
  const b2 = await open(browser, new URL(l.view).pathname);
  expect(sceneOf(await b2.app.state())).toEqual(sceneOf(await c.app.state()));
  for (const o of [a, b, c, b2]) {
    expect(unexpected(o.app.errors)).toEqual([]);
    await o.context.close();
  }
});

test('offline: the app reloads without a network, keeps working, and syncs when the server is back; a conflict keeps both versions', async ({ browser, request }) => {
  const d = await open(browser, SMALL);
  const l = await share(d);
  // The service worker has cached the app shell and the wasm.
  await d.page.evaluate(async () => {
    const reg = await navigator.serviceWorker.ready;
    return reg.active?.state;
  });
  await expect.poll(() => d.page.evaluate(async () => (await navigator.serviceWorker.getRegistration())?.active?.state)).toBe('activated');

  await d.context.setOffline(true);
  await d.page.reload();
  await d.page.waitForFunction(() => typeof window.pharos?.ready === 'function');
  await d.app.ready();
  const before = await d.app.state();
  expect(before.fragments.length).toBe(1);
  await zoom(d.page, -300);
  const offlineEdit = await d.app.waitForState((s) => s.view.distance < before.view.distance * 0.95);
  await expect.poll(() => shareState(d.page)).toMatchObject({ state: 'offline', revision: '1' });
  await expect(d.page.locator('#share-status')).toContainText('kept on this device');
  // Nothing reached the server.
  expect((await (await request.get(`/api/scenes/${l.id}`)).json()).revision).toBe(1);

  await d.context.setOffline(false);
  await expect.poll(() => shareState(d.page), { timeout: 30_000 }).toMatchObject({ state: 'synced', revision: '2' });
  const synced = await (await request.get(`/api/scenes/${l.id}`)).json();
  expect(synced.scene.view.distance).toBeCloseTo(offlineEdit.view.distance, 6);

  // A conflict: offline here, while another browser saves revision 3 with the edit link.
  await d.context.setOffline(true);
  await zoom(d.page, -300);
  await d.app.waitForState((s) => s.view.distance < offlineEdit.view.distance * 0.95);
  await expect.poll(() => shareState(d.page)).toMatchObject({ state: 'offline' });
  const e = await open(browser, new URL(l.edit).pathname + new URL(l.edit).hash);
  await zoom(e.page, 600);
  await e.app.waitForState((s) => s.view.distance > offlineEdit.view.distance * 1.05);
  await e.page.getByRole('button', { name: 'Save', exact: true }).click();
  await expect.poll(() => shareState(e.page)).toMatchObject({ state: 'synced', revision: '3' });
  const theirs = (await (await request.get(`/api/scenes/${l.id}`)).json()).scene.view.distance;

  await d.context.setOffline(false);
  await expect.poll(() => shareState(d.page), { timeout: 30_000 }).toMatchObject({ state: 'conflict' });
  await expect(d.page.locator('#share-status')).toContainText('Both versions are kept');
  // Nothing was overwritten: the server still has their revision 3.
  expect((await (await request.get(`/api/scenes/${l.id}`)).json()).revision).toBe(3);
  const mine = (await d.app.state()).view.distance;
  await d.page.getByRole('button', { name: 'Keep mine' }).click();
  await expect.poll(() => shareState(d.page)).toMatchObject({ state: 'synced', revision: '4' });
  const r3 = await (await request.get(`/api/scenes/${l.id}/revisions/3`)).json();
  const r4 = await (await request.get(`/api/scenes/${l.id}/revisions/4`)).json();
  expect(r3.scene.view.distance).toBeCloseTo(theirs, 6);
  expect(r4.scene.view.distance).toBeCloseTo(mine, 6);
  for (const o of [d, e]) {
    expect(unexpected(o.app.errors)).toEqual([]);
    await o.context.close();
  }
});

// --- the reassembly workflow -----------------------------------------------------------------

/** Keys of the reassembly state that are per device or per moment: the live result (recomputed
 * from the restored pairs), latencies, undo history (a restored scene starts a new one). */
const REASSEMBLY_VOLATILE = new Set(['engine', 'latency', 'latencies', 'superseded', 'stale', 'result', 'resultError', 'canUndo', 'canRedo', 'canValidate', 'similar', 'demo', 'splatRadii', 'curvatureReady', 'frame']);

function reassemblySceneOf(state: ReassemblyState): Record<string, unknown> {
  return rounded(Object.fromEntries(Object.entries(state).filter(([k]) => !REASSEMBLY_VOLATILE.has(k)))) as Record<string, unknown>;
}

interface OpenedReassembly {
  context: BrowserContext;
  page: Page;
  app: ReassemblyPage;
}

async function openReassembly(browser: Browser, path: string): Promise<OpenedReassembly> {
  const context = await browser.newContext({ viewport: { width: 1280, height: 800 }, hasTouch: true });
  const page = await context.newPage();
  const app = new ReassemblyPage(page);
  await app.goto(path.replace(/^\//, ''));
  await app.ready();
  return { context, page, app };
}

/** Screen points of `fragment` well inside the pane (a tap there lands on the fragment). */
async function surfacePoints(app: ReassemblyPage, side: 'left' | 'right', fragment: string, count: number, points: number): Promise<{ x: number; y: number }[]> {
  const r = await app.rect(side);
  const c = { x: r.x + r.width / 2, y: r.y + r.height / 2 };
  const all = await app.screenPositions(side, Array.from({ length: 200 }, (_, k) => ({ fragment, point: Math.floor((k * points) / 200) })));
  const near = all
    .filter((p): p is { x: number; y: number } => p !== null && Math.abs(p.x - c.x) < r.width / 4 && Math.abs(p.y - c.y) < r.height / 4)
    .sort((p, q) => Math.hypot(p.x - c.x, p.y - c.y) - Math.hypot(q.x - c.x, q.y - c.y));
  expect(near.length, `points of ${fragment} near the ${side} pane's centre`).toBeGreaterThanOrEqual(count);
  // spread: every few-th of the nearest ones
  return Array.from({ length: count }, (_, k) => near[Math.floor((k * near.length) / count)]);
}

async function assign(app: ReassemblyPage, fragment: string, side: 'left' | 'right'): Promise<void> {
  const t = (await app.screenPosition('selection', fragment, 0))!;
  await app.tap(t.x, t.y);
  await app.until((s) => s.panes[side] === fragment, `${fragment} in the ${side} pane`);
}

async function tapUntil(app: ReassemblyPage, p: { x: number; y: number }, ok: (s: ReassemblyState) => boolean, what: string): Promise<ReassemblyState> {
  await app.tap(p.x, p.y);
  return app.until(ok, what);
}

test('a reassembly session shared by URL opens the same elsewhere (fragments, poses, pairs, groups, marks, view); the edit link saves, offline too', async ({ browser, request }) => {
  const POINTS = 3000;
  const a = await openReassembly(browser, `/?points=${POINTS}`);
  // A group of two (three pairs, validated), a third fragment in the right pane with one open pair.
  await assign(a.app, 'fragment-01', 'left');
  await assign(a.app, 'fragment-02', 'right');
  const left = await surfacePoints(a.app, 'left', 'fragment-01', 4, POINTS);
  const right = await surfacePoints(a.app, 'right', 'fragment-02', 3, POINTS);
  for (let k = 0; k < 3; k++) {
    await tapUntil(a.app, left[k], (s) => s.pairs.length === k + 1, `marker ${k + 1} on the left`);
    await tapUntil(a.app, right[k], (s) => s.pairs[k]?.right !== null, `pair ${k + 1} completed`);
  }
  await a.app.until((s) => s.canValidate, 'a current result to validate');
  await a.page.getByRole('button', { name: 'Validate' }).tap();
  await a.app.until((s) => s.groups.length === 1 && s.groups[0].fragments.length === 2, 'a group of two');
  await assign(a.app, 'fragment-03', 'right');
  await tapUntil(a.app, left[3], (s) => s.pairs.length === 1 && s.pairs[0].right === null, 'an open pair');
  await a.page.getByRole('button', { name: 'Semi-transparent' }).tap();
  await a.app.until((s) => s.transparent, 'semi-transparent on');
  // continuity marks are part of the record: a line on the left pane's group, skin on fragment 3
  // (they do not pair up: the alignment stays the taps' and the ICP's)
  await a.page.getByRole('button', { name: 'Draw line' }).tap();
  await a.app.dragAlong([left[0], left[1], left[2]], 6, 16);
  await a.app.until((s) => s.marks.left.lines === 1, 'a line on the left');
  await a.page.getByRole('button', { name: 'Mark skin' }).tap();
  const skin = await surfacePoints(a.app, 'right', 'fragment-03', 2, POINTS);
  await a.app.dragAlong(skin, 6, 16);
  await a.app.until((s) => s.marks.right.skinPoints > 0, 'skin on the right');
  await a.page.getByRole('button', { name: 'Mark skin' }).tap();
  await a.app.until((s) => s.marks.mode === null, 'the paint mode off');

  await a.page.getByRole('button', { name: 'Share', exact: true }).tap();
  await expect(a.page.locator('#share-view-link')).toHaveText(/^http:\/\/127\.0\.0\.1:\d+\/s\/[A-Za-z0-9_-]+$/);
  await expect(a.page.locator('#share-edit-link')).toHaveText(/#edit=[A-Za-z0-9_-]+$/);
  const l = await links(a.page);
  const stateA = await a.app.state();
  expect(stateA.groups).toEqual([{ id: 'group-1', fragments: ['fragment-01', 'fragment-02'] }]);
  const stored = await (await request.get(`/api/scenes/${l.id}`)).json();
  expect(stored.scene.view.page).toBe('reassemble');
  expect(stored.scene.fragments.map((f: { id: string; points: number }) => [f.id, f.points])).toEqual(stateA.fragments.map((f) => [f.id, POINTS]));
  expect(stored.scene.pairings.map((p: { id: string; validated: boolean; pairs: unknown[] }) => [p.id, p.validated, p.pairs.length])).toEqual([
    ['join-1', true, 3],
    ['open', false, 1],
  ]);
  expect(stored.scene.history).toEqual([{ op: 'join', group: 'group-1', fragments: ['fragment-02'], pairing: 'join-1' }]);
  expect(Object.keys(stored.scene.view.marks ?? {}).length, 'the marks in the stored scene').toBeGreaterThanOrEqual(2);

  // The view link in a fresh browser: the same session, read-only.
  const b = await openReassembly(browser, new URL(l.view).pathname);
  const stateB = await b.app.state();
  expect(stateB.route).toBe('reassemble');
  expect(reassemblySceneOf(stateB)).toEqual(reassemblySceneOf(stateA));
  await expect(b.page.locator('#share-status')).toContainText('View only');
  await expect(b.page.getByRole('button', { name: 'Save a copy' })).toBeVisible();

  // The edit link: the same session; completing the open pair saves revision 2.
  const c = await openReassembly(browser, new URL(l.edit).pathname + new URL(l.edit).hash);
  expect(reassemblySceneOf(await c.app.state())).toEqual(reassemblySceneOf(stateA));
  await expect(c.page.getByRole('button', { name: 'Save', exact: true })).toBeVisible();
  const onThird = await surfacePoints(c.app, 'right', 'fragment-03', 2, POINTS);
  const completed = await tapUntil(c.app, onThird[0], (s) => s.pairs.length === 1 && s.pairs[0].right !== null, 'the open pair completed');
  await expect.poll(() => shareState(c.page), { timeout: 30_000 }).toMatchObject({ state: 'synced', revision: '2' });
  const saved = await (await request.get(`/api/scenes/${l.id}`)).json();
  expect(saved.scene.pairings.find((p: { id: string }) => p.id === 'open').pairs).toEqual(completed.pairs);

  // Offline: the edit link reloads without a network, keeps working, and syncs when back.
  await expect.poll(() => c.page.evaluate(async () => (await navigator.serviceWorker.getRegistration())?.active?.state)).toBe('activated');
  await c.context.setOffline(true);
  await c.page.reload();
  await c.page.waitForFunction(() => typeof window.pharos?.ready === 'function');
  await c.app.ready();
  const reloaded = await c.app.state();
  expect(reloaded.pairs).toEqual(completed.pairs);
  expect(reloaded.groups).toEqual(stateA.groups);
  await c.page.getByRole('button', { name: 'Semi-transparent' }).tap();
  await c.app.until((s) => !s.transparent, 'semi-transparent off (offline)');
  await expect.poll(() => shareState(c.page)).toMatchObject({ state: 'offline', revision: '2' });
  expect((await (await request.get(`/api/scenes/${l.id}`)).json()).revision).toBe(2);
  await c.context.setOffline(false);
  await expect.poll(() => shareState(c.page), { timeout: 30_000 }).toMatchObject({ state: 'synced', revision: '3' });
  expect((await (await request.get(`/api/scenes/${l.id}`)).json()).scene.view.transparent).toBe(false);

  // The view link again shows what the edit link saved.
  const b2 = await openReassembly(browser, new URL(l.view).pathname);
  expect(reassemblySceneOf(await b2.app.state())).toEqual(reassemblySceneOf(await c.app.state()));
  for (const o of [a, b, c, b2]) {
    expect(unexpected(o.app.errors)).toEqual([]);
    await o.context.close();
  }
});

test('a link to a scene the server does not have says so, on the page and in the state', async ({ page }) => {
  const app = new ReassemblyPage(page);
  await app.goto('s/no-such-scene-42');
  await expect(page.locator('#share-error')).toHaveText(/could not be opened: no scene no-such-scene-42/);
  await expect(page.locator('.strip-status')).toContainText('no scene no-such-scene-42');
  const s = await app.state();
  expect(s.status).toBe('error');
  expect(s.fragments).toEqual([]);
  expect(app.errors.filter((e) => !/status of 404/.test(e))).toEqual([]);
});
