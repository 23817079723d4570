// The colour maps of app/colormap.ts as GLSL functions, generated from the same stop tables so
// that a shader and the legend (or the analysis view's per-point colours) show the same
// colours. A new colour map: add its stops in app/colormap.ts, then `glslColormap` it here.
import { DIVERGING_STOPS, UNDEFINED_RGB, type Rgb } from '../app/colormap';

/** A number as a GLSL float literal. */
function glslFloat(v: number): string {
  const s = String(v);
  return /[.e]/.test(s) ? s : `${s}.0`;
}

export function glslVec3(c: Rgb): string {
  return `vec3(${c.map(glslFloat).join(', ')})`;
}

/**
 * `vec3 name(float x)`: the colour of x in [0, 1] (clamped), linear between evenly spaced
 * stops: the same function as app/colormap.ts `colorOf` on the normalised value.
 */
export function glslColormap(name: string, stops: readonly Rgb[]): string {
  const n = stops.length;
  if (n < 2) throw new Error(`colour map ${name}: at least two stops`);
  const lines = [`vec3 ${name}(float x) {`, `  float u = clamp(x, 0.0, 1.0) * ${glslFloat(n - 1)};`];
  for (let k = 0; k < n - 2; k++) lines.push(`  if (u < ${glslFloat(k + 1)}) return mix(${glslVec3(stops[k])}, ${glslVec3(stops[k + 1])}, u - ${glslFloat(k)});`);
  lines.push(`  return mix(${glslVec3(stops[n - 2])}, ${glslVec3(stops[n - 1])}, u - ${glslFloat(n - 2)});`, '}');
  return lines.join('\n');
}

/** The diverging map (κ·t, τ/t: orange concave, grey 0, blue convex) and the undefined colour. */
export const GLSL_DIVERGING = `${glslColormap('divergingColor', DIVERGING_STOPS)}\nconst vec3 UNDEFINED_COLOR = ${glslVec3(UNDEFINED_RGB)};`;
