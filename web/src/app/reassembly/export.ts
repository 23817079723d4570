// Export of an assembly: per fragment its pose as a 4×4 matrix text file in CloudCompare's
// layout (four rows of four numbers, as CloudCompare's "Apply transformation" dialog and
// `-APPLY_TRANS` read it), a JSON with every transform, and one merged PLY of all fragments at
// their poses. Packed as one uncompressed ZIP so that the browser downloads a single file.
import { apply, rotate, type Matrix } from './math';

/** Four lines of four numbers (row-major), the layout CloudCompare reads and writes. */
export function matrixText(m: Matrix): string {
  const row = (i: number) => [0, 1, 2, 3].map((j) => formatNumber(m[4 * i + j])).join(' ');
  return `${row(0)}\n${row(1)}\n${row(2)}\n${row(3)}\n`;
}

function formatNumber(v: number): string {
  if (Object.is(v, -0) || Math.abs(v) < 1e-15) return '0';
  return Number.isInteger(v) ? String(v) : v.toPrecision(17).replace(/\.?0+$/, '').replace(/\.?0+e/, 'e');
}

export interface ExportFragment {
  id: string;
  name: string;
  pose: Matrix;
  referencePose: Matrix | null;
  group: string | null;
  positions: ArrayLike<number>;
  normals: ArrayLike<number> | null;
}

export function assemblyJson(fragments: ExportFragment[], groups: { id: string; fragments: string[] }[]): string {
  return `${JSON.stringify(
    {
      format: 'pharos-assembly',
      version: 1,
      convention: 'pose: row-major 4x4 mapping the fragment file coordinates to the world',
      fragments: fragments.map((f) => ({ id: f.id, name: f.name, file: `${f.id}.txt`, points: f.positions.length / 3, group: f.group, pose: f.pose, referencePose: f.referencePose })),
      groups,
    },
    null,
    2,
  )}\n`;
}

/**
 * All fragments at their poses in one binary little-endian PLY: float x y z, nx ny nz (when
 * every fragment has normals) and ushort `fragment` (the index in `fragments`).
 */
export function mergedPly(fragments: ExportFragment[]): Uint8Array {
  const withNormals = fragments.every((f) => f.normals !== null);
  const n = fragments.reduce((s, f) => s + f.positions.length / 3, 0);
  const names = fragments.map((f, k) => `comment fragment ${k} ${f.id}`).join('\n');
  const header =
    `ply\nformat binary_little_endian 1.0\ncomment Pharos assembly\n${names}\nelement vertex ${n}\n` +
    'property float x\nproperty float y\nproperty float z\n' +
    (withNormals ? 'property float nx\nproperty float ny\nproperty float nz\n' : '') +
    'property ushort fragment\nend_header\n';
  const head = new TextEncoder().encode(header);
  const stride = (withNormals ? 24 : 12) + 2;
  const out = new Uint8Array(head.length + n * stride);
  out.set(head, 0);
  const view = new DataView(out.buffer);
  let o = head.length;
  fragments.forEach((f, k) => {
    for (let i = 0; i < f.positions.length / 3; i++) {
      const p = apply(f.pose, f.positions, 3 * i);
      view.setFloat32(o, p[0], true);
      view.setFloat32(o + 4, p[1], true);
      view.setFloat32(o + 8, p[2], true);
      o += 12;
      if (withNormals) {
        const q = rotate(f.pose, f.normals as ArrayLike<number>, 3 * i);
        view.setFloat32(o, q[0], true);
        view.setFloat32(o + 4, q[1], true);
        view.setFloat32(o + 8, q[2], true);
        o += 12;
      }
      view.setUint16(o, k, true);
      o += 2;
    }
  });
  return out;
}

/** Every exported file of the assembly, by name. */
export function assemblyFiles(fragments: ExportFragment[], groups: { id: string; fragments: string[] }[]): { name: string; data: Uint8Array }[] {
  const enc = new TextEncoder();
  return [
    ...fragments.map((f) => ({ name: `${f.id}.txt`, data: enc.encode(matrixText(f.pose)) })),
    { name: 'assembly.json', data: enc.encode(assemblyJson(fragments, groups)) },
    { name: 'assembly.ply', data: mergedPly(fragments) },
  ];
}

