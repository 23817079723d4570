// The fragments' point data on the GPU side: one geometry per fragment (positions, normals, and
// the GLS aid's per-point attributes: κ·t `kt`, the similarity highlight `hl`), shared by every
// pane that shows the fragment, and its typical point spacing.
import * as THREE from 'three';

export interface FragmentBuffers {
  id: string;
  /** Flat xyz and unit normals in the fragment's own frame. */
  positions: Float32Array;
  normals: Float32Array;
}

export interface FragmentData {
  id: string;
  geometry: THREE.BufferGeometry;
  /** Geometries sharing this fragment's attributes (the result pane's subset). */
  derived: THREE.BufferGeometry[];
  /** κ·t is attached (the curvature colouring can show). */
  hasKt: boolean;
  positions: Float32Array;
  spacing: number;
}

/** 2 × the median distance from 128 spread points to their nearest neighbour. */
export function estimateSpacing(p: Float32Array): number {
  const n = p.length / 3;
  if (n < 2) return 1;
  const step = Math.max(1, Math.floor(n / 128));
  const d: number[] = [];
  for (let i = 0; i < n; i += step) {
    let best = Infinity;
    const x = p[3 * i], y = p[3 * i + 1], z = p[3 * i + 2];
    for (let j = 0; j < n; j++) {
      if (j === i) continue;
      const dx = p[3 * j] - x, dy = p[3 * j + 1] - y, dz = p[3 * j + 2] - z;
      const q = dx * dx + dy * dy + dz * dz;
      if (q < best && q > 0) best = q;
    }
    if (Number.isFinite(best)) d.push(Math.sqrt(best));
  }
  d.sort((a, b) => a - b);
  return 2 * (d[Math.floor(d.length / 2)] ?? 1);
}

export function createFragmentData(b: FragmentBuffers): FragmentData {
  const geometry = new THREE.BufferGeometry();
  geometry.setAttribute('position', new THREE.BufferAttribute(b.positions, 3));
  geometry.setAttribute('normal', new THREE.BufferAttribute(b.normals, 3));
  geometry.computeBoundingSphere();
  geometry.computeBoundingBox();
  return { id: b.id, geometry, derived: [], hasKt: false, positions: b.positions, spacing: estimateSpacing(b.positions) };
}

/** Attaches per point κ·t (NaN where undefined) to the fragment's geometries, or drops it (null). */
export function setCurvature(data: FragmentData, values: Float32Array | null): void {
  if (values === null) {
    data.hasKt = false;
    return;
  }
  // NaN (no fit at that scale) travels as a large sentinel: the shader greys it
  const kt = new Float32Array(values.length);
  for (let i = 0; i < values.length; i++) kt[i] = Number.isFinite(values[i]) ? values[i] : 1e9;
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
    const attr = new THREE.BufferAttribute(Float32Array.from(mask), 1);
    for (const g of [data.geometry, ...data.derived]) g.setAttribute('hl', attr);
  }
  return true;
}
