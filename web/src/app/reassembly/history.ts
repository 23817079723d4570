// The undo history of the record: a change pushes the previous record on `past` (at most
// HISTORY_LIMIT) and clears `future`; undo and redo move records between them.
import { frameView } from './camera';
import type { Doc } from './doc';
import type { ReassemblyState } from './state';

export const HISTORY_LIMIT = 500;

/** The state with `doc` as the record, the previous one undoable. */
export function record(state: ReassemblyState, doc: Doc): ReassemblyState {
  return { ...state, doc, past: [...state.past, state.doc].slice(-HISTORY_LIMIT), future: [] };
}

/** The state with a record from the history (undo or redo); panes that change are framed anew. */
export function fromHistory(state: ReassemblyState, doc: Doc, past: Doc[], future: Doc[]): ReassemblyState {
  const panesChanged = doc.panes.left !== state.doc.panes.left || doc.panes.right !== state.doc.panes.right;
  let s: ReassemblyState = { ...state, doc, past, future, selectedPair: doc.pairs.some((p) => p.id === state.selectedPair) ? state.selectedPair : null };
  if (panesChanged) {
    s = { ...s, cameras: { left: frameView(s, 'left', doc), right: frameView(s, 'right', doc), result: frameView(s, 'result', doc) } };
  }
  return s;
}
