// Picking in a pane: the first splat along the ray through a page position, among the pane's
// shown objects, with a hit radius of a few pixels or most of a point spacing; on a mesh, the
// nearest corner of the first triangle hit. And the brush of "Mark skin": the visible points
// near a stroke's segment.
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

/** Cells of the brush's depth test, CSS pixels. */
const BRUSH_CELL_PX = 3;
/** The brush takes the points whose normal is within about 78° of the direction to the camera, */
const BRUSH_FACING = 0.2;
/** and within 60° of the normal of the surface under the stroke (a patch, not across a sharp edge: the skin, not the break beside it). */
const BRUSH_NORMAL = 0.5;

/**
 * The drawn points of the pane's shown objects within `radiusPx` of the page segment
 * `from`–`to` that the pane shows: facing the camera (not grazing), turned like the surface
 * under the segment's end (the point a tap there picks; its start when the end is off the
 * object; none: nothing), and not behind the surface seen there (a coarse depth buffer of the
 * facing points, one cell per BRUSH_CELL_PX, each point kept within a few spacings of its cell's
 * nearest). Each as `{ fragment, drawn index }`.
 */
export function brushHits(view: Pane, s: ReassemblyState, fragments: Map<string, FragmentData>, from: { x: number; y: number }, to: { x: number; y: number }, radiusPx: number): { fragment: string; index: number }[] {
  const rect = view.element.getBoundingClientRect();
  const x0 = Math.max(rect.left, Math.min(from.x, to.x) - radiusPx);
  const x1 = Math.min(rect.right, Math.max(from.x, to.x) + radiusPx);
  const y0 = Math.max(rect.top, Math.min(from.y, to.y) - radiusPx);
  const y1 = Math.min(rect.bottom, Math.max(from.y, to.y) + radiusPx);
  if (x1 <= x0 || y1 <= y0) return [];
  // the surface under the stroke: its normal in the world
  const hit = rayHit(view, s, fragments, to.x, to.y) ?? rayHit(view, s, fragments, from.x, from.y);
  if (!hit || hit.index === undefined) return [];
  const hitNormals = (hit.object as THREE.Points).geometry.getAttribute('normal');
  const surface = new THREE.Vector3().fromBufferAttribute(hitNormals, hit.index).transformDirection(hit.object.matrixWorld);
  const cols = Math.ceil((x1 - x0) / BRUSH_CELL_PX) + 1;
  const rows = Math.ceil((y1 - y0) / BRUSH_CELL_PX) + 1;
  const nearest = new Float32Array(cols * rows).fill(Infinity);
  const cam = s.cameras[view.name];
  const worldPerPx = (2 * cam.distance * viewRadius(s, view.name) * Math.tan((FOV_DEG * Math.PI) / 360)) / Math.max(rect.height, 1);
  const seg = { x: to.x - from.x, y: to.y - from.y };
  const len2 = seg.x * seg.x + seg.y * seg.y;
  const m = new THREE.Matrix4();
  const toObject = new THREE.Matrix4();
  const eye = new THREE.Vector3();
  const normal = new THREE.Vector3();
  const candidates: { fragment: string; index: number; depth: number; cell: number; tol: number }[] = [];
  for (const o of view.objects.values()) {
    if (!o.visible) continue;
    const fragment = o.userData.fragment as string;
    const data = fragments.get(fragment);
    if (!data) continue;
    const pos = data.geometry.getAttribute('position').array as Float32Array;
    const nor = data.geometry.getAttribute('normal').array as Float32Array;
    // clip coordinates of the object's points; the camera in the object's frame (facing test)
    m.multiplyMatrices(view.camera.projectionMatrix, view.camera.matrixWorldInverse).multiply(o.matrixWorld);
    const e = m.elements;
    eye.copy(view.camera.position).applyMatrix4(toObject.copy(o.matrixWorld).invert());
    const tol = Math.max(4 * data.spacing, 3 * BRUSH_CELL_PX * worldPerPx);
    // the surface's normal in the object's frame (rigid: the inverse's rotation)
    normal.copy(surface).transformDirection(toObject);
    for (let k = 0; k < data.drawnCount; k++) {
      const px = pos[3 * k];
      const py = pos[3 * k + 1];
      const pz = pos[3 * k + 2];
      // facing the camera, not grazing (a patch one looks at, not the sides seen edge-on)
      const vx = eye.x - px;
      const vy = eye.y - py;
      const vz = eye.z - pz;
      if (nor[3 * k] * vx + nor[3 * k + 1] * vy + nor[3 * k + 2] * vz <= BRUSH_FACING * Math.sqrt(vx * vx + vy * vy + vz * vz)) continue;
      const w = e[3] * px + e[7] * py + e[11] * pz + e[15];
      if (!(w > 0)) continue;
      const x = rect.left + ((e[0] * px + e[4] * py + e[8] * pz + e[12]) / w + 1) * 0.5 * rect.width;
      const y = rect.top + (1 - (e[1] * px + e[5] * py + e[9] * pz + e[13]) / w) * 0.5 * rect.height;
      if (x < x0 || x > x1 || y < y0 || y > y1) continue;
      const cell = Math.floor((y - y0) / BRUSH_CELL_PX) * cols + Math.floor((x - x0) / BRUSH_CELL_PX);
      if (w < nearest[cell]) nearest[cell] = w;
      const t = len2 > 0 ? Math.max(0, Math.min(1, ((x - from.x) * seg.x + (y - from.y) * seg.y) / len2)) : 0;
      const turned = nor[3 * k] * normal.x + nor[3 * k + 1] * normal.y + nor[3 * k + 2] * normal.z >= BRUSH_NORMAL;
      if (turned && Math.hypot(x - from.x - t * seg.x, y - from.y - t * seg.y) <= radiusPx) candidates.push({ fragment, index: k, depth: w, cell, tol });
    }
  }
  return candidates.filter((c) => c.depth <= nearest[c.cell] + c.tol).map((c) => ({ fragment: c.fragment, index: c.index }));
}
