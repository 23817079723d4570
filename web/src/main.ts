// The composition root: the only module that knows every layer. It builds the store,
// starts the engine worker, the view and the gestures, and installs `window.pharos`.
import { placeholderCloud } from './app/placeholder';
import { ROUTE_TITLES, routeFromPath } from './app/routes';
import { Scene } from './app/scene';
import { initialState } from './app/state';
import { createStore } from './app/store';
import { startEngine } from './engine/client';
import { attachGestures } from './input/gestures';
import { createView } from './render/renderer';
import type { PharosTestApi } from './test-api';

function element<T extends HTMLElement>(id: string): T {
  const el = document.getElementById(id);
  if (!el) throw new Error(`#${id} is missing from index.html`);
  return el as T;
}

const store = createStore(initialState(routeFromPath(location.pathname)));
const scene = new Scene();

const canvas = element<HTMLCanvasElement>('view');
const subtitle = element('subtitle');
const status = element('engine-status');

const view = createView(canvas, store, scene);
attachGestures(canvas, store);

const cloud = placeholderCloud();
scene.add(cloud);
store.dispatch({ type: 'cloud/added', cloud: cloud.info });

const engine = startEngine();
const engineReady = engine.ready.then(
  (version) => store.dispatch({ type: 'engine/ready', version }),
  (e: unknown) => {
    store.dispatch({ type: 'engine/failed', error: e instanceof Error ? e.message : String(e) });
    throw e;
  },
);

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
window.addEventListener('popstate', () => store.dispatch({ type: 'route/set', route: routeFromPath(location.pathname) }));

const ready = Promise.all([engineReady, view.firstFrame]).then(() => undefined);
ready.catch(() => undefined); // the failure is in the state (engine.status) and in ready() for callers
const api: PharosTestApi = {
  ready: () => ready,
  state: () => store.snapshot(),
};
window.pharos = api;
