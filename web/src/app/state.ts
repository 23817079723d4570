// The application state: plain JSON data (no typed arrays, no classes), so that a
// snapshot is `JSON.parse(JSON.stringify(state))` and the test API can return it as is.
// Large buffers (point positions) live in the scene model (scene.ts), referenced by id.

export type Route = 'home' | 'analyze';

export type EngineStatus = 'starting' | 'ready' | 'error';

export interface CloudInfo {
  id: string;
  /** Where the cloud came from: 'placeholder' until loading exists. */
  source: string;
  dim: 2 | 3;
  count: number;
}

export interface ViewState {
  /** Orbit angles of the camera around the cloud centre, in radians. */
  yaw: number;
  pitch: number;
  /** Camera distance as a multiple of the cloud radius. */
  distance: number;
}

export interface AppState {
  version: 1;
  route: Route;
  engine: { status: EngineStatus; version: string | null; error: string | null };
  clouds: CloudInfo[];
  view: ViewState;
  /** Frames drawn by the renderer (the test API waits for the first). */
  frames: number;
}

export function initialState(route: Route): AppState {
  return {
    version: 1,
    route,
    engine: { status: 'starting', version: null, error: null },
    clouds: [],
    view: { yaw: 0.6, pitch: 0.35, distance: 3 },
    frames: 0,
  };
}
