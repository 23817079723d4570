// The reassembly workflow's state <-> the scene document (share/document.ts). Pure: no DOM.
//
// - fragments: id, name, count, and the current pose of each (the host adds hashes and bytes);
// - pairings: one per validated match (`join-1`, `join-2`, … in the order they were made: the
//   constraint pairs it was computed from and its transform, B's frame into A's), and `open`,
//   the pairs between the panes not validated yet;
// - groups, and history: the joins and ungroups that led to them, oldest first;
// - reference: the reference assembly's poses (training scenes);
// - view: `page: "reassemble"` (share links open this page), the panes, the last-used pane,
//   the selected pair, the cameras, and the toggles (transparent, training, curvature); and
//   `marks`, the continuity marks by fragment (`{ lines: [[point…]…], skin: [point…] }`, point
//   indices; left out when there are none, so older documents read the same).
// Numbers are rounded to 12 significant digits, so that restoring a document and capturing it
// again gives the same document back.
import type { CameraState } from '../../app/reassembly/camera';
import type { Anchor, AssemblyEvent, Doc, FragmentMarks, Pair } from '../../app/reassembly/doc';
import type { RestoredView } from '../../app/reassembly/restore';
import { shownFragments, type FragmentMeta, type PaneView, type ReassemblyState, type Side } from '../../app/reassembly/state';
import type { Matrix, SceneDocument, SceneHistoryEntry, ScenePair, ScenePairing } from '../document';

/** The view key naming the page a scene opens in. */
export const PAGE = 'reassemble';
export const OPEN_PAIRING = 'open';

type Rest = Omit<SceneDocument, 'formatVersion' | 'fragments'>;

function round(x: number): number {
  return Number(x.toPrecision(12));
}

function roundAll(m: readonly number[]): number[] {
  return m.map(round);
}

function camera(c: CameraState): CameraState {
  return { yaw: round(c.yaw), pitch: round(c.pitch), distance: round(c.distance), target: roundAll(c.target) as CameraState['target'] };
}

/** Every fragment's pose in the document: the current one, rounded. */
export function documentPose(state: ReassemblyState, id: string): Matrix {
  const f = state.fragments.find((x) => x.id === id);
  return roundAll(state.doc.poses[id] ?? f?.startPose ?? []);
}

/** The document's pairings, groups, history, reference and view for a reassembly state. */
export function reassemblyRest(state: ReassemblyState, title: string): Rest {
  const { doc } = state;
  const pairings: ScenePairing[] = [];
  const history: SceneHistoryEntry[] = [];
  const shown = shownFragments(state);
  const kept = new Set(shown.map((f) => f.id));
  // a removed fragment leaves the document, and so do the events that name it
  const names = (e: AssemblyEvent) => e.fragments.every((f) => kept.has(f)) && (e.op !== 'join' || e.pairs.every((p) => (!p.left || kept.has(p.left.fragment)) && (!p.right || kept.has(p.right.fragment))));
  let joins = 0;
  for (const e of doc.history.filter(names)) {
    if (e.op === 'join') {
      const id = `join-${++joins}`;
      pairings.push({ id, pairs: e.pairs, validated: true, result: roundAll(e.transform) });
      history.push({ op: 'join', group: e.group, fragments: e.fragments, pairing: id });
    } else {
      history.push({ op: 'ungroup', group: e.group, fragments: e.fragments });
    }
  }
  if (doc.pairs.length > 0) pairings.push({ id: OPEN_PAIRING, pairs: doc.pairs, validated: false });
  const reference: Record<string, Matrix> = {};
  for (const f of shown) if (f.referencePose) reference[f.id] = roundAll(f.referencePose);
  const sources: Record<string, string> = {};
  const normals: Record<string, string> = {};
  for (const f of shown) {
    sources[f.id] = f.source ?? 'demo';
    normals[f.id] = f.normals ?? 'exact';
  }
  const marks: Record<string, FragmentMarks> = {};
  for (const f of shown) {
    const m = doc.marks?.[f.id];
    if (m && (m.lines.length > 0 || m.skin.length > 0)) marks[f.id] = { lines: m.lines.map((l) => [...l]), skin: [...m.skin] };
  }
  const c = state.cameras;
  return {
    title,
    pairings,
    groups: doc.groups,
    history,
    analysis: { scales: [] },
    ...(Object.keys(reference).length > 0 ? { reference: { poses: reference } } : {}),
    view: {
      page: PAGE,
      panes: doc.panes,
      lastPane: doc.lastPane,
      selectedPair: state.selectedPair,
      cameras: { left: camera(c.left), right: camera(c.right), result: camera(c.result) },
      transparent: state.transparent,
      training: state.training,
      curvature: { on: state.curvature.on, scale: round(state.curvature.scale) },
      sources,
      normals,
      ...(Object.keys(marks).length > 0 ? { marks } : {}),
    },
  };
}

/** The continuity marks a document's view carries (point indices, checked against the
 * fragments' counts on restore: app/reassembly/restore.ts); none: an empty record. */
