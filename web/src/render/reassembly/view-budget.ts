// View-dependent point budgets (Potree's idea of spending points where they show), at fragment
// granularity: a pane's budget is shared among its fragments by how much of the pane each
// covers. A fragment wholly outside the view frustum gets no points; the others a share in
// proportion to their projected screen area (their bounding sphere's, clipped to the viewport),
// each at most its own points, what a fragment cannot take going to the others. So a far or small
// fragment gets few points, a near one many, and the points on screen stay about equally dense.
// Pure numbers, no three.js: the matrix is column-major, as three.js's Matrix4.elements.

/** A fragment's bounding sphere in world space and the points it could draw. */
export interface BudgetSphere {
  center: ArrayLike<number>;
  radius: number;
  points: number;
}

/** The pane's camera: its view-projection matrix (column-major 4×4, world to clip, a
 * perspective projection over a rigid view) and the viewport it draws into, in pixels. */
export interface BudgetView {
  viewProjection: ArrayLike<number>;
  width: number;
  height: number;
}

/** Row `r` of a column-major 4×4. */
function row(m: ArrayLike<number>, r: number): [number, number, number, number] {
  return [m[r], m[4 + r], m[8 + r], m[12 + r]];
}

/**
 * The screen area (pixels²) of a sphere in the view: 0 when it is wholly outside the view
 * frustum; the viewport's area when the camera is inside it; otherwise the ellipse of its
 * projection, scaled by the part of its bounding rectangle inside the viewport.
 */
export function screenArea(s: Pick<BudgetSphere, 'center' | 'radius'>, view: BudgetView): number {
  const m = view.viewProjection;
  const [cx, cy, cz] = [s.center[0], s.center[1], s.center[2]];
  const r = Math.max(0, s.radius);
  const rows = [row(m, 0), row(m, 1), row(m, 2), row(m, 3)];
  const w4 = rows[3];
  // the frustum's six planes (Gribb & Hartmann), normalised: outside when behind any by more than r
  for (let k = 0; k < 3; k++) {
    for (const sign of [1, -1]) {
      const p = [0, 1, 2, 3].map((i) => w4[i] + sign * rows[k][i]);
      const n = Math.hypot(p[0], p[1], p[2]);
      if (n === 0) continue;
      if ((p[0] * cx + p[1] * cy + p[2] * cz + p[3]) / n < -r) return 0;
    }
  }
  const area = view.width * view.height;
  const dot = (q: number[]) => q[0] * cx + q[1] * cy + q[2] * cz + q[3];
  // the depth in front of the camera (clip w); the camera within the sphere (or nearly): all of it
  const w = dot(w4);
  if (w <= r * 1.0001) return area;
  // pixels per unit of tan(angle) (the projection's focal lengths, the view being rigid)
  const fx = (Math.hypot(rows[0][0], rows[0][1], rows[0][2]) * view.width) / 2;
  const fy = (Math.hypot(rows[1][0], rows[1][1], rows[1][2]) * view.height) / 2;
  const t = r / Math.sqrt(w * w - r * r);
  const rx = fx * t;
  const ry = fy * t;
  const px = ((dot(rows[0]) / w + 1) / 2) * view.width;
  const py = ((dot(rows[1]) / w + 1) / 2) * view.height;
  const inX = Math.max(0, Math.min(view.width, px + rx) - Math.max(0, px - rx));
  const inY = Math.max(0, Math.min(view.height, py + ry) - Math.max(0, py - ry));
  if (rx <= 0 || ry <= 0) return inX > 0 || inY > 0 ? Number.MIN_VALUE : 0;
  return Math.min(area, (Math.PI / 4) * inX * inY);
}

/**
 * Each fragment's points in the view under `budget` (all of them together): 0 outside the view
 * frustum; otherwise a share of the budget in proportion to the fragment's screen area, at most
 * its points, the rest going to the others (water-filling). The counts are whole numbers; they
 * add up to the budget when the visible fragments have that many points, else to all of theirs.
 */
export function viewBudget(spheres: readonly BudgetSphere[], view: BudgetView, budget: number): number[] {
  const weights = spheres.map((s) => (s.points > 0 ? screenArea(s, view) : 0));
  return shareBudget(
    weights,
    spheres.map((s) => Math.max(0, Math.floor(s.points))),
    budget,
  );
}

/**
 * `budget` shared among items in proportion to `weights` (0: none), each at most its `caps`,
 * what a capped one leaves going to the others; whole numbers, the remainders to the largest
 * fractions, so the sum is min(budget, the caps of those with weight).
 */
export function shareBudget(weights: readonly number[], caps: readonly number[], budget: number): number[] {
  const counts = weights.map(() => 0);
  let left = Math.max(0, Math.floor(budget));
  // a visible fragment's weight, however small, keeps it in the share
  const weight = weights.map((w) => (w > 0 ? Math.max(w, 1e-12) : 0));
  let active = weights.map((_, i) => i).filter((i) => weight[i] > 0 && caps[i] > 0);
  while (active.length > 0 && left > 0) {
    const total = active.reduce((n, i) => n + weight[i], 0);
    // those whose share is at least their points take all of them; the others share what is left
    const full = active.filter((i) => caps[i] <= (left * weight[i]) / total);
    if (full.length > 0) {
      for (const i of full) {
        counts[i] = caps[i];
        left -= caps[i];
      }
      active = active.filter((i) => !full.includes(i));
      continue;
    }
    const shares = active.map((i) => (left * weight[i]) / total);
    let given = 0;
    active.forEach((i, k) => {
      counts[i] = Math.floor(shares[k]);
      given += counts[i];
    });
    // the remainders (fewer than the fragments) to the largest fractions; no share reached its cap
    const order = active.map((i, k) => ({ i, f: shares[k] - counts[i] })).sort((a, b) => b.f - a.f);
    for (let k = 0; k < left - given && k < order.length; k++) counts[order[k].i]++;
    left = 0;
  }
  return counts;
}
