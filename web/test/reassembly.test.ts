// The reassembly workflow's state (web/src/app/reassembly*.ts): assignment, pairs and
// markers, history, validation into groups, errors against a reference, the alignment
// request, the export files, and the engine's request coalescing.
import { describe, expect, it, vi } from 'vitest';
import { alignRequest, TAP_STRIDE } from '../src/app/reassembly/align';
import { assemblyFiles, crc32, matrixText, mergedPly, unzipStored, zipStored } from '../src/app/reassembly/export';
import { apply, IDENTITY, invert, multiply, poseError, rotationAngleDeg, type Matrix } from '../src/app/reassembly/math';
import { quantile } from '../src/app/quantile';
import { reduceReassembly, type ReassemblyCommand } from '../src/app/reassembly/commands';
import { objectsKey, paneObject } from '../src/app/reassembly/doc';
import { canValidate, fragmentErrors, resultPoses } from '../src/app/reassembly/result';
import { reassemblySnapshot } from '../src/app/reassembly/snapshot';
import { CURVATURE_FRACTION_DEFAULT, CURVATURE_FRACTION_MAX, CURVATURE_FRACTION_MIN, curvatureSize, initialReassembly, type FragmentMeta, type ReassemblyState } from '../src/app/reassembly/state';
import { scaleText, scaleToSlider, SLIDER_STEPS, sliderToScale } from '../src/ui/reassembly/layout';
import { latestWins } from '../src/engine/coalesce';

function rotZ(a: number, t: [number, number, number] = [0, 0, 0]): Matrix {
  const c = Math.cos(a);
  const s = Math.sin(a);
  return [c, -s, 0, t[0], s, c, 0, t[1], 0, 0, 1, t[2], 0, 0, 0, 1];
}

function rotX(a: number, t: [number, number, number] = [0, 0, 0]): Matrix {
  const c = Math.cos(a);
  const s = Math.sin(a);
  return [1, 0, 0, t[0], 0, c, -s, t[1], 0, s, c, t[2], 0, 0, 0, 1];
}

const meta = (i: number): FragmentMeta => ({
  id: `f${i}`,
  name: `f${i}`,
  count: 100,
  centroid: [0, 0, 0],
  diag: 10,
  startPose: rotZ(0.3 * i, [20 * i, 0, 0]),
  referencePose: rotX(0.2 * i, [0, 0, 5 * i]),
});

function run(cmds: ReassemblyCommand[], s: ReassemblyState = initialReassembly()): ReassemblyState {
  return cmds.reduce(reduceReassembly, s);
}

function loaded(n = 4): ReassemblyState {
  return run([{ type: 'scene/loading', total: n }, ...Array.from({ length: n }, (_, i) => ({ type: 'scene/fragment', fragment: meta(i + 1) }) as ReassemblyCommand), { type: 'scene/ready' }]);
}

const anchor = (fragment: string, point: number) => ({ fragment, point });

/** The truth of the synthetic scene: B's frame into A's frame. */
function truth(a: number, b: number): Matrix {
  return multiply(invert(meta(a).referencePose as Matrix), meta(b).referencePose as Matrix);
}

function arrive(s: ReassemblyState, transform: Matrix): ReassemblyState {
  return reduceReassembly(s, {
    type: 'result/arrived',
    ticket: { input: s.input, objects: objectsKey(s.doc) },
    outcome: { transform, rms: 0.1, iterations: 5, pairsUsed: 50, method: 'horn', ms: 3, dT: 0.5, contact: 0.04, penetration: 0 },
  });
}

describe('rigid transforms', () => {
  it('compose, invert and measure errors like score.py', () => {
    const m = multiply(rotZ(0.4, [1, 2, 3]), rotX(-0.7, [0, 1, 0]));
    const back = multiply(m, invert(m));
    for (const [i, v] of back.entries()) expect(v).toBeCloseTo(IDENTITY[i], 12);
    expect(rotationAngleDeg(rotZ(0.1), IDENTITY)).toBeCloseTo((0.1 * 180) / Math.PI, 9);
    const e = poseError(rotZ(0, [0.3, 0.4, 0]), IDENTITY, [5, 5, 5], 50);
    expect(e.rotationDeg).toBeCloseTo(0, 6);
    expect(e.translation).toBeCloseTo(0.5, 12);
    expect(e.translationPct).toBeCloseTo(1, 12);
  });
});