function marksOf(v: Record<string, unknown>, ids: Set<string>): Record<string, FragmentMarks> {
  const out: Record<string, FragmentMarks> = {};
  if (!isRecord(v.marks)) return out;
  const indices = (x: unknown): number[] => (Array.isArray(x) ? x.filter((p): p is number => Number.isInteger(p) && (p as number) >= 0) : []);
  for (const [id, m] of Object.entries(v.marks)) {
    if (!ids.has(id) || !isRecord(m)) continue;
    const lines = Array.isArray(m.lines) ? m.lines.map(indices).filter((l) => l.length > 0) : [];
    const skin = [...new Set(indices(m.skin))];
    if (lines.length > 0 || skin.length > 0) out[id] = { lines, skin };
  }
  return out;
}

/** Where each fragment of a document came from and its normals (view.sources / view.normals; a
 * document without them: the demo's fragments have a reference pose, other fragments are files). */
export function fragmentInfo(d: SceneDocument): Record<string, Pick<FragmentMeta, 'source' | 'normals'>> {
  const v = isRecord(d.view) ? d.view : {};
  const sources = isRecord(v.sources) ? v.sources : {};
  const normals = isRecord(v.normals) ? v.normals : {};
  const reference = referencePoses(d);
  const out: Record<string, Pick<FragmentMeta, 'source' | 'normals'>> = {};
  for (const f of d.fragments) {
    const source = sources[f.id] === 'demo' || sources[f.id] === 'file' ? sources[f.id] : reference[f.id] ? 'demo' : 'file';
    const n = normals[f.id];
    out[f.id] = { source: source as 'demo' | 'file', normals: n === 'exact' || n === 'file' || n === 'estimated' ? n : source === 'demo' ? 'exact' : 'file' };
  }
  return out;
}

function isRecord(v: unknown): v is Record<string, unknown> {
  return typeof v === 'object' && v !== null && !Array.isArray(v);
}

function finite(v: unknown): v is number {
  return typeof v === 'number' && Number.isFinite(v);
}

function cameraOf(v: unknown): CameraState | null {
  if (!isRecord(v) || !finite(v.yaw) || !finite(v.pitch) || !finite(v.distance) || !(v.distance > 0)) return null;
  const t = v.target;
  if (!Array.isArray(t) || t.length !== 3 || !t.every(finite)) return null;
  return { yaw: v.yaw, pitch: v.pitch, distance: v.distance, target: [t[0], t[1], t[2]] };
}

function copyPair(p: ScenePair): Pair {
  const a = (x: ScenePair['left']): Anchor | null => (x ? { fragment: x.fragment, point: x.point } : null);
  return { id: p.id, left: a(p.left), right: a(p.right) };
}

/** The record and the view settings a (normalised) document gives the reassembly page. */
export function reassemblyFromDocument(d: SceneDocument): { doc: Doc; view: RestoredView } {
  const v = isRecord(d.view) ? d.view : {};
  const ids = new Set(d.fragments.map((f) => f.id));
  const paneOf = (x: unknown): string | null => (typeof x === 'string' && ids.has(x) ? x : null);
  const panes = isRecord(v.panes) ? { left: paneOf(v.panes.left), right: paneOf(v.panes.right) } : { left: null, right: null };
  const poses: Record<string, Matrix> = {};
  for (const f of d.fragments) poses[f.id] = [...f.pose];
  const byId = new Map(d.pairings.map((p) => [p.id, p]));
  const open = d.pairings.find((p) => p.id === OPEN_PAIRING && !p.validated);
  const history: AssemblyEvent[] = d.history.map((h) => {
    if (h.op === 'ungroup') return { op: 'ungroup', group: h.group, fragments: [...h.fragments] };
    const p = h.pairing ? byId.get(h.pairing) : undefined;
    return { op: 'join', group: h.group, fragments: [...h.fragments], pairs: (p?.pairs ?? []).map(copyPair), transform: p?.result ? [...p.result] : [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1] };
  });
  const cams = isRecord(v.cameras) ? (['left', 'right', 'result'] as PaneView[]).map((k) => cameraOf((v.cameras as Record<string, unknown>)[k])) : [];
  const curvature = isRecord(v.curvature) ? v.curvature : {};
  const lastPane: Side = v.lastPane === 'right' ? 'right' : 'left';
  const marks = marksOf(v, ids);
  return {
    doc: {
      panes,
      pairs: (open?.pairs ?? []).map(copyPair),
      poses,
      groups: d.groups.map((g) => ({ id: g.id, fragments: [...g.fragments] })),
      nextGroup: 1,
      lastPane,
      history,
      ...(Object.keys(marks).length > 0 ? { marks } : {}),
    },
    view: {
      selectedPair: finite(v.selectedPair) ? v.selectedPair : null,
      cameras: cams.length === 3 && cams.every((c) => c !== null) ? { left: cams[0] as CameraState, right: cams[1] as CameraState, result: cams[2] as CameraState } : null,
      transparent: v.transparent === true,
      training: v.training !== false,
      // no scale: NaN, the session's default (app/reassembly/state.ts fitCurvature)
      curvature: { on: curvature.on === true, scale: finite(curvature.scale) ? curvature.scale : Number.NaN },
    },
  };
}

/** The reference poses a document carries (training scenes), by fragment id. */
export function referencePoses(d: SceneDocument): Record<string, Matrix> {
  return d.reference?.poses ?? {};
}
