// The colour maps: one table of stops per map, the only definition of their colours. The
// analysis renderer's per-point colours (`colorOf`), the legend's CSS gradient (`cssGradient`)
// and the reassembly shader (render/colormap-glsl.ts generates its GLSL function from these
// stops) all read them, so every view shows the same colours. RGB in [0, 1].

export type Rgb = [number, number, number];

/** Orange (concave, κ < 0) – light grey (0) – blue (convex, κ > 0), as in the thesis. */
export const DIVERGING_STOPS: readonly Rgb[] = [
  [0.85, 0.33, 0.02],
  [0.97, 0.63, 0.27],
  [0.93, 0.93, 0.93],
  [0.45, 0.68, 0.92],
  [0.1, 0.32, 0.75],
];

/** Dark violet – teal – yellow (viridis-like). */
export const SEQUENTIAL_STOPS: readonly Rgb[] = [
  [0.27, 0.0, 0.33],
  [0.23, 0.32, 0.55],
  [0.13, 0.57, 0.55],
  [0.37, 0.79, 0.38],
  [0.99, 0.91, 0.14],
];

/** Colour of undefined values (no fit there). */
export const UNDEFINED_RGB: Rgb = [0.35, 0.35, 0.38];
/** Highlighted points of a similarity query, and the query point. */
export const HIGHLIGHT_RGB: Rgb = [0.2, 0.95, 0.35];
export const QUERY_POINT_RGB: Rgb = [1.0, 0.15, 0.15];

function interpolate(stops: readonly Rgb[], x: number, out: Rgb): Rgb {
  const u = Math.min(1, Math.max(0, x)) * (stops.length - 1);
  const k = Math.min(stops.length - 2, Math.floor(u));
  const f = u - k;
  const a = stops[k];
  const b = stops[k + 1];
  out[0] = a[0] + f * (b[0] - a[0]);
  out[1] = a[1] + f * (b[1] - a[1]);
  out[2] = a[2] + f * (b[2] - a[2]);
  return out;
}

/** `value` mapped with the legend range [min, max] (diverging: min = -max, 0 in the middle). */
export function colorOf(value: number, min: number, max: number, palette: 'diverging' | 'sequential', out: Rgb = [0, 0, 0]): Rgb {
  if (!Number.isFinite(value)) {
    out[0] = UNDEFINED_RGB[0];
    out[1] = UNDEFINED_RGB[1];
    out[2] = UNDEFINED_RGB[2];
    return out;
  }
  const x = max > min ? (value - min) / (max - min) : 0.5;
  return interpolate(palette === 'diverging' ? DIVERGING_STOPS : SEQUENTIAL_STOPS, x, out);
}

/** A CSS linear-gradient of a palette (left = min, right = max). */
export function cssGradient(palette: 'diverging' | 'sequential'): string {
  const stops = palette === 'diverging' ? DIVERGING_STOPS : SEQUENTIAL_STOPS;
  const css = stops.map((c, i) => `rgb(${c.map((v) => Math.round(v * 255)).join(',')}) ${Math.round((100 * i) / (stops.length - 1))}%`);
  return `linear-gradient(to right, ${css.join(', ')})`;
}