describe('panes and pairs', () => {
  it('puts a tapped thumbnail in the free pane, then in the last-used one', () => {
    let s = loaded();
    s = run([{ type: 'pane/assign-free', fragment: 'f1' }], s);
    expect(s.doc.panes).toEqual({ left: 'f1', right: null });
    s = run([{ type: 'pane/assign-free', fragment: 'f2' }], s);
    expect(s.doc.panes).toEqual({ left: 'f1', right: 'f2' });
    s = run([{ type: 'pane/assign-free', fragment: 'f3' }], s);
    expect(s.doc.panes).toEqual({ left: 'f1', right: 'f3' });
    // the same object cannot be in both panes: it moves
    s = run([{ type: 'pane/assign', side: 'left', fragment: 'f3' }], s);
    expect(s.doc.panes).toEqual({ left: 'f3', right: null });
    // unknown fragments are ignored
    expect(run([{ type: 'pane/assign', side: 'left', fragment: 'nope' }], s)).toBe(s);
  });

  it('numbers markers, completes pair k in the other pane, and keeps incomplete pairs', () => {
    let s = run([{ type: 'pane/assign-free', fragment: 'f1' }, { type: 'pane/assign-free', fragment: 'f2' }], loaded());
    s = run(
      [
        { type: 'marker/tap', side: 'left', anchor: anchor('f1', 10) },
        { type: 'marker/tap', side: 'left', anchor: anchor('f1', 11) },
        { type: 'marker/tap', side: 'right', anchor: anchor('f2', 20) },
      ],
      s,
    );
    expect(s.doc.pairs).toEqual([
      { id: 1, left: anchor('f1', 10), right: anchor('f2', 20) },
      { id: 2, left: anchor('f1', 11), right: null },
    ]);
    // a tap must land on what the pane shows
    expect(run([{ type: 'marker/tap', side: 'right', anchor: anchor('f3', 1) }], s)).toBe(s);
    // deleting one marker leaves the pair incomplete; deleting both removes it
    s = run([{ type: 'marker/delete', pair: 1, side: 'right' }], s);
    expect(s.doc.pairs[0]).toEqual({ id: 1, left: anchor('f1', 10), right: null });
    s = run([{ type: 'marker/delete', pair: 1, side: 'left' }], s);
    expect(s.doc.pairs.map((p) => p.id)).toEqual([2]);
    // the next pair takes the next free number
    s = run([{ type: 'marker/tap', side: 'right', anchor: anchor('f2', 5) }, { type: 'marker/tap', side: 'right', anchor: anchor('f2', 6) }], s);
    expect(s.doc.pairs).toEqual([
      { id: 2, left: anchor('f1', 11), right: anchor('f2', 5) },
      { id: 3, left: null, right: anchor('f2', 6) },
    ]);
  });

  it('records a drag as one undo step and bumps the alignment input at every move', () => {
    let s = run([{ type: 'pane/assign-free', fragment: 'f1' }, { type: 'pane/assign-free', fragment: 'f2' }, { type: 'marker/tap', side: 'left', anchor: anchor('f1', 1) }], loaded());
    const before = s.past.length;
    const input = s.input;
    s = run(
      [
        { type: 'marker/move', pair: 1, side: 'left', anchor: anchor('f1', 2), phase: 'start' },
        { type: 'marker/move', pair: 1, side: 'left', anchor: anchor('f1', 3), phase: 'move' },
        { type: 'marker/move', pair: 1, side: 'left', anchor: anchor('f1', 4), phase: 'end' },
      ],
      s,
    );
    expect(s.past.length).toBe(before + 1);
    expect(s.input).toBe(input + 3);
    expect(s.doc.pairs[0].left).toEqual(anchor('f1', 4));
    s = run([{ type: 'history/undo' }], s);
    expect(s.doc.pairs[0].left).toEqual(anchor('f1', 1));
    s = run([{ type: 'history/redo' }], s);
    expect(s.doc.pairs[0].left).toEqual(anchor('f1', 4));
  });

  it('undoes and redoes every action in order', () => {
    const cmds: ReassemblyCommand[] = [
      { type: 'pane/assign-free', fragment: 'f1' },
      { type: 'pane/assign-free', fragment: 'f2' },
      { type: 'marker/tap', side: 'left', anchor: anchor('f1', 1) },
      { type: 'marker/tap', side: 'right', anchor: anchor('f2', 1) },
      { type: 'pair/delete', pair: 1 },
    ];
    const states = [loaded()];
    for (const c of cmds) states.push(reduceReassembly(states[states.length - 1], c));
    let s = states[states.length - 1];
    for (let k = cmds.length - 1; k >= 0; k--) {
      s = run([{ type: 'history/undo' }], s);
      expect(s.doc).toEqual(states[k].doc);
    }
    expect(s.past).toEqual([]);
    for (let k = 1; k <= cmds.length; k++) {
      s = run([{ type: 'history/redo' }], s);
      expect(s.doc).toEqual(states[k].doc);
    }
    // a new action clears the redo list
    s = run([{ type: 'history/undo' }, { type: 'marker/tap', side: 'left', anchor: anchor('f1', 9) }], s);
    expect(s.future).toEqual([]);
  });
});

