import { fileURLToPath } from 'node:url';
import { defineConfig } from 'vitest/config';
import { pwaPrecache } from './pwa-precache';

// The same cross-origin isolation headers as `pharos serve` (server/src/app.rs), so
// that `npm run dev -w web` behaves like the served build.
const isolation = {
  'Cross-Origin-Opener-Policy': 'same-origin',
  'Cross-Origin-Embedder-Policy': 'require-corp',
};

export default defineConfig({
  root: fileURLToPath(new URL('.', import.meta.url)),
  build: {
    outDir: 'dist',
    emptyOutDir: true,
    target: 'es2022',
    chunkSizeWarningLimit: 1024,
  },
  worker: { format: 'es' },
  // precache.json and the build stamp of the service worker (web/public/sw.js).
  plugins: [pwaPrecache()],
  server: { headers: isolation },
  preview: { headers: isolation },
  test: {
    include: ['test/**/*.test.ts'],
    environment: 'node',
  },
});
