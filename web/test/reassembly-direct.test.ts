// The tangible mode's state (web/src/app/reassembly/direct.ts) and its motions
// (hand-motion.ts): the hand pose follows world motions in A's frame; the clutch; the magnet's
// answers (stale ones dropped); letting go accepts the preview of the last pose, or keeps B
// where the hand put it; the commit is undoable and the hand follows undo.
import { describe, expect, it } from 'vitest';
import { reduceReassembly, type ReassemblyCommand } from '../src/app/reassembly/commands';
import { objectsKey } from '../src/app/reassembly/doc';
import { dragInView, rotationAbout, tumbleInView, twistInView, viewBasis } from '../src/app/reassembly/hand-motion';
import { apply, IDENTITY, invert, multiply, rotationAngleDeg, type Matrix, type Vec3 } from '../src/app/reassembly/math';
import { reassemblySnapshot } from '../src/app/reassembly/snapshot';
import { defaultCamera } from '../src/app/reassembly/camera';
import { initialReassembly, type FragmentMeta, type ReassemblyState } from '../src/app/reassembly/state';
import { angleDeg, orientationQuaternion, qconj, qmul, rotationOf, turnInView, type Quaternion } from '../src/app/orientation';

const meta = (i: number): FragmentMeta => ({
  id: `f${i}`,
  name: `f${i}`,
  count: 100,
  centroid: [1, 2, 3],
  diag: 10,
  startPose: [1, 0, 0, 20 * i, 0, 0, -1, 0, 0, 1, 0, 0, 0, 0, 0, 1],
  referencePose: null,
});

function run(cmds: ReassemblyCommand[], s: ReassemblyState = initialReassembly()): ReassemblyState {
  return cmds.reduce(reduceReassembly, s);
}

function twoPanes(): ReassemblyState {
  return run([
    { type: 'scene/loading', total: 2 },
    { type: 'scene/fragment', fragment: meta(1) },
    { type: 'scene/fragment', fragment: meta(2) },
    { type: 'scene/ready' },
    { type: 'pane/assign', side: 'left', fragment: 'f1' },
    { type: 'pane/assign', side: 'right', fragment: 'f2' },
  ]);
}

const close = (a: Matrix, b: Matrix) => {
  for (const [k, v] of a.entries()) expect(v).toBeCloseTo(b[k], 9);
};
const shift = (x: number, y: number, z: number): Matrix => [1, 0, 0, x, 0, 1, 0, y, 0, 0, 1, z, 0, 0, 0, 1];

