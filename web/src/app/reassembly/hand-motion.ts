// The rigid motions (world coordinates, row-major 4×4) that the tangible mode's gestures
// apply to B, from the result pane's camera (camera.ts): its basis is right, up and back
// (towards the viewer), `right × up = back`. Rotations turn about B's centre, so a fragment
// turns in place under the fingers.
//
// The mapping (input/reassembly/direct-gestures.ts): one finger (mouse drag) translates in the
// view plane, the content following the finger; a two-finger twist turns about the view axis
// by the twist's angle; a two-finger drag (shift-drag) turns about the view's horizontal axes,
// the front of B following the fingers (half a turn per view height); a pinch (the wheel)
// moves in depth, by the pinch's log-scale times the view's radius.
import { FOV_DEG, type CameraState } from './camera';
import type { Matrix, Vec3 } from './math';

export interface ViewBasis {
  right: Vec3;
  up: Vec3;
  back: Vec3;
  /** World units per view height at the target. */
  height: number;
}

export function viewBasis(cam: CameraState, radius: number): ViewBasis {
  const cy = Math.cos(cam.yaw);
  const sy = Math.sin(cam.yaw);
  const cp = Math.cos(cam.pitch);
  const sp = Math.sin(cam.pitch);
  return {
    right: [-sy, cy, 0],
    up: [-sp * cy, -sp * sy, cp],
    back: [cp * cy, cp * sy, sp],
    height: 2 * cam.distance * radius * Math.tan((FOV_DEG * Math.PI) / 360),
  };
}

export function translation(t: Vec3): Matrix {
  return [1, 0, 0, t[0], 0, 1, 0, t[1], 0, 0, 1, t[2], 0, 0, 0, 1];
}

/** The rotation by `angle` (radians, right-handed) about the unit `axis` through `centre`. */
export function rotationAbout(axis: Vec3, angle: number, centre: Vec3): Matrix {
  const [x, y, z] = axis;
  const c = Math.cos(angle);
  const s = Math.sin(angle);
  const k = 1 - c;
  const r = [c + x * x * k, x * y * k - z * s, x * z * k + y * s, y * x * k + z * s, c + y * y * k, y * z * k - x * s, z * x * k - y * s, z * y * k + x * s, c + z * z * k];
  // x ↦ R (x − c) + c
  const t = [0, 1, 2].map((i) => centre[i] - (r[3 * i] * centre[0] + r[3 * i + 1] * centre[1] + r[3 * i + 2] * centre[2]));
  return [r[0], r[1], r[2], t[0], r[3], r[4], r[5], t[1], r[6], r[7], r[8], t[2], 0, 0, 0, 1];
}

/** A drag of `fx`, `fy` view heights (right and down positive): B follows it in the view plane. */
export function dragInView(b: ViewBasis, fx: number, fy: number): Matrix {
  return translation([0, 1, 2].map((i) => b.height * (fx * b.right[i] - fy * b.up[i])) as Vec3);
}

/** A twist of `angle` radians, clockwise on the screen: B turns the same way about the view axis. */
export function twistInView(b: ViewBasis, angle: number, centre: Vec3): Matrix {
  return rotationAbout(b.back, -angle, centre);
}

/** Half a turn per view height: a drag right turns B's front right, a drag down turns it down. */
export function tumbleInView(b: ViewBasis, fx: number, fy: number, centre: Vec3): Matrix {
  const ax: Vec3 = [0, 1, 2].map((i) => fx * b.up[i] + fy * b.right[i]) as Vec3;
  const n = Math.hypot(...ax);
  if (n === 0) return translation([0, 0, 0]);
  return rotationAbout([ax[0] / n, ax[1] / n, ax[2] / n], Math.PI * Math.hypot(fx, fy), centre);
}

/** A pinch by `scale` (> 1: fingers apart): B comes towards the viewer by ln(scale) view radii. */
export function depthInView(b: ViewBasis, scale: number, radius: number): Matrix {
  const d = Math.log(scale) * radius;
  return translation([d * b.back[0], d * b.back[1], d * b.back[2]]);
}
