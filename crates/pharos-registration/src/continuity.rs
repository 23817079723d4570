//! Continuity constraints for eroded fragments (the thesis's future work, issue 14): when the
//! break surfaces no longer touch, the pose comes from what continues across the gap — a
//! surface the user marked on both pieces (the outer skin) and feature lines drawn on both
//! (a ridge, a groove, a rim, a painted band's edge) — with the taps holding what those leave
//! free.
//!
//! What is minimised, over the pose `T` of B (Levenberg–Marquardt on the 6 pose parameters,
//! numerical derivatives; the shapes are refitted at every evaluation, so this is variable
//! projection):
//!
//! `E(T) = Σ_taps |T b − a|² / σ_tap² + skins + lines + faces + inside`
//!
//! - skin: one oriented algebraic sphere `u_c + u_l·x + u_q |x|²` (Guennebaud & Gross, the GLS
//!   fit with uniform weights) fitted to A's marked points and B's moved by `T` together;
//!   residuals `d_i = f(x_i) / |∇f(x_i)|` (the first-order distance to it, over `σ_s`) and
//!   `n_i − ∇f/|∇f|` (the normals agree with it, first order in the angle, over `σ_n`). A
//!   surface that continues smoothly across the gap is one sphere at the scale of the patch.
//! - line: one quadratic space curve fitted to both pieces' line points (parameter: the
//!   abscissa along the lines' principal axis at the start; `y(s)`, `z(s)` of degree 2 across
//!   it); the residual is the point's offset from the curve across the axis, over `σ_l`.
//! - faces (when the fragments are given): B's points paired with the nearest point of A
//!   within 6 % of the diagonal whose normal is opposed (the ICP's gate, `o_T` = 0.7) and that
//!   B's point is not more than 0.5 % behind (across a thin wall B's skin faces A's other
//!   skin), refound in each of 6 rounds; residual `(T b_i − a_i)·n_a − g`, `g` the pairs'
//!   weighted mean: the eroded faces stay parallel at one gap, whatever its width; Huber
//!   weights at 2 σ about the median let the eroded blobs go.
//! - inside: B's points behind the tangent plane of A's nearest point (within 3 %) by more
//!   than 0.25 % of the diagonal are in A's material: the depth is a residual.
//! - Each side of each term weighs the same whatever its point count, as `K` = 32
//!   observations; `σ_tap` = 3 % of the diagonal (the taps' noise); `σ_s`, `σ_l` = 0.4 % of
//!   the diagonal or 4 × the RMS each side's own fit leaves, whichever is larger, `σ_n` = 0.1
//!   or 2 × its own fit's (a patch a sphere describes poorly, or a line no quadratic follows,
//!   counts for less); faces and inside at 0.4 %.
//! - Order: the marks and the taps first, then the rounds with the faces (their nearest
//!   points are only right near the pose).
//!
//! What it cannot see: the width of the gap (nothing measures the missing material): moving
//! B across it along the skin keeps the skin and the lines continuous and the faces parallel
//! (exactly so on a thin wall), so the taps' pull, which closes the gap, decides it, up to
//! where B would enter A: the error there is about the gap's width. Sliding along what
//! continues (a sphere's own rotations, a line's tangent) is held by the faces and the taps;
//! on a thin wall the faces are narrow strips and hold little (BENCHMARKS.md "Eroded pieces":
//! the real pot sherd is where this falls short). With no marks and no fragments it is Horn
//! on the taps. Fails (the tap pose's error) with fewer than three taps and no normals; a mark
//! side with fewer than 4 points (skin) or 3 points (line) is ignored.
use crate::fragment::Fragment;
use crate::horn::{pose_from_taps, PairsError, Tap};
use crate::rigid::Rigid;
use gls_core::linalg::{add, dot, norm, scale, solve, sub, sym_eigen, V3};

/// A surface patch marked on both pieces: points and outward normals (A's frame / B's frame).
#[derive(Clone, Debug, Default)]
pub struct SkinMark {
    pub a: Vec<(V3, V3)>,
    pub b: Vec<(V3, V3)>,
}

