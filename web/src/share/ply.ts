// A fragment as PLY bytes, for upload: binary little-endian, `float x y z`, `float nx ny nz`,
// and `uchar red green blue` when the fragment has colours. Deterministic: the same points give
// the same bytes, hence the same content hash (a fragment shared twice is uploaded once).
// pharos_formats::parse_ply reads it back with the same point order, so point indices in
// the scene document (constraint pairs) stay valid.

export interface PlyInput {
  /** xyz per point. */
  positions: Float32Array;
  normals: Float32Array | null;
  /** rgb bytes per point. */
  colors: Uint8Array | null;
}

export function encodePly(c: PlyInput): Uint8Array {
  const n = c.positions.length / 3;
  if (!Number.isInteger(n) || n < 1) throw new Error('a fragment needs at least one point (xyz per point)');
  if (c.normals && c.normals.length !== c.positions.length) throw new Error('normals must match the positions');
  if (c.colors && c.colors.length !== n * 3) throw new Error('colours must be 3 bytes per point');
  const props = ['x', 'y', 'z'].map((p) => `property float ${p}\n`);
  if (c.normals) props.push(...['nx', 'ny', 'nz'].map((p) => `property float ${p}\n`));
  if (c.colors) props.push(...['red', 'green', 'blue'].map((p) => `property uchar ${p}\n`));
  const header = new TextEncoder().encode(`ply\nformat binary_little_endian 1.0\nelement vertex ${n}\n${props.join('')}end_header\n`);
  const stride = 12 + (c.normals ? 12 : 0) + (c.colors ? 3 : 0);
  const out = new Uint8Array(header.length + n * stride);
  out.set(header, 0);
  const view = new DataView(out.buffer);
  let o = header.length;
  for (let i = 0; i < n; i++) {
    for (let k = 0; k < 3; k++, o += 4) view.setFloat32(o, c.positions[3 * i + k], true);
    if (c.normals) for (let k = 0; k < 3; k++, o += 4) view.setFloat32(o, c.normals[3 * i + k], true);
    if (c.colors) for (let k = 0; k < 3; k++, o += 1) out[o] = c.colors[3 * i + k];
  }
  return out;
}
