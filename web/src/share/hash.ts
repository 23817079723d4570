// SHA-256 of bytes, lowercase hex: the content address of a fragment (the server checks it).
//
// WebCrypto (`crypto.subtle`) exists only in secure contexts (https, localhost). A tablet that
// opens the app over plain HTTP from the laptop's address has none, so there the digest comes
// from @noble/hashes (audited, pure JavaScript, the same SHA-256), fed in slices so a large
// fragment is hashed without a second copy of its bytes. A fragment kept as a Blob (its bytes
// outside the page's heap, share/ply.ts `encodePlyBlob`) is read a slice at a time.
import { sha256 } from '@noble/hashes/sha2.js';

const SLICE = 1 << 22;
/** A Blob up to this size is read whole and hashed by WebCrypto (a short-lived copy, 5× faster). */
const WHOLE_BLOB = 1 << 24;

function hex(digest: Uint8Array): string {
  return Array.from(digest, (b) => b.toString(16).padStart(2, '0')).join('');
}

export async function sha256Hex(bytes: Uint8Array): Promise<string> {
  const subtle = globalThis.crypto?.subtle;
  return hex(subtle ? new Uint8Array(await subtle.digest('SHA-256', bytes as Uint8Array<ArrayBuffer>)) : sha256Sliced(bytes));
}

/** The digest of bytes or of a Blob; a large Blob is read and hashed one slice at a time. */
export async function sha256HexOf(data: Uint8Array | Blob): Promise<string> {
  if (!(data instanceof Blob)) return sha256Hex(data);
  if (data.size <= WHOLE_BLOB && globalThis.crypto?.subtle) return sha256Hex(new Uint8Array(await data.arrayBuffer()));
  const h = sha256.create();
  for (let at = 0; at < data.size; at += SLICE) h.update(new Uint8Array(await data.slice(at, Math.min(data.size, at + SLICE)).arrayBuffer()));
  return hex(h.digest());
}

/** The plain-JavaScript digest (what a page outside a secure context uses). */
export function sha256Sliced(bytes: Uint8Array): Uint8Array {
  const h = sha256.create();
  for (let at = 0; at < bytes.length; at += SLICE) h.update(bytes.subarray(at, Math.min(bytes.length, at + SLICE)));
  return h.digest();
}
