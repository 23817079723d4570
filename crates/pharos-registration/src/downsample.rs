//! Downsampling a fragment for matching: a voxel grid sized so that about `max_points` cells
//! are occupied, one point kept per cell (the one nearest the cell centre). Deterministic,
//! spatially even (unlike a random subset), and it keeps the caller's indices so normals and
//! any per-point data follow.

use gls_core::linalg::{distance_squared, V3};
use std::collections::HashMap;

/// Indices (increasing) of at most about `max_points` points spread evenly over `points`
/// (all of them when there are not more than `max_points`).
pub fn voxel_downsample(points: &[V3], max_points: usize) -> Vec<usize> {
    let n = points.len();
    if n <= max_points || max_points == 0 {
        return (0..n).collect();
    }
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    for p in points {
        for k in 0..3 {
            lo[k] = lo[k].min(p[k]);
            hi[k] = hi[k].max(p[k]);
        }
    }
    let diag = distance_squared(&lo, &hi).sqrt().max(1e-300);
    // surfaces: occupied cells ≈ area / h²; bracket h and bisect on the occupied count.
    let mut h_lo = diag * 1e-6;
    let mut h_hi = diag;
    let mut h = diag / (max_points as f64).sqrt();
    let mut best: Option<(f64, usize)> = None;
    for _ in 0..24 {
        let c = count_cells(points, &lo, h);
        if c <= max_points {
            if best.is_none_or(|(_, bc)| c > bc) {
                best = Some((h, c));
            }
            if c as f64 >= 0.97 * max_points as f64 {
                break;
            }
            h_hi = h;
        } else {
            h_lo = h;
        }
        h = (h_lo * h_hi).sqrt();
    }
    let h = best.map_or(h_hi, |b| b.0);
    let inv = 1.0 / h;
    let mut cells: HashMap<(i64, i64, i64), (usize, f64)> = HashMap::with_capacity(max_points * 2);
    for (i, p) in points.iter().enumerate() {
        let key = cell_of(p, &lo, inv);
        let centre = [
            lo[0] + (key.0 as f64 + 0.5) * h,
            lo[1] + (key.1 as f64 + 0.5) * h,
            lo[2] + (key.2 as f64 + 0.5) * h,
        ];
        let d = distance_squared(p, &centre);
        let e = cells.entry(key).or_insert((i, d));
        if d < e.1 || (d == e.1 && i < e.0) {
            *e = (i, d);
        }
    }
    let mut out: Vec<usize> = cells.values().map(|v| v.0).collect();
    out.sort_unstable();
    out
}

#[inline(always)]
fn cell_of(p: &V3, lo: &V3, inv: f64) -> (i64, i64, i64) {
    (
        ((p[0] - lo[0]) * inv).floor() as i64,
        ((p[1] - lo[1]) * inv).floor() as i64,
        ((p[2] - lo[2]) * inv).floor() as i64,
    )
}

fn count_cells(points: &[V3], lo: &V3, h: f64) -> usize {
    let inv = 1.0 / h;
    let mut keys: Vec<(i64, i64, i64)> = points.iter().map(|p| cell_of(p, lo, inv)).collect();
    keys.sort_unstable();
    keys.dedup();
    keys.len()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keeps_all_when_small_and_about_the_target_when_large() {
        let pts: Vec<V3> = (0..40000)
            .map(|i| {
                [(i % 200) as f64 * 0.1, (i / 200) as f64 * 0.1, ((i * 7919) % 13) as f64 * 1e-3]
            })
            .collect();
        assert_eq!(voxel_downsample(&pts[..100], 1000).len(), 100);
        let k = voxel_downsample(&pts, 5000);
        assert!(k.len() <= 5000 && k.len() > 3500, "{}", k.len());
        assert!(k.windows(2).all(|w| w[0] < w[1]));
    }
}