/// A feature line drawn on both pieces: its points (A's frame / B's frame).
#[derive(Clone, Debug, Default)]
pub struct LineMark {
    pub a: Vec<V3>,
    pub b: Vec<V3>,
}

#[derive(Clone, Debug, Default)]
pub struct Marks {
    pub skins: Vec<SkinMark>,
    pub lines: Vec<LineMark>,
}

impl Marks {
    /// Marks the solver uses (each side with enough points).
    pub fn usable(&self) -> usize {
        self.skins.iter().filter(|s| s.a.len() >= 4 && s.b.len() >= 4).count()
            + self.lines.iter().filter(|l| l.a.len() >= 3 && l.b.len() >= 3).count()
    }
}

/// The solver's result: the pose and the RMS of each term at it (in units of the diagonal).
#[derive(Clone, Debug)]
pub struct Continuity {
    pub pose: Rigid,
    pub tap_rms: f64,
    pub skin_rms: f64,
    pub line_rms: f64,
    /// The break faces' mean gap and the RMS of its variation, in units of the diagonal
    /// (0 without fragments).
    pub face_gap: f64,
    pub face_rms: f64,
    pub face_pairs: usize,
    pub iterations: usize,
    pub marks_used: usize,
}

const K: f64 = 32.0;
const SIGMA_MARK: f64 = 0.004;
const SIGMA_TAP: f64 = 0.03;
const SIGMA_NORMAL: f64 = 0.1;
const FACE_SEARCH: f64 = 0.06;
const FACE_POINTS: usize = 2000;
const FACE_ROUNDS: usize = 6;
const O_T: f64 = 0.7;
/// A face pair whose B point is this far behind A's tangent plane (a share of the diagonal)
/// is no pair: across a thin wall B's skin faces A's other skin.
const FACE_BEHIND: f64 = 0.005;
/// The inside test's reach and the depth it lets pass (shares of the diagonal).
const INSIDE_SEARCH: f64 = 0.03;
const INSIDE_TOLERANCE: f64 = 0.0025;
/// A mark's σ is at least this many times the RMS its own sides' fits leave.
const CALIBRATION: f64 = 4.0;
const NORMAL_CALIBRATION: f64 = 2.0;
/// Points kept per side of a mark (evenly through the list): each side weighs as `K`
/// observations whatever its count, so more only costs time.
const MARK_POINTS: usize = 256;

/// At most `most` items of `v`, evenly spaced through it.
fn thinned<T: Copy>(v: &[T], most: usize) -> Vec<T> {
    let step = v.len().div_ceil(most.max(1)).max(1);
    v.iter().step_by(step).copied().collect()
}

/// A pair of the faces: B's point (B's frame), A's point and normal, its Huber weight.
struct FacePair {
    b: V3,
    a: V3,
    na: V3,
    w: f64,
}

/// B's points of a coarse level with A's nearest point (whatever its normal) at `pose`: the
/// inside test (B's point behind A's nearest point's tangent plane is in A's material).
fn inside_pairs(a: &Fragment, b: &Fragment, pose: &Rigid, diag: f64) -> Vec<FacePair> {
    let (la, lb) = (a.level_near(FACE_POINTS), b.level_near(FACE_POINTS));
    lb.tree
        .points
        .iter()
        .filter_map(|pb| {
            let (j, _) = la.tree.nearest(&pose.apply(pb), INSIDE_SEARCH * diag)?;
            Some(FacePair { b: *pb, a: la.tree.points[j], na: la.normals[j], w: 1.0 })
        })
        .collect()
}

/// B's points of a coarse level paired with A's nearest opposed point at `pose`.
fn face_pairs(a: &Fragment, b: &Fragment, pose: &Rigid, diag: f64) -> Vec<FacePair> {
    let (la, lb) = (a.level_near(FACE_POINTS), b.level_near(FACE_POINTS));
    let mut out = Vec::new();
    for (pb, nb) in lb.tree.points.iter().zip(&lb.normals) {
        let q = pose.apply(pb);
        let n = pose.rotate(nb);
        let hit = la.tree.nearest_where(&q, FACE_SEARCH * diag, |j| dot(&la.normals[j], &n) < -O_T);
        if let Some((j, _)) = hit {
            let (a, na) = (la.tree.points[j], la.normals[j]);
            if dot(&sub(&q, &a), &na) > -FACE_BEHIND * diag {
                out.push(FacePair { b: *pb, a, na, w: 1.0 });
            }
        }
    }
    out
}

