import { createHash } from 'node:crypto';
import { describe, expect, it } from 'vitest';
import { sha256Hex, sha256HexOf, sha256Sliced } from '../src/share/hash';

const hex = (b: Uint8Array) => Array.from(b, (x) => x.toString(16).padStart(2, '0')).join('');

describe('sha256 (content address of fragments)', () => {
  it('is the FIPS 180-2 digest of "abc", with and without WebCrypto', async () => {
    const abc = new TextEncoder().encode('abc');
    const want = 'ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad';
    expect(await sha256Hex(abc)).toBe(want);
    expect(hex(sha256Sliced(abc))).toBe(want);
  });

  it('hashes in slices exactly as one pass (a 9 MiB buffer crosses two slice borders)', () => {
    const bytes = new Uint8Array(9 * (1 << 20) + 13);
    for (let i = 0; i < bytes.length; i++) bytes[i] = (i * 2654435761) >>> 24;
    expect(hex(sha256Sliced(bytes))).toBe(createHash('sha256').update(bytes).digest('hex'));
  });

  it('hashes a Blob, small (read whole) and large (read a slice at a time), as its bytes', async () => {
    for (const size of [5, 17 * (1 << 20) + 3]) {
      const bytes = new Uint8Array(size);
      for (let i = 0; i < size; i++) bytes[i] = (i * 2654435761) >>> 24;
      const want = createHash('sha256').update(bytes).digest('hex');
      expect(await sha256HexOf(new Blob([bytes]))).toBe(want);
      expect(await sha256HexOf(bytes)).toBe(want);
    }
  });
});
