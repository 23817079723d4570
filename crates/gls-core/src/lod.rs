//! Level of detail for coarse scales (GLS.md "Cost, and how to beat the thesis"): a pyramid of
//! the point set in which the points of each grid cell are merged into one weighted sample, and
//! a multi-scale evaluator that fits each scale t on the level whose cell size is at most
//! `fraction · t`, so that a query touches a bounded number of samples whatever t is.
//!
//! # The pyramid
//! Level 0 is the point set itself (every sample has weight 1). Level L ≥ 1 merges the points of
//! each cell of a cubic grid of side `c_L = c_1 · 2^(L−1)` (c_1: the median distance to the 8th
//! closest point; cells aligned on the bounding box's lower corner) whose normals fall in the
//! same class (the signed coordinate axis closest to the normal: 2·D classes), so that the two
//! sides of a thin part (an ear, a sherd's rim) never merge into one sample with a cancelled
//! normal. A merged sample keeps what the GLS sums need of its points q_i = c + δ_i,
//! n_i = m + ν_i: the count `N` (its weight), the centroid `c`, the mean normal `m` (not
//! renormalised: `Σ n_i = N m`), `spread = mean |δ|²`, `qn = mean δ·n`, the covariance
//! `mean δδᵀ` and the cross-covariance `mean δνᵀ`.
//!
//! The sample then stands for the sums of its points expanded to second order in δ, ν about the
//! centroid (the kernel is a polynomial in d², so the expansion is finite; its truncation after
//! the second order leaves an error of order `(c_L / t)³`; the formulas are in the doc of the
//! private `LevelBlocks::accumulate_leaf`). Without the normal classes or the second-order terms
//! the error on t·κ leaves the target on real scans (BENCHMARKS.md "Level of detail"). The
//! neighbour count of a fit is the summed weight.
//!
//! # Evaluation
//! [`Pyramid::plan`] assigns each scale its level; consecutive scales on one level form a
//! *segment*, fitted from one walk of that level's kd-tree at the segment's largest scale with
//! per-bin moments, like [`crate::multiscale`] does for the whole scale set (each sample falls in
//! the bin of the smallest scale of the segment whose ball holds it; the sums at scale t_k
//! combine the bins of the segment up to k). Groups of neighbouring queries share the walk.
//! A plan whose scales all sit on level 0 is the exact evaluation (held to
//! [`crate::multiscale`] by the tests). The GPU kernels in `shaders/` compute the same bins
//! (with s per bin rather than per segment) and are held to this evaluator by gls-gpu's tests.
//!
//! The error of LOD against exact evaluation is measured (never assumed) by
//! `crates/gls-core/tests/lod.rs` on the oracle clouds and on real scans.

use crate::dual::Dual;
use crate::fit::{descriptor, Descriptor};
use crate::kdtree::KdTree;
use crate::math::{mul_add, Real, Vector};
use crate::multiscale::answer_in_row_order;
use crate::node_moments::BinMoments;
use crate::point_set::PointSet;
use crate::sums::Sums;

/// Default ratio of a level's cell size to the scales it serves: scale t is fitted on the
/// coarsest level whose cell is at most `0.35 t`. The largest that keeps the accuracy target
/// (≥ 95 % of the stable rows within 1 % on τ/t and tκ, 0.01 on φ) on every cloud of
/// `tests/lod.rs` with a margin: at 0.35 the worst share is 97.5 % (tκ); at 0.4 one cloud falls
/// to 93 % (BENCHMARKS.md "Level of detail").
pub const DEFAULT_FRACTION: Real = 0.35;

/// A level with fewer samples serves no scale: its cells are a sizeable share of the object, and
/// the fits on them leave the target (the 170k perf cloud's level of 321 samples put 38 % of the
/// top scale's rows off by more than 1 % on tκ at fraction 0.35; its level of 939: none).
pub const MIN_PLANNED_SAMPLES: usize = 512;

/// Leaf size of each level's kd-tree: one block of the vectorised leaf loop.
pub const LOD_LEAF_SIZE: usize = LANES;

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
    /// Covariance of the merged positions: mean of `δ_i δ_iᵀ`, `δ_i = q_i − position`.
    pub cov: [[Real; D]; D],
    /// Cross-covariance of positions and normals: mean of `δ_i ν_iᵀ`, `ν_i = n_i − normal`.
    pub cross: [[Real; D]; D],
}