describe('results and validation', () => {
  function paired(): ReassemblyState {
    return run(
      [
        { type: 'pane/assign-free', fragment: 'f1' },
        { type: 'pane/assign-free', fragment: 'f2' },
        { type: 'marker/tap', side: 'left', anchor: anchor('f1', 1) },
        { type: 'marker/tap', side: 'right', anchor: anchor('f2', 1) },
      ],
      loaded(),
    );
  }

  it('takes the alternatives of the current result only, shows the winner, and cycles through them', () => {
    let s = arrive(paired(), truth(1, 2));
    const ticket = { input: s.input, objects: objectsKey(s.doc) };
    const other = multiply(rotX(0.5), truth(1, 2));
    const poses = [
      { transform: truth(1, 2), contact: 0.2, penetration: 0, score: 0.19 },
      { transform: other, contact: 0.18, penetration: 0.01, score: 0.18 },
    ];
    // for an older input: stale
    const stale = reduceReassembly(s, { type: 'result/hypotheses', ticket: { ...ticket, input: ticket.input - 1 }, hypotheses: { poses, uncertain: true, starts: 7, ms: 40 } });
    expect(stale.result?.hypotheses).toBeNull();
    expect(stale.stale).toBe(s.stale + 1);
    s = reduceReassembly(s, { type: 'result/hypotheses', ticket, hypotheses: { poses, uncertain: true, starts: 7, ms: 40 } });
    let snap = reassemblySnapshot(s).result;
    expect(snap?.verified).toBe(true);
    expect(snap?.uncertain).toBe(true);
    expect(snap?.score).toBe(0.19);
    expect(snap?.alternatives).toHaveLength(2);
    expect(snap?.alternative).toBe(0);
    s = reduceReassembly(s, { type: 'result/next-alternative' });
    snap = reassemblySnapshot(s).result;
    expect(snap?.alternative).toBe(1);
    expect(snap?.transform).toEqual(other);
    expect(snap?.contact).toBe(0.18);
    expect(canValidate(s)).toBe(true);
    // validating takes the pose shown
    const v = reduceReassembly(s, { type: 'assembly/validate' });
    expect(rotationAngleDeg(multiply(invert(v.doc.poses.f1), v.doc.poses.f2), other)).toBeCloseTo(0, 9);
    s = reduceReassembly(s, { type: 'result/next-alternative' });
    expect(reassemblySnapshot(s).result?.alternative).toBe(0);
    // a new result has none yet
    s = arrive(run([{ type: 'marker/tap', side: 'left', anchor: anchor('f1', 2) }, { type: 'marker/tap', side: 'right', anchor: anchor('f2', 2) }], s), truth(1, 2));
    expect(reassemblySnapshot(s).result?.verified).toBe(false);
    expect(reassemblySnapshot(s).result?.alternatives).toEqual([]);
  });

  it('shows results for the current objects, drops stale ones, and reports the error against the reference', () => {
    let s = paired();
    const ticket = { input: s.input, objects: objectsKey(s.doc) };
    s = arrive(s, truth(1, 2));
    expect(s.result?.input).toBe(ticket.input);
    expect(canValidate(s)).toBe(true);
    const snap = reassemblySnapshot(s);
    expect(snap.result?.current).toBe(true);
    expect(snap.result?.error?.rotationDeg).toBeCloseTo(0, 6);
    expect(snap.result?.error?.translationPct).toBeCloseTo(0, 6);
    // a pair change keeps the result (not current) until the next one
    s = run([{ type: 'marker/tap', side: 'left', anchor: anchor('f1', 2) }], s);
    expect(s.result).not.toBeNull();
    expect(canValidate(s)).toBe(false);
    // a result for other objects is stale
    const other = run([{ type: 'pane/assign', side: 'right', fragment: 'f3' }, { type: 'marker/tap', side: 'left', anchor: anchor('f1', 1) }, { type: 'marker/tap', side: 'right', anchor: anchor('f3', 1) }], s);
    const dropped = reduceReassembly(other, { type: 'result/arrived', ticket, outcome: { transform: IDENTITY, rms: 0, iterations: 1, pairsUsed: 1, method: 'horn', ms: 1, dT: 1, contact: 0, penetration: 0 } });
    expect(dropped.result).toBeNull();
    expect(dropped.stale).toBe(other.stale + 1);
    // the latency is recorded once the result is drawn
    s = reduceReassembly(s, { type: 'result/shown', input: s.result?.input ?? -1, latencyMs: 12.5 });
    expect(s.latencies).toEqual([12.5]);
    expect(quantile([5, 1, 4, 2, 3, 9, 8, 7, 6, 10], 0.95)).toBe(10);
  });

  it('validates into groups with consistent poses, pairs a group with a third fragment, and undoes it', () => {
    let s = arrive(paired(), truth(1, 2));
    s = run([{ type: 'assembly/validate' }], s);
    expect(s.doc.groups).toEqual([{ id: 'group-1', fragments: ['f1', 'f2'] }]);
    expect(s.doc.panes).toEqual({ left: 'f1', right: null });
    let errors = fragmentErrors(s);
    expect(errors.f2.rotationDeg).toBeCloseTo(0, 6);
    expect(errors.f2.translation).toBeCloseTo(0, 9);
    expect(errors.f1.relativeTo).toBe('f1');
    expect(reassemblySnapshot(s).fragments.filter((f) => f.placed).map((f) => f.id)).toEqual(['f1', 'f2']);

    // the group in the left pane (in f1's frame), f3 on the right, a pair on f2's part of the group
    s = run([{ type: 'pane/assign-free', fragment: 'f3' }, { type: 'marker/tap', side: 'left', anchor: anchor('f2', 7) }, { type: 'marker/tap', side: 'right', anchor: anchor('f3', 8) }], s);
    const obj = paneObject(s.doc, 'left');
    expect(obj?.members).toEqual(['f1', 'f2']);
    const points = () => ({ positions: new Float64Array(300).map((_, i) => i), normals: new Float64Array(300).fill(0.5) });
    const req = alignRequest(s, points);
    expect(req?.taps.length).toBe(TAP_STRIDE);
    // the tap on f2 is in f1's frame: P_f1⁻¹ P_f2 applied to f2's point 7
    const expected = apply(multiply(invert(s.doc.poses.f1), s.doc.poses.f2), [21, 22, 23]);
    expect(Array.from(req?.taps.slice(0, 3) ?? [])).toEqual(expected.map((v) => expect.closeTo(v, 9)));
    s = arrive(s, truth(1, 3));
    const posed = resultPoses(s);
    expect(Object.keys(posed ?? {})).toEqual(['f3']);
    s = run([{ type: 'assembly/validate' }], s);
    expect(s.doc.groups).toEqual([{ id: 'group-1', fragments: ['f1', 'f2', 'f3'] }]);
    errors = fragmentErrors(s);
    expect(errors.f3.rotationDeg).toBeCloseTo(0, 6);
    expect(errors.f3.translationPct).toBeCloseTo(0, 6);

    // ungroup, undo it, undo the validation
    const grouped = s;
    s = run([{ type: 'assembly/ungroup', fragment: 'f1' }], s);
    expect(s.doc.groups).toEqual([]);
    s = run([{ type: 'history/undo' }], s);
    expect(s.doc).toEqual(grouped.doc);
    s = run([{ type: 'history/undo' }], s);
    expect(s.doc.groups).toEqual([{ id: 'group-1', fragments: ['f1', 'f2'] }]);
    expect(s.doc.panes.right).toBe('f3');
  });

  it('merges two groups when a group is matched against another group', () => {
    let s = arrive(paired(), truth(1, 2));
    s = run([{ type: 'assembly/validate' }, { type: 'pane/assign', side: 'left', fragment: 'f3' }, { type: 'pane/assign', side: 'right', fragment: 'f4' }, { type: 'marker/tap', side: 'left', anchor: anchor('f3', 1) }, { type: 'marker/tap', side: 'right', anchor: anchor('f4', 1) }], s);
    s = run([{ type: 'assembly/validate' }], arrive(s, truth(3, 4)));
    expect(s.doc.groups.map((g) => g.fragments)).toEqual([['f1', 'f2'], ['f3', 'f4']]);
    s = run([{ type: 'pane/assign', side: 'right', fragment: 'f1' }, { type: 'marker/tap', side: 'left', anchor: anchor('f4', 1) }, { type: 'marker/tap', side: 'right', anchor: anchor('f2', 1) }], s);
    expect(paneObject(s.doc, 'right')?.members).toEqual(['f1', 'f2']);
    s = run([{ type: 'assembly/validate' }], arrive(s, truth(3, 1)));
    expect(s.doc.groups).toEqual([{ id: 'group-2', fragments: ['f3', 'f4', 'f1', 'f2'] }]);
    const errors = fragmentErrors(s);
    for (const id of ['f1', 'f2', 'f4']) expect(errors[id].rotationDeg).toBeCloseTo(0, 6);
  });
});