/// Uniform-weight oriented sphere fit of weighted points; `None` when degenerate.
fn fit_sphere(pts: &[(V3, V3, f64)], centre: &V3) -> Option<(f64, V3, f64)> {
    let (mut w, mut sx, mut sn, mut sxx, mut sxn) = (0.0, [0.0; 3], [0.0; 3], 0.0, 0.0);
    for (p, n, wi) in pts {
        let x = sub(p, centre);
        w += wi;
        sx = add(&sx, &scale(&x, *wi));
        sn = add(&sn, &scale(n, *wi));
        sxx += wi * dot(&x, &x);
        sxn += wi * dot(&x, n);
    }
    if !(w > 0.0) {
        return None;
    }
    let den = sxx / w - dot(&sx, &sx) / (w * w);
    let num = sxn / w - dot(&sx, &sn) / (w * w);
    let uq = if den.abs() < 1e-12 * (sxx / w).max(1e-300) { 0.0 } else { 0.5 * num / den };
    let ul = scale(&sub(&sn, &scale(&sx, 2.0 * uq)), 1.0 / w);
    let uc = -(dot(&ul, &sx) + uq * sxx) / w;
    (dot(&ul, &ul) > 0.0 || uq != 0.0).then_some((uc, ul, uq))
}

/// The lines' frame: origin and principal axis of the points, then the two axes across.
fn line_frame(pts: &[V3]) -> (V3, [V3; 3]) {
    let n = pts.len() as f64;
    let c = scale(&pts.iter().fold([0.0; 3], |s, p| add(&s, p)), 1.0 / n);
    let mut m = [[0.0; 3]; 3];
    for p in pts {
        let d = sub(p, &c);
        for i in 0..3 {
            for j in 0..3 {
                m[i][j] += d[i] * d[j];
            }
        }
    }
    let (vals, vecs) = sym_eigen(&m);
    let mut order = [0, 1, 2];
    order.sort_by(|&i, &j| vals[j].total_cmp(&vals[i]));
    let col = |k: usize| [vecs[0][k], vecs[1][k], vecs[2][k]];
    (c, [col(order[0]), col(order[1]), col(order[2])])
}

/// `p` in a line's frame (origin, axes).
fn local(p: &V3, origin: &V3, axes: &[V3; 3]) -> [f64; 3] {
    let d = sub(p, origin);
    [dot(&d, &axes[0]), dot(&d, &axes[1]), dot(&d, &axes[2])]
}

/// Weighted least-squares quadratics `y(s)`, `z(s)`; returns the coefficients.
fn fit_curve(pts: &[([f64; 3], f64)]) -> Option<([f64; 3], [f64; 3])> {
    let mut m = [[0.0; 3]; 3];
    let (mut by, mut bz) = ([0.0; 3], [0.0; 3]);
    for (q, w) in pts {
        let basis = [1.0, q[0], q[0] * q[0]];
        for i in 0..3 {
            for j in 0..3 {
                m[i][j] += w * basis[i] * basis[j];
            }
            by[i] += w * basis[i] * q[1];
            bz[i] += w * basis[i] * q[2];
        }
    }
    Some((solve(&m, &by)?, solve(&m, &bz)?))
}

