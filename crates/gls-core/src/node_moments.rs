//! Exact far field of kd-tree nodes: a node's polynomial moments, taken once at build time,
//! give the bin moments of the multi-scale driver ([`crate::multiscale`]) for any query position
//! without visiting the node's points.
//!
//! Why it is exact: for a node whose points all lie in one bin b (`t_{b−1} ≤ d < t_b`), the
//! driver needs `Σ s^j·f` for j = 0..2 with `s = t_b² − d²` and the features
//! `f = (1, d², x·n, x, n)` (and `Σ s³` for the `d²` feature). Writing each point as
//! `q = c + y` about the node's centre c, and `u = c − p` for the query p, `x = y + u` and
//!
//! `s = c₀ − 2ℓ − ρ`, with `c₀ = t_b² − |u|²`, `ℓ = u·y`, `ρ = |y|²`,
//!
//! so `s^j = Σ_{a+b+e=j} j!/(a! b! e!) (−2)^a (−1)^b c₀^e ℓ^a ρ^b`, and every sum above is a
//! combination of `Σ ℓ^a ρ^b·g` for a + b ≤ 3 and g ∈ {1, y, n, y·n}. Those are the node's
//! tensor moments `Σ ρ^b y⊗…⊗y ⊗ g` (kept at build time, at most third order) contracted a
//! times with u:
//!
//! - `Σ s^j = Σ coef·c₀^e L[a][b]`, `Σ s^j d² = t_b² Σ s^j − Σ s^{j+1}`,
//! - `Σ s^j x = Σ coef·c₀^e LY[a][b] + u Σ s^j`, with `LY[a][b] = Σ ℓ^a ρ^b y` (and
//!   `L[a+1][b] = u·LY[a][b]`),
//! - `Σ s^j n = Σ coef·c₀^e LN[a][b]`, `Σ s^j x·n = Σ coef·c₀^e LG[a][b] + u·Σ s^j n`.
//!
//! These are the same sums as point by point up to rounding: the moments are taken about the
//! node's centre (|y| ≤ the node's half-diagonal), so no term is much larger than the node's
//! own contribution, and s is expanded about `c₀` (not `t_b² − d²` from an expanded `d²`), so a
//! node near the edge of its ball keeps the precision of the point-by-point path.
//! The tests hold the driver to its brute-force twin and to Ponca with node moments in use.
//!
//! Cost: about 300 multiply-adds per (query, node) in 3D, against about 60 per point for the
//! point-by-point lanes, so only nodes of at least [`MIN_POINTS`] points keep moments.

use crate::kdtree::KdTree;
use crate::math::{Real, Vector};

/// Nodes with fewer points are summed point by point.
pub const MIN_POINTS: usize = 48;

/// The tensor moments of one node about its centre c (`y = q − c`, `ρ = |y|²`, `g = y·n`).
#[derive(Clone, Copy, Debug)]
struct Tensors<const D: usize> {
    centre: Vector<D>,
    count: u32,
    /// `p[b] = Σ ρ^b` (b ≤ 3).
    p: [Real; 4],
    /// `y1[b] = Σ ρ^b y` (b ≤ 2).
    y1: [[Real; D]; 3],
    /// `y2[b] = Σ ρ^b y⊗y` (b ≤ 1).
    y2: [[[Real; D]; D]; 2],
    /// `y3 = Σ y⊗y⊗y`.
    y3: [[[Real; D]; D]; D],
    /// `n0[b] = Σ ρ^b n` (b ≤ 2).
    n0: [[Real; D]; 3],
    /// `n1[b][k] = Σ ρ^b y_k n` (b ≤ 1).
    n1: [[[Real; D]; D]; 2],
    /// `n2[k][l] = Σ y_k y_l n`.
    n2: [[[Real; D]; D]; D],
    /// `g0[b] = Σ ρ^b g` (b ≤ 2).
    g0: [Real; 3],
    /// `g1[b] = Σ ρ^b y g` (b ≤ 1).
    g1: [[Real; D]; 2],
    /// `g2 = Σ y⊗y g`.
    g2: [[Real; D]; D],
}

