//! Many points × many scales from one neighbour traversal at the largest scale
//! (GLS.md "Scales": "one neighbour traversal at the largest scale can feed the sums of every
//! smaller scale").
//!
//! The weight is a polynomial in d²: `w = (1 − d²/t²)²`, `∂w/∂t = 4d²(t² − d²)/t⁵`.
//! So each neighbour only needs to know the smallest scale whose ball contains it (its *bin*
//! b: `d < t_b`, `d ≥ t_{b−1}`), and each bin accumulates the moments
//! `Σ s^j·{1, d², x·n, x, n}` (j = 0, 1, 2, `s = t_b² − d²`). The sums at scale t_k are then the
//! combination over bins 0..=k of those moments with polynomials in t_k² − t_b² — exactly the
//! sums of [`Sums::add_local`] up to rounding (the tests hold it to the plain twin, and both to
//! Ponca). A kd-tree node that lies wholly inside one bin gives that bin's moments exactly from
//! the node's own polynomial moments ([`crate::node_moments`]) when it is large enough to have
//! them; smaller ones are accumulated in fixed-width lanes that vectorise, and each point of a
//! leaf that straddles bins goes into its own bin.
//!
//! Cost: one visit per (point, neighbour within t_max) near the bins' edges, and one per
//! (query, node) inside them, instead of one per (point, scale, neighbour within t) for
//! independent per-scale queries.

use crate::dual::Dual;
use crate::fit::{descriptor, Descriptor};
use crate::kdtree::KdTree;
use crate::math::{mul_add, Real, Vector};
use crate::node_moments::{BinMoments, NodeMoments};
use crate::point_set::PointSet;
use crate::sums::Sums;

/// Leaf size of the multi-scale tree. Nodes wholly inside one bin are taken whole whatever
/// their size, so small leaves only matter where a node straddles bins (scattered point by
/// point). Chosen by `pharos bench gls` (runs A, B and C).
pub const MULTISCALE_LEAF_SIZE: usize = 32;

/// Batches of at least this many queries use (and build) the node moments.
pub const MOMENT_BATCH: usize = 64;

/// Lanes of the vectorised leaf loop.
const LANES: usize = 4;

/// Per-bin moments. For the points of bin b (`t_{b−1} ≤ d < t_b`) and `s = t_b² − d²` (≥ 0):
/// `m[j] = Σ s^j · f` for j = 0, 1, 2 and the features `f = (1, d², x·n, x, n)`.
///
/// Writing the weight at a scale t_k ≥ t_b with `Δ = t_k² − t_b²` as
/// `w = (Δ + s)²/t_k⁴` and `∂w/∂t = 4 (t_b² − s)(Δ + s)/t_k⁵` keeps every term of the
/// value positive: a point near the edge of its ball (s → 0) is not computed as the
/// difference `1 − 2 + 1` of the expanded kernel, which would lose precision in
/// few-neighbour fits.
#[derive(Clone, Copy, Debug)]
struct Moments<const D: usize> {
    /// `scalar[j] = (Σ s^j, Σ s^j d², Σ s^j x·n)`, `x[j] = Σ s^j x`, `n[j] = Σ s^j n`.
    sums: BinMoments<D>,
    count: u32,
}

impl<const D: usize> Moments<D> {
    const ZERO: Self = Moments { sums: BinMoments::ZERO, count: 0 };

    /// Adds another set of points of the same bin.
    fn add(&mut self, o: &Self) {
        self.sums.add(&o.sums);
        self.count += o.count;
    }

