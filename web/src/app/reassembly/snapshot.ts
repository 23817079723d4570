// The snapshot of the reassembly state that the test interface's `state()` returns (test-api.ts):
// a detached JSON copy, with what the tests read derived (current, errors, undo).
import type { RadianceScaling } from '../radiance';
import { jsonCopy } from '../store';
import type { CameraState } from './camera';
import { groupOf, type Doc, type Group, type Pair } from './doc';
import { paneMarkCounts, type MarkMode } from './marks';
import type { Matrix, PoseError } from './math';
import { canValidate, fragmentErrors, resultError, type AlignHypothesis, type FragmentError, type ResultState } from './result';
import type { SimilarQuery } from './similar';
import { hasReference, shownFragments, type PaneView, type ReassemblyState } from './state';

export interface ReassemblySnapshot {
  status: ReassemblyState['status'];
  loaded: number;
  total: number;
  error: string | null;
  panes: Doc['panes'];
  pairs: Pair[];
  selectedPair: number | null;
  /** The transform of B (the right pane's fragment) into A's frame, row-major 4×4. */
  result:
    | (Omit<ResultState, 'objects' | 'input' | 'aligned' | 'hypotheses' | 'continuity'> & {
        /** The continuity path's figures (units of the larger diagonal), null when the result came from the taps and the ICP. */
        continuity: { tapRms: number; skinRms: number; lineRms: number; faceGap: number; faceRms: number; marksUsed: number } | null;
        /** False while newer input is being aligned. */
        current: boolean;
        /** Against the reference assembly (training scenes). */
        error: PoseError | null;
        /** The alternatives are computed (several starts, verified, once the input settles). */
        verified: boolean;
        /** The shown pose's choice score, null before the verification. */
        score: number | null;
        /** A distinct alternative scores nearly as well (or better): the pose may be wrong. */
        uncertain: boolean;
        /** Every verified pose, the winner first, and the index of the one shown ("Next alternative"). */
        alternatives: AlignHypothesis[];
        alternative: number;
        /** Time of the verification in the worker (ms), null before. */
        verifyMs: number | null;
      })
    | null;
  resultError: string | null;
  /** The continuity marks: the paint mode, and the lines and skin points on each pane's object. */
  marks: { mode: MarkMode | null; left: { lines: number; skinPoints: number }; right: { lines: number; skinPoints: number } };
  groups: Group[];
  fragments: {
    id: string;
    name: string;
    count: number;
    source: 'demo' | 'file';
    normals: 'exact' | 'file' | 'estimated';
    placed: boolean;
    group: string | null;
    pose: Matrix;
    referencePose: Matrix | null;
    error: FragmentError | null;
  }[];
  canUndo: boolean;
  canRedo: boolean;
  canValidate: boolean;
  transparent: boolean;
  training: boolean;
  /** The session has a reference assembly (the demo): the Training panel and the reference error are offered. */
  hasReference: boolean;
  curvature: { on: boolean; scale: number };
  similar: SimilarQuery | null;
  radianceScaling: RadianceScaling;
  eyeDome: boolean;
  cameras: Record<PaneView, CameraState>;
  /** The tangible mode: `handPose` and the preview's `transform` are B into A's frame (row-major
   * 4×4); `clutch` true while engaged; `behind`: hand poses moved since the preview's. */
  direct: {
    on: boolean;
    clutch: boolean;
    preview: { transform: Matrix; rms: number; support: number; behind: number } | null;
    handPose: Matrix | null;
    /** Hand poses so far, the latest the magnet answered, and moves ignored (clutch released). */
    moves: number;
    answered: number;
    ignored: number;
    /** The world turn of the result pane's content by the second hand (row-major 4×4). */
    aTurn: Matrix;
  };
  latencies: number[];
  superseded: number;
  stale: number;
}

export function reassemblySnapshot(state: ReassemblyState): ReassemblySnapshot {
  const errors = fragmentErrors(state);
  const r = state.result;
  return jsonCopy({
    status: state.status,
    loaded: state.loaded,
    total: state.total,
    error: state.error,
    panes: state.doc.panes,
    pairs: state.doc.pairs,
    selectedPair: state.selectedPair,
    result: r
      ? {
          left: r.left,
          right: r.right,
          transform: r.transform,
          rms: r.rms,
          iterations: r.iterations,
          ms: r.ms,
          pairsUsed: r.pairsUsed,
          method: r.method,
          dT: r.dT,
          contact: r.contact,
          penetration: r.penetration,
          latencyMs: r.latencyMs,
          current: r.input === state.input,
          error: resultError(state),
          verified: r.hypotheses !== null,
          score: r.hypotheses ? r.hypotheses.poses[r.hypotheses.shown].score : null,
          uncertain: r.hypotheses?.uncertain ?? false,
          alternatives: r.hypotheses?.poses ?? [],
          alternative: r.hypotheses?.shown ?? 0,
          verifyMs: r.hypotheses?.ms ?? null,
          continuity: r.continuity ? { tapRms: r.continuity.tapRms, skinRms: r.continuity.skinRms, lineRms: r.continuity.lineRms, faceGap: r.continuity.faceGap, faceRms: r.continuity.faceRms, marksUsed: r.continuity.marksUsed } : null,
        }
      : null,
    resultError: state.resultError,
    marks: { mode: state.markMode, left: paneMarkCounts(state.doc, 'left'), right: paneMarkCounts(state.doc, 'right') },
    groups: state.doc.groups,
    fragments: shownFragments(state).map((f) => {
      const g = groupOf(state.doc, f.id);
      return {
        id: f.id,
        name: f.name,
        count: f.count,
        source: f.source ?? 'demo',
        normals: f.normals ?? 'exact',
        placed: g !== null,
        group: g?.id ?? null,
        pose: state.doc.poses[f.id] ?? f.startPose,
        referencePose: f.referencePose,
        error: errors[f.id] ?? null,
      };
    }),
    canUndo: state.past.length > 0,
    canRedo: state.future.length > 0,
    canValidate: canValidate(state),
    transparent: state.transparent,
    training: state.training,
    hasReference: hasReference(state),
    curvature: { on: state.curvature.on, scale: state.curvature.scale },
    similar: state.similar,
    radianceScaling: state.radianceScaling,
    eyeDome: state.eyeDome,
    cameras: state.cameras,
    direct: {
      on: state.direct.on,
      clutch: state.direct.clutch,
      preview: state.direct.preview ? { transform: state.direct.preview.transform, rms: state.direct.preview.rms, support: state.direct.preview.support, behind: state.direct.seq - state.direct.preview.seq } : null,
      handPose: state.direct.handPose,
      moves: state.direct.seq,
      answered: state.direct.answered,
      ignored: state.direct.ignored,
      aTurn: state.direct.aTurn,
    },
    latencies: state.latencies,
    superseded: state.superseded,
    stale: state.stale,
  });
}