impl<const D: usize> Tensors<D> {
    fn of(centre: Vector<D>, positions: &[Vector<D>], normals: &[Vector<D>]) -> Self {
        let mut t = Tensors {
            centre,
            count: positions.len() as u32,
            p: [0.0; 4],
            y1: [[0.0; D]; 3],
            y2: [[[0.0; D]; D]; 2],
            y3: [[[0.0; D]; D]; D],
            n0: [[0.0; D]; 3],
            n1: [[[0.0; D]; D]; 2],
            n2: [[[0.0; D]; D]; D],
            g0: [0.0; 3],
            g1: [[0.0; D]; 2],
            g2: [[0.0; D]; D],
        };
        for (q, n) in positions.iter().zip(normals) {
            let y: Vector<D> = std::array::from_fn(|k| q[k] - centre[k]);
            let rho: Real = y.iter().map(|v| v * v).sum();
            let g: Real = (0..D).map(|k| y[k] * n[k]).sum();
            let rb = [1.0, rho, rho * rho, rho * rho * rho];
            for b in 0..4 {
                t.p[b] += rb[b];
            }
            for b in 0..3 {
                t.g0[b] += rb[b] * g;
                for k in 0..D {
                    t.y1[b][k] += rb[b] * y[k];
                    t.n0[b][k] += rb[b] * n[k];
                }
            }
            for k in 0..D {
                for b in 0..2 {
                    t.g1[b][k] += rb[b] * y[k] * g;
                }
                for l in 0..D {
                    let ykl = y[k] * y[l];
                    t.g2[k][l] += ykl * g;
                    for b in 0..2 {
                        t.y2[b][k][l] += rb[b] * ykl;
                        t.n1[b][k][l] += rb[b] * y[k] * n[l];
                    }
                    for m in 0..D {
                        t.y3[k][l][m] += ykl * y[m];
                        t.n2[k][l][m] += ykl * n[m];
                    }
                }
            }
        }
        t
    }
}

/// `s^j` for j = 0..3 as `Σ coef·c₀^e ℓ^a ρ^b`: per j the (a, b, e, coef) terms.
const POWERS: [&[(usize, usize, i32, Real)]; 4] = [
    &[(0, 0, 0, 1.0)],
    &[(0, 0, 1, 1.0), (1, 0, 0, -2.0), (0, 1, 0, -1.0)],
    &[
        (0, 0, 2, 1.0),
        (1, 0, 1, -4.0),
        (0, 1, 1, -2.0),
        (2, 0, 0, 4.0),
        (1, 1, 0, 4.0),
        (0, 2, 0, 1.0),
    ],
    &[
        (0, 0, 3, 1.0),
        (1, 0, 2, -6.0),
        (0, 1, 2, -3.0),
        (2, 0, 1, 12.0),
        (1, 1, 1, 12.0),
        (0, 2, 1, 3.0),
        (3, 0, 0, -8.0),
        (2, 1, 0, -12.0),
        (1, 2, 0, -6.0),
        (0, 3, 0, -1.0),
    ],
];

/// The moments of the kd-tree's larger nodes, and the evaluation of one node's bin moments.
#[derive(Clone, Debug)]
pub struct NodeMoments<const D: usize> {
    /// `slot[node]` = index into `tensors`, or `u32::MAX` for a node without moments.
    slot: Vec<u32>,
    tensors: Vec<Tensors<D>>,
}

/// One bin's moments from nodes taken whole: `scalar[j] = Σ s^j (1, d², x·n)`,
/// `x[j] = Σ s^j x`, `n[j] = Σ s^j n` (j = 0..2), in the query's frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BinMoments<const D: usize> {
    pub scalar: [[Real; 3]; 3],
    pub x: [[Real; D]; 3],
    pub n: [[Real; D]; 3],
}

impl<const D: usize> BinMoments<D> {
    pub const ZERO: Self = BinMoments { scalar: [[0.0; 3]; 3], x: [[0.0; D]; 3], n: [[0.0; D]; 3] };

    /// Adds another set's moments (same bin, same query).
    pub fn add(&mut self, o: &Self) {
        for j in 0..3 {
            for f in 0..3 {
                self.scalar[j][f] += o.scalar[j][f];
            }
            for k in 0..D {
                self.x[j][k] += o.x[j][k];
                self.n[j][k] += o.n[j][k];
            }
        }
    }
}

