// A pane's point budget over all its fragments (Potree's idea): the pane's splats draw at most
// `limit` points together, a uniform prefix of each fragment's drawn points (they are in random
// order, app/reassembly/decimate.ts) in proportion to its share, with the splats grown by √ of
// the reduction so the surface stays closed. The limit is the pane's budget at rest, and
// MOVING_POINTS while its camera moves (lighter frames), the budget again once the camera has
// stood still for MOVING_SETTLE_MS. Meshes draw all their triangles.
import type * as THREE from 'three';
import type { Pane, SplatRest } from './pane';

export const MOVING_POINTS = 60_000;
export const MOVING_SETTLE_MS = 180;

/** Shrinks the pane's shown splats to `limit` points together; the objects changed (none when
 * they fit). */
export function lighten(view: Pick<Pane, 'objects'>, limit: number): THREE.Points[] {
  const shown = [...view.objects.values()].filter((o): o is THREE.Points => o.visible && o.userData.rest !== undefined);
  const total = shown.reduce((n, o) => n + (o.userData.rest as SplatRest).count, 0);
  if (total <= limit) return [];
  const f = limit / total;
  for (const o of shown) {
    const rest = o.userData.rest as SplatRest;
    const count = Math.max(1, Math.floor(rest.count * f));
    set(o, count, Math.sqrt(rest.count / count));
  }
  return shown;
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

/** Points (splats or mesh vertices) the pane's shown objects draw. */
export function pointsDrawn(view: Pick<Pane, 'objects'>): number {
  let n = 0;
  for (const o of view.objects.values()) {
    if (!o.visible) continue;
    const count = o.geometry.getAttribute('position').count;
    n += o.userData.rest === undefined ? count : Math.min(count, o.geometry.drawRange.count);
  }
  return n;
}
