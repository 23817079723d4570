// A pane's point budget over its fragments (render/reassembly/motion.ts): the shown splats are
// cut to the limit together, each in proportion to its share, its splats grown by √ of its
// reduction, and put back as they were; meshes and hidden objects are left alone.
import * as THREE from 'three';
import { describe, expect, it } from 'vitest';
import { atRest, lighten, pointsDrawn } from '../src/render/reassembly/motion';
import type { Surface } from '../src/render/reassembly/pane';

function splats(count: number, visible = true): THREE.Points {
  const g = new THREE.BufferGeometry();
  g.setAttribute('position', new THREE.BufferAttribute(new Float32Array(3 * count), 3));
  g.setDrawRange(0, count);
  const m = new THREE.ShaderMaterial({ uniforms: { spacing: { value: 2 }, radiusScale: { value: 1 } } });
  const o = new THREE.Points(g, m);
  o.userData.rest = { count, spacing: 2, radiusScale: 1 };
  o.visible = visible;
  return o;
}

describe('pane point budget', () => {
  it('cuts the shown splats to the limit in proportion, grows them, and restores them', () => {
    const a = splats(300_000);
    const b = splats(100_000);
    const hidden = splats(500_000, false);
    const mesh = new THREE.Mesh(new THREE.BufferGeometry().setAttribute('position', new THREE.BufferAttribute(new Float32Array(3 * 1000), 3)));
    const view = { objects: new Map<string, Surface>([['a', a], ['b', b], ['h', hidden], ['m', mesh]]) };
    expect(pointsDrawn(view)).toBe(401_000);
    const changed = lighten(view, 60_000);
    expect(changed).toEqual([a, b]);
    expect([a.geometry.drawRange.count, b.geometry.drawRange.count]).toEqual([45_000, 15_000]);
    expect(pointsDrawn(view)).toBe(61_000);
    const grow = Math.sqrt(300_000 / 45_000);
    expect((a.material as THREE.ShaderMaterial).uniforms.spacing.value).toBeCloseTo(2 * grow, 12);
    expect((a.material as THREE.ShaderMaterial).uniforms.radiusScale.value).toBeCloseTo(grow, 12);
    expect(hidden.geometry.drawRange.count).toBe(500_000);
    for (const o of changed) atRest(o);
    expect([a.geometry.drawRange.count, b.geometry.drawRange.count]).toEqual([300_000, 100_000]);
    expect((a.material as THREE.ShaderMaterial).uniforms.spacing.value).toBe(2);
    expect((b.material as THREE.ShaderMaterial).uniforms.radiusScale.value).toBe(1);
  });

  it('leaves splats that fit the limit as they are', () => {
    const a = splats(20_000);
    const view = { objects: new Map<string, Surface>([['a', a]]) };
    expect(lighten(view, 60_000)).toEqual([]);
    expect(a.geometry.drawRange.count).toBe(20_000);
  });
});
