//! Level of detail for coarse scales (GLS.md "Cost, and how to beat the thesis"): a pyramid of
//! the point set in which the points of each grid cell are merged into one weighted sample, and
//! a multi-scale evaluator that fits each scale t on the level whose cell size is at most
//! `fraction · t`, so that a query touches a bounded number of samples whatever t is.
//!
//! # The pyramid
//! Level 0 is the point set itself (every sample has weight 1). Level L ≥ 1 merges the points of
//! each cell of a cubic grid of side `c_L = c_1 · 2^(L−1)` (cells aligned on the bounding box's
//! lower corner) whose normals fall in the same class (the signed coordinate axis closest to the
//! normal: 2·D classes), so that the two sides of a thin part (an ear, a sherd's rim) never merge
//! into one sample with a cancelled normal (measured: on the Armadillo this alone took the share
//! of rows within the target from 93% to 97% at fraction 1/6). A merged sample keeps what the GLS sums need of its points q_i, n_i
//! (`N` points, centroid `c`):
//! - `weight = N` (the count),
//! - `position = c = mean q_i`, `normal = mean n_i` (not renormalised: `Σ n_i = N · mean n_i`),
//! - `spread = mean |q_i − c|²` and `qn = mean (q_i − c)·n_i` (second moments about the centroid).
//!
//! With the kernel evaluated at the centroid (`w = w(|c − p|, t)`), the sample adds
//! `W += N w`, `Sx += N w (c − p)`, `Sn += N w m`, `Sxn += N w ((c − p)·m + qn)` and
//! `Sxx += N w (|c − p|² + spread)`: exact except for the variation of the kernel inside the cell,
//! an error of order `(c_L / t)²`. The neighbour count of a fit is the summed weight.
//!
//! # Evaluation
//! [`Pyramid::plan`] assigns each scale its level; consecutive scales on one level form a
//! *segment*, fitted from one traversal of that level's kd-tree at the segment's largest scale
//! with per-bin moments, exactly like [`crate::multiscale`] does for the whole scale set (each
//! sample falls in the bin of the smallest scale of the segment whose ball holds it; the sums at
//! scale t_k combine the bins of the segment up to k). A plan whose scales all sit on level 0
//! is the exact evaluation; [`Pyramid::evaluate_points`] on it is the CPU twin of the GPU kernels
//! in `shaders/` (same bins, same combination), and the tests hold it to [`crate::multiscale`].
//!
//! The error of LOD against exact evaluation is measured (never assumed) by
//! `crates/gls-core/tests/lod.rs` on the oracle clouds and on real scans.

use crate::dual::Dual;
use crate::fit::{descriptor, Descriptor};
use crate::kdtree::KdTree;
use crate::math::{Real, Vector};
use crate::point_set::PointSet;
use crate::sums::Sums;

/// Default ratio of a level's cell size to the scales it serves: scale t is fitted on the
/// coarsest level whose cell is at most `t / 4` (see the LOD error table in the tests).
pub const DEFAULT_FRACTION: Real = 0.25;

/// Leaf size of each level's kd-tree.
pub const LOD_LEAF_SIZE: usize = 32;

/// Neighbours (the point itself included) whose median distance sets the first merged cell.
const BASE_CELL_NEIGHBORS: usize = 8;

/// One weighted sample of a level (see the module doc).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sample<const D: usize> {
    pub position: Vector<D>,
    pub normal: Vector<D>,
    /// Number of merged points.
    pub weight: Real,
    /// Mean squared distance of the merged points to `position`.
    pub spread: Real,
    /// Mean of `(q_i − position)·n_i` over the merged points.
    pub qn: Real,
}

/// One level: its cell size (0 for the points themselves), its samples in kd-tree slot order
/// (`samples[slot]` sits at `tree.positions[slot]`) and the kd-tree over them.
#[derive(Clone, Debug)]
pub struct Level<const D: usize> {
    pub cell: Real,
    pub samples: Vec<Sample<D>>,
    pub tree: KdTree<D>,
}

