//! The thesis's real-time weighted ICP (chapter 5.2.4), with a coarse-to-fine schedule.
//!
//! One iteration: contact detection by recursive intersection of the two sphere hierarchies
//! with radii inflated by `d_T / 2`; for every contact point of B (moved into A's frame) its
//! closest point of A within `d_T` (and, with `symmetric_pairs`, the same from A into B);
//! smooth weights `B(d, c, α)`; one weighted minimisation step. Three minimisers:
//! point-to-point by quaternion (the thesis), point-to-plane, and symmetric point-to-plane
//! (plane normal `n_a − R n_b`, the bisector of the two opposed normals), both linearised
//! (6×6 normal equations) with a small point-to-point term that keeps sliding in check.
//!
//! Schedule: the distance threshold starts at `d_t_start` and halves after each stage has
//! converged, down to `d_t`. A large first threshold widens the basin of convergence and lets
//! an interpenetrating start back out (the normal gate rejects the pairs between a fracture
//! face and the other fragment's outer surface, and the opposed face pairs push B out);
//! the small last threshold drops the pairs across eroded gaps, which otherwise pull the
//! faces into each other.

use super::fragment::{Fragment, Level};
use super::horn::horn_unchecked;
use super::rigid::Rigid;
use super::shape::{pair_scales, shape_factor, ShapeTable};
use super::weights::{combined, f_d, f_n};
use gls_core::linalg::{add, cross, dot, normalized, scale, solve, sub, V3};
use std::sync::Arc;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Minimizer {
    PointToPoint,
    PointToPlane,
    SymmetricPlane,
}

