// Reads the entries of a ZIP with stored (uncompressed) entries, as the reassembly export
// writes it (web/src/app/reassembly-export.ts): local headers in order, CRC-32 checked.
import { readFileSync } from 'node:fs';

function crc32(data: Buffer): number {
  let c = 0xffffffff;
  for (const byte of data) {
    c ^= byte;
    for (let k = 0; k < 8; k++) c = c & 1 ? 0xedb88320 ^ (c >>> 1) : c >>> 1;
  }
  return (c ^ 0xffffffff) >>> 0;
}

export function unzip(path: string): { name: string; data: Buffer }[] {
  const zip = readFileSync(path);
  const out: { name: string; data: Buffer }[] = [];
  let o = 0;
  while (o + 4 <= zip.length && zip.readUInt32LE(o) === 0x04034b50) {
    if (zip.readUInt16LE(o + 8) !== 0) throw new Error('compressed entry');
    const crc = zip.readUInt32LE(o + 14);
    const size = zip.readUInt32LE(o + 18);
    const nameLen = zip.readUInt16LE(o + 26);
    const extra = zip.readUInt16LE(o + 28);
    const name = zip.subarray(o + 30, o + 30 + nameLen).toString('utf8');
    const start = o + 30 + nameLen + extra;
    const data = zip.subarray(start, start + size);
    if (crc32(data) !== crc) throw new Error(`${name}: CRC mismatch`);
    out.push({ name, data });
    o = start + size;
  }
  return out;
}
