// Opening a shared scene on this page: its record and view settings replace the current ones.
import { frameView, type CameraState } from './camera';
import { membersOf, type Anchor, type Doc, type FragmentMarks } from './doc';
import { fitCurvature, type PaneView, type ReassemblyState } from './state';

/** The view settings a shared scene carries for this page. */
export interface RestoredView {
  selectedPair: number | null;
  cameras: Record<PaneView, CameraState> | null;
  transparent: boolean;
  training: boolean;
  curvature: { on: boolean; scale: number };
}

/**
 * A shared scene's record and view, checked against the fragments loaded (what names a missing
 * fragment or point is dropped, never trusted): the record replaces the current one with an
 * empty undo history.
 */
export function restore(state: ReassemblyState, doc: Doc, view: RestoredView): ReassemblyState {
  const count = new Map(state.fragments.map((f) => [f.id, f.count]));
  const known = (id: string | null) => (id !== null && count.has(id) ? id : null);
  const anchorOk = (a: Anchor | null) => a === null || (count.has(a.fragment) && Number.isInteger(a.point) && a.point >= 0 && a.point < (count.get(a.fragment) as number));
  const seen = new Set<string>();
  const groups = doc.groups
    .map((g) => ({ id: g.id, fragments: g.fragments.filter((f) => {
        if (!count.has(f) || seen.has(f)) return false;
        seen.add(f);
        return true;
      }) }))
    .filter((g) => g.fragments.length >= 2);
  const poses = { ...state.doc.poses };
  for (const [id, m] of Object.entries(doc.poses)) if (count.has(id) && m.length === 16 && m.every(Number.isFinite)) poses[id] = m;
  // the continuity marks on known fragments, at points they have
  const marks: Record<string, FragmentMarks> = {};
  for (const [id, m] of Object.entries(doc.marks ?? {})) {
    const n = count.get(id);
    if (n === undefined) continue;
    const ok = (p: number) => Number.isInteger(p) && p >= 0 && p < n;
    const lines = m.lines.map((l) => l.filter(ok)).filter((l) => l.length > 0);
    const skin = m.skin.filter(ok);
    if (lines.length > 0 || skin.length > 0) marks[id] = { lines, skin };
  }
  const groupNumbers = [...groups.map((g) => g.id), ...doc.history.map((h) => h.group)].map((id) => Number(/^group-(\d+)$/.exec(id)?.[1] ?? 0));
  let next: Doc = {
    panes: { left: known(doc.panes.left), right: known(doc.panes.right) },
    pairs: doc.pairs.filter((p) => (p.left !== null || p.right !== null) && anchorOk(p.left) && anchorOk(p.right)),
    poses,
    groups,
    nextGroup: Math.max(doc.nextGroup, 1 + Math.max(0, ...groupNumbers)),
    lastPane: doc.lastPane === 'right' ? 'right' : 'left',
    history: doc.history,
    ...(Object.keys(marks).length > 0 ? { marks } : {}),
  };
  // One object per pane: B cannot be a member of A's group.
  if (next.panes.left !== null && next.panes.right !== null && membersOf(next, next.panes.left).includes(next.panes.right)) next = { ...next, panes: { ...next.panes, right: null }, pairs: [] };
  let s: ReassemblyState = {
    ...state,
    doc: next,
    past: [],
    future: [],
    result: null,
    resultError: null,
    similar: null,
    selectedPair: next.pairs.some((p) => p.id === view.selectedPair) ? view.selectedPair : null,
    transparent: view.transparent,
    training: view.training,
    // the scene's scale (the files' units) within the fragments' bounds; none: the session's default
    curvature: Number.isFinite(view.curvature.scale) ? { on: view.curvature.on, scale: view.curvature.scale, chosen: true } : { on: view.curvature.on, scale: state.curvature.scale, chosen: false },
  };
  s = { ...s, curvature: fitCurvature(s) };
  const cameras = view.cameras;
  s = { ...s, cameras: cameras ?? { left: frameView(s, 'left', next), right: frameView(s, 'right', next), result: frameView(s, 'result', next) } };
  return s;
}
