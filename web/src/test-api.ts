// `window.pharos`: the typed in-page API that the Playwright tests (and curious users in
// the console) drive the app through. Keep it small and stable; extend it with the app.
import type { AppState } from './app/state';

export interface PharosTestApi {
  /** Resolves when the engine (wasm worker) is ready and the first frame is drawn; rejects if the engine failed. */
  ready(): Promise<void>;
  /** A JSON snapshot of the app state (a copy: changing it changes nothing). */
  state(): AppState;
}

declare global {
  interface Window {
    pharos: PharosTestApi;
  }
}
