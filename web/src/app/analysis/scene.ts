// The scene model: the buffers behind the JSON state, by fragment id. No DOM, no three.js.
import type { FragmentInfo } from './state';

export interface Fragment {
  info: FragmentInfo;
  /** xyz per point (f32, for drawing and picking). */
  positions: Float32Array;
  /** Unit normals, xyz per point. */
  normals: Float32Array;
  /** RGB bytes per point, or null when the file had none. */
  colors: Uint8Array | null;
}

/** Values of one colouring (see fields.ts fieldKey) for every point of a fragment. */
export interface FieldValues {
  fragmentId: string;
  key: string;
  values: Float32Array;
}

/** The dissimilarities D of the last similarity query. */
export interface QueryValues {
  fragmentId: string;
  seq: number;
  values: Float32Array;
}

export class Scene {
  private readonly fragments = new Map<string, Fragment>();
  /** The values the view is coloured by (one field at a time). */
  field: FieldValues | null = null;
  /** κ·t at the view's scale for object-space Radiance Scaling (key as fieldKey('kappa_t', i)). */
  radiance: FieldValues | null = null;
  query: QueryValues | null = null;

  add(f: Fragment): void {
    this.fragments.set(f.info.id, f);
  }

  /** Removes every fragment but `id` (the analysis view shows one at a time). */
  keepOnly(id: string): void {
    for (const k of [...this.fragments.keys()]) if (k !== id) this.fragments.delete(k);
    if (this.field && this.field.fragmentId !== id) this.field = null;
    if (this.radiance && this.radiance.fragmentId !== id) this.radiance = null;
    if (this.query && this.query.fragmentId !== id) this.query = null;
  }

  get(id: string): Fragment | undefined {
    return this.fragments.get(id);
  }

  all(): Fragment[] {
    return [...this.fragments.values()];
  }
}

/** Bounding-sphere centre (box centre) and radius of xyz positions. */
export function boundingSphere(positions: Float32Array): { center: [number, number, number]; radius: number } {
  const lo = [Infinity, Infinity, Infinity];
  const hi = [-Infinity, -Infinity, -Infinity];
  for (let i = 0; i < positions.length; i += 3) {
    for (let k = 0; k < 3; k++) {
      const v = positions[i + k];
      if (v < lo[k]) lo[k] = v;
      if (v > hi[k]) hi[k] = v;
    }
  }
  const center: [number, number, number] = [(lo[0] + hi[0]) / 2, (lo[1] + hi[1]) / 2, (lo[2] + hi[2]) / 2];
  let r2 = 0;
  for (let i = 0; i < positions.length; i += 3) {
    const dx = positions[i] - center[0];
    const dy = positions[i + 1] - center[1];
    const dz = positions[i + 2] - center[2];
    r2 = Math.max(r2, dx * dx + dy * dy + dz * dz);
  }
  return { center, radius: Math.max(Math.sqrt(r2), 1e-9) };
}
