// The reassembly workflow's state (thesis chapter 5, ../shared/docs/REASSEMBLY.md): fragments
// in a selection strip, two manipulation panes (left: A, fixed; right: B, moved onto A), the
// undoable record (doc.ts: numbered constraint pairs between the panes, poses, the assembly
// groups that validated matches form, the continuity marks), the live alignment result
// (result.ts), the cameras (camera.ts) and the view toggles. Plain JSON, reduced by a pure
// function (commands.ts); no DOM, no three.js, no wasm.
import { defaultCamera, type CameraState } from './camera';
import { initialDirect, type DirectState } from './direct';
import type { Doc } from './doc';
import type { MarkMode } from './marks';
import type { Matrix, Vec3 } from './math';
import { initialRadiance, type RadianceScaling } from '../radiance';
import type { ResultState } from './result';
import type { SimilarQuery } from './similar';

export type Side = 'left' | 'right';
export type PaneView = Side | 'result';

/** What is known of a fragment without its points. */
export interface FragmentMeta {
  id: string;
  name: string;
  count: number;
  /** Centroid and bounding-box diagonal in the fragment's own coordinates. */
  centroid: Vec3;
  diag: number;
  /** Pose at load time and, for training scenes, in the reference assembly. */
  startPose: Matrix;
  referencePose: Matrix | null;
  /** Where it came from: the built-in demo (default) or a file the user opened. */
  source?: 'demo' | 'file';
  /** Whether its normals are the demo's exact ones (default), the file's, or estimated. */
  normals?: 'exact' | 'file' | 'estimated';
  /** The file's format (ply, obj, stl, text), for imported fragments. */
  format?: string;
}

/** The fragments shown: those not removed ("Remove fragment", undoable: the record keeps the list). */
export function shownFragments(state: Pick<ReassemblyState, 'fragments' | 'doc'>): FragmentMeta[] {
  const removed = state.doc.removed;
  return removed && removed.length > 0 ? state.fragments.filter((f) => !removed.includes(f.id)) : state.fragments;
}

/** True when the session has a reference assembly (the demo, or a scene that supplies one): training is offered. */
export function hasReference(state: Pick<ReassemblyState, 'fragments' | 'doc'>): boolean {
  return shownFragments(state).some((f) => f.referencePose !== null);
}

export interface ReassemblyState {
  status: 'loading' | 'ready' | 'error';
  loaded: number;
  total: number;
  error: string | null;
  fragments: FragmentMeta[];
  doc: Doc;
  past: Doc[];
  future: Doc[];
  selectedPair: number | null;
  /** Bumped at every change of what the alignment depends on (panes, pairs, poses). */
  input: number;
  result: ResultState | null;
  /** Why the latest alignment failed (null when it did not). */
  resultError: string | null;
  cameras: Record<PaneView, CameraState>;
  transparent: boolean;
  training: boolean;
  /** GLS aid: colour the fragments by κ·t at scale `scale` (the files' units; the slider sets it
   * as a fraction of the fragments' size, `curvatureBounds`). `chosen`: set by the user or a
   * shared scene; until then each session takes CURVATURE_FRACTION_DEFAULT of its size. */
  curvature: { on: boolean; scale: number; chosen?: boolean };
  /** GLS aid: the similarity query across the panes' fragments (a long-press on a surface), or null. */
  similar: SimilarQuery | null;
  /** Detail enhancement of the shading (app/radiance.ts); 'object' mode reads κ·t at the
   * curvature scale. */
  radianceScaling: RadianceScaling;
  /** Eye-dome lighting: edges outlined by depth in every pane (render/radiance-pass.ts). */
  eyeDome: boolean;
  /** The tangible mode in the result pane (direct.ts). */
  direct: DirectState;
  /** "Draw line" / "Mark skin": what a one-finger drag in a manipulation pane paints (marks.ts); null: it orbits. */
  markMode: MarkMode | null;
  /** Result latencies (ms) measured so far, the latest last (at most LATENCY_SAMPLES). */
  latencies: number[];
  /** Alignment requests superseded before they were sent, and results dropped as stale. */
  superseded: number;
  stale: number;
}

export const LATENCY_SAMPLES = 1000;
/** The curvature colouring's scales, relative to the fragments' size (`curvatureSize`: the median
 * bounding-box diagonal of the session's fragments), so metre and millimetre scans work alike:
 * geometric from MIN to MAX of the size (the slider), DEFAULT for a new session. The demo
 * statue's fragments (median diagonal 44.7) get 0.45 to 8.9, default 1.5, as before. */
export const CURVATURE_FRACTION_MIN = 0.01;
export const CURVATURE_FRACTION_MAX = 0.2;
export const CURVATURE_FRACTION_DEFAULT = 0.0335;
/** The scale before any fragment is loaded (the demo's default). */
export const DEFAULT_CURVATURE_SCALE = 1.5;

/** The size the curvature scale is relative to: the median diagonal of the shown fragments (1 when none). */
export function curvatureSize(state: Pick<ReassemblyState, 'fragments' | 'doc'>): number {
  const d = shownFragments(state)
    .map((f) => f.diag)
    .filter((x) => Number.isFinite(x) && x > 0)
    .sort((a, b) => a - b);
  return d.length > 0 ? d[Math.floor(d.length / 2)] : 1;
}

/** The curvature scale's bounds for a state's fragments (the files' units). */
export function curvatureBounds(state: Pick<ReassemblyState, 'fragments' | 'doc'>): [number, number] {
  const size = curvatureSize(state);
  return [CURVATURE_FRACTION_MIN * size, CURVATURE_FRACTION_MAX * size];
}

/** The curvature setting for the fragments shown: the session's default until one is chosen, else the chosen one within the bounds. */
export function fitCurvature(state: ReassemblyState): ReassemblyState['curvature'] {
  const c = state.curvature;
  // no fragments yet: nothing to be relative to
  if (shownFragments(state).length === 0) return c;
  const [lo, hi] = curvatureBounds(state);
  const scale = c.chosen ? Math.min(hi, Math.max(lo, c.scale)) : CURVATURE_FRACTION_DEFAULT * curvatureSize(state);
  return scale === c.scale ? c : { ...c, scale };
}

export function initialReassembly(): ReassemblyState {
  return {
    status: 'loading',
    loaded: 0,
    total: 0,
    error: null,
    fragments: [],
    doc: { panes: { left: null, right: null }, pairs: [], poses: {}, groups: [], nextGroup: 1, lastPane: 'left', history: [] },
    past: [],
    future: [],
    selectedPair: null,
    input: 0,
    result: null,
    resultError: null,
    cameras: { left: defaultCamera(), right: defaultCamera(), result: defaultCamera() },
    transparent: false,
    training: true,
    curvature: { on: false, scale: DEFAULT_CURVATURE_SCALE },
    similar: null,
    radianceScaling: initialRadiance(),
    eyeDome: false,
    direct: initialDirect(),
    markMode: null,
    latencies: [],
    superseded: 0,
    stale: 0,
  };
}
