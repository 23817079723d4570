// Eye-dome lighting's setting through both pages' reducers: off at first, `view/eye-dome` turns
// it on and off without touching Radiance Scaling, a command that changes nothing keeps the state
// object (no redraw), and the analysis page's `state()` snapshot carries it as `eyeDome`.
import { describe, expect, it } from 'vitest';
import { createAnalysisStore, reduce } from '../src/app/analysis/commands';
import { initialState } from '../src/app/analysis/state';
import { reduceReassembly } from '../src/app/reassembly/commands';
import { initialReassembly } from '../src/app/reassembly/state';

describe('Eye-dome lighting setting', () => {
  it('starts off on both pages', () => {
    expect(initialState().eyeDome).toBe(false);
    expect(initialReassembly().eyeDome).toBe(false);
  });

  it('turns on and off, independently of Radiance Scaling (analysis page)', () => {
    const s0 = initialState();
    const s1 = reduce(s0, { type: 'view/eye-dome', on: true });
    expect(s1.eyeDome).toBe(true);
    expect(s1.radianceScaling).toBe(s0.radianceScaling);
    expect(s1.view).toBe(s0.view);
    const s2 = reduce(s1, { type: 'view/radiance', on: true, mode: 'screen' });
    expect(s2.eyeDome).toBe(true);
    const s3 = reduce(s2, { type: 'view/eye-dome', on: false });
    expect(s3.eyeDome).toBe(false);
    expect(s3.radianceScaling).toEqual({ ...s0.radianceScaling, on: true, mode: 'screen' });
  });

  it('keeps the state when nothing changes, on both pages', () => {
    const a = initialState();
    expect(reduce(a, { type: 'view/eye-dome', on: false })).toBe(a);
    const on = reduce(a, { type: 'view/eye-dome', on: true });
    expect(reduce(on, { type: 'view/eye-dome', on: true })).toBe(on);
    const r = initialReassembly();
    expect(reduceReassembly(r, { type: 'view/eye-dome', on: false })).toBe(r);
  });

  it('shows in the analysis page snapshot and survives loading new content', () => {
    const store = createAnalysisStore(initialState());
    expect(store.snapshot().eyeDome).toBe(false);
    store.dispatch({ type: 'view/eye-dome', on: true });
    expect(store.snapshot().eyeDome).toBe(true);
    store.dispatch({
      type: 'content/loaded',
      fragment: { id: 'f1', name: 'f1', source: 'demo', format: 'ply', count: 3, normals: 'exact', normalsNote: '', hasColors: false, center: [0, 0, 0], radius: 1, pose: { rotation: [0, 0, 0, 1], translation: [0, 0, 0] } },
    });
    expect(store.getState().eyeDome).toBe(true);
  });
});
