// View-dependent point budgets (render/reassembly/view-budget.ts): a fragment outside the view
// gets nothing, the others a share by their screen area, each at most its points, what one cannot
// take going to the others; never more than the budget in all, all of it when enough is visible.
// And the pane budget with the camera (motion.ts `lighten` with a sight).
import * as THREE from 'three';
import { describe, expect, it } from 'vitest';
import { atRest, drawnByFragment, lighten, pointsDrawn, sightOf } from '../src/render/reassembly/motion';
import type { Surface } from '../src/render/reassembly/pane';
import { type BudgetSphere, type BudgetView, screenArea, shareBudget, viewBudget } from '../src/render/reassembly/view-budget';

const W = 800;
const H = 600;

/** A camera at (0, 0, 10) looking down −z, 40° vertical field of view. */
function camera(): THREE.PerspectiveCamera {
  const c = new THREE.PerspectiveCamera(40, W / H, 0.1, 100);
  c.position.set(0, 0, 10);
  c.lookAt(0, 0, 0);
  c.updateProjectionMatrix();
  c.updateMatrixWorld();
  return c;
}

function view(c = camera()): BudgetView {
  return sightOf(c, W, H);
}

const sphere = (x: number, y: number, z: number, radius: number, points: number): BudgetSphere => ({ center: [x, y, z], radius, points });
const sum = (v: number[]) => v.reduce((a, b) => a + b, 0);

describe('view-dependent point budget', () => {
  it('gives nothing to fragments wholly outside the view frustum (beside, behind, beyond the far plane)', () => {
    const v = view();
    const spheres = [sphere(0, 0, 0, 1, 100_000), sphere(40, 0, 0, 1, 100_000), sphere(0, 0, 20, 1, 100_000), sphere(0, 0, -200, 1, 100_000), sphere(0, -30, 0, 1, 100_000)];
    const counts = viewBudget(spheres, v, 50_000);
    expect(counts).toEqual([50_000, 0, 0, 0, 0]);
    expect(screenArea(spheres[1], v)).toBe(0);
    // partly in the view: some of it shows, it gets points
    const edge = sphere(5.5, 0, 0, 1, 100_000);
    expect(screenArea(edge, v)).toBeGreaterThan(0);
    expect(screenArea(edge, v)).toBeLessThan(screenArea(sphere(0, 0, 0, 1, 1), v));
    expect(viewBudget([edge], v, 1000)).toEqual([1000]);
  });

  it('never gives more than the budget, and all of it when enough points are visible', () => {
    const v = view();
    for (const budget of [0, 1, 7, 999, 60_000, 300_000]) {
      const spheres = Array.from({ length: 30 }, (_, k) => sphere(((k % 6) - 2.5) * 1.5, (Math.floor(k / 6) - 2) * 1.5, -k * 0.7, 0.2 + 0.05 * k, 1000 + 997 * k));
      const counts = viewBudget(spheres, v, budget);
      const visible = spheres.filter((s) => screenArea(s, v) > 0).reduce((n, s) => n + s.points, 0);
      expect(counts.every((c) => Number.isInteger(c) && c >= 0)).toBe(true);
      expect(sum(counts)).toBeLessThanOrEqual(budget);
      expect(sum(counts)).toBe(Math.min(budget, visible));
    }
  });

  it('gives a nearer fragment of equal size more points than a farther one, in proportion to their screen areas', () => {
    const v = view();
    const near = sphere(-1, 0, 4, 1, 1_000_000);
    const far = sphere(1, 0, -10, 1, 1_000_000);
    const [n, f] = viewBudget([near, far], v, 100_000);
    expect(n).toBeGreaterThan(f);
    expect(n + f).toBe(100_000);
    expect(n / f).toBeCloseTo(screenArea(near, v) / screenArea(far, v), 2);
    // a larger one at the same distance too
    const [big, small] = viewBudget([sphere(-2, 0, 0, 1.5, 1_000_000), sphere(2, 0, 0, 0.5, 1_000_000)], v, 100_000);
    expect(big).toBeGreaterThan(small);
  });

  it("never gives a fragment more than its points, and redistributes what it cannot take", () => {
    const v = view();
    // the near one covers the most but has few points: the far ones take the rest
    const spheres = [sphere(0, 0, 5, 1.5, 2000), sphere(-2, 0, -5, 1, 500_000), sphere(2, 0, -5, 1, 500_000)];
    const counts = viewBudget(spheres, v, 100_000);
    expect(counts[0]).toBe(2000);
    expect(counts[1] + counts[2]).toBe(98_000);
    expect(Math.abs(counts[1] - counts[2])).toBeLessThanOrEqual(1);
    // chains of caps: each capped one passes its leftover on
    expect(shareBudget([1, 1, 1, 1], [10, 20, 1000, 1000], 1000)).toEqual([10, 20, 485, 485]);
    expect(shareBudget([1, 1, 0], [10, 20, 1000], 1000)).toEqual([10, 20, 0]);
    expect(shareBudget([3, 1], [1_000_000, 1_000_000], 10)).toEqual([8, 2]);
    for (const c of viewBudget(spheres, v, 10_000_000)) expect(c).toBeLessThanOrEqual(500_000);
  });

  it('gives the whole view to a fragment the camera is inside', () => {
    const v = view();
    expect(screenArea(sphere(0, 0, 10, 2, 1), v)).toBe(W * H);
    expect(viewBudget([sphere(0, 0, 10, 2, 100_000), sphere(0, 0, 0, 0.01, 100_000)], v, 10_000)[0]).toBeGreaterThan(9_000);
  });
});

