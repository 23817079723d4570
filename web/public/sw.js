// Pharos service worker: the app shell and the wasm engine cached for offline start.
// BUILD is replaced at build time (web/pwa-precache.ts) by a hash of the built files, so a new
// build installs a new cache; /precache.json lists what to cache.
//
// - navigations: network first (3 s), then the cached app shell (every client route is the
//   same index.html);
// - same-origin GETs of built files: cache first (their names are content-hashed);
// - /api/: never touched here (the app keeps scenes and fragments in IndexedDB itself).
const BUILD = '__PHAROS_BUILD__';
const CACHE = `pharos-shell-${BUILD}`;

self.addEventListener('install', (event) => {
  event.waitUntil(
    (async () => {
      const cache = await caches.open(CACHE);
      let files = ['/'];
      try {
        const res = await fetch('/precache.json', { cache: 'no-store' });
        if (res.ok) files = (await res.json()).files;
      } catch {
        // Offline at install: cache at run time instead.
      }
      await cache.addAll(files);
      await self.skipWaiting();
    })(),
  );
});

self.addEventListener('activate', (event) => {
  event.waitUntil(
    (async () => {
      for (const key of await caches.keys()) if (key.startsWith('pharos-shell-') && key !== CACHE) await caches.delete(key);
    })(),
  );
});

async function fromNetwork(request, timeoutMs) {
  const ctl = new AbortController();
  const timer = setTimeout(() => ctl.abort(), timeoutMs);
  try {
    return await fetch(request, { signal: ctl.signal });
  } finally {
    clearTimeout(timer);
  }
}

self.addEventListener('fetch', (event) => {
  const req = event.request;
  if (req.method !== 'GET') return;
  const url = new URL(req.url);
  if (url.origin !== self.location.origin || url.pathname.startsWith('/api/') || url.pathname === '/sw.js') return;
  if (req.mode === 'navigate') {
    event.respondWith(
      (async () => {
        try {
          const res = await fromNetwork(req, 3000);
          if (res.ok) {
            const cache = await caches.open(CACHE);
            await cache.put('/', res.clone());
          }
          return res;
        } catch {
          const cached = await caches.match('/', { cacheName: CACHE });
          return cached ?? Response.error();
        }
      })(),
    );
    return;
  }
  event.respondWith(
    (async () => {
      const cached = await caches.match(req, { cacheName: CACHE, ignoreSearch: url.pathname.startsWith('/assets/') });
      if (cached) return cached;
      const res = await fetch(req);
      if (res.ok && res.type === 'basic') {
        const cache = await caches.open(CACHE);
        await cache.put(req, res.clone());
      }
      return res;
    })(),
  );
});