    /// Adds to `sums` this bin's contribution at scale `t` (`t ≥ t_b`; `tb2 = t_b²`).
    fn add_to(&self, sums: &mut Sums<D>, tb2: Real, t: Real) {
        if self.count == 0 {
            return;
        }
        let t2 = t * t;
        let delta = if t2 > tb2 { t2 - tb2 } else { 0.0 };
        let inv_t4 = 1.0 / (t2 * t2);
        let c = 4.0 / (t2 * t2 * t);
        let (cw0, cw1, cw2) = (delta * delta * inv_t4, 2.0 * delta * inv_t4, inv_t4);
        let (cd0, cd1, cd2) = (c * tb2 * delta, c * (tb2 - delta), -c);
        let comb = |m0: Real, m1: Real, m2: Real| {
            Dual::new(cw0 * m0 + cw1 * m1 + cw2 * m2, cd0 * m0 + cd1 * m1 + cd2 * m2)
        };
        let m = &self.sums.scalar;
        sums.w = sums.w + comb(m[0][0], m[1][0], m[2][0]);
        sums.sxx = sums.sxx + comb(m[0][1], m[1][1], m[2][1]);
        sums.sxn = sums.sxn + comb(m[0][2], m[1][2], m[2][2]);
        for k in 0..D {
            let (x, n) = (&self.sums.x, &self.sums.n);
            sums.sx[k] = sums.sx[k] + comb(x[0][k], x[1][k], x[2][k]);
            sums.sn[k] = sums.sn[k] + comb(n[0][k], n[1][k], n[2][k]);
        }
        sums.count += self.count as usize;
    }
}

/// Raw moments of points with d below the current scale's lower edge: `p[m] = Σ d^{2m}`
/// (m = 0..3), `xn[m] = Σ d^{2m} x·n`, `x[m]`, `n[m]` (m = 0..2).
#[derive(Clone, Copy, Debug)]
struct RawMoments<const D: usize> {
    p: [Real; 4],
    xn: [Real; 3],
    x: [[Real; D]; 3],
    n: [[Real; D]; 3],
    count: u32,
}

impl<const D: usize> RawMoments<D> {
    const ZERO: Self =
        RawMoments { p: [0.0; 4], xn: [0.0; 3], x: [[0.0; D]; 3], n: [[0.0; D]; 3], count: 0 };

    /// Adds bin b's moments (`tb2 = t_b²`), rewritten in powers of `d² = t_b² − s`.
    fn add_bin(&mut self, m: &Moments<D>, tb2: Real) {
        let raw = |s0: Real, s1: Real, s2: Real| {
            [s0, tb2 * s0 - s1, tb2 * tb2 * s0 - 2.0 * tb2 * s1 + s2]
        };
        let sc = &m.sums.scalar;
        let r = raw(sc[0][0], sc[1][0], sc[2][0]);
        let r_d2 = raw(sc[0][1], sc[1][1], sc[2][1]);
        self.p[0] += r[0];
        self.p[1] += r[1];
        self.p[2] += r[2];
        self.p[3] += r_d2[2];
        let r = raw(sc[0][2], sc[1][2], sc[2][2]);
        for j in 0..3 {
            self.xn[j] += r[j];
        }
        for k in 0..D {
            let (mx, mn) = (&m.sums.x, &m.sums.n);
            let rx = raw(mx[0][k], mx[1][k], mx[2][k]);
            let rn = raw(mn[0][k], mn[1][k], mn[2][k]);
            for j in 0..3 {
                self.x[j][k] += rx[j];
                self.n[j][k] += rn[j];
            }
        }
        self.count += m.count;
    }

    /// Adds to `sums` these points' contribution at scale t: `w = 1 − 2a d² + a² d⁴`,
    /// `∂w/∂t = (4/t³)(d² − a d⁴)`, `a = 1/t²`. Every point here lies below a smaller scale, so
    /// w ≥ (1 − t_{k−1}²/t_k²)² and the expansion loses at most that factor of precision.
    fn add_to(&self, sums: &mut Sums<D>, t: Real) {
        let a = 1.0 / (t * t);
        let c = 4.0 / (t * t * t);
        let comb = |m0: Real, m1: Real, m2: Real| {
            Dual::new(m0 - 2.0 * a * m1 + a * a * m2, c * (m1 - a * m2))
        };
        sums.w = sums.w + comb(self.p[0], self.p[1], self.p[2]);
        sums.sxx = sums.sxx + comb(self.p[1], self.p[2], self.p[3]);
        sums.sxn = sums.sxn + comb(self.xn[0], self.xn[1], self.xn[2]);
        for k in 0..D {
            sums.sx[k] = sums.sx[k] + comb(self.x[0][k], self.x[1][k], self.x[2][k]);
            sums.sn[k] = sums.sn[k] + comb(self.n[0][k], self.n[1][k], self.n[2][k]);
        }
        sums.count += self.count as usize;
    }
}

