// The store: current state, `dispatch(command)`, change listeners. No DOM, no three.js.
import { reduce, type Command } from './commands';
import type { AppState } from './state';

export type Listener = (state: AppState, previous: AppState) => void;

export interface Store {
  getState(): AppState;
  dispatch(cmd: Command): void;
  /** Returns the function that removes the listener. */
  subscribe(listener: Listener): () => void;
  /** A deep copy of the state, safe to hand out (JSON round trip). */
  snapshot(): AppState;
}

export function createStore(initial: AppState): Store {
  let state = initial;
  const listeners = new Set<Listener>();
  return {
    getState: () => state,
    dispatch(cmd) {
      const previous = state;
      state = reduce(state, cmd);
      if (state !== previous) for (const l of [...listeners]) l(state, previous);
    },
    subscribe(listener) {
      listeners.add(listener);
      return () => listeners.delete(listener);
    },
    snapshot: () => JSON.parse(JSON.stringify(state)) as AppState,
  };
}
