// The reassembly page's similarity query: D from scale-free rows, the threshold and the mask.
import { describe, expect, it } from 'vitest';
import { descriptorOf, dissimilarityFrom, similarMask, similarScales, similarThreshold, scaleFree } from '../src/app/reassembly/similar';

describe('similarity across fragments', () => {
  it('computes D like gls_core::similarity (box prior, undefined scales left out)', () => {
    const scales = similarScales(2);
    expect(scales[1]).toBe(2);
    expect(scales[0] * scales[2]).toBeCloseTo(4, 12);
    // rows: per point, per scale: tau, kappa, phi, v
    const rows = new Float64Array([
      // point 0
      0.2, 0.5, 0.1, 0, 0.2, 0.5, 0.1, 0, 0.2, 0.5, 0.1, 0,
      // point 1: the same τ, κ, φ → same as point 0
      0.2, 0.5, 0.1, 0, 0.2, 0.5, 0.1, 0, 0.2, 0.5, 0.1, 0,
      // point 2: κ differs by 1 at every scale; its first scale undefined
      NaN, NaN, NaN, NaN, 0.2, 1.5, 0.1, 0, 0.2, 1.5, 0.1, 0,
      // point 3: undefined everywhere
      NaN, NaN, NaN, NaN, NaN, NaN, NaN, NaN, NaN, NaN, NaN, NaN,
    ]);
    const table = scaleFree(rows, scales);
    expect(table[0]).toBeCloseTo(0.2 / scales[0], 6);
    expect(table[1]).toBeCloseTo(0.5 * scales[0], 6);
    const d = dissimilarityFrom(descriptorOf(table, 3, 0), table, 3);
    expect(d[0]).toBe(0);
    expect(d[1]).toBe(0);
    // (t κ difference)² averaged over the two defined scales
    expect(d[2]).toBeCloseTo((scales[1] ** 2 + scales[2] ** 2) / 2, 5);
    expect(d[3]).toBeNaN();
  });

  it('thresholds at a quantile over both fragments, NaN never similar', () => {
    const a = new Float32Array([0, 1, 2, 3, NaN]);
    const b = new Float32Array([4, 5, 6, 7, 8, 9]);
    const t = similarThreshold([a, b], 0.2);
    expect(t).toBe(1);
    expect(similarMask(a, t)).toEqual({ mask: new Uint8Array([1, 1, 0, 0, 0]), count: 2 });
    expect(similarMask(b, t).count).toBe(0);
    expect(similarThreshold([new Float32Array([NaN])])).toBeNaN();
  });
});