/// The sums at every scale from the per-bin moments, in O(S): bin k itself in its own
/// `s = t_k² − d²` form (exact near the ball's edge), plus the raw-moment prefix of bins < k.
fn sums_from_bins<'a, const D: usize>(
    bins: &'a [Moments<D>],
    scales: &'a [Real],
) -> impl Iterator<Item = Sums<D>> + 'a {
    let mut below = RawMoments::<D>::ZERO;
    (0..scales.len()).map(move |k| {
        let mut sums = Sums::default();
        let t = scales[k];
        below.add_to(&mut sums, t);
        bins[k].add_to(&mut sums, t * t, t);
        below.add_bin(&bins[k], t * t);
        sums
    })
}

/// Runs `work` over `queue` (`(sort key, row)` pairs, already in visiting order) in chunks of
/// 64 queries — on rayon's threads with the `parallel` feature — and returns the descriptors
/// row-major in row order (`rows` rows). Shared by the exact and the LOD evaluators.
pub(crate) fn answer_in_row_order<const D: usize, F>(
    queue: &[(u32, u32)],
    rows: usize,
    work: F,
) -> Vec<Descriptor<D>>
where
    F: Fn(&[(u32, u32)]) -> Vec<(u32, Vec<Descriptor<D>>)> + Sync + Send,
{
    const CHUNK: usize = 64;
    #[cfg(feature = "parallel")]
    let parts: Vec<(u32, Vec<Descriptor<D>>)> = {
        use rayon::prelude::*;
        queue.par_chunks(CHUNK).flat_map_iter(work).collect()
    };
    #[cfg(not(feature = "parallel"))]
    let parts: Vec<(u32, Vec<Descriptor<D>>)> = queue.chunks(CHUNK).flat_map(work).collect();
    let mut out: Vec<Option<Vec<Descriptor<D>>>> = vec![None; rows];
    for (row, d) in parts {
        out[row as usize] = Some(d);
    }
    out.into_iter().flat_map(|r| r.expect("every query answered")).collect()
}

/// Per-query working memory, reused across the queries of one thread.
#[derive(Default)]
struct Scratch<'a, const D: usize> {
    /// The node moments, where this batch uses them.
    moments: Option<&'a NodeMoments<D>>,
    ranges: Vec<Vec<SlotRange>>,
    /// Per bin, the nodes taken by their moments.
    nodes: Vec<Vec<u32>>,
    bins: Vec<Moments<D>>,
    /// The squared scales.
    t2: Vec<Real>,
    /// Leaves summed point by point into their bins: (start, end, lowest bin, highest bin).
    scattered: Vec<(u32, u32, u32, u32)>,
    /// Per bin, the moments and count of the scattered points.
    spread: Vec<Moments<D>>,
}

/// Per-axis arrays (structure of arrays) of positions and normals in kd-tree order.
#[derive(Clone, Debug)]
struct Soa<const D: usize> {
    pos: [Vec<Real>; D],
    nrm: [Vec<Real>; D],
}

