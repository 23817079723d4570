// SHA-256 of bytes, lowercase hex: the content address of a fragment (the server checks it).
//
// WebCrypto (`crypto.subtle`) exists only in secure contexts (https, localhost). A tablet that
// opens the app over plain HTTP from the laptop's address has none, so there the digest comes
// from @noble/hashes (audited, pure JavaScript, the same SHA-256), fed in slices so a large
// fragment is hashed without a second copy of its bytes.
import { sha256 } from '@noble/hashes/sha2.js';

const SLICE = 1 << 22;

export async function sha256Hex(bytes: Uint8Array): Promise<string> {
  const subtle = globalThis.crypto?.subtle;
  const digest = subtle ? new Uint8Array(await subtle.digest('SHA-256', bytes as Uint8Array<ArrayBuffer>)) : sha256Sliced(bytes);
  return Array.from(digest, (b) => b.toString(16).padStart(2, '0')).join('');
}

/** The plain-JavaScript digest (what a page outside a secure context uses). */
export function sha256Sliced(bytes: Uint8Array): Uint8Array {
  const h = sha256.create();
  for (let at = 0; at < bytes.length; at += SLICE) h.update(bytes.subarray(at, Math.min(bytes.length, at + SLICE)));
  return h.digest();
}
