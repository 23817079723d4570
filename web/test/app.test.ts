import { describe, expect, it } from 'vitest';
import { reduce } from '../src/app/commands';
import { placeholderCloud } from '../src/app/placeholder';
import { pathFromRoute, routeFromPath } from '../src/app/routes';
import { initialState } from '../src/app/state';
import { createStore } from '../src/app/store';

describe('routes', () => {
  it('maps paths to routes and back', () => {
    expect(routeFromPath('/')).toBe('home');
    expect(routeFromPath('/analyze')).toBe('analyze');
    expect(routeFromPath('/analyze/')).toBe('analyze');
    expect(routeFromPath('/something-else')).toBe('home');
    expect(pathFromRoute('analyze')).toBe('/analyze');
    expect(routeFromPath(pathFromRoute('home'))).toBe('home');
  });
});

describe('commands', () => {
  it('clamps the orbit pitch and the zoom distance', () => {
    let s = initialState('home');
    s = reduce(s, { type: 'view/orbit', dYaw: 0.5, dPitch: 10 });
    expect(s.view.pitch).toBeLessThan(Math.PI / 2);
    expect(s.view.yaw).toBeCloseTo(1.1);
    expect(reduce(s, { type: 'view/zoom', factor: 1e9 }).view.distance).toBe(1.2);
    expect(reduce(s, { type: 'view/zoom', factor: -1 })).toBe(s);
    expect(reduce(s, { type: 'view/zoom', factor: Number.NaN })).toBe(s);
  });

  it('records the engine state', () => {
    const s = reduce(initialState('analyze'), { type: 'engine/ready', version: '0.1.0' });
    expect(s.engine).toEqual({ status: 'ready', version: '0.1.0', error: null });
    expect(reduce(s, { type: 'engine/failed', error: 'x' }).engine.status).toBe('error');
  });

  it('replaces a cloud added twice under one id', () => {
    const info = { id: 'a', source: 'test', dim: 3 as const, count: 1 };
    let s = reduce(initialState('home'), { type: 'cloud/added', cloud: info });
    s = reduce(s, { type: 'cloud/added', cloud: { ...info, count: 2 } });
    expect(s.clouds).toEqual([{ ...info, count: 2 }]);
  });
});

describe('store', () => {
  it('notifies listeners and hands out detached JSON snapshots', () => {
    const store = createStore(initialState('home'));
    const seen: number[] = [];
    const off = store.subscribe((s) => seen.push(s.frames));
    store.dispatch({ type: 'render/frame' });
    off();
    store.dispatch({ type: 'render/frame' });
    expect(seen).toEqual([1]);
    const snap = store.snapshot();
    expect(JSON.parse(JSON.stringify(snap))).toEqual(snap);
    snap.frames = 99;
    expect(store.getState().frames).toBe(2);
  });
});

describe('placeholder cloud', () => {
  it('has unit normals and points near the unit sphere', () => {
    const c = placeholderCloud(500);
    expect(c.info.count).toBe(500);
    expect(c.positions.length).toBe(1500);
    for (let i = 0; i < 500; i++) {
      const [nx, ny, nz] = c.normals.subarray(3 * i, 3 * i + 3);
      expect(Math.hypot(nx, ny, nz)).toBeCloseTo(1, 5);
      const [x, y, z] = c.positions.subarray(3 * i, 3 * i + 3);
      expect(Math.abs(Math.hypot(x, y, z) - 1)).toBeLessThan(0.09);
    }
  });
});
