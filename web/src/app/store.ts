// The store of either page: the current state, `dispatch(command)` through the page's pure
// reducer, change listeners, and the detached snapshot the test interface shows. Each page
// binds it to its state and commands (app/analysis/commands.ts, app/reassembly/commands.ts).
// No DOM, no three.js.

export type Listener<S, C> = (state: S, previous: S, cmd: C) => void;

export interface Store<S, C, Snapshot = S> {
  getState(): S;
  dispatch(cmd: C): void;
  /** Returns the function that removes the listener. */
  subscribe(listener: Listener<S, C>): () => void;
  /** A detached copy of what the test interface shows of the state. */
  snapshot(): Snapshot;
}

/** A deep copy of plain JSON data (JSON round trip). */
export function jsonCopy<T>(value: T): T {
  return JSON.parse(JSON.stringify(value)) as T;
}

/** A store that reduces each command with `reduce`; listeners hear only of actual changes. */
export function createStore<S, C, Snapshot = S>(initial: S, reduce: (state: S, cmd: C) => S, snapshot: (state: S) => Snapshot): Store<S, C, Snapshot> {
  let state = initial;
  const listeners = new Set<Listener<S, C>>();
  return {
    getState: () => state,
    dispatch(cmd) {
      const previous = state;
      state = reduce(state, cmd);
      if (state !== previous) for (const l of [...listeners]) l(state, previous, cmd);
    },
    subscribe(listener) {
      listeners.add(listener);
      return () => listeners.delete(listener);
    },
    snapshot: () => snapshot(state),
  };
}
