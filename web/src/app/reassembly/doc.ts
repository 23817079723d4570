// The undoable record of the reassembly workflow (`Doc`: panes, pairs, poses, groups, the
// assembly's history, the continuity marks) and the queries on it: which fragments a pane shows, the object in the
// pane's frame, whether the engine can align. Every action that changes the record pushes the
// previous one on the undo history (history.ts); cameras, selection, results and toggles are
// not part of it.
import { invert, matrixKey, multiply, type Matrix } from './math';
import type { Side } from './state';

/** A point of a fragment, by index in the fragment's point list. */
export interface Anchor {
  fragment: string;
  point: number;
}

/** Constraint pair `id` (the number on both markers); a side is null while it is incomplete. */
export interface Pair {
  id: number;
  left: Anchor | null;
  right: Anchor | null;
}

/** Fragments assembled together (two or more); poses of the members are consistent. */
export interface Group {
  id: string;
  fragments: string[];
}

/**
 * What the assembly went through, oldest first (the shared scene's pairings and history):
 * a validated match joins `fragments` (B's object) to `group` with the constraint pairs it was
 * computed from and its transform (B's frame into A's); an ungroup dissolves `group`.
 */
export type AssemblyEvent =
  | { op: 'join'; group: string; fragments: string[]; pairs: Pair[]; transform: Matrix }
  | { op: 'ungroup'; group: string; fragments: string[] };

/** A fragment's continuity marks (marks.ts): its lines (each a stroke's point indices, in
 * stroke order) and its marked skin patch (point indices, each once). */
export interface FragmentMarks {
  lines: number[][];
  skin: number[];
}

/** The undoable record. */
export interface Doc {
  /** The fragment each pane was given; a pane shows that fragment's whole group. */
  panes: { left: string | null; right: string | null };
  pairs: Pair[];
  /** Current pose of every fragment (its coordinates to the world). */
  poses: Record<string, Matrix>;
  groups: Group[];
  nextGroup: number;
  /** The pane assigned last (a thumbnail tap goes to the free pane, else this one). */
  lastPane: Side;
  history: AssemblyEvent[];
  /** Fragments removed from the session ("Remove fragment"; undo brings them back). */
  removed?: string[];
  /** Continuity marks by fragment (marks.ts); absent or without an entry: none. */
  marks?: Record<string, FragmentMarks>;
}

export function other(side: Side): Side {
  return side === 'left' ? 'right' : 'left';
}

export function groupOf(doc: Doc, fragment: string): Group | null {
  return doc.groups.find((g) => g.fragments.includes(fragment)) ?? null;
}

/** The fragments a pane given `fragment` shows: its group, or itself. */
export function membersOf(doc: Doc, fragment: string): string[] {
  return groupOf(doc, fragment)?.fragments ?? [fragment];
}

export function isComplete(p: Pair): p is Pair & { left: Anchor; right: Anchor } {
  return p.left !== null && p.right !== null;
}

/**
 * The object a pane shows, in the frame of the pane's fragment: its members and each member's
 * transform into that frame (`P_frame⁻¹ P_member`). `key` names it for the engine's cache.
 */
export interface PaneObject {
  frame: string;
  members: string[];
  toFrame: Matrix[];
  key: string;
}

export function paneObject(doc: Doc, side: Side): PaneObject | null {
  const frame = doc.panes[side];
  if (frame === null) return null;
  const members = membersOf(doc, frame);
  if (members.length === 1) return { frame, members, toFrame: [[1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1]], key: frame };
  const inv = invert(doc.poses[frame]);
  const toFrame = members.map((m) => multiply(inv, doc.poses[m]));
  const key = `${frame}|${members.map((m, k) => `${m}:${matrixKey(toFrame[k])}`).join('|')}`;
  return { frame, members, toFrame, key };
}

/** Names both pane objects (a result is for these objects only). */
export function objectsKey(doc: Doc): string {
  return `${paneObject(doc, 'left')?.key ?? '-'}#${paneObject(doc, 'right')?.key ?? '-'}`;
}

/** Both panes hold objects and at least one pair is complete: the engine can align. */
export function alignable(doc: Doc): boolean {
  return doc.panes.left !== null && doc.panes.right !== null && doc.pairs.some(isComplete);
}
