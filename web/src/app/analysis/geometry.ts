// Small pure geometry for the views: the camera frame of an orbit, and the fitted sphere of a
// profile row (GLS.md "Fit at one (p, t)").
import type { ProfileRow, Vec3 } from './state';

/** Unit vectors of the orbit camera: `back` points from the target to the camera. */
export function orbitFrame(yaw: number, pitch: number): { back: Vec3; right: Vec3; up: Vec3 } {
  const back: Vec3 = [Math.cos(pitch) * Math.sin(yaw), Math.sin(pitch), Math.cos(pitch) * Math.cos(yaw)];
  const right: Vec3 = [Math.cos(yaw), 0, -Math.sin(yaw)];
  // up = back × right
  const up: Vec3 = [
    back[1] * right[2] - back[2] * right[1],
    back[2] * right[0] - back[0] * right[2],
    back[0] * right[1] - back[1] * right[0],
  ];
  return { back, right, up };
}

/** The fitted sphere at one scale, in world coordinates, for drawing. */
export interface FittedSphere {
  /** The point on the sphere closest to the evaluation point p. */
  foot: Vec3;
  /** The sphere's unit normal at the foot (η, oriented like the input normals). */
  normal: Vec3;
  /** 1/|κ|; Infinity for a plane. */
  radius: number;
  /** +1 convex (κ > 0: the centre lies behind the normal), −1 concave. */
  sign: number;
  /** The neighbourhood radius t. */
  t: number;
}

/**
 * From the normalised algebraic sphere `τ + |û_l| η·x + (κ/2)|x|²` (local frame at p, Pratt norm
 * 1, so |û_l|² = 1 + 2τκ): radius 1/|κ|, centre `p − |û_l| η / κ`, and the foot point
 * `centre + sign(κ) r η` — for κ → 0 the plane through `p − τ η` with normal η.
 */
export function fittedSphere(p: Vec3, row: ProfileRow): FittedSphere | null {
  const { tau, kappa, eta } = row;
  if (tau === null || kappa === null || eta === null || row.status === 'undefined') return null;
  const lul2 = 1 + 2 * tau * kappa;
  const lul = lul2 > 0 ? Math.sqrt(lul2) : 1;
  if (Math.abs(kappa) * row.t < 1e-6) {
    return { foot: [p[0] - tau * eta[0], p[1] - tau * eta[1], p[2] - tau * eta[2]], normal: eta, radius: Infinity, sign: 1, t: row.t };
  }
  const r = 1 / Math.abs(kappa);
  // foot = p − (|û_l|/κ) η + sign(κ) r η = p + ((1 − |û_l|)/κ) η = p − 2τ/(1 + |û_l|) η.
  const shift = (-2 * tau) / (1 + lul);
  return { foot: [p[0] + shift * eta[0], p[1] + shift * eta[1], p[2] + shift * eta[2]], normal: eta, radius: r, sign: Math.sign(kappa), t: row.t };
}