/// Each point's first-order distance to the sphere fitted to them all, and `n − ∇f/|∇f|`
/// (first order in the angle between its normal and the sphere's).
fn sphere_residuals(pts: &[(V3, V3, f64)]) -> Option<Vec<(f64, V3)>> {
    let centre = scale(&pts.iter().fold([0.0; 3], |c, q| add(&c, &q.0)), 1.0 / pts.len() as f64);
    let (uc, ul, uq) = fit_sphere(pts, &centre)?;
    Some(
        pts.iter()
            .map(|(p, n, _)| {
                let x = sub(p, &centre);
                let f = uc + dot(&ul, &x) + uq * dot(&x, &x);
                let g = add(&ul, &scale(&x, 2.0 * uq));
                let gn = norm(&g).max(1e-300);
                (f / gn, sub(n, &scale(&g, 1.0 / gn)))
            })
            .collect(),
    )
}

/// Each point's offset (across the axis) from the quadratic curve fitted to them all.
fn curve_residuals(pts: &[([f64; 3], f64)]) -> Option<Vec<[f64; 2]>> {
    let (cy, cz) = fit_curve(pts)?;
    Some(
        pts.iter()
            .map(|(q, _)| {
                let s = q[0];
                [
                    q[1] - (cy[0] + cy[1] * s + cy[2] * s * s),
                    q[2] - (cz[0] + cz[1] * s + cz[2] * s * s),
                ]
            })
            .collect(),
    )
}

/// RMS of the first components (the distances) of one side's own fit.
fn own_rms(d: Option<Vec<f64>>) -> f64 {
    match d {
        Some(v) if !v.is_empty() => (v.iter().map(|x| x * x).sum::<f64>() / v.len() as f64).sqrt(),
        _ => 0.0,
    }
}

struct Problem<'a> {
    taps: &'a [Tap],
    /// Each mark with its σ (skins: of the distances and of the normals): the floor, or
    /// [`CALIBRATION`] (normals: [`NORMAL_CALIBRATION`]) times what its own sides' fits leave.
    skins: Vec<(SkinMark, f64, f64)>,
    lines: Vec<(&'a LineMark, V3, [V3; 3], f64)>,
    faces: Vec<FacePair>,
    inside: Vec<FacePair>,
    diag: f64,
}

impl Problem<'_> {
    /// The faces' signed distances along A's normals at `pose`, and their weighted mean.
    fn face_distances(&self, pose: &Rigid, d: &mut Vec<f64>) -> f64 {
        d.clear();
        let (mut sw, mut sd) = (0.0, 0.0);
        for f in &self.faces {
            let di = dot(&sub(&pose.apply(&f.b), &f.a), &f.na);
            d.push(di);
            sw += f.w;
            sd += f.w * di;
        }
        if sw > 0.0 {
            sd / sw
        } else {
            0.0
        }
    }

    /// Residuals at `pose`, each scaled by its σ, into `out`; returns the sums of squares of
    /// the taps, skins, lines and faces (unscaled, for the result's RMS).
    fn residuals(&self, pose: &Rigid, out: &mut Vec<f64>) -> [f64; 4] {
        out.clear();
        let mut sums = [0.0; 4];
        let st = SIGMA_TAP * self.diag;
        for t in self.taps {
            let e = sub(&pose.apply(&t.b), &t.a);
            for v in e {
                out.push(v / st);
                sums[0] += v * v;
            }
        }
        let sf = SIGMA_MARK * self.diag;
        for (s, sm, sn) in &self.skins {
            let (wa, wb) = (K / s.a.len() as f64, K / s.b.len() as f64);
            let pts: Vec<(V3, V3, f64)> =
                s.a.iter()
                    .map(|&(p, n)| (p, n, wa))
                    .chain(s.b.iter().map(|(p, n)| (pose.apply(p), pose.rotate(n), wb)))
                    .collect();
            let Some(res) = sphere_residuals(&pts) else { continue };
            for ((d, dn), (_, _, w)) in res.iter().zip(&pts) {
                out.push(w.sqrt() * d / sm);
                for v in dn {
                    out.push(w.sqrt() * v / sn);
                }
                sums[1] += w / K * d * d;
            }
        }
        for (l, origin, axes, sl) in &self.lines {
            let (wa, wb) = (K / l.a.len() as f64, K / l.b.len() as f64);
            let pts: Vec<([f64; 3], f64)> =
                l.a.iter()
                    .map(|p| (local(p, origin, axes), wa))
                    .chain(l.b.iter().map(|p| (local(&pose.apply(p), origin, axes), wb)))
                    .collect();
            let Some(res) = curve_residuals(&pts) else { continue };
            for (e, (_, w)) in res.iter().zip(&pts) {
                out.push(w.sqrt() * e[0] / sl);
                out.push(w.sqrt() * e[1] / sl);
                sums[2] += w / K * (e[0] * e[0] + e[1] * e[1]);
            }
        }
        if !self.faces.is_empty() {
            let mut d = Vec::with_capacity(self.faces.len());
            let g = self.face_distances(pose, &mut d);
            let wk = K / self.faces.len() as f64;
            for (f, di) in self.faces.iter().zip(&d) {
                let e = di - g;
                out.push((wk * f.w).sqrt() * e / sf);
                sums[3] += f.w * e * e;
            }
        }
        if !self.inside.is_empty() {
            let tol = INSIDE_TOLERANCE * self.diag;
            let wk = K / self.inside.len() as f64;
            for f in &self.inside {
                let di = dot(&sub(&pose.apply(&f.b), &f.a), &f.na);
                out.push(wk.sqrt() * (di + tol).min(0.0) / sf);
            }
        }
        sums
    }

    /// Huber weights of the face pairs at `pose` (at 2 σ about the median distance).
    fn reweigh_faces(&mut self, pose: &Rigid) {
        let mut d = Vec::new();
        self.face_distances(pose, &mut d);
        let mut sorted = d.clone();
        sorted.sort_by(f64::total_cmp);
        let Some(&g) = sorted.get(sorted.len() / 2) else { return };
        let c = 2.0 * SIGMA_MARK * self.diag;
        for (f, di) in self.faces.iter_mut().zip(&d) {
            f.w = (c / (di - g).abs().max(1e-300)).min(1.0);
        }
    }
}

