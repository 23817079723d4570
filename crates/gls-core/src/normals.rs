//! Normal estimation for point sets read without normals (docs/GLS.md, "Inputs").
//!
//! Two steps, after Hoppe, DeRose, Duchamp, McDonald & Stuetzle, "Surface reconstruction from
//! unorganized points" (SIGGRAPH 1992):
//! 1. **PCA**: the normal of point i is the eigenvector of the smallest eigenvalue of the
//!    covariance `Σ (q_j − c)(q_j − c)ᵀ` of its `k` nearest points `q_j` (the point itself
//!    included) about their centroid `c`. Its sign is arbitrary at this stage.
//! 2. **Consistent orientation by minimum-spanning-tree propagation**: on the Riemannian graph,
//!    here the symmetrised kNN graph (edge i–j when j is among the k nearest of i or i among
//!    those of j), with weight `1 − |n_i · n_j|`, Prim's algorithm grows a minimum spanning tree
//!    from the point with the largest last coordinate (z in 3D, y in 2D), whose normal is turned
//!    towards +z (+y); each point added to the tree is flipped to agree with its parent
//!    (`n_parent · n_child ≥ 0`). Low weights first means the orientation travels across nearly
//!    parallel normals and reaches creases and thin parts last.
//!
//! When the kNN graph has several connected components (separate pieces of a scan), each
//! component is grown the same way from its own highest point. Hoppe also adds the Euclidean
//! MST's edges to the graph to connect everything; we do not: pieces that share no kNN edge
//! have no reliable relative orientation anyway.
//!
//! Failure modes, as in the original method: where the sampling is too sparse for the feature
//! size (two sheets closer than the k-th neighbour distance, e.g. thin fingers or ears), the kNN
//! graph bridges the sheets and orientation can flip a whole region; a neighbourhood of
//! coincident points has no defined normal and gets +z (+y), then the propagated sign.
//! Results are deterministic (ties broken by index), with or without the `parallel` feature.

use crate::kdtree::KdTree;
use crate::linalg::symmetric_eigen;
use crate::math::{dot, Real, Vector};
use crate::point_set::{PointSet, PointSetError};
use std::cmp::Reverse;
use std::collections::BinaryHeap;

/// The neighbourhood size used when the caller has no better value.
pub const DEFAULT_K: usize = 16;

/// Why normals could not be estimated.
#[derive(Clone, Debug, PartialEq)]
pub enum NormalError {
    Empty,
    NonFinite {
        index: usize,
    },
    /// `k` must be at least the dimension (D points span a hyperplane).
    KTooSmall {
        k: usize,
        dim: usize,
    },
}

impl std::fmt::Display for NormalError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            NormalError::Empty => write!(f, "no points to estimate normals for"),
            NormalError::NonFinite { index } => {
                write!(f, "point {index} has a NaN or infinite coordinate")
            }
            NormalError::KTooSmall { k, dim } => {
                write!(f, "k = {k} neighbours cannot define a normal in {dim}D (need k >= {dim})")
            }
        }
    }
}

impl std::error::Error for NormalError {}

/// Unit normals for `positions`: PCA over the `k` nearest points, then MST orientation.
pub fn estimate_normals<const D: usize>(
    positions: &[Vector<D>],
    k: usize,
) -> Result<Vec<Vector<D>>, NormalError> {
    check_input(positions, k)?;
    let tree = KdTree::build(positions);
    let (mut normals, neighbours, k_eff) = pca_normals(&tree, positions, k);
    orient_by_mst(positions, &mut normals, &neighbours, k_eff);
    Ok(normals)
}

/// A [`PointSet`] from positions alone, with normals from [`estimate_normals`].
pub fn with_estimated_normals<const D: usize>(
    positions: Vec<Vector<D>>,
    k: usize,
) -> Result<PointSet<D>, NormalError> {
    let normals = estimate_normals(&positions, k)?;
    PointSet::new(positions, normals).map_err(|e| match e {
        PointSetError::NonFinite { index } => NormalError::NonFinite { index },
        // Lengths match, the set is not empty and every normal is unit by construction.
        _ => NormalError::Empty,
    })
}

fn check_input<const D: usize>(positions: &[Vector<D>], k: usize) -> Result<(), NormalError> {
    if positions.is_empty() {
        return Err(NormalError::Empty);
    }
    if k < D {
        return Err(NormalError::KTooSmall { k, dim: D });
    }
    if let Some(index) = positions.iter().position(|p| p.iter().any(|v| !v.is_finite())) {
        return Err(NormalError::NonFinite { index });
    }
    Ok(())
}

