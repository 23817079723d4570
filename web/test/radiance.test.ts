// Radiance Scaling's setting (app/radiance.ts) through both pages' reducers: on, strength and
// mode change alone, a strength out of range is clamped, NaN and unknown modes are ignored, and
// a change that changes nothing keeps the state object (no redraw).
import { describe, expect, it } from 'vitest';
import { reduce } from '../src/app/analysis/commands';
import { initialState } from '../src/app/analysis/state';
import { reduceReassembly } from '../src/app/reassembly/commands';
import { initialReassembly } from '../src/app/reassembly/state';
import { RADIANCE_STRENGTH_DEFAULT, RADIANCE_STRENGTH_MAX } from '../src/app/radiance';

describe('Radiance Scaling setting', () => {
  it('starts off, in object space, at the default strength, on both pages', () => {
    const want = { on: false, strength: RADIANCE_STRENGTH_DEFAULT, mode: 'object' };
    expect(initialState().radianceScaling).toEqual(want);
    expect(initialReassembly().radianceScaling).toEqual(want);
  });

  it('changes what is given and keeps the rest (analysis page)', () => {
    let s = reduce(initialState(), { type: 'view/radiance', on: true });
    expect(s.radianceScaling).toEqual({ on: true, strength: RADIANCE_STRENGTH_DEFAULT, mode: 'object' });
    s = reduce(s, { type: 'view/radiance', mode: 'screen', strength: 2 });
    expect(s.radianceScaling).toEqual({ on: true, strength: 2, mode: 'screen' });
    expect(reduce(s, { type: 'view/radiance', strength: 99 }).radianceScaling.strength).toBe(RADIANCE_STRENGTH_MAX);
    expect(reduce(s, { type: 'view/radiance', strength: -1 }).radianceScaling.strength).toBe(0);
  });

  it('ignores NaN strengths and unknown modes, and keeps the state when nothing changes (reassembly page)', () => {
    const s = reduceReassembly(initialReassembly(), { type: 'view/radiance', on: true, strength: 1.5 });
    expect(s.radianceScaling).toEqual({ on: true, strength: 1.5, mode: 'object' });
    expect(reduceReassembly(s, { type: 'view/radiance', strength: Number.NaN })).toBe(s);
    expect(reduceReassembly(s, { type: 'view/radiance', mode: 'sideways' as never })).toBe(s);
    expect(reduceReassembly(s, { type: 'view/radiance', on: true, strength: 1.5, mode: 'object' })).toBe(s);
  });
});