/// Where each scale of a scale set is evaluated.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ScalePlan {
    /// Pyramid level.
    pub level: usize,
    /// First scale of this scale's segment (the run of consecutive scales on the same level).
    pub segment_start: usize,
}

/// The level-of-detail pyramid of a point set.
#[derive(Clone, Debug)]
pub struct Pyramid<const D: usize> {
    pub levels: Vec<Level<D>>,
    /// Scale t uses the coarsest level with `cell ≤ fraction · t`.
    pub fraction: Real,
}

impl<const D: usize> Pyramid<D> {
    /// Level 0 only: every plan is the exact evaluation.
    pub fn exact(set: &PointSet<D>) -> Self {
        Pyramid { levels: vec![level_zero(set)], fraction: DEFAULT_FRACTION }
    }

    /// The pyramid with the default first cell (the median distance to the 8th closest point,
    /// about 1.6 point spacings on a surface) and levels doubling the cell until fewer than 64
    /// samples remain.
    pub fn build(set: &PointSet<D>, fraction: Real) -> Self {
        let base = base_cell(set);
        Self::with_cells(set, base, fraction, 32)
    }

    /// The pyramid with first merged cell `base_cell` (> 0) and at most `max_levels` merged levels.
    pub fn with_cells(set: &PointSet<D>, base_cell: Real, fraction: Real, max_levels: usize) -> Self {
        assert!(fraction > 0.0 && fraction.is_finite(), "the LOD fraction must be positive");
        let mut levels = vec![level_zero(set)];
        if base_cell > 0.0 && base_cell.is_finite() {
            let (lo, _) = set.bounding_box();
            let mut cell = base_cell;
            for _ in 0..max_levels {
                let level = merged_level(set, &lo, cell);
                let n = level.samples.len();
                levels.push(level);
                if n < 64 {
                    break;
                }
                cell *= 2.0;
            }
        }
        Pyramid { levels, fraction }
    }

    /// The level of scale `t`: the coarsest whose cell is at most `fraction · t` (level 0 if none).
    pub fn level_for(&self, t: Real) -> usize {
        let mut best = 0;
        for (l, level) in self.levels.iter().enumerate().skip(1) {
            if level.cell <= self.fraction * t {
                best = l;
            }
        }
        best
    }

    /// The level and segment of every scale (scales strictly increasing).
    pub fn plan(&self, scales: &[Real]) -> Vec<ScalePlan> {
        let mut out: Vec<ScalePlan> = Vec::with_capacity(scales.len());
        for (k, &t) in scales.iter().enumerate() {
            let level = self.level_for(t);
            let segment_start = match out.last() {
                Some(prev) if prev.level == level => prev.segment_start,
                _ => k,
            };
            out.push(ScalePlan { level, segment_start });
        }
        out
    }

    /// The plan with every scale on level 0 (exact evaluation).
    pub fn exact_plan(scales: &[Real]) -> Vec<ScalePlan> {
        (0..scales.len()).map(|_| ScalePlan { level: 0, segment_start: 0 }).collect()
    }

    /// Descriptors at any position `p` for every scale, following `plan`.
    pub fn evaluate_at(&self, p: &Vector<D>, scales: &[Real], plan: &[ScalePlan]) -> Vec<Descriptor<D>> {
        let mut bins = Vec::new();
        let mut out = Vec::with_capacity(scales.len());
        self.evaluate_into(p, scales, plan, &mut bins, &mut out);
        out
    }

