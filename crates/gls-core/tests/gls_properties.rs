//! Analytic truth and invariances of the GLS descriptor, exact derivatives against central
//! finite differences, and the multi-scale driver against its brute-force twin.
//! Seeds are fixed (splitmix64 of pharos-test-support).
use gls_core::fit::{Descriptor, FitStatus};
use gls_core::math::Vector;
use gls_core::multiscale::{evaluate_brute_force, MultiScale};
use gls_core::point_set::PointSet;
use pharos_test_support::{bumpy, random_sphere as sphere, SplitMix64};

fn rotate(r: &[[f64; 3]; 3], v: &Vector<3>) -> Vector<3> {
    std::array::from_fn(|i| r[i][0] * v[0] + r[i][1] * v[1] + r[i][2] * v[2])
}

fn rotation(ax: f64, ay: f64, az: f64) -> [[f64; 3]; 3] {
    let (cx, sx, cy, sy, cz, sz) = (ax.cos(), ax.sin(), ay.cos(), ay.sin(), az.cos(), az.sin());
    let rx = [[1.0, 0.0, 0.0], [0.0, cx, -sx], [0.0, sx, cx]];
    let ry = [[cy, 0.0, sy], [0.0, 1.0, 0.0], [-sy, 0.0, cy]];
    let rz = [[cz, -sz, 0.0], [sz, cz, 0.0], [0.0, 0.0, 1.0]];
    let mul = |a: &[[f64; 3]; 3], b: &[[f64; 3]; 3]| -> [[f64; 3]; 3] {
        std::array::from_fn(|i| std::array::from_fn(|j| (0..3).map(|k| a[i][k] * b[k][j]).sum()))
    };
    mul(&rz, &mul(&ry, &rx))
}

fn rel(a: f64, b: f64, floor: f64) -> f64 {
    (a - b).abs() / b.abs().max(floor)
}

#[test]
fn sphere_has_curvature_one_over_r_zero_offset_and_unit_fitness() {
    for &r in &[0.5, 2.0, 30.0] {
        let set = sphere(5000, r, 11);
        let ms = MultiScale::new(&set);
        let scales = [0.2 * r, 0.5 * r, 1.0 * r, 1.9 * r];
        let rows = ms.evaluate_points(&[0, 17, 4000], &scales);
        for d in &rows {
            assert_eq!(d.status, FitStatus::Stable);
            assert!((d.kappa * r - 1.0).abs() < 1e-10, "r {r}: κ {}", d.kappa);
            assert!(d.tau.abs() < 1e-10 * r, "τ {}", d.tau);
            assert!((d.phi - 1.0).abs() < 1e-10, "φ {}", d.phi);
            assert!(d.v.abs() < 1e-12, "v {}", d.v);
        }
        // At a point off the sphere, τ is the Pratt-normalised algebraic distance d(1 + d/2r).
        let p = [0.0, 0.0, 1.1 * r];
        let d = ms.evaluate_at(&p, &[0.5 * r])[0];
        let dist = 0.1 * r;
        assert!(
            (d.tau - dist * (1.0 + dist / (2.0 * r))).abs() < 1e-9 * r,
            "off-surface τ {}",
            d.tau
        );
    }
}

#[test]
fn plane_has_zero_curvature() {
    let mut s = SplitMix64::new(5);
    let pos: Vec<Vector<3>> = (0..4000).map(|_| [s.next_f64(), s.next_f64(), 0.3]).collect();
    let set = PointSet::new(pos, vec![[0.0, 0.0, 1.0]; 4000]).unwrap();
    let rows = MultiScale::new(&set).evaluate_points(&[1, 2, 3], &[0.05, 0.2, 0.6]);
    for d in rows {
        assert_eq!(d.kappa, 0.0);
        assert!(d.tau.abs() < 1e-15 && (d.phi - 1.0).abs() < 1e-15 && d.v.abs() < 1e-20);
        assert!((d.eta[2] - 1.0).abs() < 1e-15);
    }
}

