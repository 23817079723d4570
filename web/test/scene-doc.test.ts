// The shared scene-document corpus (tests/scene-docs/cases.json) judged by the wasm build of
// pharos-scene, the code the app uses: every case must be accepted or refused exactly as the
// native side (crates/pharos-scene/tests/corpus.rs, the server's code) records it, and accepted
// cases must normalise to the same golden text.
import { readFileSync } from 'node:fs';
import { describe, expect, it } from 'vitest';
import { initSync, scene_format_version, scene_normalize } from '../src/engine/pkg/gls_wasm.js';

const root = new URL('../../tests/scene-docs/', import.meta.url);
initSync({ module: readFileSync(new URL('../src/engine/pkg/gls_wasm_bg.wasm', import.meta.url)) });

interface Case {
  name: string;
  doc?: unknown;
  raw?: string;
  error?: string;
}
const cases = JSON.parse(readFileSync(new URL('cases.json', root), 'utf8')) as Case[];

describe('scene documents through wasm judge the shared corpus like the server', () => {
  it('has the corpus and the current version', () => {
    expect(cases.length).toBeGreaterThanOrEqual(30);
    expect(scene_format_version()).toBe(2);
  });
  for (const c of cases) {
    it(c.name, () => {
      const text = c.raw ?? JSON.stringify(c.doc);
      if (c.error !== undefined) {
        expect(() => scene_normalize(text)).toThrow(c.error);
      } else {
        const golden = readFileSync(new URL(`normalized/${c.name}.json`, root), 'utf8').trimEnd();
        expect(scene_normalize(text)).toBe(golden);
      }
    });
  }
});