impl Minimizer {
    pub fn parse(s: &str) -> Option<Minimizer> {
        match s {
            "point" | "point-to-point" | "p2p" => Some(Minimizer::PointToPoint),
            "plane" | "point-to-plane" | "p2l" => Some(Minimizer::PointToPlane),
            "symmetric" | "sym" | "symmetric-plane" => Some(Minimizer::SymmetricPlane),
            _ => None,
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct IcpParams {
    /// Final distance threshold `d_T` (units of the fragments).
    pub d_t: f64,
    /// First distance threshold of the schedule (≥ `d_t`; equal means a single stage).
    pub d_t_start: f64,
    /// Normal threshold `o_T`: pairs with `n_a · R n_b > −o_T` are rejected.
    pub o_t: f64,
    /// `α` of `B(d, c, α)`: 1 distance only, 0 normals only.
    pub alpha: f64,
    pub minimizer: Minimizer,
    /// Pairs from B into A and from A into B (else B into A only).
    pub symmetric_pairs: bool,
    /// Pair each point with the nearest point whose normal passes the `o_T` gate (else the
    /// nearest point, rejected when its normal fails): on a wall thinner than `d_T` the
    /// nearest point is often on the other face. Off by default: on the benchmarks it traded
    /// as many cases as it won (BENCHMARKS.md, "Real fracture pairs").
    pub facing_nearest: bool,
    /// Weight of the point-to-point term added to the plane minimisers.
    pub point_term: f64,
    /// σ of the GLS shape factor of the pair weights (crate::shape, at the scales `d_T` and
    /// `2 d_T`); 0 (the default: measured worse, see crate::shape) leaves the shapes out.
    pub shape_sigma: f64,
    /// Number of schedules run from the start pose, their first thresholds spread
    /// geometrically from `d_t_start` down to `d_t`; the one with the largest contact support
    /// at `d_t` wins (1: a single schedule).
    pub hypotheses: usize,
    /// Size of the fragment level (points) used in the coarse stages / in the last stage.
    pub coarse_points: usize,
    pub fine_points: usize,
    /// Iteration caps: per coarse stage, in the last stage, and per hypothesis.
    pub coarse_stage_iterations: usize,
    pub stage_iterations: usize,
    pub max_iterations: usize,
    /// A stage has converged when a step moves B by less than `tolerance · d_T` (rotation
    /// measured at B's radius).
    pub tolerance: f64,
}

impl IcpParams {
    /// Defaults from the fragments' size and spacing (measured on the benchmark ladder, see
    /// the registration notes): `d_T` = max(1.2 % of the larger bounding-box diagonal,
    /// 2 point spacings), the schedule starting at 8 % of the diagonal, `o_T` = 0.7
    /// (normals within 46° of opposite), `α` = 0.8, the symmetric plane minimiser, two
    /// hypotheses (schedules from 8 % and from `d_T`).
    pub fn defaults_for(a: &Fragment, b: &Fragment) -> IcpParams {
        let size = a.diag.max(b.diag);
        let spacing = a.spacing.max(b.spacing);
        let d_t = (0.012 * size).max(2.0 * spacing);
        IcpParams {
            d_t,
            d_t_start: (0.08 * size).max(d_t),
            o_t: 0.7,
            alpha: 0.8,
            minimizer: Minimizer::SymmetricPlane,
            symmetric_pairs: false,
            facing_nearest: false,
            point_term: 0.0,
            shape_sigma: 0.0,
            coarse_points: 2000,
            fine_points: 8000,
            coarse_stage_iterations: 10,
            stage_iterations: 30,
            hypotheses: 2,
            max_iterations: 100,
            tolerance: 1e-3,
        }
    }

    /// The thresholds of the schedule, from `d_t_start` halving down to `d_t`.
    pub fn schedule(&self) -> Vec<f64> {
        schedule_from(self.d_t_start, self.d_t)
    }

    /// The schedules of the hypotheses (see [`IcpParams::hypotheses`]).
    pub fn hypothesis_schedules(&self) -> Vec<Vec<f64>> {
        let n = self.hypotheses.max(1);
        let hi = self.d_t_start.max(self.d_t);
        (0..n)
            .map(|k| {
                let f = if n == 1 { 0.0 } else { k as f64 / (n - 1) as f64 };
                schedule_from(hi * (self.d_t / hi).powf(f), self.d_t)
            })
            .collect()
    }
}

fn schedule_from(start: f64, d_t: f64) -> Vec<f64> {
    {
        let mut v = Vec::new();
        let mut d = start.max(d_t);
        while d > d_t * 1.5 {
            v.push(d);
            d *= 0.5;
        }
        v.push(d_t);
        v
    }
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct IcpResult {
    /// Maps B's coordinates into A's frame.
    pub pose: Rigid,
    /// Weighted RMS distance of the contact pairs at the end (`sqrt(Σ w d² / Σ w)`).
    pub rms: f64,
    pub iterations: usize,
    /// Pairs with a non-zero weight in the last iteration.
    pub pairs_used: usize,
    /// Their summed weight, the contact support that picks among the hypotheses.
    pub support: f64,
    /// The last stage met its convergence test before its cap.
    pub converged: bool,
}

/// One iteration, for traces and benchmarks.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct IterationReport {
    pub hypothesis: usize,
    pub stage: usize,
    pub d_t: f64,
    pub pairs: usize,
    /// Weighted RMS of the pairs before the step.
    pub rms: f64,
    /// Sum of the pair weights before the step.
    pub support: f64,
    /// How far the step moved B's centre, and its rotation times B's radius.
    pub step_translation: f64,
    pub step_rotation: f64,
}

/// One weighted pair: `a` in A's frame, `b` in B's frame, normals likewise, weight `w`.
#[derive(Clone, Copy, Debug)]
struct Pair {
    a: V3,
    b: V3,
    na: V3,
    nb: V3,
    w: f64,
}

/// Reusable buffers (one ICP run allocates them once), and the two fragments' shape tables
/// when the pair weights use them.
#[derive(Default)]
struct Scratch {
    leaves: Vec<u32>,
    pairs: Vec<Pair>,
    shapes: Option<Shapes>,
}

/// A's and B's GLS curvature (crate::shape) and the σ of their factor.
struct Shapes {
    a: Arc<ShapeTable>,
    b: Arc<ShapeTable>,
    sigma: f64,
}

impl Scratch {
    fn for_pair(a: &Fragment, b: &Fragment, p: &IcpParams) -> Scratch {
        let shapes = (p.shape_sigma > 0.0 && p.d_t > 0.0).then(|| {
            let scales = pair_scales(p.d_t);
            Shapes { a: a.shape_at(&scales), b: b.shape_at(&scales), sigma: p.shape_sigma }
        });
        Scratch { shapes, ..Scratch::default() }
    }
}

impl Shapes {
    /// The factor of the pair (A's point in `a`'s tree slot `j`, B's in `b`'s slot `i`).
    #[inline]
    fn factor(&self, a: &Level, j: usize, b: &Level, i: usize) -> f64 {
        let (ra, rb) = (a.tree.original[j] as usize, b.tree.original[i] as usize);
        shape_factor(self.a.of(ra), self.b.of(rb), self.sigma)
    }
}

fn collect_pairs(a: &Level, b: &Level, pose: &Rigid, d_t: f64, p: &IcpParams, s: &mut Scratch) {
    s.pairs.clear();
    let inv = pose.inverse();
    // B's contact points against A
    b.tree.contact_leaves(&a.tree, &inv, d_t, &mut s.leaves);
    for &leaf in &s.leaves {
        let n = b.tree.nodes[leaf as usize];
        for i in n.start as usize..n.end as usize {
            let pb = b.tree.points[i];
            let q = pose.apply(&pb);
            let nb = b.normals[i];
            let m = pose.rotate(&nb);
            let near = if p.facing_nearest {
                a.tree.nearest_where(&q, d_t, |j| dot(&a.normals[j], &m) < -p.o_t)
            } else {
                a.tree.nearest(&q, d_t)
            };
            if let Some((j, d2)) = near {
                let c = dot(&a.normals[j], &m);
                let mut w = combined(f_d(d2.sqrt(), d_t), f_n(c, p.o_t), p.alpha);
                if let (Some(sh), true) = (&s.shapes, w > 0.0) {
                    w *= sh.factor(a, j, b, i);
                }
                if w > 0.0 {
                    s.pairs.push(Pair { a: a.tree.points[j], b: pb, na: a.normals[j], nb, w });
                }
            }
        }
    }
    if p.symmetric_pairs {
        a.tree.contact_leaves(&b.tree, pose, d_t, &mut s.leaves);
        for &leaf in &s.leaves {
            let n = a.tree.nodes[leaf as usize];
            for j in n.start as usize..n.end as usize {
                let pa = a.tree.points[j];
                let q = inv.apply(&pa);
                let ma = inv.rotate(&a.normals[j]);
                let near = if p.facing_nearest {
                    b.tree.nearest_where(&q, d_t, |i| dot(&b.normals[i], &ma) < -p.o_t)
                } else {
                    b.tree.nearest(&q, d_t)
                };
                if let Some((i, d2)) = near {
                    let nb = b.normals[i];
                    let c = dot(&a.normals[j], &pose.rotate(&nb));
                    let mut w = combined(f_d(d2.sqrt(), d_t), f_n(c, p.o_t), p.alpha);
                    if let (Some(sh), true) = (&s.shapes, w > 0.0) {
                        w *= sh.factor(a, j, b, i);
                    }
                    if w > 0.0 {
                        s.pairs.push(Pair { a: pa, b: b.tree.points[i], na: a.normals[j], nb, w });
                    }
                }
            }
        }
    }
}

/// One linearised plane step (point-to-plane or symmetric) around the weighted centroid of the
/// moved B points: returns the increment to compose on the left of `pose`.
fn plane_step(pose: &Rigid, pairs: &[Pair], symmetric: bool, point_term: f64) -> Option<Rigid> {
    let mut sw = 0.0;
    let mut c = [0.0; 3];
    for pr in pairs {
        c = add(&c, &scale(&pose.apply(&pr.b), pr.w));
        sw += pr.w;
    }
    if sw <= 0.0 {
        return None;
    }
    c = scale(&c, 1.0 / sw);
    let mut h = [[0.0f64; 6]; 6];
    let mut g = [0.0f64; 6];
    let mut acc = |j: &[f64; 6], r: f64, w: f64| {
        for k in 0..6 {
            g[k] += w * j[k] * r;
            for l in k..6 {
                h[k][l] += w * j[k] * j[l];
            }
        }
    };
    for pr in pairs {
        let pb = pose.apply(&pr.b);
        let e = sub(&pb, &pr.a);
        let n = if symmetric {
            match normalized(&sub(&pr.na, &pose.rotate(&pr.nb))) {
                Some(n) => n,
                None => pr.na,
            }
        } else {
            pr.na
        };
        let p = sub(&pb, &c);
        let pn = cross(&p, &n);
        acc(&[pn[0], pn[1], pn[2], n[0], n[1], n[2]], dot(&e, &n), pr.w);
        if point_term > 0.0 {
            for k in 0..3 {
                let mut ek = [0.0; 3];
                ek[k] = 1.0;
                let pk = cross(&p, &ek);
                acc(&[pk[0], pk[1], pk[2], ek[0], ek[1], ek[2]], e[k], pr.w * point_term);
            }
        }
    }
    for k in 0..6 {
        for l in 0..k {
            h[k][l] = h[l][k];
        }
    }
    let x = solve(&h, &[-g[0], -g[1], -g[2], -g[3], -g[4], -g[5]])?;
    let rot = Rigid::from_rotation_vector([x[0], x[1], x[2]]);
    // x ↦ R (x − c) + c + τ
    let t = add(&sub(&c, &rot.rotate(&c)), &[x[3], x[4], x[5]]);
    Some(Rigid::new(rot.rotation, t))
}

fn minimise(pose: &Rigid, pairs: &[Pair], p: &IcpParams) -> Option<Rigid> {
    match p.minimizer {
        Minimizer::PointToPoint => {
            if pairs.len() < 3 {
                return None;
            }
            let a: Vec<V3> = pairs.iter().map(|q| q.a).collect();
            let b: Vec<V3> = pairs.iter().map(|q| q.b).collect();
            let w: Vec<f64> = pairs.iter().map(|q| q.w).collect();
            Some(horn_unchecked(&a, &b, &w))
        }
        Minimizer::PointToPlane | Minimizer::SymmetricPlane => {
            if pairs.len() < 6 {
                return None;
            }
            let step =
                plane_step(pose, pairs, p.minimizer == Minimizer::SymmetricPlane, p.point_term)?;
            Some(step.compose(pose))
        }
    }
}

/// The contact support of a pose: the sum of the pair weights `Σ B(d, c, α)` at threshold
/// `d_t` on the level nearest `points` — a smooth measure of how much surface touches with
/// opposed normals (larger is better; comparable between poses of the same pair).
pub fn contact_support(
    a: &Fragment,
    b: &Fragment,
    pose: &Rigid,
    d_t: f64,
    points: usize,
    p: &IcpParams,
) -> f64 {
    let mut s = Scratch::default();
    collect_pairs(a.level_near(points), b.level_near(points), pose, d_t, p, &mut s);
    s.pairs.iter().map(|q| q.w).sum()
}

/// (weighted RMS distance, number of pairs, sum of weights).
fn rms_of(pose: &Rigid, pairs: &[Pair]) -> (f64, usize, f64) {
    let mut s = 0.0;
    let mut sw = 0.0;
    for pr in pairs {
        let d = sub(&pose.apply(&pr.b), &pr.a);
        s += pr.w * dot(&d, &d);
        sw += pr.w;
    }
    (if sw > 0.0 { (s / sw).sqrt() } else { f64::NAN }, pairs.len(), sw)
}

/// Runs the weighted ICP from `init` (B's coordinates into A's frame).
pub fn icp(a: &Fragment, b: &Fragment, init: &Rigid, p: &IcpParams) -> IcpResult {
    icp_traced(a, b, init, p, None)
}

/// [`icp`], appending one [`IterationReport`] per iteration to `trace` when given.
pub fn icp_traced(
    a: &Fragment,
    b: &Fragment,
    init: &Rigid,
    p: &IcpParams,
    mut trace: Option<&mut Vec<IterationReport>>,
) -> IcpResult {
    let mut s = Scratch::for_pair(a, b, p);
    let mut best: Option<IcpResult> = None;
    let mut total = 0;
    for (h, stages) in p.hypothesis_schedules().iter().enumerate() {
        let mut r = run_schedule(a, b, init, p, stages, h, trace.as_deref_mut(), &mut s);
        total += r.iterations;
        r.iterations = total;
        if best.is_none_or(|b| r.support > b.support) {
            best = Some(r);
        }
    }
    let mut r = best.unwrap();
    r.iterations = total;
    r
}

/// One coarse-to-fine run from `init` through the thresholds `stages`.
#[allow(clippy::too_many_arguments)]
fn run_schedule(
    a: &Fragment,
    b: &Fragment,
    init: &Rigid,
    p: &IcpParams,
    stages: &[f64],
    hypothesis: usize,
    mut trace: Option<&mut Vec<IterationReport>>,
    s: &mut Scratch,
) -> IcpResult {
    let mut pose = *init;
    let radius = 0.5 * b.diag.max(1e-300);
    let centre_b = {
        let mut c = [0.0; 3];
        for q in &b.full().tree.points {
            c = add(&c, q);
        }
        scale(&c, 1.0 / b.len().max(1) as f64)
    };
    let mut iterations = 0;
    let mut converged = false;
    let mut last = (f64::NAN, 0usize, 0.0f64);
    for (si, &d_t) in stages.iter().enumerate() {
        let final_stage = si + 1 == stages.len();
        let budget = if final_stage { p.fine_points } else { p.coarse_points };
        let cap = if final_stage { p.stage_iterations } else { p.coarse_stage_iterations };
        let (la, lb) = (a.level_near(budget), b.level_near(budget));
        converged = false;
        let tol = p.tolerance * d_t;
        for _ in 0..cap {
            if iterations >= p.max_iterations {
                break;
            }
            iterations += 1;
            collect_pairs(la, lb, &pose, d_t, p, s);
            last = rms_of(&pose, &s.pairs);
            let next = minimise(&pose, &s.pairs, p);
            let (step_t, step_r) = match &next {
                Some(n) => {
                    (n.displacement_at(&pose, &centre_b), n.rotation_angle_to(&pose) * radius)
                }
                None => (f64::NAN, f64::NAN),
            };
            if let Some(t) = trace.as_deref_mut() {
                t.push(IterationReport {
                    hypothesis,
                    stage: si,
                    d_t,
                    pairs: s.pairs.len(),
                    rms: last.0,
                    support: last.2,
                    step_translation: step_t,
                    step_rotation: step_r,
                });
            }
            let Some(next) = next else { break };
            pose = next;
            if step_t < tol && step_r < tol {
                converged = true;
                break;
            }
        }
        if iterations >= p.max_iterations {
            break;
        }
    }
    IcpResult { pose, rms: last.0, iterations, pairs_used: last.1, support: last.2, converged }
}