#[test]
fn invariant_under_translation_rotation_and_uniform_scaling() {
    let set = bumpy(6000, 3, 0.1);
    let scales = [0.06, 0.12, 0.3];
    let pts = [5usize, 500, 3333];
    let base = MultiScale::new(&set).evaluate_points(&pts, &scales);
    let rot = rotation(0.3, -1.1, 2.0);
    let shift = [100.0, -50.0, 7.0];
    let moved = PointSet::new(
        set.positions
            .iter()
            .map(|p| {
                let q = rotate(&rot, p);
                [q[0] + shift[0], q[1] + shift[1], q[2] + shift[2]]
            })
            .collect(),
        set.normals.iter().map(|n| rotate(&rot, n)).collect(),
    )
    .unwrap();
    let m = MultiScale::new(&moved).evaluate_points(&pts, &scales);
    let sc = 3.5;
    let scaled = PointSet::new(
        set.positions.iter().map(|p| p.map(|v| v * sc)).collect(),
        set.normals.clone(),
    )
    .unwrap();
    let scaled_scales = scales.map(|t| t * sc);
    let z = MultiScale::new(&scaled).evaluate_points(&pts, &scaled_scales);
    for ((a, b), c) in base.iter().zip(&m).zip(&z) {
        assert_eq!((a.n_neighbors, a.status), (b.n_neighbors, b.status));
        // Translation by 100 costs about 1e-14·100/t of absolute accuracy in the local frame.
        for (x, y, f) in [
            (a.tau, b.tau, a.t),
            (a.kappa, b.kappa, 1.0 / a.t),
            (a.phi, b.phi, 1.0),
            (a.v, b.v, 1.0),
            (a.dkappa, b.dkappa, 1.0 / (a.t * a.t)),
        ] {
            assert!(rel(x, y, f * 1e-3) < 1e-7, "rigid motion: {x} vs {y}");
        }
        let eta_rot = rotate(&rot, &a.eta);
        for k in 0..3 {
            assert!((eta_rot[k] - b.eta[k]).abs() < 1e-9);
        }
        assert_eq!(a.n_neighbors, c.n_neighbors);
        assert!(
            rel(c.tau, sc * a.tau, a.t * 1e-3) < 1e-9
                && rel(c.kappa, a.kappa / sc, 1e-3 / a.t) < 1e-9
        );
        assert!(rel(c.phi, a.phi, 1e-3) < 1e-9 && rel(c.v, a.v, 1e-3) < 1e-8);
        assert!(rel(c.dtau, a.dtau, 1e-3) < 1e-8, "dτ/dt is dimension-less");
    }
}

/// Central finite differences of τ, η, κ in t against the exact derivatives. A neighbour
/// crossing the ball inside ±h only adds a weak kink, since w and ∂w/∂t vanish at d = t.
#[test]
fn exact_scale_derivatives_match_central_finite_differences() {
    let set = bumpy(20000, 9, 0.2);
    let ms = MultiScale::new(&set);
    let mut worst = [0.0f64; 3];
    for &i in &[10usize, 999, 5000, 12345, 19999] {
        for &t in &[0.05, 0.1, 0.2, 0.4] {
            let h = 1e-5 * t;
            let d = ms.evaluate_points(&[i], &[t])[0];
            let lo = ms.evaluate_points(&[i], &[t - h])[0];
            let hi = ms.evaluate_points(&[i], &[t + h])[0];
            let fd = |a: f64, b: f64| (b - a) / (2.0 * h);
            let e_tau = (fd(lo.tau, hi.tau) - d.dtau).abs();
            let e_kappa = t * t * (fd(lo.kappa, hi.kappa) - d.dkappa).abs();
            let e_eta = (0..3)
                .map(|k| t * (fd(lo.eta[k], hi.eta[k]) - d.deta[k]).abs())
                .fold(0.0, f64::max);
            for (w, e) in worst.iter_mut().zip([e_tau, e_eta, e_kappa]) {
                *w = w.max(e);
            }
        }
    }
    // Dimension-less: dτ/dt, t·dη/dt, t²·dκ/dt (values are O(0.01..1) here).
    assert!(worst.iter().all(|&w| w < 1e-5), "worst FD differences {worst:?}");
}