// ---------------------------------------------------------------------------------------
// a ZIP archive with stored (uncompressed) entries (PKWARE APPNOTE 6.3: local headers, the
// central directory and its end record; CRC-32 with the polynomial 0xEDB88320)

const CRC_TABLE = (() => {
  const t = new Uint32Array(256);
  for (let n = 0; n < 256; n++) {
    let c = n;
    for (let k = 0; k < 8; k++) c = c & 1 ? 0xedb88320 ^ (c >>> 1) : c >>> 1;
    t[n] = c >>> 0;
  }
  return t;
})();

export function crc32(data: Uint8Array): number {
  let c = 0xffffffff;
  for (let i = 0; i < data.length; i++) c = CRC_TABLE[(c ^ data[i]) & 0xff] ^ (c >>> 8);
  return (c ^ 0xffffffff) >>> 0;
}

export function zipStored(files: { name: string; data: Uint8Array }[]): Uint8Array {
  const enc = new TextEncoder();
  const names = files.map((f) => enc.encode(f.name));
  const size = files.reduce((s, f, k) => s + 30 + names[k].length + f.data.length + 46 + names[k].length, 22);
  const out = new Uint8Array(size);
  const v = new DataView(out.buffer);
  let o = 0;
  const offsets: number[] = [];
  const crcs = files.map((f) => crc32(f.data));
  // 1980-01-01 00:00 in DOS time: a fixed stamp keeps archives reproducible.
  const time = 0;
  const date = (0 << 9) | (1 << 5) | 1;
  files.forEach((f, k) => {
    offsets.push(o);
    v.setUint32(o, 0x04034b50, true);
    v.setUint16(o + 4, 20, true);
    v.setUint16(o + 6, 0x0800, true); // UTF-8 names
    v.setUint16(o + 8, 0, true); // stored
    v.setUint16(o + 10, time, true);
    v.setUint16(o + 12, date, true);
    v.setUint32(o + 14, crcs[k], true);
    v.setUint32(o + 18, f.data.length, true);
    v.setUint32(o + 22, f.data.length, true);
    v.setUint16(o + 26, names[k].length, true);
    v.setUint16(o + 28, 0, true);
    out.set(names[k], o + 30);
    out.set(f.data, o + 30 + names[k].length);
    o += 30 + names[k].length + f.data.length;
  });
  const dir = o;
  files.forEach((f, k) => {
    v.setUint32(o, 0x02014b50, true);
    v.setUint16(o + 4, 20, true);
    v.setUint16(o + 6, 20, true);
    v.setUint16(o + 8, 0x0800, true);
    v.setUint16(o + 10, 0, true);
    v.setUint16(o + 12, time, true);
    v.setUint16(o + 14, date, true);
    v.setUint32(o + 16, crcs[k], true);
    v.setUint32(o + 20, f.data.length, true);
    v.setUint32(o + 24, f.data.length, true);
    v.setUint16(o + 28, names[k].length, true);
    // extra, comment, disk, internal attributes: 0; external attributes 0
    v.setUint32(o + 42, offsets[k], true);
    out.set(names[k], o + 46);
    o += 46 + names[k].length;
  });
  v.setUint32(o, 0x06054b50, true);
  v.setUint16(o + 8, files.length, true);
  v.setUint16(o + 10, files.length, true);
  v.setUint32(o + 12, o - dir, true);
  v.setUint32(o + 16, dir, true);
  return out;
}

/** Reads back the entries of a stored ZIP (the tests' twin of `zipStored`). */
export function unzipStored(zip: Uint8Array): { name: string; data: Uint8Array }[] {
  const v = new DataView(zip.buffer, zip.byteOffset, zip.byteLength);
  const out: { name: string; data: Uint8Array }[] = [];
  let o = 0;
  const dec = new TextDecoder();
  while (o + 4 <= zip.length && v.getUint32(o, true) === 0x04034b50) {
    const size = v.getUint32(o + 18, true);
    const nameLen = v.getUint16(o + 26, true);
    const extra = v.getUint16(o + 28, true);
    const name = dec.decode(zip.subarray(o + 30, o + 30 + nameLen));
    const start = o + 30 + nameLen + extra;
    out.push({ name, data: zip.subarray(start, start + size) });
    o = start + size;
  }
  return out;
}
