// Every change of state is a command: a plain object reduced by `reduce` (a pure function),
// so that undo/redo and replay can be added without touching the callers.
import type { AppState, CloudInfo, Route } from './state';

export type Command =
  | { type: 'route/set'; route: Route }
  | { type: 'engine/ready'; version: string }
  | { type: 'engine/failed'; error: string }
  | { type: 'cloud/added'; cloud: CloudInfo }
  | { type: 'view/orbit'; dYaw: number; dPitch: number }
  | { type: 'view/zoom'; factor: number }
  | { type: 'render/frame' };

const PITCH_LIMIT = Math.PI / 2 - 0.01;

export function reduce(state: AppState, cmd: Command): AppState {
  switch (cmd.type) {
    case 'route/set':
      return { ...state, route: cmd.route };
    case 'engine/ready':
      return { ...state, engine: { status: 'ready', version: cmd.version, error: null } };
    case 'engine/failed':
      return { ...state, engine: { status: 'error', version: state.engine.version, error: cmd.error } };
    case 'cloud/added':
      return { ...state, clouds: [...state.clouds.filter((c) => c.id !== cmd.cloud.id), cmd.cloud] };
    case 'view/orbit': {
      const pitch = Math.max(-PITCH_LIMIT, Math.min(PITCH_LIMIT, state.view.pitch + cmd.dPitch));
      return { ...state, view: { ...state.view, yaw: state.view.yaw + cmd.dYaw, pitch } };
    }
    case 'view/zoom': {
      if (!(cmd.factor > 0) || !Number.isFinite(cmd.factor)) return state;
      const distance = Math.max(1.2, Math.min(50, state.view.distance / cmd.factor));
      return { ...state, view: { ...state.view, distance } };
    }
    case 'render/frame':
      return { ...state, frames: state.frames + 1 };
  }
}