#[test]
fn multiscale_driver_equals_brute_force_twin_at_cloud_points_and_anywhere() {
    let set = bumpy(8000, 21, 0.3);
    let ms = MultiScale::new(&set);
    let scales: Vec<f64> = (0..15).map(|k| 0.01 * 1.35f64.powi(k)).collect();
    let check = |a: &Descriptor<3>, b: &Descriptor<3>| {
        assert_eq!((a.n_neighbors, a.status), (b.n_neighbors, b.status), "t {}", a.t);
        if a.status != FitStatus::Undefined {
            for (x, y, f) in [
                (a.tau, b.tau, a.t),
                (a.kappa, b.kappa, 1.0 / a.t),
                (a.phi, b.phi, 1.0),
                (a.dtau, b.dtau, 1.0),
                (a.dkappa, b.dkappa, 1.0 / (a.t * a.t)),
                (a.v, b.v, 1.0),
            ] {
                assert!(rel(x, y, f * 1e-3) < 1e-9, "t {}: {x} vs {y}", a.t);
            }
        }
    };
    let pts: Vec<usize> = (0..8000).step_by(97).collect();
    let rows = ms.evaluate_points(&pts, &scales);
    for (r, &i) in pts.iter().enumerate() {
        let plain = evaluate_brute_force(&set, &set.positions[i], &scales);
        for (a, b) in rows[r * scales.len()..(r + 1) * scales.len()].iter().zip(&plain) {
            check(a, b);
        }
    }
    let mut s = SplitMix64::new(77);
    for _ in 0..20 {
        let p = [2.0 * s.next_f64() - 1.0, 2.0 * s.next_f64() - 1.0, 0.2 * s.next_f64()];
        for (a, b) in
            ms.evaluate_at(&p, &scales).iter().zip(&evaluate_brute_force(&set, &p, &scales))
        {
            check(a, b);
        }
    }
}

#[test]
fn circle_in_2d_has_curvature_one_over_r() {
    let n = 3000;
    let r = 4.0;
    let pos: Vec<Vector<2>> = (0..n)
        .map(|k| {
            let a = k as f64 * 2.0 * std::f64::consts::PI / n as f64;
            [r * a.cos(), r * a.sin()]
        })
        .collect();
    let nrm: Vec<Vector<2>> = pos.iter().map(|p| [p[0] / r, p[1] / r]).collect();
    let set = PointSet::new(pos, nrm).unwrap();
    for d in MultiScale::new(&set).evaluate_points(&[0, 1500], &[0.1, 1.0, 5.0]) {
        assert!(
            (d.kappa * r - 1.0).abs() < 1e-9 && d.tau.abs() < 1e-9 && (d.phi - 1.0).abs() < 1e-9
        );
    }
}

#[test]
fn too_few_neighbours_are_reported_as_status_not_nan() {
    let set = sphere(200, 1.0, 4);
    let rows = MultiScale::new(&set).evaluate_points(&[0], &[1e-6, 2.0]);
    assert_eq!(rows[0].status, FitStatus::Undefined);
    assert_eq!(rows[0].n_neighbors, 1);
    assert!(rows[0].kappa.is_nan());
    assert_eq!(rows[1].status, FitStatus::Stable);
    // Far from every point: no neighbour at all.
    let far = MultiScale::new(&set).evaluate_at(&[10.0, 0.0, 0.0], &[0.5]);
    assert_eq!((far[0].status, far[0].n_neighbors), (FitStatus::Undefined, 0));
}