describe('cameras', () => {
  it('orbits, zooms, pans and focuses each view on its own', () => {
    let s = run([{ type: 'pane/assign-free', fragment: 'f1' }, { type: 'pane/assign-free', fragment: 'f2' }], loaded());
    const right = s.cameras.right;
    s = run([{ type: 'camera/orbit', view: 'left', dYaw: 0.5, dPitch: 10 }, { type: 'camera/zoom', view: 'left', factor: 2 }], s);
    expect(s.cameras.right).toEqual(right);
    expect(s.cameras.left.pitch).toBeLessThan(Math.PI / 2);
    const t0 = s.cameras.left.target;
    s = run([{ type: 'camera/pan', view: 'left', fx: 0.1, fy: 0 }], s);
    expect(s.cameras.left.target).not.toEqual(t0);
    s = run([{ type: 'camera/focus', view: 'left', target: [1, 2, 3] }], s);
    expect(s.cameras.left.target).toEqual([1, 2, 3]);
    expect(run([{ type: 'camera/zoom', view: 'left', factor: NaN }], s)).toBe(s);
  });
});

describe('GLS aid', () => {
  it('toggles the curvature colouring and clamps its scale to the fragments\' size', () => {
    let s = run([{ type: 'view/curvature', on: true }], loaded());
    expect(s.curvature.on).toBe(true);
    // fragments of diagonal 10: the default fraction of it, then 1 % to 20 % of it
    expect(s.curvature.scale).toBeCloseTo(10 * CURVATURE_FRACTION_DEFAULT, 12);
    s = run([{ type: 'view/curvature', scale: 1000 }], s);
    expect(s.curvature).toEqual({ on: true, scale: 10 * CURVATURE_FRACTION_MAX, chosen: true });
    expect(run([{ type: 'view/curvature', scale: 0 }], s).curvature.scale).toBeCloseTo(10 * CURVATURE_FRACTION_MIN, 12);
    expect(run([{ type: 'view/curvature', scale: NaN }], s)).toBe(s);
    // not undoable: the view is not the record
    expect(s.past).toEqual(loaded().past);
  });

  it('is relative to the fragments\' size: metre and millimetre scans get the same slider', () => {
    const session = (diag: number) =>
      run([{ type: 'scene/loading', total: 3 }, ...[1, 2, 3].map((i) => ({ type: 'scene/fragment', fragment: { ...meta(i), diag: diag * (0.8 + 0.2 * i) } }) as ReassemblyCommand), { type: 'scene/ready' }]);
    const metres = session(0.3);
    const mm = session(300);
    // the median diagonal
    expect(curvatureSize(metres)).toBeCloseTo(0.3 * 1.2, 12);
    expect(curvatureSize(mm)).toBeCloseTo(300 * 1.2, 12);
    expect(mm.curvature.scale / metres.curvature.scale).toBeCloseTo(1000, 9);
    for (const v of [0, 7, 20, SLIDER_STEPS]) {
      const tm = sliderToScale(v, curvatureSize(metres));
      const tmm = sliderToScale(v, curvatureSize(mm));
      expect(tmm / tm).toBeCloseTo(1000, 9);
      expect(scaleToSlider(tm, curvatureSize(metres))).toBe(v);
      // the slider sets the scale in the files' units, within the bounds
      expect(run([{ type: 'view/curvature', scale: tmm }], mm).curvature.scale).toBeCloseTo(tmm, 9);
    }
    expect(sliderToScale(0, 44.7)).toBeCloseTo(0.447, 9);
    expect(scaleText(0.0093456)).toBe('0.0093');
    expect(scaleText(153.2)).toBe('150');
    // a new session takes its own default; a chosen scale stays, within the new bounds
    const chosen = run([{ type: 'view/curvature', scale: 50 }], mm);
    expect(run([{ type: 'scene/adding', count: 1 }, { type: 'scene/fragment', fragment: { ...meta(4), diag: 400 } }, { type: 'scene/ready' }], chosen).curvature.scale).toBe(50);
    expect(run([{ type: 'scene/loading', total: 1 }, { type: 'scene/fragment', fragment: { ...meta(1), diag: 0.3 } }, { type: 'scene/ready' }], chosen).curvature.scale).toBeCloseTo(0.3 * CURVATURE_FRACTION_DEFAULT, 12);
  });
});