describe('Direct', () => {
  it('starts at the recorded relative pose and moves B by world motions in A’s frame', () => {
    let s = run([{ type: 'direct/toggle', on: true }], twoPanes());
    const pa = s.doc.poses.f1;
    const rel = multiply(invert(pa), s.doc.poses.f2);
    close(s.direct.handPose as Matrix, rel);
    s = run([{ type: 'direct/move', world: shift(1, 0, 0) }], s);
    // B in the world moved by +x
    const world = multiply(pa, s.direct.handPose as Matrix);
    close(world, multiply(shift(1, 0, 0), s.doc.poses.f2));
    expect(s.direct.seq).toBe(1);
    // the record is untouched while the hand moves
    close(multiply(invert(pa), s.doc.poses.f2), rel);
  });

  it('ignores moves with the clutch released, and non-finite ones', () => {
    let s = run([{ type: 'direct/toggle', on: true }, { type: 'direct/clutch', engaged: false }], twoPanes());
    const hand = s.direct.handPose;
    s = run([{ type: 'direct/move', world: shift(1, 0, 0) }], s);
    expect(s.direct.handPose).toBe(hand);
    expect(s.direct.ignored).toBe(1);
    s = run([{ type: 'direct/clutch', engaged: true }, { type: 'direct/move', world: shift(Number.NaN, 0, 0) }], s);
    expect(s.direct.handPose).toBe(hand);
  });

  it('shows the preview of a snapped answer, drops stale and unsnapped ones, accepts it at the release (undoable)', () => {
    let s = run([{ type: 'direct/toggle', on: true }, { type: 'direct/move', world: shift(1, 0, 0) }, { type: 'direct/move', world: shift(1, 0, 0) }], twoPanes());
    const objects = objectsKey(s.doc);
    const snapped = multiply(invert(s.doc.poses.f1), multiply(shift(0.5, 0, 0), s.doc.poses.f2));
    // the answer for pose 1 comes while pose 2 is held: shown (one behind), then pose 2's
    s = run([{ type: 'direct/snapped', seq: 1, objects, outcome: { transform: snapped, rms: 0.1, support: 0.2, snapped: true } }], s);
    expect(reassemblySnapshot(s).direct.preview?.behind).toBe(1);
    // an answer for other objects is stale
    const stale = run([{ type: 'direct/snapped', seq: 2, objects: 'other', outcome: { transform: snapped, rms: 0.1, support: 0.2, snapped: true } }], s);
    expect(stale.stale).toBe(s.stale + 1);
    // released before pose 2's answer: decided when it comes
    s = run([{ type: 'direct/release' }], s);
    expect(s.direct.releasing).toBe(true);
    s = run([{ type: 'direct/snapped', seq: 2, objects, outcome: { transform: snapped, rms: 0.1, support: 0.25, snapped: true } }], s);
    expect(s.direct.preview).toBeNull();
    close(s.direct.handPose as Matrix, snapped);
    close(multiply(invert(s.doc.poses.f1), s.doc.poses.f2), snapped);
    // undo: B back where it was recorded, and the hand with it
    const before = run([{ type: 'history/undo' }], s);
    close(before.direct.handPose as Matrix, multiply(invert(before.doc.poses.f1), before.doc.poses.f2));
    expect(rotationAngleDeg(before.direct.handPose as Matrix, IDENTITY)).toBeCloseTo(rotationAngleDeg(multiply(invert(meta(1).startPose), meta(2).startPose), IDENTITY), 9);
  });

  it('records the let-go at the next move when the answer has not come (the hand gripped again)', () => {
    let s = run([{ type: 'direct/toggle', on: true }, { type: 'direct/move', world: shift(0, 2, 0) }, { type: 'direct/release' }], twoPanes());
    expect(s.direct.releasing).toBe(true);
    const let_go = s.direct.handPose as Matrix;
    const steps = s.past.length;
    s = run([{ type: 'direct/move', world: shift(1, 0, 0) }], s);
    expect(s.direct.releasing).toBe(false);
    expect(s.past.length).toBe(steps + 1);
    close(multiply(invert(s.doc.poses.f1), s.doc.poses.f2), let_go);
    // the late answer for the let-go pose commits nothing more
    s = run([{ type: 'direct/snapped', seq: 1, objects: objectsKey(s.doc), outcome: { transform: IDENTITY, rms: 0.1, support: 0.3, snapped: true } }], s);
    expect(s.past.length).toBe(steps + 1);
    close(multiply(invert(s.doc.poses.f1), s.doc.poses.f2), let_go);
  });

  it('keeps B where the hand put it when the last answer did not snap; "Accept snap" needs a preview', () => {
    let s = run([{ type: 'direct/toggle', on: true }, { type: 'direct/accept' }], twoPanes());
    expect(s.past.length).toBe(twoPanes().past.length);
    s = run([{ type: 'direct/move', world: shift(0, 3, 0) }], s);
    const hand = s.direct.handPose as Matrix;
    s = run([{ type: 'direct/snapped', seq: 1, objects: objectsKey(s.doc), outcome: { transform: IDENTITY, rms: -1, support: 0, snapped: false } }, { type: 'direct/release' }], s);
    expect(s.direct.preview).toBeNull();
    close(multiply(invert(s.doc.poses.f1), s.doc.poses.f2), hand);
  });
});

