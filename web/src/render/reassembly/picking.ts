// Picking in a pane: the first splat along the ray through a page position, among the pane's
// shown objects, with a hit radius of a few pixels or most of a point spacing; on a mesh, the
// nearest corner of the first triangle hit.
import * as THREE from 'three';
import { FOV_DEG, viewRadius } from '../../app/reassembly/camera';
import type { ReassemblyState } from '../../app/reassembly/state';
import type { FragmentData } from './fragments';
import type { Pane } from './pane';

const raycaster = new THREE.Raycaster();
const ndc = new THREE.Vector2();

/** The first splat along the ray through a page position (null outside the pane or on the background). */
export function rayHit(view: Pane, s: ReassemblyState, fragments: Map<string, FragmentData>, clientX: number, clientY: number): THREE.Intersection | null {
  const rect = view.element.getBoundingClientRect();
  if (clientX < rect.left || clientX > rect.right || clientY < rect.top || clientY > rect.bottom) return null;
  ndc.set(((clientX - rect.left) / rect.width) * 2 - 1, -((clientY - rect.top) / rect.height) * 2 + 1);
  raycaster.setFromCamera(ndc, view.camera);
  const cam = s.cameras[view.name];
  const worldPerPx = (2 * cam.distance * viewRadius(s, view.name) * Math.tan((FOV_DEG * Math.PI) / 360)) / Math.max(rect.height, 1);
  const shown = [...view.objects.values()].filter((o) => o.visible);
  let best: THREE.Intersection | null = null;
  for (const o of shown) {
    const spacing = fragments.get(o.userData.fragment as string)?.spacing ?? 0;
    raycaster.params.Points = { threshold: Math.max(3 * worldPerPx, 0.75 * spacing) };
    const hits = raycaster.intersectObject(o, false);
    if (hits.length > 0 && (!best || hits[0].distance < best.distance)) best = hits[0];
  }
  // a mesh's triangle names its corner nearest the hit: picks name points, as on splats
  if (best?.face) best.index = nearestCorner(best.object as THREE.Mesh, best.face, best.point);
  return best;
}

const corner = new THREE.Vector3();
function nearestCorner(mesh: THREE.Mesh, face: THREE.Face, hit: THREE.Vector3): number {
  const p = mesh.geometry.getAttribute('position');
  let best = face.a;
  let bestD = Infinity;
  for (const i of [face.a, face.b, face.c]) {
    const d = corner.fromBufferAttribute(p, i).applyMatrix4(mesh.matrixWorld).distanceToSquared(hit);
    if (d < bestD) {
      bestD = d;
      best = i;
    }
  }
  return best;
}
