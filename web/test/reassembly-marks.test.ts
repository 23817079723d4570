// The continuity marks of the reassembly workflow (web/src/app/reassembly/marks.ts): strokes of
// "Draw line" and "Mark skin" into the record (one undo step each), "Clear marks", the k-th line
// pairing and the flat buffers the aligner worker hands `align_continuity`, the test interface's
// counts and figures, and the marks through a scene document (share/reassembly/document.ts).
import { readFileSync } from 'node:fs';
import { describe, expect, it } from 'vitest';
import { initSync, scene_format_version, scene_normalize } from '../src/engine/pkg/gls_wasm.js';
import { alignRequest, continuityBuffers, TAP_STRIDE, tapResidual } from '../src/app/reassembly/align';
import { reduceReassembly, type ReassemblyCommand } from '../src/app/reassembly/commands';
import { objectsKey, paneObject, type PaneObject } from '../src/app/reassembly/doc';
import { hasContinuity, paneMarkCounts, paneMarks } from '../src/app/reassembly/marks';
import { apply, IDENTITY, invert, multiply, rotate } from '../src/app/reassembly/math';
import type { AlignOutcome } from '../src/app/reassembly/result';
import { reassemblySnapshot } from '../src/app/reassembly/snapshot';
import { initialReassembly, type ReassemblyState } from '../src/app/reassembly/state';
import { reassemblyTransferables, type ReassemblyRequest } from '../src/engine/reassembly/protocol';
import type { SceneDocument } from '../src/share/document';
import { documentPose, reassemblyFromDocument, reassemblyRest } from '../src/share/reassembly/document';

import { meta, run } from './reassembly-fixtures';

initSync({ module: readFileSync(new URL('../src/engine/pkg/gls_wasm_bg.wasm', import.meta.url)) });

const f = (i: number) => `fragment-0${i}`;
const a = (i: number, point: number) => ({ fragment: f(i), point });

/** Three fragments loaded, 1 in the left pane and 2 in the right, three pairs tapped. */
function paired(): ReassemblyState {
  return run(
    [
      { type: 'scene/loading', total: 3 },
      ...[1, 2, 3].map((i) => ({ type: 'scene/fragment', fragment: meta(i) }) as ReassemblyCommand),
      { type: 'scene/ready' },
      { type: 'pane/assign-free', fragment: f(1) },
      { type: 'pane/assign-free', fragment: f(2) },
      ...[1, 2, 3].flatMap((k) => [
        { type: 'marker/tap', side: 'left', anchor: a(1, 10 * k) } as ReassemblyCommand,
        { type: 'marker/tap', side: 'right', anchor: a(2, 10 * k + 1) } as ReassemblyCommand,
      ]),
    ],
    initialReassembly(),
  );
}

/** A stroke: its first event `start` (the record changes), then one `move` per further list. */
function strokeOf(side: 'left' | 'right', mode: 'line' | 'skin', events: { fragment: string; point: number }[][]): ReassemblyCommand[] {
  return events.map((anchors, k) => ({ type: 'marks/stroke', side, mode, anchors, phase: k === 0 ? 'start' : 'move' }));
}

/** Point i of every fragment at (i, 2i, 3i) with normal (0, 0, 1). */
const points = () => ({ positions: new Float64Array(300).map((_, j) => Math.floor(j / 3) * ((j % 3) + 1)), normals: new Float64Array(300).map((_, j) => (j % 3 === 2 ? 1 : 0)) });

const outcome = (continuity: AlignOutcome['continuity']): AlignOutcome => ({ transform: IDENTITY, rms: 0.1, iterations: 5, pairsUsed: 3, method: continuity ? 'continuity' : 'horn', ms: 3, dT: 0.5, contact: 0.04, penetration: 0, continuity });

