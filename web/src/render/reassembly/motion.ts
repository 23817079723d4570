// A pane's point budget over all its fragments (Potree's idea): the pane's splats draw at most
// `limit` points together, a uniform prefix of each fragment's drawn points (they are in random
// order, app/reassembly/decimate.ts), with the splats grown by √ of the reduction so the surface
// stays closed. Given the pane's camera, the limit is shared by what each fragment shows
// (view-budget.ts: none for a fragment outside the view, else in proportion to its screen area);
// without it, in proportion to the fragments' points. The limit is the pane's budget at rest, and
// MOVING_POINTS while its camera moves (lighter frames), the budget again once the camera has
// stood still for MOVING_SETTLE_MS. Meshes draw all their triangles.
import * as THREE from 'three';
import type { Pane, SplatRest } from './pane';
import { type BudgetView, viewBudget } from './view-budget';

export const MOVING_POINTS = 60_000;
export const MOVING_SETTLE_MS = 180;

/** Shrinks the pane's shown splats to `limit` points together; the objects changed (none when
 * they fit). With `sight`, the pane's camera (its view-projection matrix, column-major, and its
 * viewport in pixels), each splat's share follows its world bounding sphere's place in the view
 * (view-budget.ts), and a splat outside the view draws nothing even when all fit. */
export function lighten(view: Pick<Pane, 'objects'>, limit: number, sight?: BudgetView): THREE.Points[] {
  const shown = [...view.objects.values()].filter((o): o is THREE.Points => o.visible && o.userData.rest !== undefined);
  const rests = shown.map((o) => o.userData.rest as SplatRest);
  let counts: number[];
  if (sight) {
    counts = viewBudget(
      shown.map((o, k) => ({ ...worldSphere(o), points: rests[k].count })),
      sight,
      limit,
    );
  } else {
    const total = rests.reduce((n, r) => n + r.count, 0);
    if (total <= limit) return [];
    const f = limit / total;
    counts = rests.map((r) => Math.max(1, Math.floor(r.count * f)));
  }
  const changed: THREE.Points[] = [];
  shown.forEach((o, k) => {
    const rest = rests[k];
    const count = counts[k];
    if (count >= rest.count) return;
    set(o, count, count > 0 ? Math.sqrt(rest.count / count) : 1);
    changed.push(o);
  });
  return changed;
}

const sphere = new THREE.Sphere();
/** An object's bounding sphere in the world (its geometry's, placed by its world matrix). */
function worldSphere(o: THREE.Points): { center: [number, number, number]; radius: number } {
  const g = o.geometry;
  if (!g.boundingSphere) g.computeBoundingSphere();
  sphere.copy(g.boundingSphere as THREE.Sphere).applyMatrix4(o.matrixWorld);
  return { center: [sphere.center.x, sphere.center.y, sphere.center.z], radius: sphere.radius };
}

/** The pane camera's view-projection matrix (column-major) and its viewport, for `lighten`. */
export function sightOf(camera: THREE.Camera, width: number, height: number): BudgetView {
  const m = new THREE.Matrix4().multiplyMatrices(camera.projectionMatrix, camera.matrixWorldInverse);
  return { viewProjection: m.elements, width, height };
}

/** Back to what the splats draw at rest. */
export function atRest(o: THREE.Points): void {
  set(o, (o.userData.rest as SplatRest).count, 1);
}

function set(o: THREE.Points, count: number, grow: number): void {
  const rest = o.userData.rest as SplatRest;
  o.geometry.setDrawRange(0, count);
  const m = o.material as THREE.ShaderMaterial;
  m.uniforms.spacing.value = rest.spacing * grow;
  m.uniforms.radiusScale.value = rest.radiusScale * grow;
}

/** Points (splats or mesh vertices) each fragment shown in the pane draws (0 for one outside the
 * view), its roles together. */
export function drawnByFragment(view: Pick<Pane, 'objects'>): Record<string, number> {
  const out: Record<string, number> = {};
  for (const o of view.objects.values()) {
    if (!o.visible) continue;
    const id = String(o.userData.fragment);
    out[id] = (out[id] ?? 0) + drawnOf(o);
  }
  return out;
}

function drawnOf(o: THREE.Object3D & { geometry: THREE.BufferGeometry }): number {
  const count = o.geometry.getAttribute('position').count;
  return o.userData.rest === undefined ? count : Math.min(count, o.geometry.drawRange.count);
}

/** Points (splats or mesh vertices) the pane's shown objects draw. */
export function pointsDrawn(view: Pick<Pane, 'objects'>): number {
  let n = 0;
  for (const o of view.objects.values()) if (o.visible) n += drawnOf(o);
  return n;
}