impl<const D: usize> NodeMoments<D> {
    /// Moments of every node of `tree` with at least [`MIN_POINTS`] points; `normals` in tree
    /// order. Multi-threaded with the `parallel` feature.
    pub fn new(tree: &KdTree<D>, normals: &[Vector<D>]) -> Self {
        let mut slot = vec![u32::MAX; tree.nodes.len()];
        let mut kept = Vec::new();
        for (i, node) in tree.nodes.iter().enumerate() {
            if (node.end - node.start) as usize >= MIN_POINTS {
                slot[i] = kept.len() as u32;
                kept.push(i);
            }
        }
        let one = |&i: &usize| {
            let nd = &tree.nodes[i];
            let centre = std::array::from_fn(|k| 0.5 * (nd.lo[k] + nd.hi[k]));
            let r = nd.start as usize..nd.end as usize;
            Tensors::of(centre, &tree.positions[r.clone()], &normals[r])
        };
        #[cfg(feature = "parallel")]
        let tensors = {
            use rayon::prelude::*;
            kept.par_iter().map(one).collect()
        };
        #[cfg(not(feature = "parallel"))]
        let tensors = kept.iter().map(one).collect();
        NodeMoments { slot, tensors }
    }

    /// Whether `node` (an index into the tree's nodes) has moments.
    #[inline]
    pub fn has(&self, node: usize) -> bool {
        self.slot[node] != u32::MAX
    }

    /// Bytes held by the moments.
    pub fn bytes(&self) -> usize {
        self.tensors.len() * std::mem::size_of::<Tensors<D>>() + self.slot.len() * 4
    }