describe('continuity marks in the record', () => {
  it('makes one line per stroke, in stroke order, one undo step each; undo and redo', () => {
    let s = paired();
    const input = s.input;
    const past = s.past.length;
    s = run(strokeOf('left', 'line', [[a(1, 5)], [a(1, 6), a(1, 6), a(1, 7)], [a(1, 7), a(1, 9)]]), s);
    expect(s.doc.marks?.[f(1)]).toEqual({ lines: [[5, 6, 7, 9]], skin: [] });
    expect(s.past.length).toBe(past + 1);
    expect(s.input).toBe(input + 3);
    s = run(strokeOf('left', 'line', [[a(1, 40), a(1, 41)], [a(1, 42)]]), s);
    expect(s.doc.marks?.[f(1)].lines).toEqual([
      [5, 6, 7, 9],
      [40, 41, 42],
    ]);
    expect(paneMarkCounts(s.doc, 'left')).toEqual({ lines: 2, skinPoints: 0 });
    // undo removes the last stroke, then the first; redo brings them back
    s = run([{ type: 'history/undo' }], s);
    expect(s.doc.marks?.[f(1)].lines).toEqual([[5, 6, 7, 9]]);
    s = run([{ type: 'history/undo' }], s);
    expect(paneMarkCounts(s.doc, 'left')).toEqual({ lines: 0, skinPoints: 0 });
    expect(s.doc.pairs.length).toBe(3);
    s = run([{ type: 'history/redo' }, { type: 'history/redo' }], s);
    expect(paneMarkCounts(s.doc, 'left').lines).toBe(2);
  });

  it('adds skin points once each, ignores points off the pane, and the mode is not in the record', () => {
    let s = paired();
    s = run([{ type: 'marks/mode', mode: 'skin' }], s);
    expect(s.markMode).toBe('skin');
    expect(s.past.length).toBe(paired().past.length);
    const before = s;
    // a stroke whose points are all on a fragment not in the pane changes nothing
    expect(run(strokeOf('right', 'skin', [[a(3, 1)]]), s)).toBe(before);
    s = run(strokeOf('right', 'skin', [[a(2, 1), a(2, 2), a(3, 7)], [a(2, 2), a(2, 3), a(2, 1)]]), s);
    expect(s.doc.marks?.[f(2)]).toEqual({ lines: [], skin: [1, 2, 3] });
    expect(s.doc.marks?.[f(3)]).toBeUndefined();
    expect(s.past.length).toBe(before.past.length + 1);
    s = run([{ type: 'marks/mode', mode: null }], s);
    expect(reassemblySnapshot(s).marks).toEqual({ mode: null, left: { lines: 0, skinPoints: 0 }, right: { lines: 0, skinPoints: 3 } });
  });

  it('keeps the marks with their fragment through another pane assignment and a validation', () => {
    let s = paired();
    s = run([...strokeOf('left', 'line', [[a(1, 1), a(1, 2), a(1, 3)]]), ...strokeOf('right', 'skin', [[a(2, 4), a(2, 5)]])], s);
    s = run([{ type: 'pane/assign', side: 'right', fragment: f(3) }], s);
    expect(reassemblySnapshot(s).marks.right).toEqual({ lines: 0, skinPoints: 0 });
    s = run([{ type: 'pane/assign', side: 'right', fragment: f(2) }], s);
    expect(reassemblySnapshot(s).marks.right).toEqual({ lines: 0, skinPoints: 2 });
    // validated: the group's object in the left pane carries both fragments' marks
    s = run([{ type: 'marker/tap', side: 'left', anchor: a(1, 1) }, { type: 'marker/tap', side: 'right', anchor: a(2, 1) }], s);
    s = reduceReassembly(s, { type: 'result/arrived', ticket: { input: s.input, objects: objectsKey(s.doc) }, outcome: outcome(null) });
    s = run([{ type: 'assembly/validate' }], s);
    expect(paneMarkCounts(s.doc, 'left')).toEqual({ lines: 1, skinPoints: 2 });
  });

  it('"Clear marks" removes the marks of both panes\' fragments in one undo step, and only theirs', () => {
    let s = paired();
    s = run([...strokeOf('left', 'line', [[a(1, 1), a(1, 2), a(1, 3)]]), ...strokeOf('right', 'line', [[a(2, 1), a(2, 2), a(2, 3)]]), ...strokeOf('right', 'skin', [[a(2, 7)]])], s);
    // marks on fragment 3, away from the panes
    s = run([{ type: 'pane/assign', side: 'right', fragment: f(3) }, ...strokeOf('right', 'skin', [[a(3, 9)]]), { type: 'pane/assign', side: 'right', fragment: f(2) }], s);
    const marked = s;
    s = run([{ type: 'marks/clear' }], s);
    expect(s.doc.marks).toEqual({ [f(3)]: { lines: [], skin: [9] } });
    expect(s.past.length).toBe(marked.past.length + 1);
    expect(run([{ type: 'marks/clear' }], s)).toBe(s);
    s = run([{ type: 'history/undo' }], s);
    expect(s.doc.marks).toEqual(marked.doc.marks);
  });

  it('keeps the result while the marks change (the next one replaces it) and shows the continuity figures', () => {
    let s = paired();
    s = reduceReassembly(s, { type: 'result/arrived', ticket: { input: s.input, objects: objectsKey(s.doc) }, outcome: outcome(null) });
    expect(reassemblySnapshot(s).result?.continuity).toBeNull();
    s = run(strokeOf('left', 'skin', [[a(1, 1)]]), s);
    expect(s.result).not.toBeNull();
    expect(s.result?.input).not.toBe(s.input);
    const figures = { tapRms: 0.01, skinRms: 0.002, lineRms: 0.001, faceGap: 0.009, faceRms: 0.003, facePairs: 120, marksUsed: 2 };
    s = reduceReassembly(s, { type: 'result/arrived', ticket: { input: s.input, objects: objectsKey(s.doc) }, outcome: outcome(figures) });
    expect(reassemblySnapshot(s).result?.continuity).toEqual({ tapRms: 0.01, skinRms: 0.002, lineRms: 0.001, faceGap: 0.009, faceRms: 0.003, marksUsed: 2 });
  });
});

