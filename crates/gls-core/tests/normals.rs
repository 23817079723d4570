//! Normal estimation (PCA + MST orientation) on analytic surfaces with known normals, and on
//! the Armadillo scan against its area-weighted mesh normals. Samples come from a seeded
//! splitmix64 (seeds in the code), so every run sees the same points.
use gls_core::math::{dot, Vector};
use gls_core::normals::{estimate_normals, with_estimated_normals, DEFAULT_K};
use pharos_formats::{parse_obj, parse_ply};
use pharos_test_support::{shared_dir, SplitMix64};

/// (fraction of points whose normal agrees in sign with `truth`, fraction within `deg` degrees
/// of `truth`, worst angle in degrees).
fn compare<const D: usize>(est: &[Vector<D>], truth: &[Vector<D>], deg: f64) -> (f64, f64, f64) {
    let n = est.len() as f64;
    let mut same_sign = 0usize;
    let mut close = 0usize;
    let mut worst: f64 = 0.0;
    for (e, t) in est.iter().zip(truth) {
        let tl = dot(t, t).sqrt();
        let c = (dot(e, t) / (dot(e, e).sqrt() * tl)).clamp(-1.0, 1.0);
        let a = c.acos().to_degrees();
        if c > 0.0 {
            same_sign += 1;
        }
        if a < deg {
            close += 1;
        }
        worst = worst.max(a);
    }
    (same_sign as f64 / n, close as f64 / n, worst)
}

fn assert_unit<const D: usize>(normals: &[Vector<D>]) {
    for v in normals {
        assert!((dot(v, v).sqrt() - 1.0).abs() < 1e-12);
    }
}

#[test]
fn sphere_normals_point_outward() {
    // Uniform random points on the unit sphere (seed 1), centred off the origin.
    let mut s = SplitMix64::new(1);
    let c = [0.3, -1.0, 2.0];
    let mut pos = Vec::new();
    let mut truth = Vec::new();
    while pos.len() < 20_000 {
        let v = [2.0 * s.next_f64() - 1.0, 2.0 * s.next_f64() - 1.0, 2.0 * s.next_f64() - 1.0];
        let l = dot(&v, &v).sqrt();
        if !(1e-3..=1.0).contains(&l) {
            continue;
        }
        let u = [v[0] / l, v[1] / l, v[2] / l];
        pos.push([c[0] + u[0], c[1] + u[1], c[2] + u[2]]);
        truth.push(u);
    }
    let est = estimate_normals(&pos, DEFAULT_K).unwrap();
    assert_unit(&est);
    let (sign, close, worst) = compare(&est, &truth, 5.0);
    println!("sphere: outward {sign}, within 5° {close}, worst {worst:.2}°");
    assert_eq!(sign, 1.0, "the top point is oriented +z, i.e. outward, and so is every other");
    assert!(close >= 0.99, "{close}");
}

#[test]
fn tilted_plane_normals_point_up() {
    let mut s = SplitMix64::new(2);
    let truth_n = {
        let v = [-0.3, -0.2, 1.0];
        let l = dot(&v, &v).sqrt();
        [v[0] / l, v[1] / l, v[2] / l]
    };
    let pos: Vec<[f64; 3]> = (0..5_000)
        .map(|_| {
            let (x, y) = (s.next_f64() * 2.0 - 1.0, s.next_f64() * 2.0 - 1.0);
            [x, y, 0.3 * x + 0.2 * y + 5.0]
        })
        .collect();
    let est = estimate_normals(&pos, DEFAULT_K).unwrap();
    let truth = vec![truth_n; pos.len()];
    let (sign, close, worst) = compare(&est, &truth, 1e-6);
    println!("plane: up {sign}, worst {worst:e}°");
    assert_eq!(sign, 1.0);
    assert_eq!(close, 1.0, "a plane is exact up to rounding");
}

#[test]
fn torus_normals_consistent() {
    // Torus R = 1, r = 0.35, area-uniform samples (rejection on the area density), seed 3.
    let (big_r, r) = (1.0f64, 0.35f64);
    let mut s = SplitMix64::new(3);
    let mut pos = Vec::new();
    let mut truth = Vec::new();
    while pos.len() < 40_000 {
        let u = s.next_f64() * std::f64::consts::TAU;
        let v = s.next_f64() * std::f64::consts::TAU;
        if s.next_f64() * (big_r + r) > big_r + r * v.cos() {
            continue;
        }
        let nrm = [v.cos() * u.cos(), v.cos() * u.sin(), v.sin()];
        pos.push([(big_r + r * v.cos()) * u.cos(), (big_r + r * v.cos()) * u.sin(), r * v.sin()]);
        truth.push(nrm);
    }
    let est = estimate_normals(&pos, DEFAULT_K).unwrap();
    let (sign, close, worst) = compare(&est, &truth, 5.0);
    println!("torus: outward {sign}, within 5° {close}, worst {worst:.2}°");
    assert_eq!(sign, 1.0);
    assert!(close >= 0.99, "{close}");
}

