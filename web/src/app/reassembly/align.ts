// From the workflow's state to an alignment request for the engine: the two pane objects (a
// fragment, or a group in the frame of the pane's fragment), the complete pairs as tap
// coordinates in those frames and, when both panes carry continuity marks (marks.ts), the marks
// as flat buffers in the same frames. Pure: the point buffers come through `PointSource`.
import { apply, rotate, type Matrix } from './math';
import { alignable, isComplete, objectsKey, paneObject, type Anchor, type Doc, type PaneObject } from './doc';
import { hasContinuity, paneMarks } from './marks';
import type { AlignTicket } from './result';
import type { ReassemblyState } from './state';

/** The points of a fragment in its own frame (what the views keep). */
export type PointSource = (fragment: string) => { positions: ArrayLike<number>; normals: ArrayLike<number> } | undefined;

export interface AlignObject {
  /** Cache key of the prepared object in the engine (a fragment id for a single fragment). */
  key: string;
  members: string[];
  /** Row-major 4×4 per member: its coordinates into the object's frame. */
  toFrame: Matrix[];
}

export interface AlignRequest {
  ticket: AlignTicket;
  left: AlignObject;
  right: AlignObject;
  /** 12 numbers per complete pair: A point, A normal, B point, B normal (object frames). */
  taps: Float64Array;
  /** The continuity marks when both panes carry some (the worker then aligns with
   * gls-wasm's `align_continuity`); absent: the taps and the ICP (`align`). */
  continuity?: ContinuityBuffers;
}

/** The marks as `Aligner.align_continuity` takes them, each object's frame. */
export interface ContinuityBuffers {
  /** 6 numbers per marked skin point: x y z nx ny nz (empty on both sides unless both have skin). */
  skinA: Float64Array;
  skinB: Float64Array;
  /** 3 numbers per line point, the lines one after another. */
  linesA: Float64Array;
  linesB: Float64Array;
  /** 2 per line: its points on A, on B; the k-th line of the left pane with the k-th of the right. */
  lineCounts: Uint32Array;
}

/** Numbers per pair in `AlignRequest.taps` (gls-wasm's TAP_STRIDE). */
export const TAP_STRIDE = 12;

/** A fragment's point (and its normal) in its pane object's frame; null when it is not there. */
function tapOf(obj: PaneObject, anchor: Anchor, points: PointSource): number[] | null {
  const k = obj.members.indexOf(anchor.fragment);
  const src = points(anchor.fragment);
  if (k < 0 || !src || anchor.point < 0 || 3 * anchor.point + 2 >= src.positions.length) return null;
  const m = obj.toFrame[k];
  return [...apply(m, src.positions, 3 * anchor.point), ...rotate(m, src.normals, 3 * anchor.point)];
}

/**
 * The continuity marks of both panes as flat buffers in the objects' frames, or null when they
 * do not pair up (`hasContinuity`). The k-th line of the left object goes with the k-th of the
 * right (lines beyond the shorter list are left out); skin goes when both sides have some.
 */
export function continuityBuffers(doc: Doc, a: PaneObject, b: PaneObject, points: PointSource): ContinuityBuffers | null {
  if (!hasContinuity(doc)) return null;
  const ma = paneMarks(doc, 'left');
  const mb = paneMarks(doc, 'right');
  const skin = (obj: PaneObject, list: Anchor[]) => list.flatMap((x) => tapOf(obj, x, points) ?? []);
  const both = ma.skin.length > 0 && mb.skin.length > 0;
  const linesA: number[] = [];
  const linesB: number[] = [];
  const lineCounts: number[] = [];
  const line = (obj: PaneObject, l: { fragment: string; points: number[] }, out: number[]): number => {
    let n = 0;
    for (const point of l.points) {
      const t = tapOf(obj, { fragment: l.fragment, point }, points);
      if (!t) continue;
      out.push(t[0], t[1], t[2]);
      n++;
    }
    return n;
  };
  for (let k = 0; k < Math.min(ma.lines.length, mb.lines.length); k++) lineCounts.push(line(a, ma.lines[k], linesA), line(b, mb.lines[k], linesB));
  return {
    skinA: new Float64Array(both ? skin(a, ma.skin) : []),
    skinB: new Float64Array(both ? skin(b, mb.skin) : []),
    linesA: new Float64Array(linesA),
    linesB: new Float64Array(linesB),
    lineCounts: new Uint32Array(lineCounts),
  };
}

/** The request for the current input, or null when there is nothing to align. */
export function alignRequest(state: ReassemblyState, points: PointSource): AlignRequest | null {
  const { doc } = state;
  if (!alignable(doc)) return null;
  const a = paneObject(doc, 'left');
  const b = paneObject(doc, 'right');
  if (!a || !b) return null;
  const taps: number[] = [];
  for (const p of doc.pairs) {
    if (!isComplete(p)) continue;
    const ta = tapOf(a, p.left, points);
    const tb = tapOf(b, p.right, points);
    if (ta && tb) taps.push(...ta, ...tb);
  }
  if (taps.length === 0) return null;
  const continuity = continuityBuffers(doc, a, b, points);
  return {
    ticket: { input: state.input, objects: objectsKey(doc) },
    left: { key: a.key, members: a.members, toFrame: a.toFrame },
    right: { key: b.key, members: b.members, toFrame: b.toFrame },
    taps: new Float64Array(taps),
    ...(continuity ? { continuity } : {}),
  };
}

/** The RMS distance between the taps' A points and their B points moved by `transform` (B into A, row-major 4×4): the taps' residual at a pose, in the objects' units; 0 without taps. */
export function tapResidual(transform: Matrix, taps: ArrayLike<number>): number {
  const n = Math.floor(taps.length / TAP_STRIDE);
  if (n === 0) return 0;
  let sum = 0;
  for (let k = 0; k < n; k++) {
    const o = k * TAP_STRIDE;
    const b = apply(transform, taps, o + 6);
    sum += (b[0] - taps[o]) ** 2 + (b[1] - taps[o + 1]) ** 2 + (b[2] - taps[o + 2]) ** 2;
  }
  return Math.sqrt(sum / n);
}
