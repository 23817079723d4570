//! GLS-assisted matching (issue 14 item 4, the thesis's future work on descriptor-aided
//! matching): each matching point's GLS curvature `t·κ` at a few scales, and a pair weight
//! from the dissimilarity of the two points' local shapes, so that the ICP trusts less the
//! pairs whose neighbourhoods cannot be the two sides of one break.
//!
//! # What is computed
//! For a fragment's finest level (all its matching points, outward unit normals), the GLS fit
//! ([`gls_core::multiscale`], GLS.md) at the scales `t_k` gives the signed curvature `κ_k`
//! (> 0 where the normals diverge). Two sides of one break, in contact, are the same surface
//! seen from opposite sides: a bump of A is a dent of B, so `κ_A = −κ_B` there. A pair (j of A,
//! i of B) gets the dissimilarity
//!
//! `D = (1/K) Σ_k (t_k κ_A,k(j) + t_k κ_B,k(i))²`
//!
//! (dimensionless: `t κ` is the angle the normal turns over the neighbourhood) and the weight
//! factor `exp(−D / (2σ²))`, multiplied into the thesis's `B(d, c, α)`. A point whose fit is
//! undefined (too few neighbours) gives no information: factor 1.
//!
//! # What it was meant to help with, and why it does not (measured: off by default)
//! Chips and erosion leave surfaces on one side with no counterpart (a chip's spherical bite,
//! tκ ≈ t / its radius) that still lie within `d_T` of the other side's break: their pairs pull
//! B towards them, and their curvature disagrees with the intact side's. But at the scales the
//! ICP works at (`d_T` and `2 d_T`, chosen because smaller ones see the scan's noise) the
//! neighbourhoods of break points reach the break's rim, and a rim is a convex edge on *both*
//! pieces: there `κ_A ≈ +κ_B`, not `−κ_B`. At the known solutions of the ladder's cases the mean
//! `D` of the contact pairs is larger than that of random pairs (thin walls most: on a sherd the
//! whole break is rim), so the factor down-weights right pairs (BENCHMARKS.md "GLS-assisted pair
//! weights"). `pharos align --shape-sigma σ` turns it on for experiments; `σ = 0`, the default,
//! leaves it out.
//!
//! The tables are computed at the pair's scales on first use and kept with the fragment
//! ([`crate::fragment::Fragment::shape_at`]): the app aligns the same two fragments again at
//! every changed tap.

use crate::fragment::Level;
use gls_core::multiscale::MultiScale;
use gls_core::point_set::PointSet;

/// `t·κ` of every matching point of a fragment at a few scales.
#[derive(Clone, Debug, PartialEq)]
pub struct ShapeTable {
    /// The scales `t_k` (units of the fragment), increasing.
    pub scales: Vec<f64>,
    /// `t_k κ_k` by point rank (the index behind every level's `tree.original`), point-major;
    /// NaN where the fit is undefined.
    values: Vec<f32>,
}

impl ShapeTable {
    /// The GLS curvature of every point of `finest` (a fragment's level 0, whose
    /// `tree.original` numbers the points by rank) at `scales` (positive, increasing).
    pub fn compute(finest: &Level, scales: &[f64]) -> ShapeTable {
        let n = finest.len();
        let k = scales.len();
        let mut positions = vec![[0.0; 3]; n];
        let mut normals = vec![[0.0; 3]; n];
        for (slot, &rank) in finest.tree.original.iter().enumerate() {
            positions[rank as usize] = finest.tree.points[slot];
            normals[rank as usize] = finest.normals[slot];
        }
        let mut values = vec![f32::NAN; n * k];
        if n > 0 && k > 0 {
            if let Ok(set) = PointSet::new(positions, normals) {
                let ms = MultiScale::new(&set);
                let all: Vec<usize> = (0..n).collect();
                for (row, d) in ms.evaluate_points(&all, scales).iter().enumerate() {
                    if d.status.is_defined() && d.kappa.is_finite() {
                        values[row] = (d.t * d.kappa) as f32;
                    }
                }
            }
        }
        ShapeTable { scales: scales.to_vec(), values }
    }

    /// `t_k κ_k` of the point of rank `rank`, one value a scale.
    pub fn of(&self, rank: usize) -> &[f32] {
        let k = self.scales.len();
        &self.values[rank * k..(rank + 1) * k]
    }
}