    /// Descriptors of the cloud points `points` (positions `positions[i]`) at every scale,
    /// point-major like [`crate::multiscale::MultiScale::evaluate_points`]. Multi-threaded with
    /// the `parallel` feature.
    pub fn evaluate_points(&self, positions: &[Vector<D>], points: &[usize], scales: &[Real], plan: &[ScalePlan]) -> Vec<Descriptor<D>> {
        assert_eq!(plan.len(), scales.len(), "one plan entry per scale");
        let s = scales.len();
        // Queries in level-0 tree order, so that consecutive queries touch the same leaves.
        let tree0 = &self.levels[0].tree;
        let mut slot_of = vec![0u32; tree0.len()];
        for (slot, &i) in tree0.order.iter().enumerate() {
            slot_of[i as usize] = slot as u32;
        }
        let mut queue: Vec<(u32, u32)> = points
            .iter()
            .enumerate()
            .map(|(row, &i)| (slot_of.get(i).copied().unwrap_or(u32::MAX), row as u32))
            .collect();
        queue.sort_unstable();
        let work = |chunk: &[(u32, u32)]| -> Vec<(u32, Vec<Descriptor<D>>)> {
            let mut bins = Vec::new();
            chunk
                .iter()
                .map(|&(_, row)| {
                    let mut out = Vec::with_capacity(s);
                    self.evaluate_into(&positions[points[row as usize]], scales, plan, &mut bins, &mut out);
                    (row, out)
                })
                .collect()
        };
        const CHUNK: usize = 64;
        #[cfg(feature = "parallel")]
        let parts: Vec<(u32, Vec<Descriptor<D>>)> = {
            use rayon::prelude::*;
            queue.par_chunks(CHUNK).flat_map_iter(work).collect()
        };
        #[cfg(not(feature = "parallel"))]
        let parts: Vec<(u32, Vec<Descriptor<D>>)> = queue.chunks(CHUNK).flat_map(work).collect();
        let mut rows: Vec<Option<Vec<Descriptor<D>>>> = vec![None; points.len()];
        for (row, d) in parts {
            rows[row as usize] = Some(d);
        }
        rows.into_iter().flat_map(|r| r.expect("every query answered")).collect()
    }

    /// The neighbourhood sums at `p` for every scale, following `plan`.
    pub fn sums_at(&self, p: &Vector<D>, scales: &[Real], plan: &[ScalePlan]) -> Vec<Sums<D>> {
        let mut bins = vec![BinMoments::ZERO; scales.len()];
        self.fill_bins(p, scales, plan, &mut bins);
        (0..scales.len()).map(|k| sums_from_bins(&bins, scales, plan, k)).collect()
    }

    fn evaluate_into(&self, p: &Vector<D>, scales: &[Real], plan: &[ScalePlan], bins: &mut Vec<BinMoments<D>>, out: &mut Vec<Descriptor<D>>) {
        bins.clear();
        bins.resize(scales.len(), BinMoments::ZERO);
        self.fill_bins(p, scales, plan, bins);
        for k in 0..scales.len() {
            out.push(descriptor(&sums_from_bins(bins, scales, plan, k), scales[k]));
        }
    }

    /// `bins[k]` = the moments of the samples of scale k's level with `t_{k−1} ≤ d < t_k`
    /// (no lower bound at a segment's first scale).
    fn fill_bins(&self, p: &Vector<D>, scales: &[Real], plan: &[ScalePlan], bins: &mut [BinMoments<D>]) {
        let t2: Vec<Real> = scales.iter().map(|t| t * t).collect();
        let mut a = 0;
        while a < scales.len() {
            let mut b = a;
            while b + 1 < scales.len() && plan[b + 1].segment_start == a {
                b += 1;
            }
            let level = &self.levels[plan[a].level];
            let seg = &t2[a..=b];
            let bin_of = |d2: Real| a + seg.partition_point(|&x| x <= d2);
            level.tree.leaves_within(p, scales[b], |start, end, dmin2, dmax2| {
                let lo = bin_of(dmin2 * (1.0 - 1e-10));
                let hi = bin_of(dmax2 * (1.0 + 1e-10)).min(b);
                if lo > b {
                    return;
                }
                for slot in start..end {
                    let q = &level.tree.positions[slot];
                    let mut x = [0.0; D];
                    let mut d2 = 0.0;
                    for k in 0..D {
                        x[k] = q[k] - p[k];
                        d2 += x[k] * x[k];
                    }
                    let mut bin = lo;
                    while bin <= hi && d2 >= t2[bin] {
                        bin += 1;
                    }
                    if bin > hi {
                        continue;
                    }
                    bins[bin].add(&level.samples[slot], &x, d2, t2[bin]);
                }
            });
            a = b + 1;
        }
    }
}