/// The multi-scale GLS evaluator of one point set: a kd-tree and the point data in tree order.
///
/// ```
/// use gls_core::multiscale::MultiScale;
/// use gls_core::point_set::PointSet;
/// // 3000 points of a sphere of radius 2 (Fibonacci lattice), outward normals.
/// let n = 3000;
/// let (pos, nrm): (Vec<[f64; 3]>, Vec<[f64; 3]>) = (0..n).map(|i| {
///     let z = 1.0 - 2.0 * (i as f64 + 0.5) / n as f64;
///     let (r, a) = ((1.0 - z * z).sqrt(), i as f64 * 2.399963229728653);
///     let u = [r * a.cos(), r * a.sin(), z];
///     ([2.0 * u[0], 2.0 * u[1], 2.0 * u[2]], u)
/// }).unzip();
/// let ms = MultiScale::new(&PointSet::new(pos, nrm).unwrap());
/// let rows = ms.evaluate_points(&[0, 1500], &[0.3, 0.6, 1.2]); // point-major
/// assert_eq!(rows.len(), 6);
/// assert!(rows.iter().all(|d| (d.kappa - 0.5).abs() < 1e-3));
/// ```
#[derive(Clone, Debug)]
pub struct MultiScale<const D: usize> {
    tree: KdTree<D>,
    soa: Soa<D>,
    /// Built on the first batch of at least [`MOMENT_BATCH`] queries (they pay for themselves
    /// over many queries, not over one).
    moments: std::sync::OnceLock<NodeMoments<D>>,
    /// `slot_of[i]` = tree slot of the caller's point i.
    slot_of: Vec<u32>,
}

impl<const D: usize> MultiScale<D> {
    pub fn new(set: &PointSet<D>) -> Self {
        let tree = KdTree::build_with_leaf_size(&set.positions, MULTISCALE_LEAF_SIZE);
        let mut pos: [Vec<Real>; D] = std::array::from_fn(|_| Vec::with_capacity(set.len()));
        let mut nrm: [Vec<Real>; D] = std::array::from_fn(|_| Vec::with_capacity(set.len()));
        let mut slot_of = vec![0u32; set.len()];
        for (slot, &i) in tree.order.iter().enumerate() {
            slot_of[i as usize] = slot as u32;
            for k in 0..D {
                pos[k].push(set.positions[i as usize][k]);
                nrm[k].push(set.normals[i as usize][k]);
            }
        }
        MultiScale { tree, soa: Soa { pos, nrm }, moments: std::sync::OnceLock::new(), slot_of }
    }

    /// The node moments, built on first use.
    fn moments(&self) -> &NodeMoments<D> {
        self.moments.get_or_init(|| {
            let normals: Vec<Vector<D>> = (0..self.len())
                .map(|slot| std::array::from_fn(|k| self.soa.nrm[k][slot]))
                .collect();
            NodeMoments::new(&self.tree, &normals)
        })
    }

    /// Bytes held by the node moments (the far-field cache; builds them).
    pub fn moment_bytes(&self) -> usize {
        self.moments().bytes()
    }

    pub fn tree(&self) -> &KdTree<D> {
        &self.tree
    }

    pub fn len(&self) -> usize {
        self.slot_of.len()
    }

    pub fn is_empty(&self) -> bool {
        self.slot_of.is_empty()
    }

    /// Descriptors at position `p` (any position, not only a cloud point) for each scale of
    /// `scales` (strictly increasing, positive; checked by [`crate::scales::validate`]).
    pub fn evaluate_at(&self, p: &Vector<D>, scales: &[Real]) -> Vec<Descriptor<D>> {
        let mut out = Vec::with_capacity(scales.len());
        self.evaluate_into(p, scales, &mut Scratch::default(), &mut out);
        out
    }

    /// Descriptors of the cloud points `points` (indices into the point set) at every scale,
    /// point-major: row `i * scales.len() + k` is point `points[i]` at scale `k`.
    /// Multi-threaded with the `parallel` feature.
    pub fn evaluate_points(&self, points: &[usize], scales: &[Real]) -> Vec<Descriptor<D>> {
        let s = scales.len();
        // Visit the queries in tree order, so that consecutive queries touch the same leaves.
        let mut queue: Vec<(u32, u32)> =
            points.iter().enumerate().map(|(row, &i)| (self.slot_of[i], row as u32)).collect();
        queue.sort_unstable();
        let moments = (points.len() >= MOMENT_BATCH).then(|| self.moments());
        let work = |chunk: &[(u32, u32)]| -> Vec<(u32, Vec<Descriptor<D>>)> {
            let mut scratch = Scratch { moments, ..Scratch::default() };
            chunk
                .iter()
                .map(|&(slot, row)| {
                    let p = self.tree.positions[slot as usize];
                    let mut out = Vec::with_capacity(s);
                    self.evaluate_into(&p, scales, &mut scratch, &mut out);
                    (row, out)
                })
                .collect()
        };
        answer_in_row_order(&queue, points.len(), work)
    }

