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
function importsOf(code: string): string[] {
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

/** The layers: one folder each under src/; everything else (main.ts, test-api.ts and the page
 * folders analysis/ and reassembly/ at the root) is the composition root, 'root'. */
const LAYERS = ['app', 'engine', 'render', 'input', 'ui', 'share'];
/** The page folders: inside each layer (app/analysis/, render/reassembly/, …) and at the root. */
const PAGES = ['analysis', 'reassembly', 'prop'];

interface Place {
  /** 'app', 'engine', 'render', 'input', 'ui', 'share', 'pkg' (the wasm package) or 'root'. */
  layer: string;
  /** 'analysis' or 'reassembly' inside a page folder, null for the layer's shared code. */
  page: string | null;
}

/** Where a file or a resolved import lies: its layer and its page folder. */
function placeOf(absPath: string): Place {
  const rel = relative(SRC, absPath).split(sep);
  if (rel[0] === 'engine' && rel[1] === 'pkg') return { layer: 'pkg', page: null };
  if (rel.length > 1 && LAYERS.includes(rel[0])) return { layer: rel[0], page: rel.length > 2 && PAGES.includes(rel[1]) ? rel[1] : null };
  if (rel.length > 1) return { layer: PAGES.includes(rel[0]) ? 'root' : rel[0], page: PAGES.includes(rel[0]) ? rel[0] : null };
  return { layer: 'root', page: null };
}

/** What each layer may import: other layers of ours, and packages. */
const RULES: Record<string, { layers: string[]; packages: string[] }> = {
  app: { layers: ['app'], packages: [] },
  engine: { layers: ['engine', 'app', 'pkg'], packages: [] },
  render: { layers: ['render', 'app'], packages: ['three'] },
  input: { layers: ['input', 'app'], packages: ['hammerjs'] },
  ui: { layers: ['ui', 'app'], packages: [] },
  share: { layers: ['share', 'app'], packages: ['@noble/hashes'] },
  root: { layers: ['app', 'engine', 'render', 'input', 'ui', 'share', 'root'], packages: [] },
};

/**
 * The page rule, in every layer: a page folder imports its own page's folders and shared code
 * (a layer's root), never the other page's. Shared code imports no page folder, except the
 * composition root's shared files: main.ts picks a page and loads it, and test-api.ts types
 * `window.pharos` as either page's.
 */
const SHARED_MAY_IMPORT_PAGES = ['main.ts', 'test-api.ts'];

function pageAllows(from: Place, name: string, to: Place): boolean {
  if (to.page === null) return true;
  if (from.page !== null) return from.page === to.page;
  return SHARED_MAY_IMPORT_PAGES.includes(name);
}

const files = sources(SRC);

describe('layering of web/src', () => {
  it('finds the source files and their imports', () => {
    expect(files.length).toBeGreaterThan(5);
    expect(importsOf("import * as THREE from 'three';\nimport type { A } from './a';")).toEqual(['three', './a']);
    expect(importsOf("const w = new Worker(new URL('./worker.ts', import.meta.url));")).toEqual(['./worker.ts']);
  });

  it('places files in layers and page folders', () => {
    const at = (p: string) => placeOf(join(SRC, p));
    expect(at('app/store.ts')).toEqual({ layer: 'app', page: null });
    expect(at('app/reassembly/state.ts')).toEqual({ layer: 'app', page: 'reassembly' });
    expect(at('render/analysis/renderer.ts')).toEqual({ layer: 'render', page: 'analysis' });
    expect(at('engine/pkg/gls_wasm.js')).toEqual({ layer: 'pkg', page: null });
    expect(at('analysis/main.ts')).toEqual({ layer: 'root', page: 'analysis' });
    expect(at('main.ts')).toEqual({ layer: 'root', page: null });
    expect(at('elsewhere/x.ts')).toEqual({ layer: 'elsewhere', page: null });
    expect(pageAllows({ layer: 'ui', page: 'analysis' }, 'ui/analysis/x.ts', { layer: 'app', page: 'reassembly' })).toBe(false);
    expect(pageAllows({ layer: 'ui', page: null }, 'ui/dom.ts', { layer: 'app', page: 'analysis' })).toBe(false);
    expect(pageAllows({ layer: 'ui', page: 'analysis' }, 'ui/analysis/x.ts', { layer: 'ui', page: null })).toBe(true);
  });

  for (const file of files) {
    const from = placeOf(file);
    const layer = from.layer;
    const name = relative(SRC, file).split(sep).join('/');
    it(`${name} (${layer}${from.page ? `, ${from.page}` : ''}) imports only what its layer and page may`, () => {
      const rule = RULES[layer];
      expect(rule, `no rule for layer ${layer}`).toBeDefined();
      const code = readFileSync(file, 'utf8');
      for (const spec of importsOf(code)) {
        if (spec.startsWith('.')) {
          const to = placeOf(resolve(dirname(file), spec));
          expect(rule.layers, `${name} imports ${spec} (layer ${to.layer})`).toContain(to.layer);
          expect(pageAllows(from, name, to), `${name} imports ${spec} (page ${to.page})`).toBe(true);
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