function splats(count: number, x: number, id: string): THREE.Points {
  const g = new THREE.BufferGeometry();
  g.setAttribute('position', new THREE.BufferAttribute(new Float32Array(3 * count), 3));
  g.setDrawRange(0, count);
  g.boundingSphere = new THREE.Sphere(new THREE.Vector3(0, 0, 0), 1);
  const m = new THREE.ShaderMaterial({ uniforms: { spacing: { value: 2 }, radiusScale: { value: 1 } } });
  const o = new THREE.Points(g, m);
  o.position.set(x, 0, 0);
  o.updateMatrixWorld();
  o.userData.rest = { count, spacing: 2, radiusScale: 1 };
  o.userData.fragment = id;
  return o;
}

describe('pane point budget with the camera', () => {
  it('draws nothing of a fragment outside the view, gives its share to the visible ones, and restores them', () => {
    const inView = splats(300_000, 0, 'a');
    const alsoInView = splats(100_000, 2, 'b');
    const outside = splats(200_000, 50, 'c');
    const v = { objects: new Map<string, Surface>([['a', inView], ['b', alsoInView], ['c', outside]]) };
    const changed = lighten(v, 60_000, view());
    expect(changed).toContain(outside);
    expect(outside.geometry.drawRange.count).toBe(0);
    // equal screen areas (nearly: b is off-centre), equal shares, within the limit
    const [a, b] = [inView.geometry.drawRange.count, alsoInView.geometry.drawRange.count];
    expect(a + b).toBe(60_000);
    expect(Math.abs(a - b)).toBeLessThan(3000);
    expect(drawnByFragment(v)).toEqual({ a, b, c: 0 });
    expect(pointsDrawn(v)).toBe(60_000);
    expect((inView.material as THREE.ShaderMaterial).uniforms.radiusScale.value).toBeCloseTo(Math.sqrt(300_000 / a), 12);
    for (const o of changed) atRest(o);
    expect(pointsDrawn(v)).toBe(600_000);
    // all fit: only the one outside is cut
    expect(lighten(v, 1_000_000, view())).toEqual([outside]);
    expect(drawnByFragment(v)).toEqual({ a: 300_000, b: 100_000, c: 0 });
  });
});
