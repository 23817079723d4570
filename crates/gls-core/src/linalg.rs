//! The small dense linear algebra of Pharos: 3-vectors and 3×3 matrices (the vector helpers
//! are those of [`crate::math`] at `D = 3`), the symmetric eigen-decomposition by cyclic Jacobi
//! rotations (the one solver, used by normal estimation and by registration) and a pivoted
//! linear solve.
//!
//! Everything is fixed-size and allocation-free so that it runs the same natively and in wasm.

pub use crate::math::{add, distance_squared, dot, norm, normalized, scale, sub};
use crate::math::{Real, Vector};

pub type V3 = Vector<3>;
pub type M3 = [[Real; 3]; 3];

/// `a × b`.
#[inline(always)]
pub fn cross(a: &V3, b: &V3) -> V3 {
    [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
}
#[inline(always)]
pub fn mat_vec(m: &M3, v: &V3) -> V3 {
    [dot(&m[0], v), dot(&m[1], v), dot(&m[2], v)]
}
/// `mᵀ v`.
#[inline(always)]
pub fn mat_t_vec(m: &M3, v: &V3) -> V3 {
    [
        m[0][0] * v[0] + m[1][0] * v[1] + m[2][0] * v[2],
        m[0][1] * v[0] + m[1][1] * v[1] + m[2][1] * v[2],
        m[0][2] * v[0] + m[1][2] * v[1] + m[2][2] * v[2],
    ]
}
pub fn mat_mul(a: &M3, b: &M3) -> M3 {
    let mut r = [[0.0; 3]; 3];
    for i in 0..3 {
        for j in 0..3 {
            r[i][j] = a[i][0] * b[0][j] + a[i][1] * b[1][j] + a[i][2] * b[2][j];
        }
    }
    r
}
pub fn transpose(a: &M3) -> M3 {
    let mut r = [[0.0; 3]; 3];
    for i in 0..3 {
        for j in 0..3 {
            r[i][j] = a[j][i];
        }
    }
    r
}

/// Eigen-decomposition of a symmetric matrix by cyclic Jacobi rotations:
/// `(eigenvalues, V)` with eigenvector j in column j of V (`A V = V diag(λ)`).
pub fn symmetric_eigen<const D: usize>(mut a: [[Real; D]; D]) -> ([Real; D], [[Real; D]; D]) {
    let mut v = [[0.0; D]; D];
    for k in 0..D {
        v[k][k] = 1.0;
    }
    let scale: Real = a.iter().flatten().map(|x| x * x).sum::<Real>();
    for _sweep in 0..64 {
        let mut off = 0.0;
        for p in 0..D {
            for q in p + 1..D {
                off += a[p][q] * a[p][q];
            }
        }
        if off <= scale * 1e-32 || off == 0.0 {
            break;
        }
        for p in 0..D {
            for q in p + 1..D {
                if a[p][q] == 0.0 {
                    continue;
                }
                // Rotation J (J_pp = J_qq = c, J_pq = s, J_qp = -s) that zeroes a[p][q] in JᵀAJ.
                let theta = (a[q][q] - a[p][p]) / (2.0 * a[p][q]);
                let t = if theta.is_finite() {
                    theta.signum() / (theta.abs() + (theta * theta + 1.0).sqrt())
                } else {
                    0.0
                };
                let c = 1.0 / (t * t + 1.0).sqrt();
                let s = t * c;
                for k in 0..D {
                    let (akp, akq) = (a[k][p], a[k][q]);
                    a[k][p] = c * akp - s * akq;
                    a[k][q] = s * akp + c * akq;
                }
                for k in 0..D {
                    let (apk, aqk) = (a[p][k], a[q][k]);
                    a[p][k] = c * apk - s * aqk;
                    a[q][k] = s * apk + c * aqk;
                }
                for k in 0..D {
                    let (vkp, vkq) = (v[k][p], v[k][q]);
                    v[k][p] = c * vkp - s * vkq;
                    v[k][q] = s * vkp + c * vkq;
                }
            }
        }
    }
    let mut values = [0.0; D];
    for k in 0..D {
        values[k] = a[k][k];
    }
    (values, v)
}

/// [`symmetric_eigen`] of the symmetric matrix whose upper triangle is that of `m`, sorted:
/// the eigenvalues in decreasing order and the matching unit eigenvectors (`vectors[k]`
/// belongs to `values[k]`). A zero matrix gives zeros and the identity; a non-finite one its
/// diagonal and the identity.
pub fn sym_eigen<const N: usize>(m: &[[Real; N]; N]) -> ([Real; N], [[Real; N]; N]) {
    let mut a = *m;
    for i in 0..N {
        for j in 0..i {
            a[i][j] = a[j][i];
        }
    }
    let scale_ref: Real = a.iter().flat_map(|r| r.iter()).map(|x| x * x).sum::<Real>().sqrt();
    if scale_ref == 0.0 || !scale_ref.is_finite() {
        let vals = std::array::from_fn(|i| if scale_ref.is_finite() { 0.0 } else { a[i][i] });
        let vecs = std::array::from_fn(|i| std::array::from_fn(|j| if i == j { 1.0 } else { 0.0 }));
        return (vals, vecs);
    }
    let (values, v) = symmetric_eigen(a);
    let mut order: [usize; N] = std::array::from_fn(|i| i);
    order.sort_by(|&i, &j| values[j].partial_cmp(&values[i]).unwrap_or(std::cmp::Ordering::Equal));
    let vals = std::array::from_fn(|k| values[order[k]]);
    let vecs = std::array::from_fn(|k| std::array::from_fn(|r| v[r][order[k]]));
    (vals, vecs)
}

/// Solves `m x = b` by Gaussian elimination with partial pivoting; `None` when `m` is
/// singular to working precision (a pivot below `1e-14` times the largest entry).
pub fn solve<const N: usize>(m: &[[Real; N]; N], b: &[Real; N]) -> Option<[Real; N]> {
    let mut a = *m;
    let mut x = *b;
    let big = a.iter().flat_map(|r| r.iter()).fold(0.0f64, |s, v| s.max(v.abs()));
    if big == 0.0 || !big.is_finite() {
        return None;
    }
    for col in 0..N {
        let mut piv = col;
        for r in (col + 1)..N {
            if a[r][col].abs() > a[piv][col].abs() {
                piv = r;
            }
        }
        if a[piv][col].abs() <= 1e-14 * big {
            return None;
        }
        a.swap(col, piv);
        x.swap(col, piv);
        for r in (col + 1)..N {
            let f = a[r][col] / a[col][col];
            if f != 0.0 {
                for c in col..N {
                    a[r][c] -= f * a[col][c];
                }
                x[r] -= f * x[col];
            }
        }
    }
    for col in (0..N).rev() {
        let mut s = x[col];
        for c in (col + 1)..N {
            s -= a[col][c] * x[c];
        }
        x[col] = s / a[col][col];
    }
    if x.iter().all(|v| v.is_finite()) {
        Some(x)
    } else {
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn jacobi_reconstructs_a_symmetric_matrix() {
        let m = [
            [4.0, 1.0, -2.0, 0.5],
            [1.0, 3.0, 0.0, 1.0],
            [-2.0, 0.0, 1.0, 0.3],
            [0.5, 1.0, 0.3, -2.0],
        ];
        let (vals, vecs) = sym_eigen(&m);
        for k in 0..3 {
            assert!(vals[k] >= vals[k + 1]);
        }
        for (k, v) in vecs.iter().enumerate() {
            for i in 0..4 {
                let mv: f64 = (0..4).map(|j| m[i][j] * v[j]).sum();
                assert!((mv - vals[k] * v[i]).abs() < 1e-10);
            }
        }
    }

    #[test]
    fn solve_matches_and_reports_singular() {
        let m = [[2.0, 1.0, 0.0], [1.0, 3.0, 1.0], [0.0, 1.0, 4.0]];
        let x = solve(&m, &[1.0, 2.0, 3.0]).unwrap();
        for i in 0..3 {
            let r: f64 = (0..3).map(|j| m[i][j] * x[j]).sum();
            assert!((r - [1.0, 2.0, 3.0][i]).abs() < 1e-12);
        }
        assert!(solve(&[[1.0, 2.0], [2.0, 4.0]], &[1.0, 1.0]).is_none());
    }
}