/// `D` of a pair (module doc): the mean of `(tκ_A + tκ_B)²` over the scales both fits define,
/// `None` when there is none.
pub fn dissimilarity(a: &[f32], b: &[f32]) -> Option<f64> {
    let (mut sum, mut n) = (0.0f64, 0usize);
    for (&x, &y) in a.iter().zip(b) {
        if x.is_finite() && y.is_finite() {
            let s = f64::from(x) + f64::from(y);
            sum += s * s;
            n += 1;
        }
    }
    (n > 0).then(|| sum / n as f64)
}

/// The weight factor `exp(−D / (2σ²))` of a pair of points (1 without information).
pub fn shape_factor(a: &[f32], b: &[f32], sigma: f64) -> f64 {
    match dissimilarity(a, b) {
        Some(d) => (-d / (2.0 * sigma * sigma)).exp(),
        None => 1.0,
    }
}

/// The scales of a pair whose final ICP threshold is `d_t`.
pub fn pair_scales(d_t: f64) -> [f64; 2] {
    [d_t, 2.0 * d_t]
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fragment::Fragment;

    /// `n` points of a sphere of radius `r` (a Fibonacci lattice), normals outward × `side`.
    fn sphere(n: usize, r: f64, side: f64) -> Fragment {
        let golden = std::f64::consts::PI * (3.0 - 5f64.sqrt());
        let (mut p, mut nr) = (Vec::new(), Vec::new());
        for i in 0..n {
            let z = 1.0 - 2.0 * (i as f64 + 0.5) / n as f64;
            let rho = (1.0 - z * z).sqrt();
            let u = [rho * (golden * i as f64).cos(), rho * (golden * i as f64).sin(), z];
            p.push([r * u[0], r * u[1], r * u[2]]);
            nr.push([side * u[0], side * u[1], side * u[2]]);
        }
        Fragment::new(&p, &nr, n).unwrap()
    }

    #[test]
    fn curvature_of_a_sphere_is_t_over_r_signed_by_the_normals() {
        let r = 10.0;
        let scales = [1.0, 2.0];
        let outward = sphere(6000, r, 1.0).shape_at(&scales);
        let inward = sphere(6000, r, -1.0).shape_at(&scales);
        for rank in (0..6000).step_by(97) {
            for (k, &t) in scales.iter().enumerate() {
                assert!(
                    (f64::from(outward.of(rank)[k]) - t / r).abs() < 2e-3,
                    "{:?}",
                    outward.of(rank)
                );
                assert!(
                    (f64::from(inward.of(rank)[k]) + t / r).abs() < 2e-3,
                    "{:?}",
                    inward.of(rank)
                );
            }
            // the two sides of one surface match (factor 1); two convex sides do not
            assert!(shape_factor(outward.of(rank), inward.of(rank), 0.1) > 0.999);
            let d = dissimilarity(outward.of(rank), outward.of(rank)).unwrap();
            let want = ((2.0 * 1.0 / r).powi(2) + (2.0 * 2.0 / r).powi(2)) / 2.0;
            assert!((d - want).abs() < 1e-3 * want.max(1.0), "{d} vs {want}");
            assert!(shape_factor(outward.of(rank), outward.of(rank), 0.1) < 0.1);
        }
    }

    #[test]
    fn undefined_fits_give_no_information() {
        // scales below the spacing: too few neighbours for a fit
        let t = sphere(200, 10.0, 1.0).shape_at(&[1e-6]);
        assert!(t.of(0)[0].is_nan());
        assert_eq!(dissimilarity(t.of(0), t.of(1)), None);
        assert_eq!(shape_factor(t.of(0), t.of(1), 0.3), 1.0);
    }

    #[test]
    fn the_fragment_keeps_the_last_table() {
        let f = sphere(2000, 10.0, 1.0);
        let a = f.shape_at(&[1.0, 2.0]);
        assert!(std::sync::Arc::ptr_eq(&a, &f.shape_at(&[1.0, 2.0])));
        let b = f.shape_at(&[2.0, 4.0]);
        assert_eq!(b.scales, vec![2.0, 4.0]);
        assert!(!std::sync::Arc::ptr_eq(&a, &f.shape_at(&[1.0, 2.0])));
    }
}
