// A phone's orientation as a rotation, and the turn between two of them as a rotation of the
// result pane's world (the prop of the tangible mode, prop/main.ts and reassembly/prop-host.ts).
//
// DeviceOrientation (W3C) gives intrinsic Z-X'-Y'' angles in degrees: alpha about the earth's
// up axis z, then beta about the device's x, then gamma about its y; the rotation from the
// device frame to the earth frame (x east, y north, z up) is R = Rz(α) Rx(β) Ry(γ). The turn
// from one reading to the next, in the earth frame, is D = R₁ R₀ᵀ; a phone lying in front of
// the screen with its top towards the screen has earth x to the right, y into the screen and z
// up, so D is carried into the view as C D Cᵀ with C = [right, −back, up] (columns: where
// earth x, y, z go). Quaternions are [x, y, z, w].
/** Row-major 4×4 and 3-vectors, as app/reassembly/math.ts (shared code imports no page's). */
type Matrix = number[];
type Vec3 = [number, number, number];

export type Quaternion = [number, number, number, number];

function axisAngle(axis: Vec3, deg: number): Quaternion {
  const h = (deg * Math.PI) / 360;
  const s = Math.sin(h);
  return [axis[0] * s, axis[1] * s, axis[2] * s, Math.cos(h)];
}

export function qmul(a: Quaternion, b: Quaternion): Quaternion {
  const [ax, ay, az, aw] = a;
  const [bx, by, bz, bw] = b;
  return [aw * bx + ax * bw + ay * bz - az * by, aw * by - ax * bz + ay * bw + az * bx, aw * bz + ax * by - ay * bx + az * bw, aw * bw - ax * bx - ay * by - az * bz];
}

export function qconj(q: Quaternion): Quaternion {
  return [-q[0], -q[1], -q[2], q[3]];
}

/** The device-to-earth rotation of a DeviceOrientation reading (degrees; null ones as 0). */
export function orientationQuaternion(alpha: number | null, beta: number | null, gamma: number | null): Quaternion | null {
  const [a, b, g] = [alpha ?? 0, beta ?? 0, gamma ?? 0];
  if (![a, b, g].every(Number.isFinite)) return null;
  return qmul(qmul(axisAngle([0, 0, 1], a), axisAngle([1, 0, 0], b)), axisAngle([0, 1, 0], g));
}

/** The row-major 3×3 of a unit quaternion. */
export function rotationOf(q: Quaternion): number[] {
  const n = Math.hypot(...q) || 1;
  const [x, y, z, w] = q.map((v) => v / n);
  return [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w), 2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w), 2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)];
}

/** The angle of a unit quaternion's rotation, degrees. */
export function angleDeg(q: Quaternion): number {
  const n = Math.hypot(...q) || 1;
  return (2 * Math.atan2(Math.hypot(q[0], q[1], q[2]) / n, Math.abs(q[3]) / n) * 180) / Math.PI;
}

/**
 * The turn from reading `from` to reading `to` (earth frame), as a world rigid motion about
 * `centre` in a view whose basis is `right`, `up`, `back` (hand-motion.ts's viewBasis).
 */
export function turnInView(from: Quaternion, to: Quaternion, view: { right: Vec3; up: Vec3; back: Vec3 }, centre: Vec3): Matrix {
  const d = rotationOf(qmul(to, qconj(from)));
  const c = [0, 1, 2].map((i) => [view.right[i], -view.back[i], view.up[i]]);
  // C D Cᵀ
  const cd = [0, 1, 2].map((i) => [0, 1, 2].map((j) => c[i][0] * d[j] + c[i][1] * d[3 + j] + c[i][2] * d[6 + j]));
  const r = [0, 1, 2].map((i) => [0, 1, 2].map((j) => cd[i][0] * c[j][0] + cd[i][1] * c[j][1] + cd[i][2] * c[j][2]));
  const t = [0, 1, 2].map((i) => centre[i] - (r[i][0] * centre[0] + r[i][1] * centre[1] + r[i][2] * centre[2]));
  return [r[0][0], r[0][1], r[0][2], t[0], r[1][0], r[1][1], r[1][2], t[1], r[2][0], r[2][1], r[2][2], t[2], 0, 0, 0, 1];
}
