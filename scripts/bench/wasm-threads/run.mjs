// Serves this folder cross-origin isolated (COOP/COEP, for SharedArrayBuffer) on loopback and
// times the evaluation in headless Chromium: `node run.mjs [POINTS] [THREADS,THREADS…]`.
import { createServer } from 'node:http';
import { readFile } from 'node:fs/promises';
import { dirname, extname, join } from 'node:path';
import { fileURLToPath } from 'node:url';
import { createRequire } from 'node:module';

const here = dirname(fileURLToPath(import.meta.url));
const { chromium } = createRequire(join(here, '../../../package.json'))('playwright-core');
const types = { '.html': 'text/html', '.js': 'text/javascript', '.wasm': 'application/wasm' };
const server = createServer(async (req, res) => {
  try {
    let p = decodeURIComponent(new URL(req.url, 'http://x').pathname);
    // wasm-bindgen-rayon's worker imports its package by the folder's name (a bundler's habit)
    if (p === '/pkg/' || p === '/pkg') p = '/pkg/wasm_threads_bench.js';
    const path = join(here, p);
    if (!path.startsWith(here)) throw new Error('outside');
    const body = await readFile(path);
    res.writeHead(200, {
      'content-type': types[extname(path)] ?? 'application/octet-stream',
      'cross-origin-opener-policy': 'same-origin',
      'cross-origin-embedder-policy': 'require-corp',
    });
    res.end(body);
  } catch {
    res.writeHead(404);
    res.end();
  }
});
await new Promise((ok) => server.listen(0, '127.0.0.1', ok));
const url = `http://127.0.0.1:${server.address().port}/index.html`;
const browser = await chromium.launch({ executablePath: process.env.PHAROS_CHROMIUM ?? '/usr/bin/chromium' });
const n = Number(process.argv[2] ?? 200000);
try {
  for (const threads of (process.argv[3] ?? '1,2').split(',').map(Number)) {
    const page = await browser.newPage();
    page.on('pageerror', (e) => console.log('page error:', e.message));
    await page.goto(url);
    await page.waitForFunction(() => window.ready === true);
    const r = await page.evaluate(([t, k]) => window.run(t, k), [threads, n]);
    console.log(`${n} points × ${r.scales} scales, ${r.threads} thread(s) (isolated: ${r.isolated}): evaluation ${(r.evaluateMs / 1000).toFixed(2)} s (demo built in ${r.demoMs.toFixed(0)} ms), Σ tκ ${r.sum}`);
    await page.close();
  }
} finally {
  await browser.close();
  server.close();
}