/// Per-bin moments of weighted samples: for `s = t_b² − d²` and j = 0, 1, 2,
/// `Σ s^j N (1, d² + spread, x·m + qn)`, `Σ s^j N x`, `Σ s^j N m` (see [`crate::multiscale`]
/// for why the weight is written `(Δ + s)²/t⁴` with `Δ = t_k² − t_b²`).
#[derive(Clone, Copy, Debug)]
struct BinMoments<const D: usize> {
    scalar: [[Real; 3]; 3],
    x: [[Real; D]; 3],
    n: [[Real; D]; 3],
    count: Real,
}

impl<const D: usize> BinMoments<D> {
    const ZERO: Self = BinMoments { scalar: [[0.0; 3]; 3], x: [[0.0; D]; 3], n: [[0.0; D]; 3], count: 0.0 };

    #[inline]
    fn add(&mut self, sample: &Sample<D>, x: &Vector<D>, d2: Real, tb2: Real) {
        let s = tb2 - d2;
        let nw = sample.weight;
        let pw = [nw, nw * s, nw * s * s];
        let mut xm = sample.qn;
        for k in 0..D {
            xm += x[k] * sample.normal[k];
        }
        let dd = d2 + sample.spread;
        for j in 0..3 {
            self.scalar[j][0] += pw[j];
            self.scalar[j][1] += pw[j] * dd;
            self.scalar[j][2] += pw[j] * xm;
            for k in 0..D {
                self.x[j][k] += pw[j] * x[k];
                self.n[j][k] += pw[j] * sample.normal[k];
            }
        }
        self.count += nw;
    }

    /// Adds this bin's contribution at scale `t ≥ t_b` (`tb2 = t_b²`).
    fn add_to(&self, sums: &mut Sums<D>, tb2: Real, t: Real) {
        if self.count == 0.0 {
            return;
        }
        let t2 = t * t;
        let delta = (t2 - tb2).max(0.0);
        let inv_t4 = 1.0 / (t2 * t2);
        let c = 4.0 / (t2 * t2 * t);
        let (cw0, cw1, cw2) = (delta * delta * inv_t4, 2.0 * delta * inv_t4, inv_t4);
        let (cd0, cd1, cd2) = (c * tb2 * delta, c * (tb2 - delta), -c);
        let comb = |m0: Real, m1: Real, m2: Real| Dual::new(cw0 * m0 + cw1 * m1 + cw2 * m2, cd0 * m0 + cd1 * m1 + cd2 * m2);
        let m = &self.scalar;
        sums.w = sums.w + comb(m[0][0], m[1][0], m[2][0]);
        sums.sxx = sums.sxx + comb(m[0][1], m[1][1], m[2][1]);
        sums.sxn = sums.sxn + comb(m[0][2], m[1][2], m[2][2]);
        for k in 0..D {
            sums.sx[k] = sums.sx[k] + comb(self.x[0][k], self.x[1][k], self.x[2][k]);
            sums.sn[k] = sums.sn[k] + comb(self.n[0][k], self.n[1][k], self.n[2][k]);
        }
    }
}

/// The sums at scale k: the bins of k's segment up to k.
fn sums_from_bins<const D: usize>(bins: &[BinMoments<D>], scales: &[Real], plan: &[ScalePlan], k: usize) -> Sums<D> {
    let mut sums = Sums::default();
    let mut count = 0.0;
    for b in plan[k].segment_start..=k {
        bins[b].add_to(&mut sums, scales[b] * scales[b], scales[k]);
        count += bins[b].count;
    }
    sums.count = count.round() as usize;
    sums
}

fn level_zero<const D: usize>(set: &PointSet<D>) -> Level<D> {
    let tree = KdTree::build_with_leaf_size(&set.positions, LOD_LEAF_SIZE);
    let samples = tree
        .order
        .iter()
        .map(|&i| Sample { position: set.positions[i as usize], normal: set.normals[i as usize], weight: 1.0, spread: 0.0, qn: 0.0 })
        .collect();
    Level { cell: 0.0, samples, tree }
}

