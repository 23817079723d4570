// The constraint pairs: a tap on a pane's object completes the oldest pair open on the other
// side or opens a new one; markers move (a drag is one undo step) and are deleted.
import type { ReassemblyCommand } from './commands';
import { membersOf, other, type Anchor, type Pair } from './doc';
import { record } from './history';
import type { ReassemblyState, Side } from './state';

/** A tap on pane `side` at `anchor`. */
export function tap(state: ReassemblyState, side: Side, anchor: Anchor): ReassemblyState {
  const { doc } = state;
  const shown = doc.panes[side];
  if (shown === null || !membersOf(doc, shown).includes(anchor.fragment)) return state;
  const o = other(side);
  // Complete the oldest pair opened in the other pane; else open a new one.
  const open = doc.pairs.find((p) => p[side] === null && p[o] !== null);
  if (open) {
    const pairs = doc.pairs.map((p) => (p === open ? { ...p, [side]: anchor } : p));
    return { ...record(state, { ...doc, pairs }), selectedPair: open.id };
  }
  const id = doc.pairs.reduce((m, p) => Math.max(m, p.id), 0) + 1;
  const pair: Pair = { id, left: null, right: null, [side]: anchor };
  return { ...record(state, { ...doc, pairs: [...doc.pairs, pair] }), selectedPair: id };
}

export function moveMarker(state: ReassemblyState, cmd: Extract<ReassemblyCommand, { type: 'marker/move' }>): ReassemblyState {
  const { doc } = state;
  const pair = doc.pairs.find((p) => p.id === cmd.pair);
  const shown = doc.panes[cmd.side];
  if (!pair || pair[cmd.side] === null || shown === null || !membersOf(doc, shown).includes(cmd.anchor.fragment)) return state;
  const cur = pair[cmd.side] as Anchor;
  const same = cur.fragment === cmd.anchor.fragment && cur.point === cmd.anchor.point;
  const pairs = same ? doc.pairs : doc.pairs.map((p) => (p === pair ? { ...p, [cmd.side]: cmd.anchor } : p));
  const next = same ? doc : { ...doc, pairs };
  // A drag is one undo step: the record before it is recorded at its start.
  if (cmd.phase === 'start') return { ...record(state, next), selectedPair: cmd.pair };
  return next === doc ? state : { ...state, doc: next };
}

export function deleteMarker(state: ReassemblyState, id: number, side: Side): ReassemblyState {
  const { doc } = state;
  const pair = doc.pairs.find((p) => p.id === id);
  if (!pair || pair[side] === null) return state;
  const rest: Pair = { ...pair, [side]: null };
  const pairs = rest.left === null && rest.right === null ? doc.pairs.filter((p) => p !== pair) : doc.pairs.map((p) => (p === pair ? rest : p));
  return { ...record(state, { ...doc, pairs }), selectedPair: pairs.some((p) => p.id === id) ? id : null };
}
