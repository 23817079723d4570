// The one line a page shows when it is not a secure context (plain HTTP from another address,
// as a tablet on the dig's network opens the laptop's server): what needs HTTPS and where to
// set it up. Everything else works there (sharing hashes without WebCrypto: hash.ts).

/** The hint, or null in a secure context (https, localhost). */
export function secureContextHint(secure = window.isSecureContext): HTMLElement | null {
  if (secure) return null;
  const p = document.createElement('p');
  p.id = 'https-hint';
  p.className = 'share-https';
  p.setAttribute('role', 'note');
  const a = document.createElement('a');
  a.href = '/connect';
  a.textContent = 'set up HTTPS';
  p.append('Offline use and WebGPU need HTTPS on this network: ', a, '.');
  return p;
}
