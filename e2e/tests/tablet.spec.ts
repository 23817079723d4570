// Pharos as a tablet on the dig's network sees it, with every byte on loopback: Chromium maps the
// name pharos-field.test to 127.0.0.1 (--host-resolver-rules), so the page's origin is neither
// localhost nor https — not a potentially trustworthy origin, exactly a tablet's situation.
//
// Over plain HTTP the page is not a secure context (no WebCrypto, no service worker, no WebGPU,
// no cross-origin isolation): sharing still works (fragments hashed without crypto.subtle) and
// the page says in one line what needs HTTPS, with a link to /connect. Over `pharos serve
// --https`, with the authority it generated trusted (--ignore-certificate-errors-spki-list with
// the server key's SPKI hash), the page is a secure context, cross-origin isolated, registers its
// service worker, shares, and reloads offline.
import { type ChildProcess, spawn } from 'node:child_process';
import { createHash, X509Certificate } from 'node:crypto';
import { existsSync, mkdtempSync, readFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { type Browser, chromium, expect, type Page, test } from '@playwright/test';
import { AppPage } from '../pages/app-page';
import { BASE_ARGS, CHROMIUM } from '../pages/browser';
import { PHAROS, ROOT } from '../pages/cli';

const FIELD = 'pharos-field.test';
const RESOLVE = `--host-resolver-rules=MAP ${FIELD} 127.0.0.1`;
const PORT = Number(process.env.PHAROS_E2E_PORT ?? 8181);
const SMALL = '/analyze?demo=20000';

test.describe.configure({ timeout: 180_000 });

async function launch(extra: string[] = []): Promise<Browser> {
  return chromium.launch({ executablePath: CHROMIUM, args: [...BASE_ARGS, RESOLVE, ...extra] });
}

/** What the page can use here. */
async function context(page: Page) {
  return page.evaluate(() => ({
    secure: window.isSecureContext,
    isolated: window.crossOriginIsolated,
    subtle: typeof globalThis.crypto?.subtle !== 'undefined',
    worker: 'serviceWorker' in navigator,
  }));
}

/** Share, then the links as the page shows them, on the page's own origin. */
async function share(page: Page, origin: string): Promise<{ view: string; edit: string }> {
  await page.getByRole('button', { name: 'Share', exact: true }).click();
  const escaped = origin.replace(/[.:/]/g, (c) => `\\${c}`);
  await expect(page.locator('#share-view-link')).toHaveText(new RegExp(`^${escaped}/s/[A-Za-z0-9_-]+$`), { timeout: 60_000 });
  await expect(page.locator('#share')).toHaveAttribute('data-state', 'synced');
  return { view: (await page.locator('#share-view-link').textContent()) ?? '', edit: (await page.locator('#share-edit-link').textContent()) ?? '' };
}

test('over plain HTTP from another address: sharing works and the page says what needs HTTPS', async () => {
  const browser = await launch();
  const page = await browser.newPage();
  const origin = `http://${FIELD}:${PORT}`;
  const app = new AppPage(page);
  await app.goto(`${origin}${SMALL}`);
  await app.ready();
  expect(await context(page)).toEqual({ secure: false, isolated: false, subtle: false, worker: false });

  const hint = page.locator('#https-hint');
  await expect(hint).toBeVisible();
  await expect(hint).toContainText('Offline use and WebGPU need HTTPS');
  await expect(hint.getByRole('link')).toHaveAttribute('href', '/connect');

  // The fragment is hashed without WebCrypto: the server accepts the upload under that hash.
  const { view } = await share(page, origin);
  const id = new URL(view).pathname.split('/')[2];
  // (From the test, the server is 127.0.0.1: only the browser knows the field name.)
  const direct = `http://127.0.0.1:${PORT}`;
  const scene = await (await page.request.get(`${direct}/api/scenes/${id}`)).json();
  const hash = scene.scene.fragments[0].hash as string;
  expect((await page.request.head(`${direct}/api/fragments/${hash}`)).status()).toBe(200);

  // The view link opens the same scene in a fresh context, still over plain HTTP.
  const other = await browser.newPage();
  const shared = new AppPage(other);
  await shared.goto(view);
  await shared.ready();
  expect((await shared.state()).fragments[0].count).toBe(20000);

  // The reassembly page shows the same hint, and /connect says how to turn HTTPS on.
  await page.goto(`${origin}/`);
  await expect(page.locator('#https-hint')).toBeVisible();
  await page.getByRole('link', { name: 'set up HTTPS' }).click();
  await expect(page.locator('pre')).toHaveText('pharos serve --https');
  expect(unexpected(app.errors)).toEqual([]);
  await browser.close();
});

/** Console errors other than the HEAD 404 the upload protocol asks on purpose, the offline
 * reload's failed requests, and Chromium's own notice that it ignores COOP on an untrustworthy
 * origin (the situation under test: the server sends it on every response). */
function unexpected(errors: string[]): string[] {
  return errors.filter(
    (e) =>
      !/Failed to load resource: (net::ERR_INTERNET_DISCONNECTED|the server responded with a status of 404)/.test(e) &&
      !/The Cross-Origin-Opener-Policy header has been ignored, because the URL's origin was untrustworthy/.test(e),
  );
}

/** `pharos serve --https` on its own ports and data folder; resolves once both listeners answer. */
async function serveHttps(httpPort: number, httpsPort: number): Promise<{ server: ChildProcess; data: string }> {
  const data = mkdtempSync(join(tmpdir(), 'pharos-e2e-https-'));
  const args = ['serve', '--port', String(httpPort), '--https', '--https-port', String(httpsPort), '--dist', 'web/dist', '--data', data, '--quiet'];
  const server = spawn(PHAROS, args, { cwd: ROOT, stdio: ['ignore', 'pipe', 'pipe'] });
  let output = '';
  server.stdout?.on('data', (b) => {
    output += b;
  });
  server.stderr?.on('data', (b) => {
    output += b;
  });
  await expect
    .poll(async () => {
      if (server.exitCode !== null) throw new Error(`pharos serve --https exited ${server.exitCode}: ${output}`);
      return output.includes(`https://localhost:${httpsPort}/`) && existsSync(join(data, 'tls', 'server.crt'));
    }, { timeout: 30_000 })
    .toBe(true);
  return { server, data };
}

/** Base64 SHA-256 of the certificate's SubjectPublicKeyInfo, as Chromium's SPKI list takes it. */
function spkiHash(pemFile: string): string {
  const der = new X509Certificate(readFileSync(pemFile)).publicKey.export({ type: 'spki', format: 'der' });
  return createHash('sha256').update(der).digest('base64');
}

test('over pharos serve --https with its authority trusted: secure, isolated, offline, sharing', async () => {
  const { server, data } = await serveHttps(PORT + 20, PORT + 21);
  const browser = await launch([`--ignore-certificate-errors-spki-list=${spkiHash(join(data, 'tls', 'server.crt'))}`]);
  try {
    const ctx = await browser.newContext();
    const page = await ctx.newPage();
    const origin = `https://${FIELD}:${PORT + 21}`;
    const app = new AppPage(page);
    await app.goto(`${origin}${SMALL}`);
    await app.ready();
    expect(await context(page)).toEqual({ secure: true, isolated: true, subtle: true, worker: true });
    await expect(page.locator('#https-hint')).toHaveCount(0);

    // The authority is served for the tablet to trust, and /connect explains it.
    const ca = await page.evaluate(async () => {
      const r = await fetch('/ca.crt');
      return { status: r.status, type: r.headers.get('content-type'), text: await r.text() };
    });
    expect(ca).toEqual({ status: 200, type: 'application/x-pem-file', text: readFileSync(join(data, 'tls', 'ca.crt'), 'utf8') });

    await share(page, origin);
    await expect.poll(() => page.evaluate(async () => (await navigator.serviceWorker.getRegistration())?.active?.state)).toBe('activated');

    // Offline: the service worker serves the app, the device's store the scene.
    await ctx.setOffline(true);
    await page.reload();
    await page.waitForFunction(() => typeof window.pharos?.ready === 'function');
    await app.ready();
    expect((await app.state()).fragments[0].count).toBe(20000);
    expect(await page.evaluate(() => navigator.onLine)).toBe(false);
    await expect(page.locator('#share')).toHaveAttribute('data-mode', 'edit');
    expect(unexpected(app.errors)).toEqual([]);
    await ctx.close();
  } finally {
    await browser.close();
    server.kill('SIGTERM');
  }
});
