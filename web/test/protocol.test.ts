import { describe, expect, it } from 'vitest';
import { transferables } from '../src/engine/protocol';

describe('engine protocol', () => {
  it('lists each typed array buffer of a message once, for transfer', () => {
    const positions = new Float64Array(6);
    const scales = new Float64Array([0.1, 0.2]);
    const msg = { id: 1, type: 'analyze' as const, positions, normals: positions, dim: 3 as const, scales };
    expect(transferables(msg)).toEqual([positions.buffer, scales.buffer]);
    expect(transferables({ id: 2, type: 'version' })).toEqual([]);
  });
});