/// The points of `set` merged per cell of side `cell` (grid anchored at `origin`) and per normal
/// class (the signed axis closest to the normal), so that the two sides of a thin part never
/// merge into one sample with a cancelled normal.
fn merged_level<const D: usize>(set: &PointSet<D>, origin: &Vector<D>, cell: Real) -> Level<D> {
    let key = |q: &Vector<D>| -> [i64; D] { std::array::from_fn(|k| ((q[k] - origin[k]) / cell).floor() as i64) };
    let face = |n: &Vector<D>| -> u8 {
        let mut best = 0;
        for k in 1..D {
            if n[k].abs() > n[best].abs() {
                best = k;
            }
        }
        (2 * best + (n[best] < 0.0) as usize) as u8
    };
    let mut idx: Vec<(([i64; D], u8), u32)> = set.positions.iter().enumerate().map(|(i, q)| ((key(q), face(&set.normals[i])), i as u32)).collect();
    idx.sort_unstable();
    let mut samples: Vec<Sample<D>> = Vec::new();
    let mut a = 0;
    while a < idx.len() {
        let mut b = a;
        while b < idx.len() && idx[b].0 == idx[a].0 {
            b += 1;
        }
        let members = &idx[a..b];
        let nw = members.len() as Real;
        let mut c = [0.0; D];
        let mut m = [0.0; D];
        for &(_, i) in members {
            for k in 0..D {
                c[k] += set.positions[i as usize][k];
                m[k] += set.normals[i as usize][k];
            }
        }
        for k in 0..D {
            c[k] /= nw;
            m[k] /= nw;
        }
        let (mut spread, mut qn) = (0.0, 0.0);
        for &(_, i) in members {
            for k in 0..D {
                let dq = set.positions[i as usize][k] - c[k];
                spread += dq * dq;
                qn += dq * set.normals[i as usize][k];
            }
        }
        samples.push(Sample { position: c, normal: m, weight: nw, spread: spread / nw, qn: qn / nw });
        a = b;
    }
    let positions: Vec<Vector<D>> = samples.iter().map(|s| s.position).collect();
    let tree = KdTree::build_with_leaf_size(&positions, LOD_LEAF_SIZE);
    let samples = tree.order.iter().map(|&i| samples[i as usize]).collect();
    Level { cell, samples, tree }
}

