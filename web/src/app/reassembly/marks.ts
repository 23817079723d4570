// Continuity marks for eroded fragments (issue 14, item 5): when two breaks no longer touch, the
// user draws feature lines (a ridge, a rim, a painted band's edge) on each fragment and marks a
// patch of the outer skin that continues across the gap; the aligner makes them continuous
// (pharos_registration::continuity). The marks are part of the record (doc.ts `marks`),
// attached to fragments by point index (file indices, as the pairs' anchors), so they follow
// the fragment through re-posing and grouping: a stroke is one undo step, "Clear marks" one.
// The paint mode ("Draw line", "Mark skin") is a view setting beside the record.
import { membersOf, type Anchor, type Doc, type FragmentMarks } from './doc';
import { record } from './history';
import type { ReassemblyState, Side } from './state';

/** What a one-finger drag in a manipulation pane paints while a mode is on. */
export type MarkMode = 'line' | 'skin';

export type { FragmentMarks } from './doc';

const NONE: FragmentMarks = { lines: [], skin: [] };

export function marksOf(doc: Doc, fragment: string): FragmentMarks {
  return doc.marks?.[fragment] ?? NONE;
}

/** The fragments a pane shows (its object's members), none when it is empty. */
function paneMembers(doc: Doc, side: Side): string[] {
  const f = doc.panes[side];
  return f === null ? [] : membersOf(doc, f);
}

/**
 * The marks of a pane's object, members in their group's order: its lines (each with its
 * fragment; the k-th of the left pane continues into the k-th of the right pane) and its skin
 * points.
 */
export function paneMarks(doc: Doc, side: Side): { lines: { fragment: string; points: number[] }[]; skin: Anchor[] } {
  const lines: { fragment: string; points: number[] }[] = [];
  const skin: Anchor[] = [];
  for (const f of paneMembers(doc, side)) {
    const m = marksOf(doc, f);
    for (const points of m.lines) lines.push({ fragment: f, points });
    for (const point of m.skin) skin.push({ fragment: f, point });
  }
  return { lines, skin };
}

/** Counts for the test interface: lines and skin points on a pane's object. */
export function paneMarkCounts(doc: Doc, side: Side): { lines: number; skinPoints: number } {
  let lines = 0;
  let skinPoints = 0;
  for (const f of paneMembers(doc, side)) {
    const m = marksOf(doc, f);
    lines += m.lines.length;
    skinPoints += m.skin.length;
  }
  return { lines, skinPoints };
}

/** Both panes carry marks that pair up (a line on each side, or skin on each): the alignment takes the continuity path. */
export function hasContinuity(doc: Doc): boolean {
  const a = paneMarkCounts(doc, 'left');
  const b = paneMarkCounts(doc, 'right');
  return (a.lines > 0 && b.lines > 0) || (a.skinPoints > 0 && b.skinPoints > 0);
}

function withMarks(doc: Doc, fragment: string, m: FragmentMarks): Doc {
  const marks = { ...doc.marks };
  if (m.lines.length === 0 && m.skin.length === 0) delete marks[fragment];
  else marks[fragment] = m;
  return { ...doc, marks };
}

/**
 * A stroke's points in pane `side` (`anchors`: those the drag went over since its last event).
 * A line stroke is one line on the fragment of its first point (points on other members of a
 * group are left out), its points in stroke order, a point repeated at once kept once; a skin
 * stroke adds each point to its fragment's patch. `start` records the record before the stroke
 * (one undo step), `move` extends it.
 */
export function stroke(state: ReassemblyState, side: Side, mode: MarkMode, anchors: Anchor[], phase: 'start' | 'move'): ReassemblyState {
  const { doc } = state;
  const shown = new Set(paneMembers(doc, side));
  const ok = anchors.filter((a) => shown.has(a.fragment) && Number.isInteger(a.point) && a.point >= 0);
  if (ok.length === 0) return state;
  let next = doc;
  if (mode === 'line') {
    const fragment = ok[0].fragment;
    const m = marksOf(doc, fragment);
    const open = phase === 'move' && m.lines.length > 0;
    const line = open ? [...m.lines[m.lines.length - 1]] : [];
    for (const a of ok) if (a.fragment === fragment && line[line.length - 1] !== a.point) line.push(a.point);
    if (open && line.length === m.lines[m.lines.length - 1].length) return state;
    const lines = open ? [...m.lines.slice(0, -1), line] : [...m.lines, line];
    next = withMarks(doc, fragment, { ...m, lines });
  } else {
    const byFragment = new Map<string, number[]>();
    for (const a of ok) {
      const list = byFragment.get(a.fragment);
      if (list) list.push(a.point);
      else byFragment.set(a.fragment, [a.point]);
    }
    for (const [fragment, points] of byFragment) {
      const m = marksOf(next, fragment);
      const have = new Set(m.skin);
      const added: number[] = [];
      for (const p of points) {
        if (have.has(p)) continue;
        have.add(p);
        added.push(p);
      }
      if (added.length > 0) next = withMarks(next, fragment, { ...m, skin: [...m.skin, ...added] });
    }
  }
  if (phase === 'start') return record(state, next);
  return next === doc ? state : { ...state, doc: next };
}

/** "Clear marks": the marks of the fragments in both panes go, one undo step (nothing to clear: no step). */
export function clearMarks(state: ReassemblyState): ReassemblyState {
  const { doc } = state;
  const members = [...paneMembers(doc, 'left'), ...paneMembers(doc, 'right')].filter((f) => doc.marks?.[f] !== undefined);
  if (members.length === 0) return state;
  const marks = { ...doc.marks };
  for (const f of members) delete marks[f];
  return record(state, { ...doc, marks });
}
