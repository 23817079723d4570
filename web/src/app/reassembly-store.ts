// The reassembly workflow's store: the current state, `dispatch(command)`, change listeners.
// No DOM, no three.js.
import { initialReassembly, reassemblySnapshot, reduceReassembly, type ReassemblyCommand, type ReassemblySnapshot, type ReassemblyState } from './reassembly';

export type ReassemblyListener = (state: ReassemblyState, previous: ReassemblyState, cmd: ReassemblyCommand) => void;

export interface ReassemblyStore {
  getState(): ReassemblyState;
  dispatch(cmd: ReassemblyCommand): void;
  /** Returns the function that removes the listener. */
  subscribe(listener: ReassemblyListener): () => void;
  /** What the test interface's `state()` shows of the workflow (a detached copy). */
  snapshot(): ReassemblySnapshot;
}

export function createReassemblyStore(initial: ReassemblyState = initialReassembly()): ReassemblyStore {
  let state = initial;
  const listeners = new Set<ReassemblyListener>();
  return {
    getState: () => state,
    dispatch(cmd) {
      const previous = state;
      state = reduceReassembly(state, cmd);
      if (state !== previous) for (const l of [...listeners]) l(state, previous, cmd);
    },
    subscribe(listener) {
      listeners.add(listener);
      return () => listeners.delete(listener);
    },
    snapshot: () => reassemblySnapshot(state),
  };
}
