import { defineConfig, devices } from '@playwright/test';
import { mkdtempSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { fileURLToPath } from 'node:url';
import { BASE_ARGS, CHROMIUM } from './pages/browser';

// The e2e tests run the release build (`scripts/build.sh` makes it) behind `pharos serve`,
// in the Debian Chromium: Playwright never downloads a browser here.
const root = fileURLToPath(new URL('..', import.meta.url));
const port = Number(process.env.PHAROS_E2E_PORT ?? 8181);
// The server's fragments and scenes for this run: a fresh temporary folder (shared with the
// worker processes through the environment), never the checkout's ./data.
process.env.PHAROS_E2E_DATA ??= mkdtempSync(join(tmpdir(), 'pharos-e2e-'));
const data = process.env.PHAROS_E2E_DATA;

export default defineConfig({
  testDir: './tests',
  outputDir: '../test-results',
  forbidOnly: true,
  retries: 0,
  workers: 1,
  timeout: 60_000,
  expect: { timeout: 15_000 },
  // The list on the console; the JSON report lets scripts/test.sh repeat each failure's first
  // lines under its summary (where a CI log's tail shows them).
  reporter: [['list'], ['json', { outputFile: '../test-results/e2e-report.json' }]],
  use: {
    baseURL: `http://127.0.0.1:${port}`,
    viewport: { width: 800, height: 600 },
    // Touch emulated (touch events from the DevTools protocol); the mouse works as well.
    hasTouch: true,
    trace: 'off',
    screenshot: 'only-on-failure',
  },
  projects: [
    {
      name: 'chromium',
      use: {
        ...devices['Desktop Chrome'],
        viewport: { width: 800, height: 600 },
        hasTouch: true,
        launchOptions: {
          executablePath: CHROMIUM,
          // WebGL on the CPU (SwiftShader through ANGLE): no GPU on the test machine. No WebGPU
          // adapter here (the analysis falls back to the CPU); analysis.spec.ts launches with one.
          args: BASE_ARGS,
        },
      },
    },
  ],
  webServer: {
    command: `${process.env.PHAROS_BIN ?? './target/release/pharos'} serve --port ${port} --dist ${process.env.PHAROS_E2E_DIST ?? 'web/dist'} --data ${data} --quiet`,
    cwd: root,
    url: `http://127.0.0.1:${port}/`,
    reuseExistingServer: false,
    timeout: 30_000,
    stdout: 'pipe',
  },
});
