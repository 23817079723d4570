// Sharing, offline storage and the PWA, installed into the page by the composition root:
// the service worker (app shell + wasm cached for offline start), persistent storage, the
// offline store, the share session and its panel, and the scene link of the page address.
import { httpServer } from './api';
import type { SceneFormat } from './document';
import type { SceneLink } from './links';
import { mountSharePanel } from './panel';
import { secureContextHint } from './secure-context';
import { ShareSession, type ShareHost } from './session';
import { memoryStore, openIndexedDbStore, requestPersistence } from './store';
import { DeviceKeeper } from './device';

export { DeviceKeeper, type DeviceStatus } from './device';

export { parseSceneLink } from './links';
export type { SceneLink } from './links';
export type { ShareHost, HostContent, HostFragment, ShareStatus } from './session';

/** Registers /sw.js (built by web/pwa-precache.ts) in production builds. */
export function registerServiceWorker(): void {
  if (!import.meta.env.PROD || !('serviceWorker' in navigator)) return;
  const go = () => navigator.serviceWorker.register('/sw.js').catch((e: unknown) => console.warn('pharos: no service worker:', e));
  if (document.readyState === 'complete') go();
  else window.addEventListener('load', go, { once: true });
}

export interface ShareOptions {
  host: ShareHost;
  /** The scene format (wasm), loaded on demand. */
  format: () => Promise<SceneFormat>;
  /** The page's share link, read before anything rewrote the address. */
  link: SceneLink | null;
  /** Where the panel goes (default: #panel, else the body). */
  parent?: HTMLElement;
  /** Keeps the user's own session on the device (the reassembly page); `report` shows errors. */
  device?: { report(message: string): void };
}

/** The share layer's offline store and scene format, opened once per page. */
export async function openOffline(format: () => Promise<SceneFormat>): Promise<{ store: Awaited<ReturnType<typeof openIndexedDbStore>>; format: SceneFormat }> {
  const store = await openIndexedDbStore().catch(() => memoryStore());
  return { store, format: await format() };
}

export async function installShare(o: ShareOptions, offline?: { store: Awaited<ReturnType<typeof openIndexedDbStore>>; format: SceneFormat; keeper?: DeviceKeeper }): Promise<ShareSession> {
  registerServiceWorker();
  void requestPersistence();
  const { store, format } = offline ?? (await openOffline(o.format));
  const keeper = offline?.keeper ?? (o.device ? new DeviceKeeper(store, format, o.device.report) : undefined);
  const session = new ShareSession({
    captured: keeper,
    host: o.host,
    server: httpServer(),
    store,
    format,
    origin: location.origin,
    navigate: (path) => history.replaceState(history.state, '', path),
  });
  const panel = mountSharePanel(o.parent ?? document.getElementById('panel') ?? document.body, session);
  const hint = secureContextHint();
  if (hint) panel.prepend(hint);
  window.addEventListener('online', () => session.networkBack());
  window.addEventListener('offline', () => session.networkLost());
  if (o.link) await session.open(o.link);
  return session;
}