describe('hand motions', () => {
  const cam = { ...defaultCamera([0, 0, 0]), yaw: 0.4, pitch: 0.3 };
  const b = viewBasis(cam, 2);
  const dot = (u: Vec3, v: Vec3) => u[0] * v[0] + u[1] * v[1] + u[2] * v[2];
  it('has a right-handed orthonormal view basis', () => {
    for (const [u, v] of [[b.right, b.up], [b.up, b.back], [b.back, b.right]] as [Vec3, Vec3][]) expect(dot(u, v)).toBeCloseTo(0, 12);
    const cross: Vec3 = [b.right[1] * b.up[2] - b.right[2] * b.up[1], b.right[2] * b.up[0] - b.right[0] * b.up[2], b.right[0] * b.up[1] - b.right[1] * b.up[0]];
    for (let k = 0; k < 3; k++) expect(cross[k]).toBeCloseTo(b.back[k], 12);
  });
  it('turns about the centre, which stays put', () => {
    const c: Vec3 = [1, -2, 0.5];
    const m = rotationAbout(b.up, 0.7, c);
    for (const [k, v] of apply(m, c).entries()) expect(v).toBeCloseTo(c[k], 12);
    expect(rotationAngleDeg(m, IDENTITY)).toBeCloseTo((0.7 * 180) / Math.PI, 9);
  });
  it('moves the front of B the way the fingers go', () => {
    const c: Vec3 = [0, 0, 0];
    const front: Vec3 = [b.back[0], b.back[1], b.back[2]];
    // drag right: B goes right; tumble right: the front turns right; tumble down: it turns down
    expect(dot(apply(dragInView(b, 0.1, 0), c), b.right)).toBeCloseTo(0.1 * b.height, 9);
    expect(dot(apply(dragInView(b, 0, 0.1), c), b.up)).toBeCloseTo(-0.1 * b.height, 9);
    expect(dot(apply(tumbleInView(b, 0.05, 0, c), front), b.right)).toBeGreaterThan(0.1);
    expect(dot(apply(tumbleInView(b, 0, 0.05, c), front), b.up)).toBeLessThan(-0.1);
    // a clockwise twist on the screen (right goes down) turns B's right side down
    expect(dot(apply(twistInView(b, 0.2, c), b.right), b.up)).toBeLessThan(-0.1);
  });
});

describe('the second hand', () => {
  it('turns A in the pane while B stays where it is in the world', () => {
    let s = run([{ type: 'direct/toggle', on: true }], twoPanes());
    const worldB = (x: ReassemblyState) => multiply(multiply(x.direct.aTurn, x.doc.poses.f1), x.direct.handPose as Matrix);
    const before = worldB(s);
    const turn = rotationAbout([0, 0, 1], 0.4, [5, 1, 0]);
    s = run([{ type: 'direct/move', world: turn, hand: 1 }], s);
    close(worldB(s), before);
    expect(rotationAngleDeg(s.direct.aTurn, IDENTITY)).toBeCloseTo((0.4 * 180) / Math.PI, 9);
    // the record does not change, B's pose relative to A does
    expect(s.past).toHaveLength(twoPanes().past.length);
    expect(rotationAngleDeg(s.direct.handPose as Matrix, multiply(invert(s.doc.poses.f1), s.doc.poses.f2))).toBeCloseTo((0.4 * 180) / Math.PI, 9);
  });
});

describe('phone orientation', () => {
  it('follows the W3C Z-X′-Y″ convention', () => {
    // alpha 90°: the device's y (its top) points west
    const top = (q: Quaternion) => {
      const r = rotationOf(q);
      return [r[1], r[4], r[7]];
    };
    for (const [k, v] of top(orientationQuaternion(90, 0, 0) as Quaternion).entries()) expect(v).toBeCloseTo([-1, 0, 0][k], 12);
    // beta 90°: the device stands upright, its top towards the sky
    for (const [k, v] of top(orientationQuaternion(0, 90, 0) as Quaternion).entries()) expect(v).toBeCloseTo([0, 0, 1][k], 12);
    expect(orientationQuaternion(Number.NaN, 0, 0)).toBeNull();
    expect(angleDeg(orientationQuaternion(0, 0, 35) as Quaternion)).toBeCloseTo(35, 9);
  });
  it('turns the view about its up axis for a turn about the earth’s vertical, by the same angle', () => {
    const cam = { ...defaultCamera([0, 0, 0]), yaw: -1.1, pitch: 0.5 };
    const b = viewBasis(cam, 1);
    const c: Vec3 = [2, 0, 1];
    const m = turnInView(orientationQuaternion(10, 20, 5) as Quaternion, qmul(orientationQuaternion(40, 0, 0) as Quaternion, qmul(qconj(orientationQuaternion(10, 0, 0) as Quaternion), orientationQuaternion(10, 20, 5) as Quaternion)), b, c);
    expect(rotationAngleDeg(m, IDENTITY)).toBeCloseTo(30, 9);
    // the axis is the view's up, and the centre stays
    for (const [k, v] of apply(m, [c[0] + b.up[0], c[1] + b.up[1], c[2] + b.up[2]]).entries()) expect(v).toBeCloseTo(c[k] + b.up[k], 9);
    for (const [k, v] of apply(m, c).entries()) expect(v).toBeCloseTo(c[k], 9);
  });
});
