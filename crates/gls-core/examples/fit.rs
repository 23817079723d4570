//! One GLS fit on an analytic sample: 4000 points of a sphere of radius 2 (Fibonacci lattice,
//! exact outward normals), the neighbourhood sums of one point at scale t = 0.8
//! (`Sums::brute_force`), the oriented sphere fit and its descriptor (`fit::descriptor`).
//! Prints τ, κ, φ and checks κ against 1/r; exits non-zero if the check fails.
//!
//! `cargo run --release -p gls-core --example fit`
use gls_core::fit::{descriptor, FitStatus};
use gls_core::sums::Sums;

fn main() {
    let (n, r, t) = (4000, 2.0, 0.8);
    let golden = std::f64::consts::PI * (3.0 - 5f64.sqrt());
    let mut positions = Vec::with_capacity(n);
    let mut normals = Vec::with_capacity(n);
    for i in 0..n {
        let z = 1.0 - 2.0 * (i as f64 + 0.5) / n as f64;
        let (q, a) = ((1.0 - z * z).sqrt(), golden * i as f64);
        let u = [q * a.cos(), q * a.sin(), z];
        positions.push([r * u[0], r * u[1], r * u[2]]);
        normals.push(u);
    }
    let p = positions[n / 3];
    let sums = Sums::brute_force(&positions, &normals, &p, t);
    let d = descriptor(&sums, t);
    println!(
        "sphere of radius {r}, {n} points; point {} at scale t = {t}: {} neighbours, {}",
        n / 3,
        d.n_neighbors,
        d.status.as_str()
    );
    println!("tau   = {:+.3e} (offset to the fitted sphere; 0 on the surface)", d.tau);
    println!("kappa = {:.6} (1/r = {:.6})", d.kappa, 1.0 / r);
    println!("phi   = {:.6} (fitness; 1 for a perfect sphere)", d.phi);
    let err = (d.kappa * r - 1.0).abs();
    println!("relative error of kappa: {err:.2e}");
    if d.status != FitStatus::Stable || err > 1e-3 || d.tau.abs() > 1e-3 * t {
        eprintln!("fit: FAILED (expected a stable fit with kappa within 0.1% of 1/r)");
        std::process::exit(1);
    }
    println!("fit: ok");
}
