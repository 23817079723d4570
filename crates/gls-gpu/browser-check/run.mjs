// The browser check of gls-gpu: WebGPU (SwiftShader in headless Chromium) held to the wasm CPU twin.
//
//   cargo build --release --target wasm32-unknown-unknown -p gls-wasm
//   wasm-bindgen --target web --out-dir crates/gls-gpu/browser-check/pkg target/wasm32-unknown-unknown/release/gls_wasm.wasm
//   node crates/gls-gpu/browser-check/run.mjs        (PHAROS_CHROMIUM=/usr/bin/chromium by default)
//
// Tolerances: exact GPU vs CPU 1e-4 (f32 vs f64, same as tests/gpu_vs_cpu.rs), LOD GPU vs exact CPU
// 2e-2 on raw tau, kappa, phi, v (the LOD target is on the normalised quantities, checked natively).
// Exit 1 on failure, 0 with "browser check: ok"; without WebGPU in the browser it fails loudly.
import { createServer } from 'node:http';
import { readFile } from 'node:fs/promises';
import { dirname, extname, join } from 'node:path';
import { fileURLToPath } from 'node:url';
import { createRequire } from 'node:module';

const here = dirname(fileURLToPath(import.meta.url));
const require = createRequire(join(here, '../../../package.json'));
const { chromium } = require('playwright-core');
const types = { '.html': 'text/html', '.js': 'text/javascript', '.wasm': 'application/wasm', '.ts': 'text/plain' };
const server = createServer(async (req, res) => {
  try {
    const path = join(here, decodeURIComponent(new URL(req.url, 'http://x').pathname));
    if (!path.startsWith(here)) throw new Error('outside');
    const body = await readFile(path);
    res.writeHead(200, { 'content-type': types[extname(path)] ?? 'application/octet-stream' });
    res.end(body);
  } catch {
    res.writeHead(404);
    res.end();
  }
});
await new Promise((ok) => server.listen(0, '127.0.0.1', ok));
const url = `http://127.0.0.1:${server.address().port}/index.html`;
const browser = await chromium.launch({
  executablePath: process.env.PHAROS_CHROMIUM ?? '/usr/bin/chromium',
  args: ['--enable-unsafe-webgpu', '--enable-features=Vulkan,WebGPU', '--use-webgpu-adapter=swiftshader', '--use-angle=swiftshader', '--ignore-gpu-blocklist'],
});
let code = 1;
try {
  const page = await browser.newPage();
  await page.goto(url);
  await page.waitForFunction(() => !document.getElementById('out').textContent.startsWith('running'), null, { timeout: 120_000 });
  const text = await page.textContent('#out');
  console.log(text);
  if (text.startsWith('RESULT ')) {
    const r = JSON.parse(text.slice(7));
    const ok = r.webgpu && r.available && r.exact.worst <= 1e-4 && r.exact.nanMismatch === 0 && r.lod.worst <= 2e-2 && r.lod.nanMismatch === 0;
    console.log(ok ? 'browser check: ok' : 'browser check: FAILED');
    code = ok ? 0 : 1;
  }
} finally {
  await browser.close();
  server.close();
}
process.exit(code);