describe('the continuity request', () => {
  it('goes to the plain path until both panes carry marks that pair up', () => {
    let s = paired();
    const plain = alignRequest(s, points);
    expect(plain?.taps.length).toBe(3 * TAP_STRIDE);
    expect(plain && 'continuity' in plain).toBe(false);
    s = run(strokeOf('left', 'line', [[a(1, 1), a(1, 2), a(1, 3)]]), s);
    expect(hasContinuity(s.doc)).toBe(false);
    expect(alignRequest(s, points)?.continuity).toBeUndefined();
    // skin on the right only does not pair with a line on the left
    s = run(strokeOf('right', 'skin', [[a(2, 4), a(2, 5), a(2, 6), a(2, 7)]]), s);
    expect(hasContinuity(s.doc)).toBe(false);
    s = run(strokeOf('right', 'line', [[a(2, 11), a(2, 12), a(2, 13), a(2, 14)]]), s);
    expect(hasContinuity(s.doc)).toBe(true);
    const c = alignRequest(s, points)?.continuity;
    expect(c).toBeDefined();
    // the line pair, and no skin: only the right side has some
    expect(Array.from(c?.lineCounts ?? [])).toEqual([3, 4]);
    expect(c?.skinA.length).toBe(0);
    expect(c?.skinB.length).toBe(0);
    expect(Array.from(c?.linesA ?? [])).toEqual([1, 2, 3, 2, 4, 6, 3, 6, 9]);
    expect(Array.from(c?.linesB.slice(0, 3) ?? [])).toEqual([11, 22, 33]);
  });

  it('pairs the k-th line of the left pane with the k-th of the right, and sends skin of both sides (6 numbers a point)', () => {
    let s = paired();
    s = run(
      [
        ...strokeOf('left', 'line', [[a(1, 1), a(1, 2), a(1, 3)]]),
        ...strokeOf('left', 'line', [[a(1, 50), a(1, 51), a(1, 52), a(1, 53), a(1, 54)]]),
        ...strokeOf('left', 'line', [[a(1, 70), a(1, 71), a(1, 72)]]),
        ...strokeOf('right', 'line', [[a(2, 20), a(2, 21), a(2, 22), a(2, 23)]]),
        ...strokeOf('right', 'line', [[a(2, 60), a(2, 61), a(2, 62)]]),
        ...strokeOf('left', 'skin', [[a(1, 90), a(1, 91)]]),
        ...strokeOf('right', 'skin', [[a(2, 95)]]),
      ],
      s,
    );
    const c = alignRequest(s, points)?.continuity;
    // two lines on each side pair up; the left's third waits for its partner
    expect(Array.from(c?.lineCounts ?? [])).toEqual([3, 4, 5, 3]);
    expect(c?.linesA.length).toBe(3 * 8);
    expect(c?.linesB.length).toBe(3 * 7);
    expect(Array.from(c?.linesA.slice(9, 12) ?? [])).toEqual([50, 100, 150]);
    expect(Array.from(c?.linesB.slice(12, 15) ?? [])).toEqual([60, 120, 180]);
    expect(Array.from(c?.skinA ?? [])).toEqual([90, 180, 270, 0, 0, 1, 91, 182, 273, 0, 0, 1]);
    expect(Array.from(c?.skinB ?? [])).toEqual([95, 190, 285, 0, 0, 1]);
    expect(paneMarks(s.doc, 'left').lines.map((l) => l.points.length)).toEqual([3, 5, 3]);
  });

  it('puts a group member\'s marks in the frame of the pane\'s fragment, as the taps', () => {
    let s = paired();
    s = run(strokeOf('right', 'skin', [[a(2, 7)]]), s);
    s = reduceReassembly(s, { type: 'result/arrived', ticket: { input: s.input, objects: objectsKey(s.doc) }, outcome: outcome(null) });
    s = run([{ type: 'assembly/validate' }, { type: 'pane/assign', side: 'right', fragment: f(3) }, ...strokeOf('right', 'skin', [[a(3, 4)]])], s);
    const left = paneObject(s.doc, 'left') as PaneObject;
    const right = paneObject(s.doc, 'right') as PaneObject;
    expect(left.members).toEqual([f(1), f(2)]);
    const c = continuityBuffers(s.doc, left, right, points);
    const m = multiply(invert(s.doc.poses[f(1)]), s.doc.poses[f(2)]);
    expect(Array.from(c?.skinA ?? [])).toEqual([...apply(m, [7, 14, 21]), ...rotate(m, [0, 0, 1])].map((v) => expect.closeTo(v, 9)));
    expect(Array.from(c?.skinB ?? [])).toEqual([4, 8, 12, 0, 0, 1]);
  });

  it('transfers copies of its buffers to the worker, and measures the taps\' residual at a pose', () => {
    let s = paired();
    s = run([...strokeOf('left', 'skin', [[a(1, 1)]]), ...strokeOf('right', 'skin', [[a(2, 2)]])], s);
    const req = alignRequest(s, points);
    const c = req?.continuity;
    if (!req || !c) throw new Error('no continuity request');
    const msg: ReassemblyRequest = { id: 1, type: 'align', left: req.left, right: req.right, taps: req.taps, sentAt: 0, continuity: c };
    const buffers = reassemblyTransferables(msg);
    for (const b of [req.taps, c.skinA, c.skinB, c.linesA, c.linesB, c.lineCounts]) expect(buffers).toContain(b.buffer);
    // taps: A at (k, 0, 0), B at (k, 0, 0) − (1, 2, 2): the translation (1, 2, 2) leaves none, the identity 3
    const taps = new Float64Array(2 * TAP_STRIDE);
    for (let k = 0; k < 2; k++) taps.set([k, 0, 0, 0, 0, 1, k - 1, -2, -2, 0, 0, -1], k * TAP_STRIDE);
    expect(tapResidual([1, 0, 0, 1, 0, 1, 0, 2, 0, 0, 1, 2, 0, 0, 0, 1], taps)).toBeCloseTo(0, 12);
    expect(tapResidual(IDENTITY, taps)).toBeCloseTo(3, 12);
    expect(tapResidual(IDENTITY, new Float64Array(0))).toBe(0);
  });
});