/// Unoriented PCA normals and the kNN lists they came from: `neighbours[i * k_eff ..][..k_eff]`
/// are the `k_eff = min(k, n)` nearest points of i (i itself first), by increasing distance.
pub fn pca_normals<const D: usize>(
    tree: &KdTree<D>,
    positions: &[Vector<D>],
    k: usize,
) -> (Vec<Vector<D>>, Vec<u32>, usize) {
    let n = positions.len();
    let k_eff = k.min(n).max(1);
    let one = |i: usize| -> (Vector<D>, Vec<u32>) {
        let nb = tree.nearest_k(&positions[i], k_eff);
        let pts: Vec<Vector<D>> = nb.iter().map(|b| positions[b.index]).collect();
        let mut ids: Vec<u32> = nb.iter().map(|b| b.index as u32).collect();
        ids.resize(k_eff, i as u32);
        (pca_normal(&pts), ids)
    };
    #[cfg(feature = "parallel")]
    let per_point: Vec<(Vector<D>, Vec<u32>)> = {
        use rayon::prelude::*;
        (0..n).into_par_iter().map(one).collect()
    };
    #[cfg(not(feature = "parallel"))]
    let per_point: Vec<(Vector<D>, Vec<u32>)> = (0..n).map(one).collect();
    let mut normals = Vec::with_capacity(n);
    let mut neighbours = Vec::with_capacity(n * k_eff);
    for (nrm, ids) in per_point {
        normals.push(nrm);
        neighbours.extend_from_slice(&ids);
    }
    (normals, neighbours, k_eff)
}

/// The unit normal of the best-fit hyperplane of `points` (sign arbitrary): the eigenvector of
/// the smallest eigenvalue of their covariance. +last axis for a degenerate (zero) covariance.
pub fn pca_normal<const D: usize>(points: &[Vector<D>]) -> Vector<D> {
    let mut up = [0.0; D];
    up[D - 1] = 1.0;
    if points.is_empty() {
        return up;
    }
    let mut c = [0.0; D];
    for p in points {
        for k in 0..D {
            c[k] += p[k];
        }
    }
    for v in c.iter_mut() {
        *v /= points.len() as Real;
    }
    let mut a = [[0.0; D]; D];
    for p in points {
        for r in 0..D {
            let dr = p[r] - c[r];
            for s in 0..D {
                a[r][s] += dr * (p[s] - c[s]);
            }
        }
    }
    let trace: Real = (0..D).map(|k| a[k][k]).sum();
    if trace.is_nan() || trace <= 0.0 || trace.is_infinite() {
        return up;
    }
    let (values, vectors) = symmetric_eigen(a);
    let mut m = 0;
    for k in 1..D {
        if values[k] < values[m] {
            m = k;
        }
    }
    let mut nrm = [0.0; D];
    for r in 0..D {
        nrm[r] = vectors[r][m];
    }
    let l = dot(&nrm, &nrm).sqrt();
    if l > 0.0 && l.is_finite() {
        for v in nrm.iter_mut() {
            *v /= l;
        }
        nrm
    } else {
        up
    }
}