/// One level: its cell size (0 for the points themselves), its samples in kd-tree slot order
/// (`samples[slot]` sits at `tree.positions[slot]`) and the kd-tree over them.
#[derive(Clone, Debug)]
pub struct Level<const D: usize> {
    pub cell: Real,
    pub samples: Vec<Sample<D>>,
    pub tree: KdTree<D>,
    blocks: LevelBlocks<D>,
}

/// Where each scale of a scale set is evaluated.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ScalePlan {
    /// Pyramid level.
    pub level: usize,
    /// First scale of this scale's segment (the run of consecutive scales on the same level).
    pub segment_start: usize,
}

/// The level-of-detail pyramid of a point set. [`crate::evaluator::LodEvaluator`] holds one
/// with the cloud's positions and is the usual way to evaluate on it.
///
/// ```
/// use gls_core::lod::{Pyramid, DEFAULT_FRACTION};
/// use gls_core::point_set::PointSet;
/// let pos: Vec<[f64; 3]> = (0..10_000).map(|i| [(i % 100) as f64 * 0.01, (i / 100) as f64 * 0.01, 0.0]).collect();
/// let set = PointSet::new(pos.clone(), vec![[0.0, 0.0, 1.0]; pos.len()]).unwrap();
/// let pyramid = Pyramid::build(&set, DEFAULT_FRACTION);
/// let scales = [0.03, 0.3];
/// let plan = pyramid.plan(&scales);
/// assert_eq!(plan[0].level, 0);
/// assert!(plan[1].level > 0, "the coarse scale runs on merged samples");
/// let rows = pyramid.evaluate_points(&pos, &[5050], &scales, &plan);
/// assert!(rows.iter().all(|d| d.kappa.abs() < 1e-9 && d.n_neighbors > 0));
/// ```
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

    /// Level 0 only, on a median-split kd-tree with leaves of at most `leaf_size` points (the GPU
    /// walks prefer larger leaves than the CPU's blocks).
    pub fn exact_with_leaf_size(set: &PointSet<D>, leaf_size: usize) -> Self {
        let tree = KdTree::build_with_leaf_size(&set.positions, leaf_size);
        let samples: Vec<Sample<D>> =
            tree.order.iter().map(|&i| point_sample(set, i as usize)).collect();
        let level = Level { cell: 0.0, blocks: LevelBlocks::new(&samples, &tree), samples, tree };
        Pyramid { levels: vec![level], fraction: DEFAULT_FRACTION }
    }

    /// The pyramid with the default first cell (the median distance to the 8th closest point,
    /// about 1.6 point spacings on a surface) and levels doubling the cell until fewer than 64
    /// samples remain.
    pub fn build(set: &PointSet<D>, fraction: Real) -> Self {
        let base = base_cell(set);
        Self::with_cells(set, base, fraction, 32)
    }

    /// The pyramid with first merged cell `base_cell` (> 0) and at most `max_levels` merged levels.
    pub fn with_cells(
        set: &PointSet<D>,
        base_cell: Real,
        fraction: Real,
        max_levels: usize,
    ) -> Self {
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

    /// The pyramid of `mode`: [`Pyramid::exact_with_leaf_size`] (`exact_leaf_size`) when exact,
    /// [`Pyramid::build`] with the mode's fraction otherwise.
    pub fn for_mode(
        set: &PointSet<D>,
        mode: crate::evaluator::Mode,
        exact_leaf_size: usize,
    ) -> Self {
        match mode {
            crate::evaluator::Mode::Exact => Self::exact_with_leaf_size(set, exact_leaf_size),
            crate::evaluator::Mode::Lod { fraction } => Self::build(set, fraction),
        }
    }

    /// The level of scale `t`: the coarsest whose cell is at most `fraction · t` and that has at
    /// least [`MIN_PLANNED_SAMPLES`] samples (level 0 if none).
    pub fn level_for(&self, t: Real) -> usize {
        let mut best = 0;
        for (l, level) in self.levels.iter().enumerate().skip(1) {
            if level.cell <= self.fraction * t && level.samples.len() >= MIN_PLANNED_SAMPLES {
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
    pub fn evaluate_at(
        &self,
        p: &Vector<D>,
        scales: &[Real],
        plan: &[ScalePlan],
    ) -> Vec<Descriptor<D>> {
        let mut scratch = Scratch::default();
        self.fill_sums(std::slice::from_ref(p), scales, plan, &mut scratch);
        scratch.sums[0].iter().zip(scales).map(|(s, &t)| descriptor(s, t)).collect()
    }

    /// Descriptors of the cloud points `points` (positions `positions[i]`) at every scale,
    /// point-major like [`crate::multiscale::MultiScale::evaluate_points`]. Multi-threaded with
    /// the `parallel` feature.
    pub fn evaluate_points(
        &self,
        positions: &[Vector<D>],
        points: &[usize],
        scales: &[Real],
        plan: &[ScalePlan],
    ) -> Vec<Descriptor<D>> {
        assert_eq!(plan.len(), scales.len(), "one plan entry per scale");
        // Queries in level-0 tree order, so that consecutive queries touch the same leaves and
        // a group of GROUP of them shares one walk per level.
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
            let mut scratch = Scratch::default();
            let mut out = Vec::with_capacity(chunk.len());
            for group in chunk.chunks(GROUP) {
                let ps: Vec<Vector<D>> =
                    group.iter().map(|&(_, row)| positions[points[row as usize]]).collect();
                self.fill_sums(&ps, scales, plan, &mut scratch);
                for (g, &(_, row)) in group.iter().enumerate() {
                    out.push((
                        row,
                        scratch.sums[g]
                            .iter()
                            .zip(scales)
                            .map(|(s, &t)| descriptor(s, t))
                            .collect(),
                    ));
                }
            }
            out
        };
        answer_in_row_order(&queue, points.len(), work)
    }

    /// The neighbourhood sums at `p` for every scale, following `plan`.
    pub fn sums_at(&self, p: &Vector<D>, scales: &[Real], plan: &[ScalePlan]) -> Vec<Sums<D>> {
        let mut scratch = Scratch::default();
        self.fill_sums(std::slice::from_ref(p), scales, plan, &mut scratch);
        scratch.sums.swap_remove(0)
    }

    /// `scratch.sums[g][k]` = the neighbourhood sums of query `ps[g]` at scale k on its level.
    /// Each segment `a..=b` (one level) is one walk of the level's kd-tree for the whole group
    /// (the leaves within `T = t_b` of the group's bounding box), then, per query, the leaves
    /// within T of it. Every sample's moments are taken with `s = T² − d²` (the segment's top, so
    /// one computation serves every bin), put in the bin of the smallest scale of the segment
    /// whose ball holds it, and the sums at t_k are the combination of the bins `a..=k` with
    /// `Δ = T² − t_k²`: `w = (s − Δ)²/t⁴`, `∂w/∂t = 4 (T² − s)(s − Δ)/t⁵` (in f64 the
    /// cancellation near the ball's edge is harmless at the 1% accuracy of LOD; the exact driver
    /// and the GPU kernel use per-bin s instead).
    fn fill_sums(
        &self,
        ps: &[Vector<D>],
        scales: &[Real],
        plan: &[ScalePlan],
        scratch: &mut Scratch<D>,
    ) {
        let n = scales.len();
        scratch.sums.resize(ps.len(), Vec::new());
        for sums in scratch.sums.iter_mut().take(ps.len()) {
            sums.clear();
            sums.resize(n, Sums::default());
        }
        let t2: Vec<Real> = scales.iter().map(|t| t * t).collect();
        let (mut glo, mut ghi) = ([Real::INFINITY; D], [Real::NEG_INFINITY; D]);
        for p in ps {
            for k in 0..D {
                glo[k] = glo[k].min(p[k]);
                ghi[k] = ghi[k].max(p[k]);
            }
        }
        let mut a = 0;
        while a < n {
            let mut b = a;
            while b + 1 < n && plan[b + 1].segment_start == a {
                b += 1;
            }
            let level = &self.levels[plan[a].level];
            let seg = &t2[a..=b];
            let top2 = t2[b];
            level.leaves_near_box(&glo, &ghi, top2, &mut scratch.leaves);
            // Segments hold a few scales: a branch-free count beats a binary search.
            let bin_of = |d2: Real| seg.iter().map(|&x| (x <= d2) as usize).sum::<usize>();
            // Leaf-major: each leaf's blocks are loaded once for the whole group.
            let nb = b - a + 1;
            scratch.lanes.clear();
            scratch.lanes.resize(ps.len() * nb, LaneMoments::ZERO);
            for &leaf in &scratch.leaves {
                let node = &level.tree.nodes[leaf as usize];
                for (g, p) in ps.iter().enumerate() {
                    let (mut dmin2, mut dmax2) = (0.0, 0.0);
                    for k in 0..D {
                        let (lo, hi) = (node.lo[k] - p[k], node.hi[k] - p[k]);
                        let near = lo.max(-hi).max(0.0);
                        let far = lo.abs().max(hi.abs());
                        dmin2 += near * near;
                        dmax2 += far * far;
                    }
                    if dmin2 >= top2 {
                        continue;
                    }
                    let lo = bin_of(dmin2 * (1.0 - 1e-10));
                    let hi = bin_of(dmax2 * (1.0 + 1e-10));
                    // hi == 0: the whole leaf inside the segment's smallest ball.
                    let bins = BinRange { lo, hi: hi.min(b - a), inside: hi == 0 };
                    let leaf = LeafSlots {
                        start: node.start as usize,
                        len: (node.end - node.start) as usize,
                    };
                    let query = SegmentQuery { p, seg, top2 };
                    level.blocks.accumulate_leaf(
                        leaf,
                        &query,
                        &bins,
                        &mut scratch.lanes[g * nb..(g + 1) * nb],
                    );
                }
            }
            for g in 0..ps.len() {
                // Prefix over the bins: the moments of every sample with d < t_k.
                let mut acc = Moments::<D>::ZERO;
                for (j, lane) in scratch.lanes[g * nb..(g + 1) * nb].iter().enumerate() {
                    acc.add(&lane.reduce());
                    scratch.sums[g][a + j] = acc.sums(top2, scales[a + j]);
                }
            }
            a = b + 1;
        }
    }
}

/// Queries sharing one walk per level (consecutive in level-0 tree order, so close together).
const GROUP: usize = 8;

impl<const D: usize> Level<D> {
    /// The leaves (node indices) whose box comes closer than `√r2` to the box `lo..hi`.
    fn leaves_near_box(&self, lo: &Vector<D>, hi: &Vector<D>, r2: Real, out: &mut Vec<u32>) {
        out.clear();
        let nodes = &self.tree.nodes;
        if nodes.is_empty() {
            return;
        }
        let mut stack: [u32; 64] = [0; 64];
        let mut top = 1;
        while top > 0 {
            top -= 1;
            let node = &nodes[stack[top] as usize];
            let mut d2 = 0.0;
            for k in 0..D {
                let gap = (node.lo[k] - hi[k]).max(lo[k] - node.hi[k]).max(0.0);
                d2 += gap * gap;
            }
            if d2 >= r2 {
                continue;
            }
            if node.is_leaf() {
                out.push(stack[top]);
            } else {
                stack[top] = node.right;
                stack[top + 1] = node.left;
                top += 2;
            }
        }
    }
}

/// Per-thread working memory.
#[derive(Default)]
struct Scratch<const D: usize> {
    lanes: Vec<LaneMoments<D>>,
    /// Per query of the group, per scale.
    sums: Vec<Vec<Sums<D>>>,
    leaves: Vec<u32>,
}

/// The tree slots of one leaf: `start..start + len`.
#[derive(Clone, Copy, Debug)]
struct LeafSlots {
    start: usize,
    len: usize,
}

/// One query point against one segment: the point, the segment's squared scales and its top
/// `top2 = T²` (the largest of them).
#[derive(Clone, Copy, Debug)]
struct SegmentQuery<'a, const D: usize> {
    p: &'a Vector<D>,
    seg: &'a [Real],
    top2: Real,
}

/// The bins of the segment a leaf can fall in: `lo..=hi`; `inside`: the whole leaf is in the
/// segment's smallest ball (bin 0, no mask).
#[derive(Clone, Copy, Debug)]
struct BinRange {
    lo: usize,
    hi: usize,
    inside: bool,
}

/// Lanes of the vectorised leaf loop (one AVX-512 register of f64; leaves hold at most this many
/// samples, so a leaf is one block).
const LANES: usize = 8;

/// A level's samples packed for the vectorised leaf loop: each kd-tree leaf is one or more
/// blocks of `LANES` samples, and a block stores its fields one after the other
/// (`data[(block · FIELDS + field) · LANES + lane]`), so that one leaf is one contiguous run of
/// memory. Lanes past a leaf's end are zero samples (weight 0: they add nothing). The
/// second-order terms are pre-multiplied by the weight N: `a = N·spread`, `nqn = N·qn`,
/// `cov = N·Cov(δ)` (upper triangle), `cross = N·Cov(δ, ν)`.
#[derive(Clone, Debug)]
struct LevelBlocks<const D: usize> {
    data: Vec<Real>,
    /// `block_of[start]` = first block of the leaf whose first slot is `start`.
    block_of: Vec<u32>,
    /// Every sample is a point (no spread, covariance or cross-covariance: level 0): the
    /// second-order terms are zero and the leaf loop skips them.
    points_only: bool,
}

/// Field offsets inside a block (in units of `LANES` values).
struct Fields<const D: usize>;

impl<const D: usize> Fields<D> {
    const POS: usize = 0;
    const NRM: usize = D;
    const W: usize = 2 * D;
    const A: usize = 2 * D + 1;
    const NQN: usize = 2 * D + 2;
    const COV: usize = 2 * D + 3;
    const CROSS: usize = 2 * D + 3 + D * (D + 1) / 2;
    const COUNT: usize = 2 * D + 3 + D * (D + 1) / 2 + D * D;

    /// Index of the symmetric entry (r, c) in the upper triangle.
    #[inline(always)]
    const fn cov(r: usize, c: usize) -> usize {
        let (r, c) = if r <= c { (r, c) } else { (c, r) };
        Self::COV + r * D - r * (r + 1) / 2 + c
    }
}

impl<const D: usize> LevelBlocks<D> {
    fn new(samples: &[Sample<D>], tree: &KdTree<D>) -> Self {
        let f = Fields::<D>::COUNT;
        let mut data = Vec::new();
        let mut block_of = vec![u32::MAX; samples.len()];
        let mut blocks = 0u32;
        for node in tree.nodes.iter().filter(|n| n.is_leaf()) {
            let (start, end) = (node.start as usize, node.end as usize);
            block_of[start] = blocks;
            for chunk in (start..end).collect::<Vec<_>>().chunks(LANES) {
                let base = data.len();
                data.resize(base + f * LANES, 0.0);
                for (l, &slot) in chunk.iter().enumerate() {
                    let s = &samples[slot];
                    let mut put = |field: usize, v: Real| data[base + field * LANES + l] = v;
                    for k in 0..D {
                        put(Fields::<D>::POS + k, s.position[k]);
                        put(Fields::<D>::NRM + k, s.normal[k]);
                    }
                    put(Fields::<D>::W, s.weight);
                    put(Fields::<D>::A, s.weight * s.spread);
                    put(Fields::<D>::NQN, s.weight * s.qn);
                    for r in 0..D {
                        for c in r..D {
                            put(Fields::<D>::cov(r, c), s.weight * s.cov[r][c]);
                        }
                        for c in 0..D {
                            put(Fields::<D>::CROSS + r * D + c, s.weight * s.cross[r][c]);
                        }
                    }
                }
                blocks += 1;
            }
        }
        let zero = [[0.0; D]; D];
        let points_only = samples
            .iter()
            .all(|s| s.spread == 0.0 && s.qn == 0.0 && s.cov == zero && s.cross == zero);
        LevelBlocks { data, block_of, points_only }
    }

    /// Adds to `lanes` (one per bin of the segment) the moments of the samples of `leaf`, whose
    /// bins lie in `bins`, for the query point and segment of `query`, with `s = top2 − d²`.
    ///
    /// A sample of N points q_i = c + δ_i with normals n_i = m + ν_i (Σδ = Σν = 0) stands for
    /// their sums, expanded to second order in δ, ν about its centroid. With x = c − p, d² = |x|²,
    /// `e_i = 2 x·δ_i + |δ_i|²` (so that `s_i = s − e_i`), `A = Σ|δ|²`, `B = 4 xᵀ(Σδδᵀ)x`,
    /// `Cx = (Σδδᵀ)x`, `Kx = Σ (x·δ_i) ν_i`, `a1 = Ns − A`, `a2 = Ns² − 2sA + B`:
    /// `Σ s_i^j` = `(N, a1, a2)`,
    /// `Σ s_i^j d_i²` = `(Nd² + A, d²a1 + sA − B, d²a2 + s(sA − 2B))`,
    /// `Σ s_i^j x_i` = `(Nx, a1x − 2Cx, a2x − 4sCx)`,
    /// `Σ s_i^j n_i` = `(Nm, a1m − 2Kx, a2m − 4sKx)`,
    /// `Σ s_i^j x_i·n_i` = `(X, sX − E, s(sX − 2E) + B x·m)` with `X = N x·m + Σδ·ν`,
    /// `E = A x·m + 2 x·Kx + 2 Cx·m`. The terms of third order (Σ|δ|²δ, Σ e_i²ν_i, …) are
    /// dropped: the error of a merged sample is of order (cell / t)³ (measured in tests/lod.rs).
    /// On level 0 (N = 1, no spread) the expansion is exact.
    #[inline]
    fn accumulate_leaf(
        &self,
        leaf: LeafSlots,
        query: &SegmentQuery<D>,
        bins: &BinRange,
        lanes: &mut [LaneMoments<D>],
    ) {
        let first = self.block_of[leaf.start] as usize;
        for block in first..first + leaf.len.div_ceil(LANES) {
            if self.points_only {
                self.accumulate_block::<false>(block, query, bins, lanes);
            } else {
                self.accumulate_block::<true>(block, query, bins, lanes);
            }
        }
    }

    /// One block's contributions; `SECOND`: with the second-order terms (false only where
    /// they are all zero: the same sums, fewer operations).
    #[inline]
    fn accumulate_block<const SECOND: bool>(
        &self,
        block: usize,
        query: &SegmentQuery<D>,
        bins: &BinRange,
        lanes: &mut [LaneMoments<D>],
    ) {
        let SegmentQuery { p, seg, top2 } = *query;
        let BinRange { lo, hi, inside } = *bins;
        let base = block * Fields::<D>::COUNT * LANES;
        let data = &self.data[base..base + Fields::<D>::COUNT * LANES];
        let ld = |field: usize| -> [Real; LANES] {
            data[field * LANES..(field + 1) * LANES].try_into().expect("LANES slice")
        };
        let mut x = [[0.0; LANES]; D];
        let mut m = [[0.0; LANES]; D];
        for k in 0..D {
            let (ps, ns) = (ld(Fields::<D>::POS + k), ld(Fields::<D>::NRM + k));
            for l in 0..LANES {
                x[k][l] = ps[l] - p[k];
                m[k][l] = ns[l];
            }
        }
        let w = ld(Fields::<D>::W);
        let a = ld(Fields::<D>::A);
        let nqn = ld(Fields::<D>::NQN);
        let mut d2 = [0.0; LANES];
        let mut xm = [0.0; LANES];
        for k in 0..D {
            for l in 0..LANES {
                d2[l] = mul_add(x[k][l], x[k][l], d2[l]);
                xm[l] = mul_add(x[k][l], m[k][l], xm[l]);
            }
        }
        // Cx, Kx (= crossᵀ x), x·Cx, x·Kx, Cx·m.
        let mut cx = [[0.0; LANES]; D];
        let mut kx = [[0.0; LANES]; D];
        let mut xcx = [0.0; LANES];
        let mut xkx = [0.0; LANES];
        let mut xcm = [0.0; LANES];
        if SECOND {
            for r in 0..D {
                for c in 0..D {
                    let (cv, kv) = (ld(Fields::<D>::cov(r, c)), ld(Fields::<D>::CROSS + c * D + r));
                    for l in 0..LANES {
                        cx[r][l] = mul_add(cv[l], x[c][l], cx[r][l]);
                        kx[r][l] = mul_add(kv[l], x[c][l], kx[r][l]);
                    }
                }
            }
            for k in 0..D {
                for l in 0..LANES {
                    xcx[l] = mul_add(x[k][l], cx[k][l], xcx[l]);
                    xkx[l] = mul_add(x[k][l], kx[k][l], xkx[l]);
                    xcm[l] = mul_add(m[k][l], cx[k][l], xcm[l]);
                }
            }
        }
        // The contribution of each lane (see accumulate_leaf).
        let mut c = LaneMoments::<D>::ZERO;
        for l in 0..LANES {
            let s = top2 - d2[l];
            let (wl, al, dl) = (w[l], a[l], d2[l]);
            let b = 4.0 * xcx[l];
            let xn0 = mul_add(wl, xm[l], nqn[l]);
            let e1 = mul_add(al, xm[l], 2.0 * (xkx[l] + xcm[l]));
            let a1 = mul_add(wl, s, -al);
            let a2 = mul_add(s, a1 - al, b);
            let sa = s * al;
            c.scalar[0][0][l] = wl;
            c.scalar[1][0][l] = a1;
            c.scalar[2][0][l] = a2;
            c.scalar[0][1][l] = mul_add(wl, dl, al);
            c.scalar[1][1][l] = mul_add(dl, a1, sa - b);
            c.scalar[2][1][l] = mul_add(dl, a2, s * (sa - 2.0 * b));
            let sx = s * xn0;
            c.scalar[0][2][l] = xn0;
            c.scalar[1][2][l] = sx - e1;
            c.scalar[2][2][l] = mul_add(s, sx - 2.0 * e1, b * xm[l]);
            let (s2, s4) = (-2.0, -4.0 * s);
            for k in 0..D {
                c.x[0][k][l] = wl * x[k][l];
                c.x[1][k][l] = mul_add(a1, x[k][l], s2 * cx[k][l]);
                c.x[2][k][l] = mul_add(a2, x[k][l], s4 * cx[k][l]);
                c.n[0][k][l] = wl * m[k][l];
                c.n[1][k][l] = mul_add(a1, m[k][l], s2 * kx[k][l]);
                c.n[2][k][l] = mul_add(a2, m[k][l], s4 * kx[k][l]);
            }
        }
        if inside {
            // The whole leaf in the segment's first bin (no lower bound): no mask.
            lanes[0].add(&c);
            return;
        }
        for bin in lo..=hi {
            let lower = if bin == 0 { Real::NEG_INFINITY } else { seg[bin - 1] };
            let upper = seg[bin];
            let mut mask = [0.0; LANES];
            for l in 0..LANES {
                mask[l] = (d2[l] >= lower && d2[l] < upper) as u8 as Real;
            }
            lanes[bin].add_masked(&c, &mask);
        }
    }
}

/// Moments of one bin in `LANES` partial sums: `scalar[j][f]` for the features
/// (1, d², x·n), `x[j]`, `n[j]`, j = power of s.
#[derive(Clone, Copy, Debug)]
struct LaneMoments<const D: usize> {
    scalar: [[[Real; LANES]; 3]; 3],
    x: [[[Real; LANES]; D]; 3],
    n: [[[Real; LANES]; D]; 3],
}

impl<const D: usize> LaneMoments<D> {
    const ZERO: Self = LaneMoments {
        scalar: [[[0.0; LANES]; 3]; 3],
        x: [[[0.0; LANES]; D]; 3],
        n: [[[0.0; LANES]; D]; 3],
    };

    #[inline(always)]
    fn add(&mut self, c: &Self) {
        for j in 0..3 {
            for f in 0..3 {
                for l in 0..LANES {
                    self.scalar[j][f][l] += c.scalar[j][f][l];
                }
            }
            for k in 0..D {
                for l in 0..LANES {
                    self.x[j][k][l] += c.x[j][k][l];
                    self.n[j][k][l] += c.n[j][k][l];
                }
            }
        }
    }

    #[inline(always)]
    fn add_masked(&mut self, c: &Self, mask: &[Real; LANES]) {
        for j in 0..3 {
            for f in 0..3 {
                for l in 0..LANES {
                    self.scalar[j][f][l] =
                        mul_add(mask[l], c.scalar[j][f][l], self.scalar[j][f][l]);
                }
            }
            for k in 0..D {
                for l in 0..LANES {
                    self.x[j][k][l] = mul_add(mask[l], c.x[j][k][l], self.x[j][k][l]);
                    self.n[j][k][l] = mul_add(mask[l], c.n[j][k][l], self.n[j][k][l]);
                }
            }
        }
    }

    fn reduce(&self) -> Moments<D> {
        let mut m = Moments::ZERO;
        for j in 0..3 {
            for f in 0..3 {
                m.scalar[j][f] = self.scalar[j][f].iter().sum();
            }
            for k in 0..D {
                m.x[j][k] = self.x[j][k].iter().sum();
                m.n[j][k] = self.n[j][k].iter().sum();
            }
        }
        m
    }
}

/// The moments of a set of samples, with `s = T² − d²` for the segment's top T (the bin
/// moments of the exact driver and of node moments).
type Moments<const D: usize> = BinMoments<D>;

impl<const D: usize> BinMoments<D> {
    /// The sums at scale `t ≤ T` (`top2 = T²`) of the samples with d < t:
    /// `w = (s − Δ)²/t⁴`, `∂w/∂t = 4 (T² − s)(s − Δ)/t⁵`, `Δ = T² − t²`.
    fn sums(&self, top2: Real, t: Real) -> Sums<D> {
        let t2 = t * t;
        let delta = (top2 - t2).max(0.0);
        let inv_t4 = 1.0 / (t2 * t2);
        let c = 4.0 * inv_t4 / t;
        let (cw0, cw1, cw2) = (delta * delta * inv_t4, -2.0 * delta * inv_t4, inv_t4);
        let (cd0, cd1, cd2) = (-c * top2 * delta, c * (top2 + delta), -c);
        let comb = |m0: Real, m1: Real, m2: Real| {
            Dual::new(cw0 * m0 + cw1 * m1 + cw2 * m2, cd0 * m0 + cd1 * m1 + cd2 * m2)
        };
        let m = &self.scalar;
        Sums {
            w: comb(m[0][0], m[1][0], m[2][0]),
            sxx: comb(m[0][1], m[1][1], m[2][1]),
            sxn: comb(m[0][2], m[1][2], m[2][2]),
            sx: std::array::from_fn(|k| comb(self.x[0][k], self.x[1][k], self.x[2][k])),
            sn: std::array::from_fn(|k| comb(self.n[0][k], self.n[1][k], self.n[2][k])),
            count: m[0][0].round() as usize,
        }
    }
}

/// A kd-tree like [`KdTree::build_with_leaf_size`] (split on the widest axis of the node's box)
/// whose splits put a multiple of `LANES` points on the left, so that leaves hold whole blocks:
/// the vectorised leaf loop then runs with full lanes (a median split leaves them ~70% full).
pub fn build_block_tree<const D: usize>(points: &[Vector<D>]) -> KdTree<D> {
    KdTree::build_with_split(points, LOD_LEAF_SIZE, &|n| {
        ((n / 2 + LANES / 2) / LANES * LANES).clamp(LANES, n - 1)
    })
}

fn point_sample<const D: usize>(set: &PointSet<D>, i: usize) -> Sample<D> {
    Sample {
        position: set.positions[i],
        normal: set.normals[i],
        weight: 1.0,
        spread: 0.0,
        qn: 0.0,
        cov: [[0.0; D]; D],
        cross: [[0.0; D]; D],
    }
}

fn level_zero<const D: usize>(set: &PointSet<D>) -> Level<D> {
    let tree = build_block_tree(&set.positions);
    let samples = tree
        .order
        .iter()
        .map(|&i| Sample {
            position: set.positions[i as usize],
            normal: set.normals[i as usize],
            weight: 1.0,
            spread: 0.0,
            qn: 0.0,
            cov: [[0.0; D]; D],
            cross: [[0.0; D]; D],
        })
        .collect();
    let samples: Vec<Sample<D>> = samples;
    Level { cell: 0.0, blocks: LevelBlocks::new(&samples, &tree), samples, tree }
}

/// The points of `set` merged per cell of side `cell` (grid anchored at `origin`) and per normal
/// class (the signed axis closest to the normal), so that the two sides of a thin part never
/// merge into one sample with a cancelled normal.
fn merged_level<const D: usize>(set: &PointSet<D>, origin: &Vector<D>, cell: Real) -> Level<D> {
    let key = |q: &Vector<D>| -> [i64; D] {
        std::array::from_fn(|k| ((q[k] - origin[k]) / cell).floor() as i64)
    };
    let face = |n: &Vector<D>| -> u8 {
        let mut best = 0;
        for k in 1..D {
            if n[k].abs() > n[best].abs() {
                best = k;
            }
        }
        (2 * best + (n[best] < 0.0) as usize) as u8
    };
    let mut idx: Vec<(([i64; D], u8), u32)> = set
        .positions
        .iter()
        .enumerate()
        .map(|(i, q)| ((key(q), face(&set.normals[i])), i as u32))
        .collect();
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
        let mut cov = [[0.0; D]; D];
        let mut cross = [[0.0; D]; D];
        for &(_, i) in members {
            let dq: Vector<D> = std::array::from_fn(|k| set.positions[i as usize][k] - c[k]);
            let dn: Vector<D> = std::array::from_fn(|k| set.normals[i as usize][k] - m[k]);
            for a in 0..D {
                spread += dq[a] * dq[a];
                qn += dq[a] * set.normals[i as usize][a];
                for b in 0..D {
                    cov[a][b] += dq[a] * dq[b] / nw;
                    cross[a][b] += dq[a] * dn[b] / nw;
                }
            }
        }
        samples.push(Sample {
            position: c,
            normal: m,
            weight: nw,
            spread: spread / nw,
            qn: qn / nw,
            cov,
            cross,
        });
        a = b;
    }
    let positions: Vec<Vector<D>> = samples.iter().map(|s| s.position).collect();
    let tree = build_block_tree(&positions);
    let samples: Vec<Sample<D>> = tree.order.iter().map(|&i| samples[i as usize]).collect();
    Level { cell, blocks: LevelBlocks::new(&samples, &tree), samples, tree }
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
        .map(|i| {
            tree.nearest_k(&set.positions[i], BASE_CELL_NEIGHBORS)
                .last()
                .map_or(0.0, |n| n.distance_squared.sqrt())
        })
        .collect();
    d.sort_by(|a, b| a.total_cmp(b));
    d[d.len() / 2]
}