/// `T` moved by the 6 parameters: a rotation vector about `c` then a translation (× `scale_t`).
fn moved(pose: &Rigid, x: &[f64; 6], c: &V3, scale_t: f64) -> Rigid {
    let rot = Rigid::from_rotation_vector([x[0], x[1], x[2]]);
    let t = add(&sub(c, &rot.rotate(c)), &scale(&[x[3], x[4], x[5]], scale_t));
    Rigid::new(rot.rotation, t).compose(pose)
}

/// Levenberg–Marquardt from `pose` on the problem's residuals; returns the iterations.
fn minimise(problem: &Problem, pose: &mut Rigid, centre_b: &V3) -> usize {
    let (mut r, mut rp, mut rm) = (Vec::new(), Vec::new(), Vec::new());
    let cost = |v: &[f64]| v.iter().map(|x| x * x).sum::<f64>();
    problem.residuals(pose, &mut r);
    let mut e = cost(&r);
    let mut lambda = 1e-3;
    let mut iterations = 0;
    let diag = problem.diag;
    let h = 1e-5;
    for _ in 0..60 {
        iterations += 1;
        let c = pose.apply(centre_b);
        // numerical Jacobian, central differences
        let mut jac = vec![[0.0; 6]; r.len()];
        for k in 0..6 {
            let mut x = [0.0; 6];
            x[k] = h;
            problem.residuals(&moved(pose, &x, &c, diag), &mut rp);
            x[k] = -h;
            problem.residuals(&moved(pose, &x, &c, diag), &mut rm);
            if rp.len() != r.len() || rm.len() != r.len() {
                break;
            }
            for i in 0..r.len() {
                jac[i][k] = (rp[i] - rm[i]) / (2.0 * h);
            }
        }
        let mut jtj = [[0.0; 6]; 6];
        let mut jtr = [0.0; 6];
        for (row, ri) in jac.iter().zip(&r) {
            for a in 0..6 {
                jtr[a] += row[a] * ri;
                for b in 0..6 {
                    jtj[a][b] += row[a] * row[b];
                }
            }
        }
        let mut improved = false;
        for _ in 0..10 {
            let mut m = jtj;
            for (a, row) in m.iter_mut().enumerate() {
                row[a] += lambda * jtj[a][a].max(1e-12);
            }
            let Some(x) = solve(&m, &[-jtr[0], -jtr[1], -jtr[2], -jtr[3], -jtr[4], -jtr[5]]) else {
                lambda *= 10.0;
                continue;
            };
            let cand = moved(pose, &x, &c, diag);
            problem.residuals(&cand, &mut rp);
            let ec = cost(&rp);
            if ec.is_finite() && ec < e {
                let step = norm(&[x[0], x[1], x[2]]) + norm(&[x[3], x[4], x[5]]);
                *pose = cand;
                std::mem::swap(&mut r, &mut rp);
                let rel = (e - ec) / e.max(1e-300);
                e = ec;
                lambda = (lambda * 0.3).max(1e-9);
                improved = rel > 1e-10 && step > 1e-9;
                break;
            }
            lambda *= 10.0;
        }
        if !improved {
            break;
        }
    }
    iterations
}

