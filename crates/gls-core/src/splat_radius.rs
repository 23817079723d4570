//! The radius of each point's splat: the distance to its k-th nearest other point, so that
//! discs of that radius overlap their neighbours' wherever the sampling is sparse (a scan's
//! spacing varies by two or three times over one fragment; one radius for all either leaves
//! holes where it is sparse or blurs where it is dense). Points that coincide with others count
//! as neighbours at distance 0; a cloud of fewer than k + 1 points uses its farthest neighbour.

use crate::kdtree::KdTree;
use crate::math::{Real, Vector};

/// The splat radius of every point of `positions`: the distance to its `k`-th nearest other
/// point (0 for a single point; NaN positions are the caller's to filter).
pub fn splat_radii<const D: usize>(positions: &[Vector<D>], k: usize) -> Vec<Real> {
    if positions.len() < 2 || k == 0 {
        return vec![0.0; positions.len()];
    }
    let tree = KdTree::build(positions);
    let (mut near, mut stack) = (Vec::with_capacity(k + 2), Vec::new());
    positions
        .iter()
        .map(|p| {
            // The point itself is its own nearest (distance 0): ask for one more.
            tree.nearest_k_into(p, k + 1, &mut near, &mut stack);
            near.last().map_or(0.0, |n| n.distance_squared.sqrt())
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::SplitMix64;

    #[test]
    fn equals_the_brute_force_kth_neighbour() {
        let mut rng = SplitMix64::new(3);
        // Denser on one side: x² spacing.
        let positions: Vec<[f64; 3]> = (0..600)
            .map(|_| {
                let u = rng.next_f64();
                [u * u, rng.next_f64(), 0.01 * rng.next_f64()]
            })
            .collect();
        let k = 6;
        let radii = splat_radii(&positions, k);
        for (i, p) in positions.iter().enumerate() {
            let mut d: Vec<f64> = positions
                .iter()
                .enumerate()
                .filter(|&(j, _)| j != i)
                .map(|(_, q)| {
                    ((p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2) + (p[2] - q[2]).powi(2)).sqrt()
                })
                .collect();
            d.sort_by(f64::total_cmp);
            assert!((radii[i] - d[k - 1]).abs() < 1e-12, "point {i}: {} vs {}", radii[i], d[k - 1]);
        }
        // Sparse side (large x) gets larger splats than the dense side.
        let mean = |f: &dyn Fn(&[f64; 3]) -> bool| {
            let r: Vec<f64> =
                positions.iter().zip(&radii).filter(|(p, _)| f(p)).map(|(_, &r)| r).collect();
            r.iter().sum::<f64>() / r.len() as f64
        };
        assert!(mean(&|p| p[0] > 0.6) > 1.5 * mean(&|p| p[0] < 0.1));
    }

    #[test]
    fn small_clouds() {
        assert_eq!(splat_radii::<3>(&[], 6), Vec::<f64>::new());
        assert_eq!(splat_radii(&[[1.0, 2.0, 3.0]], 6), vec![0.0]);
        // Fewer points than k + 1: the farthest other point.
        let r = splat_radii(&[[0.0, 0.0], [3.0, 4.0], [0.0, 1.0]], 6);
        assert_eq!(r, vec![5.0, 5.0, 4.242640687119285]);
    }
}
