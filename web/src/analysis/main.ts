// The composition root of the analysis page (/analyze; main.ts picks the page): the only module
// that knows every layer. It builds the store, starts the engine worker, the view, the gestures,
// the panels and the controller, loads the demo, and installs `window.pharos`.
import { defaultWorkers, parseParams } from '../app/analysis/params';
import { ROUTE_TITLES, pathFromRoute } from '../app/routes';
import { Scene } from '../app/analysis/scene';
import { initialState } from '../app/analysis/state';
import { createAnalysisStore } from '../app/analysis/commands';
import { createController } from './controller';
import { startEngine } from '../engine/analysis/client';
import { attachGestures } from '../input/analysis/gestures';
import { createView } from '../render/analysis/renderer';
import type { PharosTestApi } from '../test-api';
import { mountAlert } from '../ui/analysis/alert';
import { mountDisplay } from '../ui/analysis/display';
import { byId } from '../ui/dom';
import { mountImport } from '../ui/analysis/importer';
import { mountInfo } from '../ui/analysis/info';
import { mountProfile } from '../ui/analysis/profile';
import { mountProgress } from '../ui/analysis/progress';
import { mountQuery } from '../ui/analysis/query';
import { loadSceneFormat } from '../engine/scene-format';
import { installShare, parseSceneLink } from '../share';
import { createShareHost } from './share-host';

const params = parseParams(location.search);
// This page is the analysis view: main.ts chose it by the path (app/routes.ts) or by a share
// link's scene.
const route = 'analyze';
// A share link (/s/{id}, share/links.ts) keeps its address: the share layer opens its scene.
const shareLink = parseSceneLink(location.pathname, location.hash);
if (!shareLink && location.pathname !== pathFromRoute(route)) history.replaceState(null, '', pathFromRoute(route) + location.search);

const store = createAnalysisStore(initialState(route));
const scene = new Scene();
const canvas = byId<HTMLCanvasElement>('view');
const view = createView(canvas, store, scene);
attachGestures(canvas, store, view);

const engine = startEngine();
const controller = createController(store, scene, engine, view, {
  neighbourBudget: params.neighbourBudget,
  workers: params.workers ?? defaultWorkers(navigator.hardwareConcurrency),
  backend: params.backend,
  mode: params.mode,
});

mountAlert(byId('alert'), store);
mountProgress(store, controller);
mountInfo(byId('content-info'), store, controller);
mountDisplay(byId('display'), store);
mountProfile(byId('profile'), store);
mountQuery(byId('query'), store);
mountImport(controller);

const subtitle = byId('subtitle');
const status = byId('engine-status');
function paintChrome(): void {
  const s = store.getState();
  subtitle.textContent = ROUTE_TITLES[s.route];
  status.dataset.status = s.engine.status;
  status.textContent =
    s.engine.status === 'ready' ? `engine ${s.engine.version}` : s.engine.status === 'error' ? `engine error: ${s.engine.error}` : 'engine: starting';
}
store.subscribe((s, prev) => {
  if (s.route !== prev.route || s.engine !== prev.engine) paintChrome();
});
paintChrome();

engine.ready.then(
  (version) => {
    store.dispatch({ type: 'engine/ready', version });
    if (!shareLink) void controller.loadDemo(params.demoPoints, params.demoFragment ?? undefined);
  },
  (e: unknown) => store.dispatch({ type: 'engine/failed', error: e instanceof Error ? e.message : String(e) }),
);

const api: PharosTestApi = {
  ready: () => view.firstFrame.then(() => controller.whenReady()),
  state: () => store.snapshot(),
  screenPosition: (name, fragmentId, pointIndex) => (name === 'analysis' ? view.screenPosition(fragmentId, pointIndex) : null),
  storedRows: async (indices) => Array.from(await engine.storedRows(indices), (x) => (Number.isFinite(x) ? x : null)),
};
window.pharos = api;

// Sharing, offline storage and the service worker (share/); the host maps app <-> scene document.
void installShare({ host: createShareHost(store, scene, controller), format: loadSceneFormat, link: shareLink });
