// The fragments' point data on the GPU side: one geometry per fragment (positions, normals, and
// the per-point attributes: the GLS aid's κ·t `kt`, the similarity highlight `hl`, the
// continuity marks `mk`), shared by every
// pane that shows the fragment, its typical point spacing, and a mesh's triangles when it is
// drawn as one.
import * as THREE from 'three';
import { gather } from '../../app/reassembly/decimate';
import type { FragmentMarks } from '../../app/reassembly/doc';
import { estimateSpacing } from '../spacing';

export interface FragmentBuffers {
  id: string;
  /** Flat xyz and unit normals in the fragment's own frame. */
  positions: Float32Array;
  normals: Float32Array;
  /** The file indices of the points drawn, in drawing order (app/reassembly/decimate.ts); all, in order, when absent. */
  drawn?: Uint32Array;
  /** A mesh's triangles (3 file indices each): drawn as triangles when every point is drawn in file order. */
  triangles?: Uint32Array;
}

export interface FragmentData {
  id: string;
  geometry: THREE.BufferGeometry;
  /** Geometries sharing this fragment's attributes (the result pane's subset). */
  derived: THREE.BufferGeometry[];
  /** κ·t is attached (the curvature colouring can show). */
  hasKt: boolean;
  /** Each drawn point's splat radius is attached (`radius`); the global spacing sizes them until then. */
  hasRadius: boolean;
  /** Every point of the file (file order): where a file index is. */
  positions: Float32Array;
  /** The file index of each drawn point (null: every point, in file order). */
  drawn: Uint32Array | null;
  /** Points drawn. */
  drawnCount: number;
  /** Typical distance between the drawn points. */
  spacing: number;
  /** The triangles when the fragment is drawn as a mesh (null: as splats). */
  index: THREE.BufferAttribute | null;
}

/** The file index of a drawn point (what a pick reports). */
export function fileIndexOf(data: FragmentData, drawnIndex: number): number {
  return data.drawn ? data.drawn[drawnIndex] : drawnIndex;
}

export function createFragmentData(b: FragmentBuffers): FragmentData {
  const count = b.positions.length / 3;
  const identity = !b.drawn || (b.drawn.length === count && b.drawn.every((v, k) => v === k));
  const drawn = identity ? null : (b.drawn as Uint32Array);
  const positions = drawn ? gather(b.positions, drawn, 3) : b.positions;
  const normals = drawn ? gather(b.normals, drawn, 3) : b.normals;
  const geometry = new THREE.BufferGeometry();
  geometry.setAttribute('position', new THREE.BufferAttribute(positions, 3));
  geometry.setAttribute('normal', new THREE.BufferAttribute(normals, 3));
  geometry.computeBoundingSphere();
  geometry.computeBoundingBox();
  // a mesh is drawn as one only with every point, in file order (the triangles index the file)
  const index = drawn === null && b.triangles && b.triangles.length >= 3 ? new THREE.BufferAttribute(b.triangles, 1) : null;
  return { id: b.id, geometry, derived: [], hasKt: false, hasRadius: false, positions: b.positions, drawn, drawnCount: positions.length / 3, spacing: estimateSpacing(positions), index };
}

/** Attaches each drawn point's splat radius (drawn order: gls-wasm `splat_radii` of the drawn
 * points); false when they do not match the drawn points. */
export function setSplatRadii(data: FragmentData, radii: Float32Array): boolean {
  if (radii.length !== data.drawnCount) return false;
  const attr = new THREE.BufferAttribute(radii, 1);
  for (const g of [data.geometry, ...data.derived]) g.setAttribute('radius', attr);
  data.hasRadius = true;
  return true;
}

/** Attaches per point κ·t (NaN where undefined) to the fragment's geometries, or drops it (null). */
export function setCurvature(data: FragmentData, values: Float32Array | null): void {
  if (values === null) {
    data.hasKt = false;
    return;
  }
  // NaN (no fit at that scale) travels as a large sentinel: the shader greys it
  const shown = data.drawn ? gather(values, data.drawn) : values;
  const kt = new Float32Array(shown.length);
  for (let i = 0; i < shown.length; i++) kt[i] = Number.isFinite(shown[i]) ? shown[i] : 1e9;
  const attr = new THREE.BufferAttribute(kt, 1);
  for (const g of [data.geometry, ...data.derived]) g.setAttribute('kt', attr);
  data.hasKt = true;
}

/** Attaches the similarity highlight (1 per highlighted point), or clears it (null); false when
 * there was nothing to clear. */
export function setSimilar(data: FragmentData, mask: Uint8Array | null): boolean {
  const have = data.geometry.getAttribute('hl') as THREE.BufferAttribute | undefined;
  if (mask === null) {
    if (!have) return false;
    (have.array as Float32Array).fill(0);
    have.needsUpdate = true;
  } else {
    const attr = new THREE.BufferAttribute(Float32Array.from(data.drawn ? gather(mask, data.drawn) : mask), 1);
    for (const g of [data.geometry, ...data.derived]) g.setAttribute('hl', attr);
  }
  return true;
}

/** The drawn index of each file index (−1: not drawn), made once per fragment. */
const drawnIndex = new WeakMap<FragmentData, Int32Array>();
function drawnIndexOf(data: FragmentData): Int32Array {
  const have = drawnIndex.get(data);
  if (have) return have;
  const at = new Int32Array(data.positions.length / 3).fill(-1);
  const drawn = data.drawn;
  for (let k = 0; k < (drawn ? drawn.length : at.length); k++) at[drawn ? drawn[k] : k] = k;
  drawnIndex.set(data, at);
  return at;
}

/** Marks the fragment's continuity marks (`mk`: 1 on a line's points, 2 on the skin patch's; a
 * line over the skin), or clears them (null or none); false when there was nothing to clear. */
export function setMarks(data: FragmentData, marks: FragmentMarks | null): boolean {
  const have = data.geometry.getAttribute('mk') as THREE.BufferAttribute | undefined;
  if (!marks || (marks.lines.length === 0 && marks.skin.length === 0)) {
    if (!have) return false;
    (have.array as Float32Array).fill(0);
    have.needsUpdate = true;
    return true;
  }
  const at = drawnIndexOf(data);
  // updated in place once made (a stroke changes it at every move)
  const mk = have ? (have.array as Float32Array).fill(0) : new Float32Array(data.drawnCount);
  const set = (point: number, v: number) => {
    const k = point >= 0 && point < at.length ? at[point] : -1;
    if (k >= 0) mk[k] = v;
  };
  for (const p of marks.skin) set(p, 2);
  for (const line of marks.lines) for (const p of line) set(p, 1);
  if (have) have.needsUpdate = true;
  else {
    const attr = new THREE.BufferAttribute(mk, 1);
    for (const g of [data.geometry, ...data.derived]) g.setAttribute('mk', attr);
  }
  return true;
}