/// The pose of B that keeps the marks continuous, the faces parallel and the taps close
/// (module doc). `fragments`: A and B for the face term (none: marks and taps only). `diag`:
/// the fragments' size (the larger bounding-box diagonal). `init`: a start (default: Horn on
/// the taps, or the 1–2-pair pose with normals).
pub fn align_continuity(
    taps: &[Tap],
    marks: &Marks,
    fragments: Option<(&Fragment, &Fragment)>,
    diag: f64,
    init: Option<Rigid>,
) -> Result<Continuity, PairsError> {
    let start = match init {
        Some(p) => p,
        None => pose_from_taps(taps)?.pose,
    };
    let skins: Vec<(SkinMark, f64, f64)> = marks
        .skins
        .iter()
        .filter(|s| s.a.len() >= 4 && s.b.len() >= 4)
        .map(|s| SkinMark { a: thinned(&s.a, MARK_POINTS), b: thinned(&s.b, MARK_POINTS) })
        .map(|s| {
            let own = |side: &[(V3, V3)]| {
                let pts: Vec<(V3, V3, f64)> = side.iter().map(|&(p, n)| (p, n, 1.0)).collect();
                let r = sphere_residuals(&pts);
                let d = own_rms(r.as_ref().map(|r| r.iter().map(|x| x.0).collect()));
                let n = own_rms(r.map(|r| r.iter().map(|x| norm(&x.1)).collect()));
                (d, n)
            };
            let ((da, na), (db, nb)) = (own(&s.a), own(&s.b));
            let sm = (SIGMA_MARK * diag).max(CALIBRATION * da.max(db));
            let sn = SIGMA_NORMAL.max(NORMAL_CALIBRATION * na.max(nb));
            (s, sm, sn)
        })
        .collect();
    let thin_lines: Vec<LineMark> = marks
        .lines
        .iter()
        .map(|l| LineMark { a: thinned(&l.a, MARK_POINTS), b: thinned(&l.b, MARK_POINTS) })
        .collect();
    let lines = thin_lines
        .iter()
        .filter(|l| l.a.len() >= 3 && l.b.len() >= 3)
        .map(|l| {
            let both: Vec<V3> =
                l.a.iter().copied().chain(l.b.iter().map(|p| start.apply(p))).collect();
            let (o, axes) = line_frame(&both);
            let own = |side: &[V3]| {
                let pts: Vec<([f64; 3], f64)> =
                    side.iter().map(|p| (local(p, &o, &axes), 1.0)).collect();
                own_rms(curve_residuals(&pts).map(|r| r.iter().map(|e| e[0].hypot(e[1])).collect()))
            };
            let own_b: Vec<V3> = l.b.iter().map(|p| start.apply(p)).collect();
            (l, o, axes, (SIGMA_MARK * diag).max(CALIBRATION * own(&l.a).max(own(&own_b))))
        })
        .collect::<Vec<_>>();
    let mut problem = Problem { taps, skins, lines, faces: Vec::new(), inside: Vec::new(), diag };
    let marks_used = problem.skins.len() + problem.lines.len();
    // the centre of rotation: the centroid of B's marks and taps, moved
    let mut c = [0.0; 3];
    let mut n = 0.0f64;
    for p in problem
        .skins
        .iter()
        .flat_map(|s| s.0.b.iter().map(|q| q.0))
        .chain(problem.lines.iter().flat_map(|l| l.0.b.iter().copied()))
        .chain(taps.iter().map(|t| t.b))
    {
        c = add(&c, &p);
        n += 1.0;
    }
    let centre_b = scale(&c, 1.0 / n.max(1.0));
    let mut pose = start;
    let mut iterations = 0;
    // the marks and the taps first (the faces' nearest points are only right near the pose)
    if marks_used > 0 {
        iterations += minimise(&problem, &mut pose, &centre_b);
    }
    for _round in 0..if fragments.is_some() { FACE_ROUNDS } else { 0 } {
        if let Some((a, b)) = fragments {
            problem.faces = face_pairs(a, b, &pose, diag);
            problem.inside = inside_pairs(a, b, &pose, diag);
            problem.reweigh_faces(&pose);
        }
        let before = pose;
        iterations += minimise(&problem, &mut pose, &centre_b);
        if before.rotation_angle_to(&pose) < 1e-4
            && before.displacement_at(&pose, &centre_b) < 1e-4 * diag
        {
            break;
        }
    }
    let mut r = Vec::new();
    let sums = problem.residuals(&pose, &mut r);
    let mut d = Vec::new();
    let gap = problem.face_distances(&pose, &mut d);
    let face_weight: f64 = problem.faces.iter().map(|f| f.w).sum();
    let ntaps = taps.len().max(1) as f64;
    let rms =
        |s: f64, count: usize| if count == 0 { 0.0 } else { (s / count as f64).sqrt() / diag };
    Ok(Continuity {
        pose,
        tap_rms: (sums[0] / ntaps).sqrt() / diag,
        skin_rms: rms(sums[1], problem.skins.len() * 2),
        line_rms: rms(sums[2], problem.lines.len() * 2),
        face_gap: gap / diag,
        face_rms: if face_weight > 0.0 { (sums[3] / face_weight).sqrt() / diag } else { 0.0 },
        face_pairs: problem.faces.len(),
        iterations,
        marks_used,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A ball of radius 1 cut by the plane z = 0 into A (z > g/2) and B (z < −g/2): a slab of
    /// width g removed, A's face eroded further by a blob. The skin near the gap (the sphere),
    /// two lines across it (the twist) and the faces (parallel: the hinge) fix the rotation
    /// that noisy taps get wrong; the gap's width stays the taps'.
    #[test]
    fn the_skin_lines_and_faces_fix_the_pose_across_a_gap() {
        use std::f64::consts::FRAC_PI_2;
        let gap = 0.03;
        let mut rng = gls_core::rng::SplitMix64::new(7);
        let sphere =
            |theta: f64, phi: f64| [theta.sin() * phi.cos(), theta.sin() * phi.sin(), theta.cos()];
        let truth = Rigid::from_rotation_vector([0.3, -0.2, 0.5])
            .compose(&Rigid::translation([0.2, 0.1, -0.3]));
        let to_b = truth.inverse();
        let (mut pa, mut na, mut pb, mut nb) = (vec![], vec![], vec![], vec![]);
        let mut skin = SkinMark::default();
        for _ in 0..6000 {
            // uniform on the sphere
            let z: f64 = 2.0 * rng.next_f64() - 1.0;
            let phi = (rng.next_f64() - 0.5) * std::f64::consts::TAU;
            let p = sphere(z.acos(), phi);
            let in_patch = (z.acos() - FRAC_PI_2).abs() < 0.3 && phi.abs() < 0.6;
            if z > gap / 2.0 {
                pa.push(p);
                na.push(p);
                if in_patch {
                    skin.a.push((p, p));
                }
            } else if z < -gap / 2.0 {
                pb.push(to_b.apply(&p));
                nb.push(to_b.rotate(&p));
                if in_patch {
                    skin.b.push((to_b.apply(&p), to_b.rotate(&p)));
                }
            }
        }
        for _ in 0..3000 {
            let (r, t) = (rng.next_f64().sqrt() * 0.999, rng.next_f64() * std::f64::consts::TAU);
            let (x, y) = (r * t.cos(), r * t.sin());
            let blob = 0.02 * (-((x - 0.3).powi(2) + (y + 0.2).powi(2)) / 0.05).exp();
            pa.push([x, y, gap / 2.0 + blob]);
            na.push([0.0, 0.0, -1.0]);
            pb.push(to_b.apply(&[x, y, -gap / 2.0]));
            nb.push(to_b.rotate(&[0.0, 0.0, 1.0]));
        }
        let mut lines = vec![LineMark::default(), LineMark::default()];
        for (line, phi0) in lines.iter_mut().zip([-0.35, 0.4]) {
            for i in 0..60 {
                let theta = FRAC_PI_2 + (i as f64 / 59.0 - 0.5) * 0.6;
                let p = sphere(theta, phi0 + 0.1 * (theta - 1.5).powi(2));
                if p[2] > gap / 2.0 {
                    line.a.push(p);
                } else if p[2] < -gap / 2.0 {
                    line.b.push(to_b.apply(&p));
                }
            }
        }
        // taps across the gap on the rim, with 3 % noise on A's side
        let taps: Vec<Tap> = [(-0.4, 0.0), (0.0, 0.3), (0.4, -0.1), (0.2, 0.4)]
            .iter()
            .map(|&(phi, jit): &(f64, f64)| {
                let above = sphere(FRAC_PI_2 - gap, phi);
                let below = sphere(FRAC_PI_2 + gap, phi);
                let noise = [0.03 * jit, -0.03 * jit, 0.02 * jit.signum()];
                Tap {
                    a: add(&above, &noise),
                    b: to_b.apply(&below),
                    normal_a: None,
                    normal_b: None,
                }
            })
            .collect();
        let fa = Fragment::new(&pa, &na, 20_000).unwrap();
        let fb = Fragment::new(&pb, &nb, 20_000).unwrap();
        let horn = pose_from_taps(&taps).unwrap().pose;
        let err_deg = |p: &Rigid| p.rotation_angle_to(&truth).to_degrees();
        let centre = to_b.apply(&[0.7, 0.0, -0.3]);
        let marks = Marks { skins: vec![skin], lines };
        let r = align_continuity(&taps, &marks, Some((&fa, &fb)), 2.0, None).unwrap();
        assert!(err_deg(&horn) > 2.0, "the taps alone: {:.2}°", err_deg(&horn));
        assert!(
            err_deg(&r.pose) < 1.0,
            "{:.2}° (taps {:.2}°): {r:?}",
            err_deg(&r.pose),
            err_deg(&horn)
        );
        // the gap's width is the taps' (they pull the faces together): off by about the gap
        let moved = r.pose.displacement_at(&truth, &centre);
        assert!(moved < 1.5 * gap, "{moved}: {r:?}");
        assert!(r.skin_rms < 0.002 && r.line_rms < 0.002 && r.face_rms < 0.002, "{r:?}");
        assert_eq!(r.marks_used, 3);
        // without the faces the hinge across the gap is the taps' alone
        let loose = align_continuity(&taps, &marks, None, 2.0, None).unwrap();
        assert!(err_deg(&loose.pose) > err_deg(&r.pose) + 1.0, "{:.2}°", err_deg(&loose.pose));
    }

    #[test]
    fn without_marks_it_is_horn() {
        let taps: Vec<Tap> = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]
            .iter()
            .map(|p| Tap { a: add(p, &[0.5, 0.0, 0.0]), b: *p, normal_a: None, normal_b: None })
            .collect();
        let r = align_continuity(&taps, &Marks::default(), None, 1.0, None).unwrap();
        assert!(r.pose.displacement_at(&Rigid::translation([0.5, 0.0, 0.0]), &[0.0; 3]) < 1e-9);
        assert_eq!(r.marks_used, 0);
    }
}