describe('similarity query', () => {
  it('is kept beside the record, not undoable, and goes with the panes it was computed on', () => {
    let s = run([{ type: 'pane/assign', side: 'left', fragment: 'f1' }, { type: 'pane/assign', side: 'right', fragment: 'f2' }], loaded());
    const q = { pane: 'left' as const, fragment: 'f1', point: 7, status: 'done' as const, count: { left: 10, right: 12 }, threshold: 0.01, ms: 5 };
    const past = s.past;
    s = run([{ type: 'view/similar', similar: q }], s);
    expect(reassemblySnapshot(s).similar).toEqual(q);
    expect(s.past).toBe(past);
    expect(run([{ type: 'view/similar', similar: null }], s).similar).toBeNull();
    expect(run([{ type: 'pane/assign', side: 'right', fragment: 'f3' }], s).similar).toBeNull();
  });
});

describe('export', () => {
  const frag = (id: string, pose: Matrix) => ({ id, name: id, pose, referencePose: null, group: null, positions: new Float32Array([0, 0, 0, 1, 2, 3]), normals: new Float32Array([0, 0, 1, 1, 0, 0]) });

  it('writes four rows of four numbers per fragment, a JSON of transforms and a merged PLY', () => {
    const text = matrixText(rotZ(Math.PI / 2, [1, 2, 3]));
    const rows = text.trim().split('\n').map((l) => l.split(' ').map(Number));
    expect(rows.length).toBe(4);
    expect(rows.every((r) => r.length === 4)).toBe(true);
    expect(rows[0][3]).toBe(1);
    expect(rows[3]).toEqual([0, 0, 0, 1]);
    expect(rows[1][0]).toBeCloseTo(1, 15);

    const ply = mergedPly([frag('a', IDENTITY), frag('b', rotZ(0, [10, 0, 0]))]);
    const head = new TextDecoder().decode(ply.subarray(0, 400));
    expect(head).toContain('element vertex 4');
    const body = ply.subarray(head.indexOf('end_header\n') + 'end_header\n'.length);
    expect(body.length).toBe(4 * 26);
    const v = new DataView(body.buffer, body.byteOffset);
    expect(v.getFloat32(3 * 26, true)).toBe(11); // b's second point, moved
    expect(v.getUint16(3 * 26 + 24, true)).toBe(1);

    const files = assemblyFiles([frag('a', IDENTITY)], []);
    expect(files.map((f) => f.name)).toEqual(['a.txt', 'assembly.json', 'assembly.ply']);
    const zip = zipStored(files);
    const back = unzipStored(zip);
    expect(back.map((f) => f.name)).toEqual(files.map((f) => f.name));
    expect(back[1].data).toEqual(files[1].data);
    expect(crc32(new TextEncoder().encode('123456789'))).toBe(0xcbf43926);
  });
});

describe('engine request coalescing', () => {
  it('runs one request at a time, the latest pending one wins, and counts from the earliest change', async () => {
    const started: number[] = [];
    const finish: (() => void)[] = [];
    const delivered: { request: number; changedAt: number }[] = [];
    const c = latestWins<number, number>(
      (r) => {
        started.push(r);
        return new Promise((resolve) => finish.push(() => resolve(r * 10)));
      },
      (d) => delivered.push({ request: d.request, changedAt: d.changedAt }),
    );
    c.submit(1, 100);
    c.submit(2, 110);
    c.submit(3, 120);
    c.submit(4, 130);
    expect(started).toEqual([1]);
    expect(c.superseded).toBe(2);
    finish.shift()?.();
    await Promise.resolve();
    await Promise.resolve();
    expect(started).toEqual([1, 4]);
    finish.shift()?.();
    await vi.waitFor(() => expect(delivered).toHaveLength(2), { interval: 1 });
    expect(delivered).toEqual([
      { request: 1, changedAt: 100 },
      { request: 4, changedAt: 110 },
    ]);
    expect(c.busy).toBe(false);
  });
});
