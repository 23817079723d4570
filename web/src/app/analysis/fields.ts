// The colourings of the analysis view: which engine field each one shows, its palette and how
// its legend range is chosen. Pure data and functions (no DOM, no three.js).
import { quantile } from '../quantile';
import type { ColorBy } from './state';

export interface FieldSpec {
  colorBy: ColorBy;
  label: string;
  /** The engine's stored field index (0 τ/t, 1 tκ, 2 φ, 3 v), or 'f_v', or null (no values). */
  source: 0 | 1 | 2 | 3 | 'f_v' | null;
  palette: 'diverging' | 'sequential' | 'none';
  /** True when the values depend on the scale slider. */
  perScale: boolean;
}

export const FIELDS: readonly FieldSpec[] = [
  { colorBy: 'kappa_t', label: 'κ·t (curvature × scale)', source: 1, palette: 'diverging', perScale: true },
  { colorBy: 'v', label: 'v (geometric variation)', source: 3, palette: 'sequential', perScale: true },
  { colorBy: 'phi', label: 'φ (fitness)', source: 2, palette: 'sequential', perScale: true },
  { colorBy: 'tau_t', label: 'τ/t (offset / scale)', source: 0, palette: 'diverging', perScale: true },
  { colorBy: 'f_v', label: 'f_v (pertinence, ∫ tanh v d ln t)', source: 'f_v', palette: 'sequential', perScale: false },
  { colorBy: 'shading', label: 'shading (normals)', source: null, palette: 'none', perScale: false },
  { colorBy: 'scan', label: 'scan colours', source: null, palette: 'none', perScale: false },
];

export function fieldSpec(c: ColorBy): FieldSpec {
  return FIELDS.find((f) => f.colorBy === c) ?? FIELDS[0];
}

/** The key of the values a colouring needs (the scene caches one field array under it). */
export function fieldKey(c: ColorBy, scaleIndex: number): string {
  const f = fieldSpec(c);
  return f.perScale ? `${c}@${scaleIndex}` : c;
}

/** Values a legend range or an auto threshold is read from, at most (a fixed stride). */
export const QUANTILE_SAMPLE = 20000;

/** The legend range of a field's values: symmetric around 0 (98% of |x|) for diverging
 * palettes, the 1%–99% quantiles for sequential ones. */
export function legendRange(values: ArrayLike<number>, palette: FieldSpec['palette']): { min: number; max: number } {
  if (palette === 'diverging') {
    const stride = Math.max(1, Math.floor(values.length / QUANTILE_SAMPLE));
    const abs: number[] = [];
    for (let i = 0; i < values.length; i += stride) {
      const v = values[i];
      if (Number.isFinite(v)) abs.push(Math.abs(v));
    }
    const m = quantile(abs, 0.98);
    const r = Number.isFinite(m) && m > 0 ? m : 1;
    return { min: -r, max: r };
  }
  if (palette === 'sequential') {
    const lo = quantile(values, 0.01, QUANTILE_SAMPLE);
    const hi = quantile(values, 0.99, QUANTILE_SAMPLE);
    if (!Number.isFinite(lo) || !Number.isFinite(hi)) return { min: 0, max: 1 };
    return hi > lo ? { min: lo, max: hi } : { min: lo, max: lo + 1 };
  }
  return { min: 0, max: 1 };
}
