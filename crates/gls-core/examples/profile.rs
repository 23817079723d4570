//! The multi-scale profile of one point: a height field with a bump of radius ~0.25 on a
//! plane, 40,000 points, 16 geometric scales, evaluated by `MultiScale` (one traversal at the
//! largest scale for all scales). Prints t, τ/t, t·κ, φ and the scale-invariant v of each scale
//! at the bump's top, and the pertinent scales of its v profile; checks that the curvature is
//! positive at the bump's size and vanishes at scales much larger than the bump.
//!
//! `cargo run --release -p gls-core --example profile`
use gls_core::multiscale::MultiScale;
use gls_core::pertinence::pertinence;
use gls_core::point_set::PointSet;
use gls_core::scales::{scale_set, Spacing};

fn main() {
    let side = 200;
    let h = |x: f64, y: f64| 0.05 * (-(x * x + y * y) / (2.0 * 0.1 * 0.1)).exp();
    let mut positions = Vec::new();
    let mut normals = Vec::new();
    for i in 0..side {
        for j in 0..side {
            let (x, y) = (
                -2.0 + 4.0 * i as f64 / (side - 1) as f64,
                -2.0 + 4.0 * j as f64 / (side - 1) as f64,
            );
            let e = 1e-5;
            let (hx, hy) =
                ((h(x + e, y) - h(x - e, y)) / (2.0 * e), (h(x, y + e) - h(x, y - e)) / (2.0 * e));
            let l = (hx * hx + hy * hy + 1.0).sqrt();
            positions.push([x, y, h(x, y)]);
            normals.push([-hx / l, -hy / l, 1.0 / l]);
        }
    }
    let top = (0..positions.len()).min_by(|&a, &b| {
        let d = |i: usize| positions[i][0].powi(2) + positions[i][1].powi(2);
        d(a).total_cmp(&d(b))
    });
    let top = top.unwrap_or(0);
    let set = PointSet::new(positions, normals).expect("unit normals");
    let scales = scale_set(0.05, 1.5, 16, Spacing::Geometric).expect("scales");
    let rows = MultiScale::new(&set).evaluate_points(&[top], &scales);
    println!("{:>8} {:>10} {:>10} {:>8} {:>10} {:>6}", "t", "tau/t", "t*kappa", "phi", "v", "n");
    for d in &rows {
        println!(
            "{:>8.4} {:>10.5} {:>10.5} {:>8.5} {:>10.5} {:>6}",
            d.t,
            d.tau / d.t,
            d.t * d.kappa,
            d.phi,
            d.v,
            d.n_neighbors
        );
    }
    let v: Vec<f64> = rows.iter().map(|d| d.v).collect();
    let p = pertinence(&scales, &v);
    let list: Vec<String> =
        p.scales.iter().map(|s| format!("t = {:.4} (mu {:.3})", s.t, s.mu)).collect();
    println!(
        "pertinent scales: {}",
        if list.is_empty() { "none".to_string() } else { list.join(", ") }
    );
    // At the bump's top the surface is a cap seen from its normal side: t·κ grows to the
    // bump's scale, then fades as the ball takes in more and more of the flat plane.
    let near = rows.iter().find(|d| d.t >= 0.1).map(|d| d.t * d.kappa).unwrap_or(0.0);
    let far = rows.last().map(|d| d.t * d.kappa).unwrap_or(f64::NAN);
    println!("t*kappa at the bump's scale: {near:.4}; at the largest scale: {far:.4}");
    if !(near.abs() > 0.05 && far.abs() < near.abs() / 2.0) {
        eprintln!("profile: FAILED (expected the curvature of the bump at its scale, fading at large scales)");
        std::process::exit(1);
    }
    println!("profile: ok");
}
