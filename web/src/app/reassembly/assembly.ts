// The assembly groups: validating the current result joins B's group to A's (B's members take
// the result's poses, the event goes into the record's history); ungrouping dissolves a group.
import { frameView } from './camera';
import { groupOf, isComplete, membersOf, type AssemblyEvent, type Doc, type Group } from './doc';
import { record } from './history';
import { canValidate, resultPoses, type ResultState } from './result';
import type { ReassemblyState } from './state';

export function validate(state: ReassemblyState): ReassemblyState {
  if (!canValidate(state)) return state;
  const { doc } = state;
  const a = doc.panes.left as string;
  const poses = { ...doc.poses, ...resultPoses(state) };
  const ga = groupOf(doc, a);
  const bMembers = membersOf(doc, doc.panes.right as string);
  const gb = groupOf(doc, doc.panes.right as string);
  let groups = doc.groups.filter((g) => g !== ga && g !== gb);
  let nextGroup = doc.nextGroup;
  if (ga) groups = [...groups, { id: ga.id, fragments: [...ga.fragments, ...bMembers] }];
  else groups = [...groups, { id: `group-${nextGroup++}`, fragments: [a, ...bMembers] }];
  // Keep the groups in creation order.
  groups.sort((x, y) => Number(x.id.split('-')[1]) - Number(y.id.split('-')[1]));
  const joined = groups.find((g) => g.fragments.includes(a)) as Group;
  const event: AssemblyEvent = { op: 'join', group: joined.id, fragments: bMembers, pairs: doc.pairs.filter(isComplete), transform: (state.result as ResultState).transform };
  const history = [...doc.history, event];
  const next: Doc = { ...doc, poses, groups, nextGroup, pairs: [], panes: { left: a, right: null }, lastPane: 'right', history };
  const s = record(state, next);
  return { ...s, result: null, selectedPair: null, cameras: { ...s.cameras, left: frameView(s, 'left', next), result: frameView(s, 'result', next) } };
}

export function ungroup(state: ReassemblyState, fragment: string): ReassemblyState {
  const { doc } = state;
  const g = groupOf(doc, fragment);
  if (!g) return state;
  const groups = doc.groups.filter((x) => x !== g);
  const history: AssemblyEvent[] = [...doc.history, { op: 'ungroup', group: g.id, fragments: g.fragments }];
  return { ...record(state, { ...doc, groups, pairs: [], history }), selectedPair: null };
}

/**
 * Removes a fragment from the session (undoable: the record lists it as removed and undo brings
 * it back with its group): it leaves the panes and its group (a group left with one member is
 * dissolved), and the pairs on it go.
 */
export function removeFragment(state: ReassemblyState, fragment: string): ReassemblyState {
  const { doc } = state;
  if (!state.fragments.some((f) => f.id === fragment) || doc.removed?.includes(fragment)) return state;
  const groups = doc.groups.map((g) => (g.fragments.includes(fragment) ? { ...g, fragments: g.fragments.filter((f) => f !== fragment) } : g)).filter((g) => g.fragments.length >= 2);
  const inPane = (side: 'left' | 'right') => doc.panes[side] !== null && membersOf(doc, doc.panes[side] as string).includes(fragment);
  const panes = { left: inPane('left') ? null : doc.panes.left, right: inPane('right') ? null : doc.panes.right };
  const touched = panes.left !== doc.panes.left || panes.right !== doc.panes.right;
  const pairs = touched ? [] : doc.pairs.filter((p) => p.left?.fragment !== fragment && p.right?.fragment !== fragment);
  const next: Doc = { ...doc, panes, groups, pairs, removed: [...(doc.removed ?? []), fragment] };
  const s = record(state, next);
  return { ...s, selectedPair: null, result: touched ? null : s.result };
}

/** The fragment "Remove fragment" acts on: the last-used pane's, else the other pane's. */
export function removalTarget(doc: Doc): string | null {
  const last = doc.panes[doc.lastPane];
  return last ?? doc.panes[doc.lastPane === 'left' ? 'right' : 'left'];
}
