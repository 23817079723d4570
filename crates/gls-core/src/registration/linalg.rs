//! Small dense linear algebra for registration: 3-vectors, 3×3 matrices, the symmetric
//! eigen-decomposition (cyclic Jacobi) and a pivoted linear solve.
//!
//! Everything is fixed-size and allocation-free so that it runs the same natively and in wasm.

pub type V3 = [f64; 3];
pub type M3 = [[f64; 3]; 3];

#[inline(always)]
pub fn dot(a: &V3, b: &V3) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}
#[inline(always)]
pub fn sub(a: &V3, b: &V3) -> V3 {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
#[inline(always)]
pub fn add(a: &V3, b: &V3) -> V3 {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}
#[inline(always)]
pub fn scale(a: &V3, s: f64) -> V3 {
    [a[0] * s, a[1] * s, a[2] * s]
}
#[inline(always)]
pub fn cross(a: &V3, b: &V3) -> V3 {
    [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
}
#[inline(always)]
pub fn norm2(a: &V3) -> f64 {
    dot(a, a)
}
#[inline(always)]
pub fn norm(a: &V3) -> f64 {
    dot(a, a).sqrt()
}
#[inline(always)]
pub fn dist2(a: &V3, b: &V3) -> f64 {
    let d = sub(a, b);
    dot(&d, &d)
}
/// `a / |a|`, or `None` for a zero or non-finite vector.
pub fn normalized(a: &V3) -> Option<V3> {
    let n = norm(a);
    if n > 0.0 && n.is_finite() {
        Some(scale(a, 1.0 / n))
    } else {
        None
    }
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

/// Eigen-decomposition of a symmetric `N×N` matrix by cyclic Jacobi rotations.
/// Returns the eigenvalues in decreasing order and the matching unit eigenvectors
/// (`vectors[k]` belongs to `values[k]`). Only the upper triangle is read.
pub fn sym_eigen<const N: usize>(m: &[[f64; N]; N]) -> ([f64; N], [[f64; N]; N]) {
    let mut a = *m;
    for i in 0..N {
        for j in 0..i {
            a[i][j] = a[j][i];
        }
    }
    let mut v = [[0.0; N]; N]; // columns are eigenvectors
    for (i, row) in v.iter_mut().enumerate() {
        row[i] = 1.0;
    }
    let scale_ref: f64 = a.iter().flat_map(|r| r.iter()).map(|x| x * x).sum::<f64>().sqrt();
    if scale_ref == 0.0 || !scale_ref.is_finite() {
        let mut vals = [0.0; N];
        for (i, val) in vals.iter_mut().enumerate() {
            *val = if scale_ref.is_finite() { 0.0 } else { a[i][i] };
        }
        let mut vecs = [[0.0; N]; N];
        for (i, row) in vecs.iter_mut().enumerate() {
            row[i] = 1.0;
        }
        return (vals, vecs);
    }
    for _sweep in 0..64 {
        let mut off = 0.0;
        for i in 0..N {
            for j in (i + 1)..N {
                off += a[i][j] * a[i][j];
            }
        }
        if off.sqrt() <= 1e-15 * scale_ref {
            break;
        }
        for p in 0..N {
            for q in (p + 1)..N {
                let apq = a[p][q];
                if apq.abs() <= 1e-300 {
                    continue;
                }
                let theta = (a[q][q] - a[p][p]) / (2.0 * apq);
                let t = theta.signum() / (theta.abs() + (theta * theta + 1.0).sqrt());
                let t = if theta == 0.0 { 1.0 } else { t };
                let c = 1.0 / (t * t + 1.0).sqrt();
                let s = t * c;
                for k in 0..N {
                    let akp = a[k][p];
                    let akq = a[k][q];
                    a[k][p] = c * akp - s * akq;
                    a[k][q] = s * akp + c * akq;
                }
                for k in 0..N {
                    let apk = a[p][k];
                    let aqk = a[q][k];
                    a[p][k] = c * apk - s * aqk;
                    a[q][k] = s * apk + c * aqk;
                }
                for row in v.iter_mut() {
                    let vkp = row[p];
                    let vkq = row[q];
                    row[p] = c * vkp - s * vkq;
                    row[q] = s * vkp + c * vkq;
                }
            }
        }
    }
    let mut order: [usize; N] = [0; N];
    for (i, o) in order.iter_mut().enumerate() {
        *o = i;
    }
    order.sort_by(|&i, &j| a[j][j].partial_cmp(&a[i][i]).unwrap_or(std::cmp::Ordering::Equal));
    let mut vals = [0.0; N];
    let mut vecs = [[0.0; N]; N];
    for (k, &i) in order.iter().enumerate() {
        vals[k] = a[i][i];
        for r in 0..N {
            vecs[k][r] = v[r][i];
        }
    }
    (vals, vecs)
}

/// Solves `m x = b` by Gaussian elimination with partial pivoting; `None` when `m` is
/// singular to working precision (a pivot below `1e-14` times the largest entry).
pub fn solve<const N: usize>(m: &[[f64; N]; N], b: &[f64; N]) -> Option<[f64; N]> {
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
        let m = [[4.0, 1.0, -2.0, 0.5], [1.0, 3.0, 0.0, 1.0], [-2.0, 0.0, 1.0, 0.3], [0.5, 1.0, 0.3, -2.0]];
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