    /// The neighbourhood sums at `p` for every scale (what [`MultiScale::evaluate_at`] fits).
    pub fn sums_at(&self, p: &Vector<D>, scales: &[Real]) -> Vec<Sums<D>> {
        let mut scratch = Scratch::default();
        let mut out = Vec::new();
        self.traverse(p, scales, &mut scratch);
        out.extend(sums_from_bins(&scratch.bins, scales));
        out
    }

    fn evaluate_into(
        &self,
        p: &Vector<D>,
        scales: &[Real],
        scratch: &mut Scratch<'_, D>,
        out: &mut Vec<Descriptor<D>>,
    ) {
        self.traverse(p, scales, scratch);
        out.extend(
            sums_from_bins(&scratch.bins, scales).zip(scales).map(|(s, &t)| descriptor(&s, t)),
        );
    }

    /// Fills `scratch.bins[k]` with the moments of the points whose smallest enclosing scale is
    /// t_k. First the walk sorts the nodes: a node wholly inside one bin is listed under it
    /// whole, however large (by its moments when it has them, else as a slot range), and a leaf
    /// that straddles bins is listed for scattering; then each bin's ranges are summed in one
    /// pass whose lane sums stay in registers, the scattered leaves point by point, and the
    /// nodes from their moments.
    fn traverse(&self, p: &Vector<D>, scales: &[Real], scratch: &mut Scratch<'_, D>) {
        let s = scales.len();
        scratch.bins.clear();
        scratch.ranges.resize_with(s, Vec::new);
        scratch.ranges.iter_mut().for_each(Vec::clear);
        scratch.nodes.resize_with(s, Vec::new);
        scratch.nodes.iter_mut().for_each(Vec::clear);
        if s == 0 {
            return;
        }
        scratch.t2.clear();
        scratch.t2.extend(scales.iter().map(|t| t * t));
        let t2 = &scratch.t2;
        let moments = scratch.moments;
        let (ranges, nodes, scattered) =
            (&mut scratch.ranges, &mut scratch.nodes, &mut scratch.scattered);
        scattered.clear();
        let tree = &self.tree;
        if tree.nodes.is_empty() {
            scratch.bins.resize(s, Moments::ZERO);
            return;
        }
        // Depth-first, each node with the bins its parent's points could fall in: a child's
        // bins are a sub-range, found by a short linear scan (margins cover rounding of the
        // box bounds). Bin s stands for "beyond the largest scale".
        let r2 = t2[s - 1];
        let mut stack: [(u32, u32, u32); 64] = [(0, 0, 0); 64];
        stack[0] = (0, 0, s as u32);
        let mut top = 1;
        while top > 0 {
            top -= 1;
            let (id, plo, phi) = stack[top];
            let node = &tree.nodes[id as usize];
            let dmin2 = node.min_distance_squared(p);
            if dmin2 >= r2 {
                continue;
            }
            let dmax2 = node.max_distance_squared(p);
            let (a, b) = (dmin2 * (1.0 - 1e-10), dmax2 * (1.0 + 1e-10));
            let mut lo = plo as usize;
            while lo < s && t2[lo] <= a {
                lo += 1;
            }
            let mut hi = lo;
            while hi < phi as usize && t2[hi] <= b {
                hi += 1;
            }
            if lo == hi && hi < s {
                if moments.is_some_and(|m| m.has(id as usize)) {
                    nodes[lo].push(id);
                } else {
                    ranges[lo].push(node.start..node.end);
                }
            } else if node.is_leaf() {
                scattered.push((node.start, node.end, lo as u32, hi as u32));
            } else {
                stack[top] = (node.right, lo as u32, hi as u32);
                stack[top + 1] = (node.left, lo as u32, hi as u32);
                top += 2;
            }
        }
        let spread = &mut scratch.spread;
        spread.clear();
        spread.resize(s, Moments::ZERO);
        for &(start, end, lo, hi) in scattered.iter() {
            self.scatter(start as usize..end as usize, lo as usize..hi as usize, p, t2, spread);
        }
        for b in 0..s {
            let mut m = self.accumulate_bin(&scratch.ranges[b], p, t2[b]).reduce();
            m.add(&spread[b]);
            for &id in &scratch.nodes[b] {
                m.count += moments.map_or(0, |nm| nm.add_bin(id as usize, p, t2[b], &mut m.sums));
            }
            scratch.bins.push(m);
        }
    }

