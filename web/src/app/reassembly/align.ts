// From the workflow's state to an alignment request for the engine: the two pane objects (a
// fragment, or a group in the frame of the pane's fragment) and the complete pairs as tap
// coordinates in those frames. Pure: the point buffers come through `PointSource`.
import { apply, rotate, type Matrix } from './math';
import { alignable, isComplete, objectsKey, paneObject, type Anchor, type PaneObject } from './doc';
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
}

/** Numbers per pair in `AlignRequest.taps` (gls-wasm's TAP_STRIDE). */
export const TAP_STRIDE = 12;

function tapOf(obj: PaneObject, anchor: Anchor, points: PointSource): number[] | null {
  const k = obj.members.indexOf(anchor.fragment);
  const src = points(anchor.fragment);
  if (k < 0 || !src || anchor.point < 0 || 3 * anchor.point + 2 >= src.positions.length) return null;
  const m = obj.toFrame[k];
  return [...apply(m, src.positions, 3 * anchor.point), ...rotate(m, src.normals, 3 * anchor.point)];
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
  return {
    ticket: { input: state.input, objects: objectsKey(doc) },
    left: { key: a.key, members: a.members, toFrame: a.toFrame },
    right: { key: b.key, members: b.members, toFrame: b.toFrame },
    taps: new Float64Array(taps),
  };
}
