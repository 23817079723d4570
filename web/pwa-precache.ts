// A Vite plugin for the service worker (public/sw.js): after the build, lists every file of
// the output (the app shell, scripts, styles, the wasm, public files) in precache.json, and
// stamps sw.js with a hash of them, so that each build installs its own cache.
import { createHash } from 'node:crypto';
import { readdirSync, readFileSync, statSync, writeFileSync } from 'node:fs';
import { join, relative, sep } from 'node:path';
import type { Plugin, ResolvedConfig } from 'vite';

function walk(dir: string): string[] {
  return readdirSync(dir).flatMap((name) => {
    const p = join(dir, name);
    return statSync(p).isDirectory() ? walk(p) : [p];
  });
}

export function pwaPrecache(): Plugin {
  let config: ResolvedConfig;
  return {
    name: 'pharos-pwa-precache',
    apply: 'build',
    configResolved(c) {
      config = c;
    },
    closeBundle() {
      const out = join(config.root, config.build.outDir);
      const skip = new Set(['sw.js', 'precache.json']);
      const files = walk(out)
        .map((p) => relative(out, p).split(sep).join('/'))
        .filter((f) => !skip.has(f) && !f.endsWith('.map'))
        .sort();
      const hash = createHash('sha256');
      for (const f of files) hash.update(f).update(readFileSync(join(out, f)));
      const build = hash.digest('hex').slice(0, 16);
      const urls = files.map((f) => (f === 'index.html' ? '/' : `/${f}`));
      writeFileSync(join(out, 'precache.json'), `${JSON.stringify({ build, files: urls }, null, 1)}\n`);
      const sw = join(out, 'sw.js');
      writeFileSync(sw, readFileSync(sw, 'utf8').replace('__PHAROS_BUILD__', build));
    },
  };
}
