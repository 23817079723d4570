// The demo statue's start: its fragments come from the files built with the app (`pharos demo
// reassembly` in scripts/build.sh, served static from /demo/reassembly/ and precached for
// offline: an offline reload opens them from the service worker); a build without them generates
// the same fragments in the browser. The time from navigation to the demo ready (first frame
// drawn) is reported, not asserted.
import { expect, test, type Browser } from '@playwright/test';
import { demoScene, ReassemblyPage, type ReassemblyState } from '../pages/reassembly-page';

test.use({ viewport: { width: 1280, height: 800 }, hasTouch: true });

/** A fresh page (no service worker, so that routes see every request) on the demo, once ready. */
async function openDemo(browser: Browser, block: boolean): Promise<{ s: ReassemblyState; requested: string[]; close: () => Promise<void> }> {
  const context = await browser.newContext({ serviceWorkers: 'block', viewport: { width: 1280, height: 800 }, hasTouch: true });
  const page = await context.newPage();
  const requested: string[] = [];
  page.on('request', (r) => {
    const path = new URL(r.url()).pathname;
    if (path.startsWith('/demo/')) requested.push(path);
  });
  if (block) await page.route('**/demo/reassembly/**', (route) => route.fulfill({ status: 404, contentType: 'text/plain', body: 'not built' }));
  const app = new ReassemblyPage(page);
  await app.goto();
  await app.ready();
  const s = await app.until((x) => x.demo !== null, 'the demo ready', 60_000);
  return { s, requested, close: () => context.close() };
}

test('the demo statue opens from the files built with the app; without them the same fragments are generated', async ({ browser }, info) => {
  test.setTimeout(180_000);
  const native = demoScene();
  const files = await openDemo(browser, false);
  expect(files.s.demo?.from).toBe('files');
  expect(files.requested.sort()).toEqual(['/demo/reassembly/scene.json', ...[...native.keys()].map((id) => `/demo/reassembly/${id}.ply`)].sort());
  expect(files.s.fragments.map((f) => [f.id, f.count]).sort()).toEqual([...native.keys()].map((id) => [id, 60000]).sort());
  for (const f of files.s.fragments) expect(f.referencePose).toEqual(native.get(f.id)!.referencePose.map((v) => expect.closeTo(v, 9)));
  await files.close();

  const generated = await openDemo(browser, true);
  expect(generated.s.demo?.from).toBe('generated');
  const byId = (s: ReassemblyState) => [...s.fragments].sort((a, b) => a.id.localeCompare(b.id)).map((f) => ({ id: f.id, count: f.count, pose: f.pose, referencePose: f.referencePose }));
  const want = byId(files.s).map((f) => ({ ...f, pose: f.pose.map((v) => expect.closeTo(v, 9)), referencePose: f.referencePose!.map((v) => expect.closeTo(v, 9)) }));
  expect(byId(generated.s)).toEqual(want);
  await generated.close();

  const line = `demo statue ready ${(files.s.demo!.readyMs / 1000).toFixed(2)} s after navigation from the built files, ${(generated.s.demo!.readyMs / 1000).toFixed(2)} s generated in the browser`;
  console.log(line);
  info.annotations.push({ type: 'time to ready', description: line });
});

test('offline, the demo statue comes from the files the service worker keeps', async ({ browser }) => {
  test.setTimeout(180_000);
  const context = await browser.newContext({ viewport: { width: 1280, height: 800 }, hasTouch: true });
  const page = await context.newPage();
  const app = new ReassemblyPage(page);
  await app.goto();
  await app.ready();
  // The service worker is active once everything of precache.json, the demo's files too, is kept.
  await expect.poll(() => page.evaluate(async () => (await navigator.serviceWorker.getRegistration())?.active?.state), { timeout: 60_000 }).toBe('activated');
  await context.setOffline(true);
  await page.reload();
  await page.waitForFunction(() => typeof window.pharos?.ready === 'function');
  await app.ready();
  const s = await app.until((x) => x.demo !== null, 'the demo ready offline', 60_000);
  expect(s.demo?.from).toBe('files');
  expect(s.fragments).toHaveLength(6);
  await context.close();
});