    /// Point by point, each point of the slots `range` (a leaf that straddles bins) into its
    /// own bin, one of `bins.start ..= bins.end` counted without branches (bin s is outside the
    /// largest scale). Measured faster than one masked vector pass per bin from two bins on
    /// (`pharos bench gls`), and much faster where the bins are thin.
    fn scatter(
        &self,
        range: std::ops::Range<usize>,
        bins: std::ops::Range<usize>,
        p: &Vector<D>,
        t2: &[Real],
        spread: &mut [Moments<D>],
    ) {
        let s = t2.len();
        for i in range {
            let x: Vector<D> = std::array::from_fn(|k| self.soa.pos[k][i] - p[k]);
            let n: Vector<D> = std::array::from_fn(|k| self.soa.nrm[k][i]);
            let mut d2 = 0.0;
            let mut xn = 0.0;
            for k in 0..D {
                d2 = mul_add(x[k], x[k], d2);
                xn = mul_add(x[k], n[k], xn);
            }
            let b =
                bins.start + t2[bins.clone()].iter().map(|&e| (e <= d2) as usize).sum::<usize>();
            if b == s {
                continue;
            }
            let sv = t2[b] - d2;
            let Moments { sums: acc, count } = &mut spread[b];
            *count += 1;
            for (j, pw) in [1.0, sv, sv * sv].into_iter().enumerate() {
                let sc = &mut acc.scalar[j];
                sc[0] += pw;
                sc[1] = mul_add(pw, d2, sc[1]);
                sc[2] = mul_add(pw, xn, sc[2]);
                for k in 0..D {
                    acc.x[j][k] = mul_add(pw, x[k], acc.x[j][k]);
                    acc.n[j][k] = mul_add(pw, n[k], acc.n[j][k]);
                }
            }
        }
    }

    /// The moments of bin b (`d² < upper = t_b²`) over its slot ranges, in `LANES`
    /// independent lanes that the compiler maps to vector registers. Two passes over the same
    /// ranges (the scalar and position moments, then the normal moments) keep every partial
    /// sum in a register. The last block of a range is padded with masked lanes.
    fn accumulate_bin(&self, ranges: &[SlotRange], p: &Vector<D>, upper: Real) -> LaneSums<D> {
        let mut acc = LaneSums::<D>::ZERO;
        let (scalar, x) = self.pass::<false>(ranges, p, upper);
        let (_, n) = self.pass::<true>(ranges, p, upper);
        acc.scalar = scalar;
        acc.x = x;
        acc.n = n;
        acc
    }