    /// Adds to `acc` node `node`'s bin moments for the query `p` and the bin's upper edge
    /// `tb2 = t_b²` (every point of the node in the bin); returns the node's point count.
    pub fn add_bin(&self, node: usize, p: &Vector<D>, tb2: Real, acc: &mut BinMoments<D>) -> u32 {
        let t = &self.tensors[self.slot[node] as usize];
        let u: Vector<D> = std::array::from_fn(|k| t.centre[k] - p[k]);
        let dot = |a: &Vector<D>, b: &Vector<D>| -> Real { (0..D).map(|k| a[k] * b[k]).sum() };
        let mat_u = |m: &[[Real; D]; D]| -> Vector<D> { std::array::from_fn(|k| dot(&m[k], &u)) };
        let c0 = tb2 - dot(&u, &u);
        // LY[a][b] = Σ ℓ^a ρ^b y for a + b ≤ 2; L[a][b] = Σ ℓ^a ρ^b for a + b ≤ 3.
        let y3u: [[Real; D]; D] = std::array::from_fn(|k| mat_u(&t.y3[k]));
        let ly = [
            [t.y1[0], t.y1[1], t.y1[2]],
            [mat_u(&t.y2[0]), mat_u(&t.y2[1]), [0.0; D]],
            [mat_u(&y3u), [0.0; D], [0.0; D]],
        ];
        let mut l = [[0.0; 4]; 4];
        for b in 0..4 {
            l[0][b] = t.p[b];
        }
        for a in 0..3 {
            for b in 0..3 - a {
                l[a + 1][b] = dot(&u, &ly[a][b]);
            }
        }
        // LN[a][b] = Σ ℓ^a ρ^b n and LG[a][b] = Σ ℓ^a ρ^b (y·n) for a + b ≤ 2.
        let u_t = |m: &[[Real; D]; D]| -> Vector<D> {
            std::array::from_fn(|c| (0..D).map(|k| u[k] * m[k][c]).sum())
        };
        let n2u: [[Real; D]; D] = std::array::from_fn(|k| u_t(&t.n2[k]));
        let ln = [
            [t.n0[0], t.n0[1], t.n0[2]],
            [u_t(&t.n1[0]), u_t(&t.n1[1]), [0.0; D]],
            [u_t(&n2u), [0.0; D], [0.0; D]],
        ];
        let lg = [
            [t.g0[0], t.g0[1], t.g0[2]],
            [dot(&u, &t.g1[0]), dot(&u, &t.g1[1]), 0.0],
            [dot(&u, &mat_u(&t.g2)), 0.0, 0.0],
        ];
        let c0p = [1.0, c0, c0 * c0, c0 * c0 * c0];
        let mut sum_s = [0.0; 4];
        for (j, terms) in POWERS.iter().enumerate() {
            let (mut ss, mut sy, mut sn, mut sg) = (0.0, [0.0; D], [0.0; D], 0.0);
            for &(a, b, e, coef) in terms.iter() {
                let f = coef * c0p[e as usize];
                ss += f * l[a][b];
                if j < 3 {
                    for k in 0..D {
                        sy[k] += f * ly[a][b][k];
                        sn[k] += f * ln[a][b][k];
                    }
                    sg += f * lg[a][b];
                }
            }
            sum_s[j] = ss;
            if j < 3 {
                acc.scalar[j][2] += sg + dot(&u, &sn);
                for k in 0..D {
                    acc.x[j][k] += sy[k] + u[k] * ss;
                    acc.n[j][k] += sn[k];
                }
            }
        }
        for j in 0..3 {
            acc.scalar[j][0] += sum_s[j];
            acc.scalar[j][1] += tb2 * sum_s[j] - sum_s[j + 1];
        }
        t.count
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::SplitMix64;

    /// The plain twin: a node's bin moments point by point.
    fn point_by_point<const D: usize>(
        pos: &[Vector<D>],
        nrm: &[Vector<D>],
        p: &Vector<D>,
        tb2: Real,
    ) -> BinMoments<D> {
        let mut m = BinMoments::ZERO;
        for (q, n) in pos.iter().zip(nrm) {
            let x: Vector<D> = std::array::from_fn(|k| q[k] - p[k]);
            let d2: Real = x.iter().map(|v| v * v).sum();
            let xn: Real = (0..D).map(|k| x[k] * n[k]).sum();
            let s = tb2 - d2;
            for (j, sj) in [1.0, s, s * s].into_iter().enumerate() {
                m.scalar[j][0] += sj;
                m.scalar[j][1] += sj * d2;
                m.scalar[j][2] += sj * xn;
                for k in 0..D {
                    m.x[j][k] += sj * x[k];
                    m.n[j][k] += sj * n[k];
                }
            }
        }
        m
    }

    fn check<const D: usize>(seed: u64) {
        let mut rng = SplitMix64::new(seed);
        let pos: Vec<Vector<D>> =
            (0..4000).map(|_| std::array::from_fn(|_| rng.next_f64() * 2.0 - 1.0)).collect();
        let nrm: Vec<Vector<D>> = (0..4000)
            .map(|_| {
                let v: Vector<D> = std::array::from_fn(|_| rng.next_f64() - 0.5);
                let l = v.iter().map(|a| a * a).sum::<Real>().sqrt();
                std::array::from_fn(|k| v[k] / l)
            })
            .collect();
        let tree = KdTree::build_with_leaf_size(&pos, 16);
        let normals: Vec<Vector<D>> = tree.order.iter().map(|&i| nrm[i as usize]).collect();
        let nm = NodeMoments::new(&tree, &normals);
        let mut tested = 0;
        for (id, node) in tree.nodes.iter().enumerate() {
            if !nm.has(id) {
                assert!(((node.end - node.start) as usize) < MIN_POINTS);
                continue;
            }
            let p: Vector<D> = std::array::from_fn(|_| rng.next_f64() * 6.0 - 3.0);
            let dmax2 = node.max_distance_squared(&p);
            // The ball's edge just beyond the node (s → 0 at the far corner) and well beyond.
            for tb2 in [dmax2 * (1.0 + 1e-9), dmax2 * 1.3 + 0.5] {
                let r = node.start as usize..node.end as usize;
                let want = point_by_point(&tree.positions[r.clone()], &normals[r], &p, tb2);
                let mut got = BinMoments::ZERO;
                let count = nm.add_bin(id, &p, tb2, &mut got);
                assert_eq!(count, node.end - node.start);
                // Each sum against the sum of the magnitudes of its terms.
                let scale = |j: usize| (node.end - node.start) as Real * tb2.powi(j as i32 + 1);
                for j in 0..3 {
                    for f in 0..3 {
                        let e = (got.scalar[j][f] - want.scalar[j][f]).abs() / scale(j);
                        assert!(e < 1e-12, "node {id} j {j} f {f}: {e:e}");
                    }
                    for k in 0..D {
                        assert!((got.x[j][k] - want.x[j][k]).abs() / scale(j) < 1e-12);
                        assert!((got.n[j][k] - want.n[j][k]).abs() / scale(j) < 1e-12);
                    }
                }
                tested += 1;
            }
        }
        assert!(tested > 100, "{tested} nodes with moments");
    }

    #[test]
    fn node_moments_equal_point_by_point_sums_in_3d_and_2d() {
        check::<3>(5);
        check::<2>(6);
    }
}
