//! The kd-tree against brute force (radius and k-nearest queries, 2D and 3D), its strict
//! radius rule, its leaves, and degenerate inputs. Seeds fixed (splitmix64).
use gls_core::kdtree::{KdTree, LEAF_SIZE};
use gls_core::math::{distance_squared, Real, Vector};
use pharos_test_support::uniform_points as cloud;

fn brute_within<const D: usize>(pts: &[Vector<D>], p: &Vector<D>, r: Real) -> Vec<usize> {
    (0..pts.len()).filter(|&i| distance_squared(&pts[i], p) < r * r).collect()
}

#[test]
fn within_equals_brute_force_3d_and_2d() {
    for seed in [1u64, 2, 3] {
        let pts = cloud::<3>(3000, seed);
        let tree = KdTree::build(&pts);
        let qs = cloud::<3>(50, seed + 100);
        for (qi, q) in qs.iter().enumerate() {
            let r = 0.05 + 0.02 * qi as f64;
            let mut got: Vec<usize> = Vec::new();
            tree.within(q, r, |i, d2| {
                assert!((d2 - distance_squared(&pts[i], q)).abs() < 1e-15);
                got.push(i)
            });
            got.sort();
            assert_eq!(got, brute_within(&pts, q, r), "seed {seed} query {qi}");
        }
        let pts2 = cloud::<2>(2000, seed);
        let tree2 = KdTree::build(&pts2);
        for q in cloud::<2>(30, seed + 7) {
            let mut got = Vec::new();
            tree2.within(&q, 0.2, |i, _| got.push(i));
            got.sort();
            assert_eq!(got, brute_within(&pts2, &q, 0.2));
        }
    }
}

#[test]
fn strict_radius_rule_excludes_points_at_exactly_r() {
    let pts = vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.5, 0.0, 0.0]];
    let tree = KdTree::build(&pts);
    let mut got = Vec::new();
    tree.within(&[0.0, 0.0, 0.0], 1.0, |i, _| got.push(i));
    got.sort();
    assert_eq!(got, vec![0, 2]);
}

#[test]
fn nearest_k_equals_brute_force() {
    let pts = cloud::<3>(2000, 9);
    let tree = KdTree::build(&pts);
    for q in cloud::<3>(40, 10) {
        for k in [1, 5, 16] {
            let got: Vec<usize> = tree.nearest_k(&q, k).iter().map(|n| n.index).collect();
            let mut all: Vec<(Real, usize)> =
                pts.iter().enumerate().map(|(i, p)| (distance_squared(p, &q), i)).collect();
            all.sort_by(|a, b| a.partial_cmp(b).unwrap());
            let want: Vec<usize> = all[..k].iter().map(|x| x.1).collect();
            assert_eq!(got, want);
        }
    }
    assert_eq!(tree.nearest_one(&pts[17]).unwrap().index, 17);
}

#[test]
fn leaves_are_contiguous_and_cover_all_points_once() {
    let pts = cloud::<3>(1000, 4);
    let tree = KdTree::build(&pts);
    let mut seen = vec![0u32; pts.len()];
    tree.leaves_within(&[0.0; 3], 10.0, |s, e, dmin, dmax| {
        assert!(e - s <= LEAF_SIZE && dmin <= dmax);
        for slot in s..e {
            seen[tree.order[slot] as usize] += 1;
            assert_eq!(tree.positions[slot], pts[tree.order[slot] as usize]);
        }
    });
    assert!(seen.iter().all(|&c| c == 1));
}

#[test]
fn empty_and_duplicate_points() {
    let tree = KdTree::<3>::build(&[]);
    assert!(tree.nearest_k(&[0.0; 3], 3).is_empty());
    let pts = vec![[0.5, 0.5, 0.5]; 100];
    let tree = KdTree::build(&pts);
    let mut n = 0;
    tree.within(&[0.5; 3], 1e-9, |_, _| n += 1);
    assert_eq!(n, 100);
}