    /// One pass of [`MultiScale::accumulate_bin`]: `NORMALS = false` sums
    /// `s^j·(1, d², x·n)` and `s^j·x`; `NORMALS = true` sums `s^j·n` (in the second result).
    #[inline(never)]
    #[allow(clippy::type_complexity)]
    fn pass<const NORMALS: bool>(
        &self,
        ranges: &[SlotRange],
        p: &Vector<D>,
        upper: Real,
    ) -> ([[[Real; LANES]; 3]; 3], [[[Real; LANES]; D]; 3]) {
        let mut sc = [[[0.0; LANES]; 3]; 3];
        let mut vec = [[[0.0; LANES]; D]; 3];
        for r in ranges {
            let (start, end) = (r.start as usize, r.end as usize);
            let mut i = start;
            while i < end {
                let valid = (end - i).min(LANES);
                let mut x = [[0.0; LANES]; D];
                let mut n = [[0.0; LANES]; D];
                for k in 0..D {
                    if valid == LANES {
                        let ps: &[Real; LANES] =
                            self.soa.pos[k][i..i + LANES].try_into().expect("LANES slice");
                        let ns: &[Real; LANES] =
                            self.soa.nrm[k][i..i + LANES].try_into().expect("LANES slice");
                        for l in 0..LANES {
                            x[k][l] = ps[l] - p[k];
                            n[k][l] = ns[l];
                        }
                    } else {
                        for l in 0..valid {
                            x[k][l] = self.soa.pos[k][i + l] - p[k];
                            n[k][l] = self.soa.nrm[k][i + l];
                        }
                    }
                }
                let mut d2 = [0.0; LANES];
                for k in 0..D {
                    for l in 0..LANES {
                        d2[l] = mul_add(x[k][l], x[k][l], d2[l]);
                    }
                }
                let mut mask = [1.0; LANES];
                if valid < LANES {
                    for (l, m) in mask.iter_mut().enumerate() {
                        *m = (l < valid) as u8 as Real;
                    }
                }
                let mut pw = [[0.0; LANES]; 3];
                for l in 0..LANES {
                    let s = upper - d2[l];
                    pw[0][l] = mask[l];
                    pw[1][l] = mask[l] * s;
                    pw[2][l] = pw[1][l] * s;
                }
                if NORMALS {
                    for j in 0..3 {
                        for k in 0..D {
                            for l in 0..LANES {
                                vec[j][k][l] = mul_add(pw[j][l], n[k][l], vec[j][k][l]);
                            }
                        }
                    }
                } else {
                    let mut xn = [0.0; LANES];
                    for k in 0..D {
                        for l in 0..LANES {
                            xn[l] = mul_add(x[k][l], n[k][l], xn[l]);
                        }
                    }
                    for j in 0..3 {
                        for l in 0..LANES {
                            sc[j][0][l] += pw[j][l];
                            sc[j][1][l] = mul_add(pw[j][l], d2[l], sc[j][1][l]);
                            sc[j][2][l] = mul_add(pw[j][l], xn[l], sc[j][2][l]);
                        }
                        for k in 0..D {
                            for l in 0..LANES {
                                vec[j][k][l] = mul_add(pw[j][l], x[k][l], vec[j][k][l]);
                            }
                        }
                    }
                }
                i += LANES;
            }
        }
        (sc, vec)
    }
}

/// A run of tree slots listed for one bin.
type SlotRange = std::ops::Range<u32>;

/// The moments of one bin (see [`Moments`]) kept in `LANES` partial sums while a query runs.
#[derive(Clone, Copy, Debug)]
struct LaneSums<const D: usize> {
    scalar: [[[Real; LANES]; 3]; 3],
    x: [[[Real; LANES]; D]; 3],
    n: [[[Real; LANES]; D]; 3],
}

impl<const D: usize> LaneSums<D> {
    const ZERO: Self = LaneSums {
        scalar: [[[0.0; LANES]; 3]; 3],
        x: [[[0.0; LANES]; D]; 3],
        n: [[[0.0; LANES]; D]; 3],
    };

    /// The horizontal sum: the bin's moments.
    fn reduce(&self) -> Moments<D> {
        let mut m = BinMoments::ZERO;
        for j in 0..3 {
            for f in 0..3 {
                m.scalar[j][f] = self.scalar[j][f].iter().sum();
            }
            for k in 0..D {
                m.x[j][k] = self.x[j][k].iter().sum();
                m.n[j][k] = self.n[j][k].iter().sum();
            }
        }
        Moments { count: m.scalar[0][0].round() as u32, sums: m }
    }
}

/// The plain twin: an independent brute-force neighbourhood and fit per (point, scale).
pub fn evaluate_brute_force<const D: usize>(
    set: &PointSet<D>,
    p: &Vector<D>,
    scales: &[Real],
) -> Vec<Descriptor<D>> {
    scales
        .iter()
        .map(|&t| descriptor(&Sums::brute_force(&set.positions, &set.normals, p, t), t))
        .collect()
}
