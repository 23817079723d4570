// The reassembly page's bootstrap (/, and share links of reassembly scenes): the page chrome
// (title, the link to the analysis view), the workflow (reassembly/main.ts) in <main>, the
// sharing panel (share/, reassembly/share-host.ts), and `window.pharos`. A share link opens its
// scene instead of the demo.
//   ?points=N   points per demo fragment (default 60 000, `pharos demo reassembly`'s count)
//   ?workers=N  workers generating the demo (default: the cores, at most 3)
//   ?budget=N   points drawn per pane (default 300 000; app/reassembly/decimate.ts)
import { loadSceneFormat } from '../engine/scene-format';
import { startReassemblyPage, DEMO_POINTS } from './main';
import { createReassemblyShareHost } from './share-host';
import { ROUTE_TITLES } from '../app/routes';
import { DeviceKeeper, installShare, openOffline, parseSceneLink } from '../share';
import { pointBudget } from '../app/reassembly/decimate';
import type { PharosTestApi } from '../test-api';

function intParam(q: URLSearchParams, name: string, lo: number, hi: number): number | undefined {
  const v = Number(q.get(name) ?? NaN);
  return Number.isFinite(v) && (q.get(name) ?? '').trim() !== '' ? Math.min(hi, Math.max(lo, Math.round(v))) : undefined;
}

const q = new URLSearchParams(location.search);
const shareLink = parseSceneLink(location.pathname, location.hash);
document.body.classList.add('page-reassemble');
document.title = 'Pharos · reassembly';
const subtitle = document.getElementById('subtitle');
const title = shareLink ? 'Shared reassembly scene' : ROUTE_TITLES.reassemble;
if (subtitle) subtitle.textContent = title;
const main = document.querySelector('main') ?? document.body;
// The page's own file input ("Open fragments…", reassembly/main.ts) is the first of the page.
document.getElementById('file-input')?.remove();
document.getElementById('open-label')?.remove();

// The user's own session kept on this device (share/device.ts) opens instead of the demo.
const offline = shareLink ? null : await openOffline(loadSceneFormat).catch(() => null);
let alertPage: (m: string) => void = (m) => console.warn(`pharos: ${m}`);
const keeper = offline ? new DeviceKeeper(offline.store, offline.format, (m) => alertPage(m)) : null;
const kept = keeper ? await keeper.load() : null;
const page = startReassemblyPage(main, {
  points: intParam(q, 'points', 100, 1_000_000) ?? DEMO_POINTS,
  workers: intParam(q, 'workers', 1, 8),
  demo: !shareLink && !kept,
  budget: pointBudget(q.get('budget')),
});
alertPage = (m) => page.alert(m);
page.onDemo(() => void keeper?.forget());
const host = createReassemblyShareHost(page, 'Demo statue');
if (kept) void host.restore(kept.doc, kept.blobs).catch((e: unknown) => page.fail(e instanceof Error ? e.message : String(e)));
void installShare({ host, format: loadSceneFormat, link: shareLink, parent: page.shareParent }, offline && keeper ? { ...offline, keeper } : undefined).then(
  (session) => {
    // A link that could not be opened (never seen here and no server): the panel says why; the strip too.
    if (shareLink && session.status().error) page.fail(session.status().error as string);
  },
  (e: unknown) => page.fail(e instanceof Error ? e.message : String(e)),
);

const status = document.getElementById('engine-status');
function paintStatus(): void {
  if (!status) return;
  const e = page.state().engine;
  status.dataset.status = e.status;
  status.textContent = e.status === 'ready' ? `engine ${e.version}` : e.status === 'error' ? `engine error: ${e.error}` : 'engine: starting';
}
paintStatus();
void page.ready().then(paintStatus, paintStatus);

const api: PharosTestApi = {
  ready: () => page.ready(),
  // the kept session, null while nothing is kept (the demo, a share link)
  state: () => ({ ...page.state(), device: keeper && keeper.current().state !== 'off' ? keeper.current() : null }),
  screenPosition: (view, fragmentId, pointIndex) => (view === 'analysis' ? null : page.screenPosition(view, fragmentId, pointIndex)),
};
window.pharos = api;
