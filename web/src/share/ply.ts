// A fragment as PLY bytes, for upload: binary little-endian, `float x y z`, `float nx ny nz`,
// and `uchar red green blue` when the fragment has colours, then its mesh's triangles when it
// has them (`element face`, `property list uchar uint vertex_indices`, three per face). Deterministic: the same points give
// the same bytes, hence the same content hash (a fragment shared twice is uploaded once).
// pharos_formats::parse_ply reads it back with the same point order, so point indices in
// the scene document (constraint pairs) stay valid.
//
// `encodePlyBlob` writes it in parts of PART_POINTS points into a Blob, each part added to the
// Blob before the next is written: the page never holds a second whole copy of a large
// fragment (the Blob's bytes live in the browser's blob store, and go from there to IndexedDB
// and to the upload without coming back into the page).

export interface PlyInput {
  /** xyz per point. */
  positions: Float32Array;
  normals: Float32Array | null;
  /** rgb bytes per point. */
  colors: Uint8Array | null;
  /** A mesh's triangles, 3 point indices each (absent or null: points only). */
  triangles?: Uint32Array | null;
}

/** Points per part of `encodePlyBlob` (about 1.5 MiB with normals). */
export const PART_POINTS = 65_536;

/** The header, then the points in parts of `partPoints`. */
export function* plyParts(c: PlyInput, partPoints = PART_POINTS): Generator<Uint8Array> {
  const n = c.positions.length / 3;
  if (!Number.isInteger(n) || n < 1) throw new Error('a fragment needs at least one point (xyz per point)');
  if (c.normals && c.normals.length !== c.positions.length) throw new Error('normals must match the positions');
  if (c.colors && c.colors.length !== n * 3) throw new Error('colours must be 3 bytes per point');
  const t = c.triangles && c.triangles.length > 0 ? c.triangles : null;
  if (t && (t.length % 3 !== 0 || t.some((i) => i >= n))) throw new Error('triangles must be 3 indices of points each');
  const props = ['x', 'y', 'z'].map((p) => `property float ${p}\n`);
  if (c.normals) props.push(...['nx', 'ny', 'nz'].map((p) => `property float ${p}\n`));
  if (c.colors) props.push(...['red', 'green', 'blue'].map((p) => `property uchar ${p}\n`));
  const faces = t ? `element face ${t.length / 3}\nproperty list uchar uint vertex_indices\n` : '';
  yield new TextEncoder().encode(`ply\nformat binary_little_endian 1.0\nelement vertex ${n}\n${props.join('')}${faces}end_header\n`);
  const stride = 12 + (c.normals ? 12 : 0) + (c.colors ? 3 : 0);
  for (let first = 0; first < n; first += partPoints) {
    const last = Math.min(n, first + partPoints);
    const out = new Uint8Array((last - first) * stride);
    const view = new DataView(out.buffer);
    let o = 0;
    for (let i = first; i < last; i++) {
      for (let k = 0; k < 3; k++, o += 4) view.setFloat32(o, c.positions[3 * i + k], true);
      if (c.normals) for (let k = 0; k < 3; k++, o += 4) view.setFloat32(o, c.normals[3 * i + k], true);
      if (c.colors) for (let k = 0; k < 3; k++, o += 1) out[o] = c.colors[3 * i + k];
    }
    yield out;
  }
  if (!t) return;
  const m = t.length / 3;
  for (let first = 0; first < m; first += partPoints) {
    const last = Math.min(m, first + partPoints);
    const out = new Uint8Array((last - first) * 13);
    const view = new DataView(out.buffer);
    for (let f = first, o = 0; f < last; f++, o += 13) {
      out[o] = 3;
      for (let k = 0; k < 3; k++) view.setUint32(o + 1 + 4 * k, t[3 * f + k], true);
    }
    yield out;
  }
}

export function encodePly(c: PlyInput): Uint8Array {
  const parts = [...plyParts(c)];
  const out = new Uint8Array(parts.reduce((s, p) => s + p.length, 0));
  let o = 0;
  for (const p of parts) {
    out.set(p, o);
    o += p.length;
  }
  return out;
}

/** The same bytes as `encodePly`, as a Blob built part by part. */
export function encodePlyBlob(c: PlyInput, partPoints = PART_POINTS): Blob {
  let blob = new Blob([], { type: 'application/octet-stream' });
  for (const part of plyParts(c, partPoints)) blob = new Blob([blob, part as Uint8Array<ArrayBuffer>], { type: 'application/octet-stream' });
  return blob;
}
