// The reassembly page's similarity query across fragments (GLS aid): the multi-scale
// dissimilarity D of gls_core::similarity (thesis Eq. 4.10–4.11), with the box prior over a few
// scales around the curvature slider's, from one pressed point to every point of the fragments
// in both panes; the closest SIMILAR_FRACTION of them are highlighted. Pure functions; the
// aligner worker evaluates the descriptors with gls-wasm's Analyzer.
import { quantile } from '../quantile';
import type { Side } from './state';

/** The share of the panes' points highlighted as similar (the D quantile used as threshold). */
export const SIMILAR_FRACTION = 0.03;

/** The scales of the query: the curvature scale t and its neighbours t/√2, t·√2. */
export function similarScales(t: number): number[] {
  return [t / Math.SQRT2, t, t * Math.SQRT2];
}

/**
 * Scale-free fields `(τ/t, tκ, φ)` from Analyzer.evaluate_range rows (point-major, one row of
 * `τ, κ, φ, v` per scale): n × S × 3 values, NaN where the fit is undefined.
 */
export function scaleFree(rows: ArrayLike<number>, scales: number[]): Float32Array {
  const s = scales.length;
  const n = rows.length / (4 * s);
  const out = new Float32Array(n * s * 3);
  for (let i = 0; i < n; i++)
    for (let k = 0; k < s; k++) {
      const r = 4 * (i * s + k);
      const o = 3 * (i * s + k);
      const t = scales[k];
      out[o] = rows[r] / t;
      out[o + 1] = rows[r + 1] * t;
      out[o + 2] = rows[r + 2];
    }
  return out;
}

/** One point's S × 3 scale-free fields. */
export function descriptorOf(table: Float32Array, scales: number, point: number): Float32Array {
  return table.slice(point * scales * 3, (point + 1) * scales * 3);
}

/**
 * D from the query's fields to every point of a table (box prior over every scale, 1/S each):
 * scales where either fit is undefined are left out and the prior renormalised over the rest;
 * NaN when none remains (never similar) — as gls_core::similarity::dissimilarity.
 */
export function dissimilarityFrom(query: Float32Array, table: Float32Array, scales: number): Float32Array {
  const n = table.length / (3 * scales);
  const out = new Float32Array(n);
  for (let i = 0; i < n; i++) {
    let sum = 0;
    let m = 0;
    for (let k = 0; k < scales; k++) {
      const o = 3 * (i * scales + k);
      const q = 3 * k;
      const d = (table[o] - query[q]) ** 2 + (table[o + 1] - query[q + 1]) ** 2 + (table[o + 2] - query[q + 2]) ** 2;
      if (Number.isFinite(d)) {
        sum += d;
        m++;
      }
    }
    out[i] = m > 0 ? sum / m : NaN;
  }
  return out;
}

/** The threshold on D: the `fraction` quantile of the finite values of all lists (NaN if none). */
export function similarThreshold(lists: Float32Array[], fraction = SIMILAR_FRACTION): number {
  const all: number[] = [];
  for (const l of lists) for (const v of l) if (Number.isFinite(v)) all.push(v);
  return quantile(all, fraction);
}

/** 1 where D ≤ threshold (0 where NaN), and how many. */
export function similarMask(d: Float32Array, threshold: number): { mask: Uint8Array; count: number } {
  const mask = new Uint8Array(d.length);
  let count = 0;
  for (let i = 0; i < d.length; i++)
    if (d[i] <= threshold) {
      mask[i] = 1;
      count++;
    }
  return { mask, count };
}

/** A similarity query from a pressed point: computing, then how many points are highlighted per pane. */
export interface SimilarQuery {
  pane: Side;
  fragment: string;
  point: number;
  status: 'computing' | 'done' | 'failed';
  /** Highlighted points in each pane (null until done). */
  count: Record<Side, number> | null;
  /** The threshold on D (the SIMILAR_FRACTION quantile), null until done. */
  threshold: number | null;
  /** Time in the worker (descriptors of the fragments not yet evaluated at these scales, then D), null until done. */
  ms: number | null;
}
