// The dependency rules of web/src (see README "Architecture"), checked by reading the
// import statements of every source file. Cheaper than a linter, and it cannot drift.
import { readdirSync, readFileSync } from 'node:fs';
import { dirname, join, relative, resolve, sep } from 'node:path';
import { fileURLToPath } from 'node:url';
import { describe, expect, it } from 'vitest';

const SRC = resolve(dirname(fileURLToPath(import.meta.url)), '../src');

function sources(dir: string): string[] {
  return readdirSync(dir, { withFileTypes: true }).flatMap((e) => {
    const p = join(dir, e.name);
    if (e.isDirectory()) return e.name === 'pkg' ? [] : sources(p);
    return /\.(ts|tsx|js|mjs)$/.test(e.name) ? [p] : [];
  });
}

/** Module specifiers of static imports, re-exports, dynamic imports and `new URL(…)` worker references. */
export function importsOf(code: string): string[] {
  const out: string[] = [];
  const patterns = [
    /\bimport\s+(?:type\s+)?(?:[\w*{}\s,]+?\s+from\s+)?['"]([^'"]+)['"]/g,
    /\bexport\s+(?:type\s+)?[\w*{}\s,]+?\s+from\s+['"]([^'"]+)['"]/g,
    /\bimport\s*\(\s*['"]([^'"]+)['"]\s*\)/g,
    /\bnew\s+URL\s*\(\s*['"]([^'"]+)['"]\s*,\s*import\.meta\.url/g,
  ];
  for (const re of patterns) for (const m of code.matchAll(re)) out.push(m[1]);
  return out;
}

/** The layer of a file or resolved import: 'app', 'engine', 'render', 'input', 'ui', 'pkg', or 'root'. */
function layerOf(absPath: string): string {
  const rel = relative(SRC, absPath).split(sep);
  if (rel[0] === 'engine' && rel[1] === 'pkg') return 'pkg';
  return rel.length > 1 ? rel[0] : 'root';
}

/** What each layer may import: other layers of ours, and packages. */
const RULES: Record<string, { layers: string[]; packages: string[] }> = {
  app: { layers: ['app'], packages: [] },
  engine: { layers: ['engine', 'app', 'pkg'], packages: [] },
  render: { layers: ['render', 'app'], packages: ['three'] },
  input: { layers: ['input', 'app'], packages: ['hammerjs'] },
  ui: { layers: ['ui', 'app'], packages: [] },
  share: { layers: ['share', 'app'], packages: [] },
  root: { layers: ['app', 'engine', 'render', 'input', 'ui', 'share', 'root'], packages: [] },
};

const files = sources(SRC);

describe('layering of web/src', () => {
  it('finds the source files and their imports', () => {
    expect(files.length).toBeGreaterThan(5);
    expect(importsOf("import * as THREE from 'three';\nimport type { A } from './a';")).toEqual(['three', './a']);
    expect(importsOf("const w = new Worker(new URL('./worker.ts', import.meta.url));")).toEqual(['./worker.ts']);
  });

  for (const file of files) {
    const layer = layerOf(file);
    const name = relative(SRC, file);
    it(`${name} (${layer}) imports only what its layer may`, () => {
      const rule = RULES[layer];
      expect(rule, `no rule for layer ${layer}`).toBeDefined();
      const code = readFileSync(file, 'utf8');
      for (const spec of importsOf(code)) {
        if (spec.startsWith('.')) {
          const target = layerOf(resolve(dirname(file), spec));
          expect(rule.layers, `${name} imports ${spec} (layer ${target})`).toContain(target);
        } else {
          const pkg = spec.startsWith('@') ? spec.split('/').slice(0, 2).join('/') : spec.split('/')[0];
          expect(rule.packages, `${name} imports package ${spec}`).toContain(pkg);
        }
      }
      if (layer === 'app') {
        // No DOM in the headless core: not even a global reference.
        expect(code, `${name} uses the DOM`).not.toMatch(/\b(document|window|navigator|HTMLElement|requestAnimationFrame)\b/);
      }
    });
  }
});