#[test]
fn circle_in_2d() {
    let n = 2_000;
    let pos: Vec<[f64; 2]> = (0..n)
        .map(|i| {
            let a = i as f64 / n as f64 * std::f64::consts::TAU;
            [3.0 * a.cos() + 1.0, 3.0 * a.sin()]
        })
        .collect();
    let truth: Vec<[f64; 2]> = pos.iter().map(|p| [(p[0] - 1.0) / 3.0, p[1] / 3.0]).collect();
    let est = estimate_normals(&pos, 8).unwrap();
    let (sign, close, _) = compare(&est, &truth, 1.0);
    assert_eq!(sign, 1.0);
    assert_eq!(close, 1.0);
}

#[test]
fn two_separate_spheres_each_oriented_from_its_top() {
    let mut pos = Vec::new();
    let mut truth = Vec::new();
    let m = 3_000;
    for (cx, cz) in [(0.0, 0.0), (10.0, -3.0)] {
        for i in 0..m {
            // Fibonacci sphere.
            let z = 1.0 - 2.0 * (i as f64 + 0.5) / m as f64;
            let rr = (1.0 - z * z).sqrt();
            let a = i as f64 * 2.399963229728653;
            let u = [rr * a.cos(), rr * a.sin(), z];
            pos.push([cx + u[0], u[1], cz + u[2]]);
            truth.push(u);
        }
    }
    let ps = with_estimated_normals(pos, DEFAULT_K).unwrap();
    let (sign, close, _) = compare(&ps.normals, &truth, 5.0);
    assert_eq!(sign, 1.0);
    assert!(close >= 0.99);
}

#[test]
fn deterministic() {
    let mut s = SplitMix64::new(4);
    let pos: Vec<[f64; 3]> =
        (0..3000).map(|_| [s.next_f64(), s.next_f64(), 0.1 * s.next_f64()]).collect();
    assert_eq!(
        estimate_normals(&pos, DEFAULT_K).unwrap(),
        estimate_normals(&pos, DEFAULT_K).unwrap()
    );
}

#[test]
fn armadillo_scan_against_mesh_normals() {
    let data = shared_dir().join("data/libigl_scans");
    let obj = parse_obj(&std::fs::read(data.join("armadillo.obj")).unwrap()).unwrap();
    let reference = parse_ply(&std::fs::read(data.join("armadillo_normals.ply")).unwrap()).unwrap();
    let pos: Vec<[f64; 3]> = obj.positions.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect();
    let truth: Vec<[f64; 3]> =
        reference.normals.unwrap().chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect();
    let est = estimate_normals(&pos, DEFAULT_K).unwrap();
    let (sign, close20, worst) = compare(&est, &truth, 20.0);
    // Up to a global sign.
    let (sign, flip) = if sign >= 0.5 { (sign, false) } else { (1.0 - sign, true) };
    let est_g: Vec<[f64; 3]> =
        if flip { est.iter().map(|v| [-v[0], -v[1], -v[2]]).collect() } else { est.clone() };
    let (_, close10, _) = compare(&est_g, &truth, 10.0);
    let (_, close20g, _) = compare(&est_g, &truth, 20.0);
    let mut angles: Vec<f64> = est_g
        .iter()
        .zip(&truth)
        .map(|(e, t)| (dot(e, t) / dot(t, t).sqrt()).clamp(-1.0, 1.0).acos().to_degrees())
        .collect();
    angles.sort_by(f64::total_cmp);
    let median = angles[angles.len() / 2];
    println!(
        "armadillo: agreeing orientation {sign:.4} (global flip {flip}), median angle {median:.2}°, within 10° {close10:.4}, within 20° {close20g:.4} (unflipped {close20:.4}), worst {worst:.1}°"
    );
    assert!(
        !flip,
        "the mesh normals point outward and the top point is oriented +z (the top is convex)"
    );
    // Measured (k = 16): orientation 0.9998, within 10° 0.789, within 20° 0.972. PCA over 16
    // neighbours of a decimated (irregular) mesh differs from area-weighted face normals by a few
    // degrees almost everywhere and by more at creases; the sign is what MST must get right.
    assert!(sign >= 0.999, "orientation consistent with the mesh on {sign}");
    assert!(median < 8.0, "{median}");
    assert!(close10 >= 0.75, "{close10}");
    assert!(close20g >= 0.95, "{close20g}");
}
