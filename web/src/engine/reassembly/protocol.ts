// Messages between the main thread (reassembly/client.ts) and a reassembly worker
// (reassembly/worker.ts). Typed arrays cross as transferables.
import type { AlignObject, ContinuityBuffers } from '../../app/reassembly/align';
import type { AlignOutcome } from '../../app/reassembly/result';

export interface GeneratedFragment {
  id: string;
  /** Flat xyz and unit normals in the fragment's own frame. */
  positions: Float64Array;
  normals: Float64Array;
  /** Row-major 4×4, own coordinates to the world: scattered, and assembled. */
  pose: number[];
  referencePose: number[];
}

export type ReassemblyRequest =
  | { id: number; type: 'generate'; index: number; points: number }
  | { id: number; type: 'add-fragment'; fragment: string; positions: Float64Array; normals: Float64Array }
  /** A point file (a shared scene's PLY): its points and normals (estimated when it has none). */
  | { id: number; type: 'parse'; name: string; bytes: Uint8Array }
  /** `sentAt`: performance.timeOrigin + performance.now() when posted (the worker says how long
   * the request waited for it: busy with a verification, a curvature, a similarity query).
   * `continuity`: the marks of both panes (gls-wasm's `align_continuity` instead of `align`). */
  | { id: number; type: 'align'; left: AlignObject; right: AlignObject; taps: Float64Array; sentAt: number; continuity?: ContinuityBuffers }
  /** Several starts around the taps' pose, refined and verified (the alternatives). */
  | { id: number; type: 'hypotheses'; left: AlignObject; right: AlignObject; taps: Float64Array; starts: number }
  /** The tangible mode's magnet: the ICP from a hand pose (B into A, row-major 4×4). */
  | { id: number; type: 'snap'; left: AlignObject; right: AlignObject; hand: number[] }
  /** κ·t of every point of a fragment at scale t (GLS, gls-wasm's Analyzer). */
  | { id: number; type: 'curvature'; fragment: string; t: number }
  /** Similarity query: D from `point` of `fragment` to every point of each of `fragments`, at `scales`. */
  | { id: number; type: 'similar'; fragment: string; point: number; fragments: string[]; scales: number[] }
  /** Prepares a group ahead of its first alignment (a new group in a pane). */
  | { id: number; type: 'prepare'; object: AlignObject }
  /** Forgets every fragment (the session was replaced). */
  | { id: number; type: 'reset' }
  /** The splat radius of each of `positions` (flat xyz, the points a pane draws): gls-wasm `splat_radii`. */
  | { id: number; type: 'splat-radii'; positions: Float32Array; k: number };

export type ReassemblyReply =
  | { type: 'ready'; version: string; fragments: number }
  | { type: 'failed'; error: string }
  | { id: number; type: 'generated'; fragment: GeneratedFragment; ms: number }
  | { id: number; type: 'added'; kept: number; ms: number }
  | { id: number; type: 'splat-radii'; radii: Float32Array; ms: number }
  | {
      id: number;
      type: 'parsed';
      positions: Float64Array;
      normals: Float64Array;
      /** Where the normals come from: the file's, or estimated (the file had none usable). */
      normalsSource: 'file' | 'estimated';
      /** ply, obj, stl or text. */
      format: string;
      /** A mesh's triangles (3 point indices each); empty when the file has no faces. */
      triangles: Uint32Array;
      ms: number;
    }
  /** A long request's stage (a file being parsed: "estimating normals"). */
  | { id: number; type: 'progress'; stage: string }
  | { id: number; type: 'reset' }
  | { id: number; type: 'prepared'; ms: number }
  | { id: number; type: 'curvature'; fragment: string; t: number; values: Float32Array; ms: number }
  /** D per point of each requested fragment, in order (NaN where undefined). */
  | { id: number; type: 'similar'; values: Float32Array[]; ms: number }
  | {
      id: number;
      type: 'aligned';
      outcome: AlignOutcome;
      /** Contact points of A and of B (in A's frame), flat xyz. */
      contactA: Float32Array;
      contactB: Float32Array;
      /** Time spent preparing group objects for this request (0 when cached). */
      prepareMs: number;
      /** From the request's posting to the worker starting it (ms). */
      waitMs: number;
    }
  | { id: number; type: 'snapped'; outcome: SnapOutcome }
  | { id: number; type: 'hypotheses'; poses: Hypothesis[]; uncertain: boolean; starts: number; ms: number }
  | { id: number; type: 'error'; error: string };

/** One refined, verified pose of the alternatives (gls-wasm's Hypotheses), the winner first. */
export interface Hypothesis {
  transform: number[];
  contact: number;
  penetration: number;
  /** The choice score: contact weighted by the taps' agreement, minus penetration. */
  score: number;
}

/** What the worker answers for a hand pose (gls-wasm's SnapResult). */
export interface SnapOutcome {
  /** Where the ICP went from the hand pose (B into A, row-major 4×4). */
  transform: number[];
  /** RMS of the last ICP pairs, −1 when none. */
  rms: number;
  /** Share of B's points touching A at that pose. */
  support: number;
  penetration: number;
  /** Offered as the snap (enough support, within reach of the hand). */
  snapped: boolean;
  /** The ICP's final distance threshold (the gauge's scale). */
  dT: number;
  ms: number;
}

/** The buffers of a message, to pass as the transfer list of `postMessage`. */
export function reassemblyTransferables(msg: ReassemblyRequest | ReassemblyReply): ArrayBuffer[] {
  const out: ArrayBuffer[] = [];
  const visit = (v: unknown, depth: number) => {
    if (ArrayBuffer.isView(v)) {
      if (v.buffer instanceof ArrayBuffer && !out.includes(v.buffer)) out.push(v.buffer);
    } else if (v && typeof v === 'object' && depth < 2) {
      for (const x of Object.values(v)) visit(x, depth + 1);
    }
  };
  visit(msg, 0);
  return out;
}
