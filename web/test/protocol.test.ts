import { describe, expect, it } from 'vitest';
import { profileRows } from '../src/analysis/controller';
import { FULL_FIELDS, transferables } from '../src/engine/analysis/protocol';

describe('engine protocol', () => {
  it('lists each typed array buffer of a message once, for transfer', () => {
    const positions = new Float64Array(6);
    const scales = new Float64Array([0.1, 0.2]);
    const msg = { id: 1, type: 'init' as const, positions, normals: positions, scales };
    expect(transferables(msg)).toEqual([positions.buffer, scales.buffer]);
    expect(transferables({ id: 2, type: 'version' })).toEqual([]);
  });

  it('turns full profile rows into JSON rows with nulls for undefined fits', () => {
    expect(FULL_FIELDS.length).toBe(14);
    const rows = new Float64Array(28);
    rows.set([0.001, 0, 0, 1, 2, 0.99, 0, 0, 0, 0, 0, 0.5, 40, 0], 0);
    rows.set([NaN, NaN, NaN, NaN, NaN, NaN, NaN, NaN, NaN, NaN, NaN, NaN, 2, 2], 14);
    const out = profileRows({
      scales: new Float64Array([0.1, 0.2]),
      rows,
      mu: new Float64Array(2),
      feature: 0,
      pertinentIndices: new Uint32Array(0),
      pertinentMu: new Float64Array(0),
    });
    expect(out[0]).toEqual({ t: 0.1, tau: 0.001, kappa: 2, phi: 0.99, v: 0.5, eta: [0, 0, 1], status: 'stable' });
    expect(out[1]).toEqual({ t: 0.2, tau: null, kappa: null, phi: null, v: null, eta: null, status: 'undefined' });
    expect(JSON.parse(JSON.stringify(out))).toEqual(out);
  });
});