/// The median, over at most 2000 points taken at a fixed stride, of the distance to the
/// 8th closest point (the point itself counts): about 1.6 point spacings on a surface.
fn base_cell<const D: usize>(set: &PointSet<D>) -> Real {
    if set.len() <= BASE_CELL_NEIGHBORS {
        return 0.0;
    }
    let tree = KdTree::build(&set.positions);
    let stride = set.len().div_ceil(2000);
    let mut d: Vec<Real> = (0..set.len())
        .step_by(stride)
        .map(|i| tree.nearest_k(&set.positions[i], BASE_CELL_NEIGHBORS).last().map_or(0.0, |n| n.distance_squared.sqrt()))
        .collect();
    d.sort_by(|a, b| a.total_cmp(b));
    d[d.len() / 2]
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::multiscale::MultiScale;

    fn sphere(n: usize) -> PointSet<3> {
        // Fibonacci sphere of radius 2, outward normals.
        let golden = std::f64::consts::PI * (3.0 - 5f64.sqrt());
        let mut pos = Vec::new();
        let mut nrm = Vec::new();
        for i in 0..n {
            let y = 1.0 - 2.0 * (i as f64 + 0.5) / n as f64;
            let r = (1.0 - y * y).sqrt();
            let a = golden * i as f64;
            let u = [r * a.cos(), y, r * a.sin()];
            pos.push([2.0 * u[0], 2.0 * u[1], 2.0 * u[2]]);
            nrm.push(u);
        }
        PointSet::new(pos, nrm).unwrap()
    }

    #[test]
    fn exact_plan_reproduces_the_multiscale_driver() {
        let set = sphere(4000);
        let scales = crate::scales::scale_set(0.08, 1.5, 9, crate::scales::Spacing::Geometric).unwrap();
        let pyr = Pyramid::exact(&set);
        let plan = Pyramid::<3>::exact_plan(&scales);
        let points: Vec<usize> = (0..set.len()).step_by(97).collect();
        let ours = pyr.evaluate_points(&set.positions, &points, &scales, &plan);
        let want = MultiScale::new(&set).evaluate_points(&points, &scales);
        for (a, b) in ours.iter().zip(&want) {
            assert_eq!(a.n_neighbors, b.n_neighbors);
            assert_eq!(a.status, b.status);
            if !a.status.is_defined() {
                continue;
            }
            for (x, y) in [(a.tau, b.tau), (a.kappa, b.kappa), (a.phi, b.phi), (a.dkappa, b.dkappa), (a.v, b.v)] {
                assert!((x - y).abs() <= 1e-9 * (1.0 + y.abs()), "{x} vs {y}");
            }
        }
    }

    #[test]
    fn merged_levels_keep_count_mass_and_moments() {
        let set = sphere(3000);
        let pyr = Pyramid::build(&set, DEFAULT_FRACTION);
        assert!(pyr.levels.len() >= 3, "levels: {}", pyr.levels.len());
        for level in &pyr.levels[1..] {
            let total: Real = level.samples.iter().map(|s| s.weight).sum();
            assert_eq!(total, set.len() as Real);
            let mut cx = [0.0; 3];
            for s in &level.samples {
                for k in 0..3 {
                    cx[k] += s.weight * s.position[k];
                }
            }
            let mut want = [0.0; 3];
            for q in &set.positions {
                for k in 0..3 {
                    want[k] += q[k];
                }
            }
            for k in 0..3 {
                assert!((cx[k] - want[k]).abs() < 1e-9);
            }
            assert!(level.samples.iter().all(|s| s.spread >= 0.0 && s.spread <= 3.0 * level.cell * level.cell));
            for (slot, s) in level.samples.iter().enumerate() {
                assert_eq!(level.tree.positions[slot], s.position);
            }
        }
        assert!(pyr.levels.windows(2).all(|w| w[1].samples.len() <= w[0].samples.len()));
    }

    #[test]
    fn plan_uses_coarser_levels_for_larger_scales_in_segments() {
        let set = sphere(3000);
        let pyr = Pyramid::build(&set, DEFAULT_FRACTION);
        let scales = crate::scales::scale_set(0.05, 2.0, 20, crate::scales::Spacing::Geometric).unwrap();
        let plan = pyr.plan(&scales);
        assert_eq!(plan[0].level, 0);
        assert!(plan.last().unwrap().level >= 2);
        for k in 1..plan.len() {
            assert!(plan[k].level >= plan[k - 1].level);
            let same = plan[k].level == plan[k - 1].level;
            assert_eq!(plan[k].segment_start, if same { plan[k - 1].segment_start } else { k });
        }
        for (k, p) in plan.iter().enumerate() {
            assert!(pyr.levels[p.level].cell <= pyr.fraction * scales[k]);
        }
    }

    #[test]
    fn lod_on_a_sphere_keeps_the_curvature() {
        let set = sphere(20000);
        let pyr = Pyramid::build(&set, DEFAULT_FRACTION);
        let scales = [0.3, 0.6, 1.0, 1.5];
        let plan = pyr.plan(&scales);
        assert!(plan[3].level > 0);
        for i in (0..set.len()).step_by(1999) {
            for d in pyr.evaluate_at(&set.positions[i], &scales, &plan) {
                assert!((d.kappa - 0.5).abs() < 0.005, "t {} kappa {}", d.t, d.kappa);
                assert!(d.tau.abs() / d.t < 0.005, "t {} tau {}", d.t, d.tau);
            }
        }
    }
}
