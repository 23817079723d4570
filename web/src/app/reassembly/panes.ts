// Giving a fragment to a pane: the pane shows the fragment's whole group; the same object is
// never on both sides; a thumbnail tap goes to the free pane, else to the one assigned last.
import { frameView } from './camera';
import { membersOf, other, type Doc } from './doc';
import { record } from './history';
import type { ReassemblyState, Side } from './state';

export function assign(state: ReassemblyState, side: Side, fragment: string): ReassemblyState {
  const { doc } = state;
  if (!state.fragments.some((f) => f.id === fragment)) return state;
  if (doc.panes[side] === fragment) return state;
  const members = membersOf(doc, fragment);
  const panes = { ...doc.panes, [side]: fragment };
  // The same object cannot be on both sides: it moves.
  const o = other(side);
  if (panes[o] !== null && members.includes(panes[o] as string)) panes[o] = null;
  const next: Doc = { ...doc, panes, pairs: [], lastPane: side };
  let s = record(state, next);
  s = { ...s, selectedPair: null, cameras: { ...s.cameras, [side]: frameView(s, side, next) } };
  if (side === 'left' || panes.left === null) s = { ...s, cameras: { ...s.cameras, result: frameView(s, 'result', next) } };
  return s;
}

export function freePane(doc: Doc): Side {
  if (doc.panes.left === null) return 'left';
  if (doc.panes.right === null) return 'right';
  return doc.lastPane;
}