describe('continuity marks in a scene document', () => {
  function documentOf(s: ReassemblyState): string {
    const fragments = s.fragments.map((x, k) => ({ id: x.id, hash: String(k + 1).repeat(64), name: x.name, points: x.count, hasColor: false, hasNormals: true, pose: documentPose(s, x.id) }));
    return scene_normalize(JSON.stringify({ ...reassemblyRest(s, 'Demo statue'), formatVersion: scene_format_version(), fragments }));
  }
  function restored(json: string, count = 100): ReassemblyState {
    const doc = JSON.parse(json) as SceneDocument;
    const fresh = run([{ type: 'scene/loading', total: doc.fragments.length }, ...doc.fragments.map((x) => ({ type: 'scene/fragment', fragment: { ...meta(Number(x.id.slice(-1))), count, startPose: x.pose } }) as ReassemblyCommand)], initialReassembly());
    const { doc: record, view } = reassemblyFromDocument(doc);
    return run([{ type: 'scene/restore', doc: record, view }, { type: 'scene/ready' }], fresh);
  }

  it('carries the marks (the server rules accept them) and restores them, back to the same text', () => {
    let s = paired();
    s = run([...strokeOf('left', 'line', [[a(1, 1), a(1, 2), a(1, 3)]]), ...strokeOf('right', 'skin', [[a(2, 99), a(2, 98)]])], s);
    const json = documentOf(s);
    const doc = JSON.parse(json) as SceneDocument;
    expect(doc.view.marks).toEqual({ [f(1)]: { lines: [[1, 2, 3]], skin: [] }, [f(2)]: { lines: [], skin: [99, 98] } });
    const r = restored(json);
    expect(r.doc.marks).toEqual(s.doc.marks);
    expect(reassemblySnapshot(r).marks).toEqual(reassemblySnapshot(s).marks);
    expect(documentOf(r)).toBe(json);
    // points a page's fragment does not have are dropped
    const small = restored(json, 99);
    expect(small.doc.marks).toEqual({ [f(1)]: { lines: [[1, 2, 3]], skin: [] }, [f(2)]: { lines: [], skin: [98] } });
  });

  it('leaves a session without marks as before: no `marks` in the document, none restored', () => {
    const s = paired();
    const doc = JSON.parse(documentOf(s)) as SceneDocument;
    expect('marks' in doc.view).toBe(false);
    const r = restored(documentOf(s));
    expect(r.doc.marks).toBeUndefined();
    expect(reassemblySnapshot(r).marks).toEqual({ mode: null, left: { lines: 0, skinPoints: 0 }, right: { lines: 0, skinPoints: 0 } });
    // junk where the marks go is ignored
    const junk = reassemblyFromDocument({ ...doc, view: { ...doc.view, marks: { [f(1)]: { lines: [[1, -2, 'x']], skin: 7 }, nope: { skin: [1] } } } });
    expect(junk.doc.marks).toEqual({ [f(1)]: { lines: [[1]], skin: [] } });
  });
});
