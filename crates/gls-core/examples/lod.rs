//! A level-of-detail run against the exact one on a generated cloud: 60,000 points of a torus
//! (R = 1, r = 0.35, exact normals), every 97th point at 12 scales from 0.03 to 0.6, through
//! the one evaluator interface in both modes (`gls_core::evaluator`). Prints the levels used and
//! the share of stable rows whose τ/t and t·κ agree within 0.01 (the LOD target of
//! crates/gls-core/tests/lod.rs); exits non-zero below 95 %.
//!
//! `cargo run --release -p gls-core --example lod`
use gls_core::evaluator::{evaluator, Mode};
use gls_core::fit::FitStatus;
use gls_core::point_set::PointSet;
use gls_core::scales::{scale_set, Spacing};

fn main() {
    let (big, small, nu, nv) = (1.0, 0.35, 400, 150);
    let mut positions = Vec::new();
    let mut normals = Vec::new();
    for i in 0..nu {
        for j in 0..nv {
            // Staggered rows, so the sample is not a grid aligned with the LOD cells.
            let u = std::f64::consts::TAU * (i as f64 + 0.5 * (j % 2) as f64) / nu as f64;
            let v = std::f64::consts::TAU * j as f64 / nv as f64;
            let n = [v.cos() * u.cos(), v.cos() * u.sin(), v.sin()];
            let c = [big * u.cos(), big * u.sin(), 0.0];
            positions.push([c[0] + small * n[0], c[1] + small * n[1], c[2] + small * n[2]]);
            normals.push(n);
        }
    }
    let set = PointSet::new(positions, normals).expect("unit normals");
    let scales = scale_set(0.03, 0.6, 12, Spacing::Geometric).expect("scales");
    let points: Vec<usize> = (0..set.len()).step_by(97).collect();
    let exact = evaluator(&set, Mode::Exact);
    let lod = evaluator(&set, Mode::LOD);
    let levels = lod.levels(&scales);
    println!(
        "{} points, {} queries x {} scales; LOD levels per scale: {levels:?}",
        set.len(),
        points.len(),
        scales.len()
    );
    let a = exact.evaluate_points(&points, &scales);
    let b = lod.evaluate_points(&points, &scales);
    let (mut stable, mut within, mut worst) = (0usize, 0usize, 0.0f64);
    for (e, l) in a.iter().zip(&b) {
        if e.status != FitStatus::Stable {
            continue;
        }
        stable += 1;
        let t = e.t;
        let err = ((l.tau - e.tau) / t)
            .abs()
            .max((t * (l.kappa - e.kappa)).abs() / (t * e.kappa).abs().max(1.0));
        worst = worst.max(err);
        within += usize::from(l.status == FitStatus::Stable && err <= 0.01);
    }
    let share = within as f64 / stable.max(1) as f64;
    println!("stable exact rows: {stable}; LOD within 0.01 on tau/t and t*kappa: {:.1} % (worst {worst:.2e})", 100.0 * share);
    if stable == 0 || share < 0.95 {
        eprintln!("lod: FAILED (expected at least 95 % of the stable rows within 0.01)");
        std::process::exit(1);
    }
    println!("lod: ok");
}