/// Orients `normals` consistently by MST propagation over the symmetrised kNN graph given by
/// `neighbours` (`k` entries per point, as returned by [`pca_normals`]). See the module docs.
pub fn orient_by_mst<const D: usize>(
    positions: &[Vector<D>],
    normals: &mut [Vector<D>],
    neighbours: &[u32],
    k: usize,
) {
    let n = positions.len();
    assert_eq!(normals.len(), n, "orient_by_mst: one normal per point");
    assert_eq!(neighbours.len(), n * k, "orient_by_mst: k neighbours per point");
    if n == 0 {
        return;
    }
    // Symmetrised adjacency in CSR form (duplicate edges are harmless for Prim).
    let mut degree = vec![0u32; n + 1];
    for i in 0..n {
        for &j in &neighbours[i * k..(i + 1) * k] {
            let j = j as usize;
            if j != i {
                degree[i] += 1;
                degree[j] += 1;
            }
        }
    }
    let mut start = vec![0usize; n + 1];
    for i in 0..n {
        start[i + 1] = start[i] + degree[i] as usize;
    }
    let mut fill = start.clone();
    let mut adj = vec![0u32; start[n]];
    for i in 0..n {
        for &j in &neighbours[i * k..(i + 1) * k] {
            let ju = j as usize;
            if ju != i {
                adj[fill[i]] = j;
                fill[i] += 1;
                adj[fill[ju]] = i as u32;
                fill[ju] += 1;
            }
        }
    }

    // Seeds: points by decreasing last coordinate (ties by index).
    let mut by_height: Vec<u32> = (0..n as u32).collect();
    by_height.sort_by(|&a, &b| {
        positions[b as usize][D - 1].total_cmp(&positions[a as usize][D - 1]).then(a.cmp(&b))
    });
    let mut in_tree = vec![false; n];
    let mut best = vec![Real::INFINITY; n];
    // Weights are in [0, 1]: their bit patterns order like the values.
    let mut heap: BinaryHeap<Reverse<(u64, u32, u32)>> = BinaryHeap::new();
    let weight = |a: &Vector<D>, b: &Vector<D>| -> Real { (1.0 - dot(a, b).abs()).max(0.0) };
    for &seed in &by_height {
        let seed = seed as usize;
        if in_tree[seed] {
            continue;
        }
        if normals[seed][D - 1] < 0.0 {
            for v in normals[seed].iter_mut() {
                *v = -*v;
            }
        }
        in_tree[seed] = true;
        let mut push_edges = |i: usize,
                              heap: &mut BinaryHeap<Reverse<(u64, u32, u32)>>,
                              in_tree: &[bool],
                              normals: &[Vector<D>]| {
            for &j in &adj[start[i]..start[i + 1]] {
                let ju = j as usize;
                if in_tree[ju] {
                    continue;
                }
                let w = weight(&normals[i], &normals[ju]);
                if w < best[ju] {
                    best[ju] = w;
                    heap.push(Reverse((w.to_bits(), j, i as u32)));
                }
            }
        };
        push_edges(seed, &mut heap, &in_tree, normals);
        while let Some(Reverse((_, node, parent))) = heap.pop() {
            let node = node as usize;
            if in_tree[node] {
                continue;
            }
            let p = normals[parent as usize];
            if dot(&p, &normals[node]) < 0.0 {
                for v in normals[node].iter_mut() {
                    *v = -*v;
                }
            }
            in_tree[node] = true;
            push_edges(node, &mut heap, &in_tree, normals);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn jacobi_diagonalises() {
        let a = [[4.0, 1.0, -2.0], [1.0, 2.0, 0.5], [-2.0, 0.5, 3.0]];
        let (l, v) = symmetric_eigen(a);
        for j in 0..3 {
            for r in 0..3 {
                let av: f64 = (0..3).map(|c| a[r][c] * v[c][j]).sum();
                assert!((av - l[j] * v[r][j]).abs() < 1e-12, "A v = λ v");
            }
            for m in 0..3 {
                let d: f64 = (0..3).map(|r| v[r][j] * v[r][m]).sum();
                assert!((d - if j == m { 1.0 } else { 0.0 }).abs() < 1e-12, "V orthonormal");
            }
        }
        let (l2, _) = symmetric_eigen([[2.0, 0.0], [0.0, 1.0]]);
        assert_eq!(l2, [2.0, 1.0]);
    }

    #[test]
    fn pca_of_a_tilted_plane_patch() {
        let nrm = [0.3, -0.4, (1.0f64 - 0.25).sqrt()];
        let u = [nrm[2], 0.0, -nrm[0]];
        let w = [
            nrm[1] * u[2] - nrm[2] * u[1],
            nrm[2] * u[0] - nrm[0] * u[2],
            nrm[0] * u[1] - nrm[1] * u[0],
        ];
        let pts: Vec<[f64; 3]> = (0..20)
            .map(|i| {
                let (a, b) = ((i % 5) as f64 * 0.1, (i / 5) as f64 * 0.13);
                [1.0 + a * u[0] + b * w[0], 2.0 + a * u[1] + b * w[1], a * u[2] + b * w[2]]
            })
            .collect();
        let l =
            (u.iter().map(|x| x * x).sum::<f64>() * w.iter().map(|x| x * x).sum::<f64>()).sqrt();
        assert!(l > 0.1);
        let e = pca_normal(&pts);
        assert!((dot(&e, &nrm).abs() - 1.0).abs() < 1e-10, "{e:?}");
    }

    #[test]
    fn errors() {
        assert_eq!(estimate_normals::<3>(&[], 16), Err(NormalError::Empty));
        assert_eq!(
            estimate_normals(&[[0.0, 0.0, 0.0]], 2),
            Err(NormalError::KTooSmall { k: 2, dim: 3 })
        );
        assert_eq!(
            estimate_normals(&[[0.0, 0.0, 0.0], [f64::NAN, 0.0, 0.0]], 16),
            Err(NormalError::NonFinite { index: 1 })
        );
        // One point: +z.
        assert_eq!(estimate_normals(&[[1.0, 2.0, 3.0]], 16).unwrap(), vec![[0.0, 0.0, 1.0]]);
    }
}
