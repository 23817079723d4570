// Rigid transforms as row-major 4×4 matrices in flat arrays of 16 numbers (the layout of the
// test interface, of scene.json and of CloudCompare's matrix files):
// [r00 r01 r02 tx, r10 r11 r12 ty, r20 r21 r22 tz, 0 0 0 1]. A pose maps a fragment's own
// coordinates to the world; a result maps B's coordinates into A's frame.

export type Matrix = number[];
export type Vec3 = [number, number, number];

export const IDENTITY: Matrix = [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1];

export function multiply(a: Matrix, b: Matrix): Matrix {
  const o = new Array<number>(16).fill(0);
  for (let i = 0; i < 4; i++)
    for (let j = 0; j < 4; j++) {
      let s = 0;
      for (let k = 0; k < 4; k++) s += a[4 * i + k] * b[4 * k + j];
      o[4 * i + j] = s;
    }
  return o;
}

/** The inverse of a rigid transform (transposed rotation). */
export function invert(m: Matrix): Matrix {
  const r = [m[0], m[4], m[8], m[1], m[5], m[9], m[2], m[6], m[10]];
  const t = [m[3], m[7], m[11]];
  return [
    r[0], r[1], r[2], -(r[0] * t[0] + r[1] * t[1] + r[2] * t[2]),
    r[3], r[4], r[5], -(r[3] * t[0] + r[4] * t[1] + r[5] * t[2]),
    r[6], r[7], r[8], -(r[6] * t[0] + r[7] * t[1] + r[8] * t[2]),
    0, 0, 0, 1,
  ];
}

export function apply(m: Matrix, p: ArrayLike<number>, offset = 0): Vec3 {
  const x = p[offset], y = p[offset + 1], z = p[offset + 2];
  return [m[0] * x + m[1] * y + m[2] * z + m[3], m[4] * x + m[5] * y + m[6] * z + m[7], m[8] * x + m[9] * y + m[10] * z + m[11]];
}

export function rotate(m: Matrix, v: ArrayLike<number>, offset = 0): Vec3 {
  const x = v[offset], y = v[offset + 1], z = v[offset + 2];
  return [m[0] * x + m[1] * y + m[2] * z, m[4] * x + m[5] * y + m[6] * z, m[8] * x + m[9] * y + m[10] * z];
}

/** Angle of the rotation `R_a R_bᵀ`, in degrees. */
export function rotationAngleDeg(a: Matrix, b: Matrix): number {
  const d = multiply(a, invert(b));
  // atan2(sin, cos) keeps small angles exact (acos near 1 does not).
  const c = (d[0] + d[5] + d[10] - 1) / 2;
  const s = Math.hypot(d[9] - d[6], d[2] - d[8], d[4] - d[1]) / 2;
  return (Math.atan2(s, c) * 180) / Math.PI;
}

export function distance(a: ArrayLike<number>, b: ArrayLike<number>): number {
  return Math.hypot(a[0] - b[0], a[1] - b[1], a[2] - b[2]);
}

/**
 * The error of an estimated transform against the true one, as the benchmark's score.py
 * measures it: the rotation angle of `R_est R_trueᵀ` and the distance between the two images
 * of `point` (the moved fragment's centroid), also as a percentage of `diag`.
 */
export interface PoseError {
  rotationDeg: number;
  translation: number;
  translationPct: number;
}

export function poseError(estimate: Matrix, truth: Matrix, point: Vec3, diag: number): PoseError {
  const translation = distance(apply(estimate, point), apply(truth, point));
  return { rotationDeg: rotationAngleDeg(estimate, truth), translation, translationPct: (100 * translation) / Math.max(diag, 1e-12) };
}

/** Rounds for keys and snapshots: 1e-9 relative noise does not make a new object. */
export function matrixKey(m: Matrix): string {
  return m.map((v) => (Math.abs(v) < 1e-12 ? '0' : v.toPrecision(10))).join(',');
}

export function clamp(v: number, lo: number, hi: number): number {
  return Math.max(lo, Math.min(hi, v));
}
