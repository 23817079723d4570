// The GLSL colour map is generated from the same table as the legend: run the generated
// function (GLSL's mix and clamp, in JavaScript) and compare it with colorOf.
import { describe, expect, it } from 'vitest';
import { DIVERGING_STOPS, SEQUENTIAL_STOPS, colorOf, type Rgb } from '../src/app/colormap';
import { GLSL_DIVERGING, glslColormap } from '../src/render/colormap-glsl';

/** The generated function as JavaScript: `vec3` → array, `float` → let, mix and clamp as in GLSL. */
function runGlsl(source: string, name: string): (x: number) => Rgb {
  const js = source
    .replace(new RegExp(`vec3 ${name}\\(float x\\)`), `function ${name}(x)`)
    .replace(/\bfloat (\w+) =/g, 'let $1 =')
    .replace(/\bvec3\(/g, 'vec3(');
  const body = `const vec3 = (...c) => c; const clamp = (v, a, b) => Math.min(b, Math.max(a, v));
    const mix = (a, b, t) => a.map((v, i) => v + t * (b[i] - v)); ${js}; return ${name};`;
  return new Function(body)() as (x: number) => Rgb;
}

describe('colour maps', () => {
  for (const [label, stops, palette] of [
    ['diverging', DIVERGING_STOPS, 'diverging'],
    ['sequential', SEQUENTIAL_STOPS, 'sequential'],
  ] as const) {
    it(`the GLSL ${label} map shows the legend's colours`, () => {
      const glsl = runGlsl(glslColormap('colorMap', stops), 'colorMap');
      for (let i = -10; i <= 110; i++) {
        const x = i / 100;
        const want = colorOf(x, 0, 1, palette);
        const got = glsl(x);
        for (let c = 0; c < 3; c++) expect(got[c]).toBeCloseTo(want[c], 12);
      }
    });
  }

  it('colours κ·t in the reassembly shader as the analysis view does: ±range at the ends', () => {
    const fn = GLSL_DIVERGING.split('\nconst ')[0];
    const glsl = runGlsl(fn, 'divergingColor');
    const range = 0.3;
    for (const kt of [-1, -0.3, -0.1, 0, 0.05, 0.3, 2]) {
      const want = colorOf(kt, -range, range, 'diverging');
      const got = glsl(0.5 + 0.5 * Math.min(1, Math.max(-1, kt / range)));
      for (let c = 0; c < 3; c++) expect(got[c]).toBeCloseTo(want[c], 12);
    }
    expect(GLSL_DIVERGING).toContain('const vec3 UNDEFINED_COLOR = vec3(0.35, 0.35, 0.38);');
  });
});
