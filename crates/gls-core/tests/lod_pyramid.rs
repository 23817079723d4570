//! The LOD pyramid itself: its exact plan reproduces the multi-scale driver, merged levels keep
//! count, mass and moments, plans use coarser levels for larger scales, and a sphere keeps its
//! curvature. (The error of LOD against exact on the oracle clouds and scans: tests/lod.rs.)
use gls_core::lod::{Pyramid, DEFAULT_FRACTION, MIN_PLANNED_SAMPLES};
use gls_core::math::Real;
use gls_core::multiscale::MultiScale;
use gls_core::point_set::PointSet;

fn sphere(n: usize) -> PointSet<3> {
    // Fibonacci sphere of radius 2, outward normals.
    let golden = std::f64::consts::PI * (3.0 - 5f64.sqrt());
    let mut pos = Vec::new();
    let mut nrm = Vec::new();
    for i in 0..n {
        let y = 1.0 - 2.0 * (i as f64 + 0.5) / n as f64;
        let r = (1.0 - y * y).sqrt();
        let a = golden * i as f64;
        let u = [r * a.cos(), y, r * a.sin()];
        pos.push([2.0 * u[0], 2.0 * u[1], 2.0 * u[2]]);
        nrm.push(u);
    }
    PointSet::new(pos, nrm).unwrap()
}

#[test]
fn exact_plan_reproduces_the_multiscale_driver() {
    let set = sphere(4000);
    let scales =
        gls_core::scales::scale_set(0.08, 1.5, 9, gls_core::scales::Spacing::Geometric).unwrap();
    let pyr = Pyramid::exact(&set);
    let plan = Pyramid::<3>::exact_plan(&scales);
    let points: Vec<usize> = (0..set.len()).step_by(97).collect();
    let ours = pyr.evaluate_points(&set.positions, &points, &scales, &plan);
    let want = MultiScale::new(&set).evaluate_points(&points, &scales);
    for (a, b) in ours.iter().zip(&want) {
        assert_eq!(a.n_neighbors, b.n_neighbors);
        assert_eq!(a.status, b.status);
        if !a.status.is_defined() {
            continue;
        }
        // One segment from t_min to t_max (T/t up to 19): s = T² − d² costs about (T/t)⁴ ulps
        // at the smallest scales (the LOD plan's level-0 segment spans T/t ≈ 3).
        let t = a.t;
        for (x, y) in [
            (a.tau / t, b.tau / t),
            (t * a.kappa, t * b.kappa),
            (a.phi, b.phi),
            (t * t * a.dkappa, t * t * b.dkappa),
            (a.v, b.v),
        ] {
            assert!((x - y).abs() <= 1e-6 * (1.0 + y.abs()), "{x} vs {y}");
        }
    }
}

#[test]
fn merged_levels_keep_count_mass_and_moments() {
    let set = sphere(3000);
    let pyr = Pyramid::build(&set, DEFAULT_FRACTION);
    assert!(pyr.levels.len() >= 3, "levels: {}", pyr.levels.len());
    for level in &pyr.levels[1..] {
        let total: Real = level.samples.iter().map(|s| s.weight).sum();
        assert_eq!(total, set.len() as Real);
        let mut cx = [0.0; 3];
        for s in &level.samples {
            for k in 0..3 {
                cx[k] += s.weight * s.position[k];
            }
        }
        let mut want = [0.0; 3];
        for q in &set.positions {
            for k in 0..3 {
                want[k] += q[k];
            }
        }
        for k in 0..3 {
            assert!((cx[k] - want[k]).abs() < 1e-9);
        }
        assert!(level
            .samples
            .iter()
            .all(|s| s.spread >= 0.0 && s.spread <= 3.0 * level.cell * level.cell));
        for (slot, s) in level.samples.iter().enumerate() {
            assert_eq!(level.tree.positions[slot], s.position);
        }
    }
    assert!(pyr.levels.windows(2).all(|w| w[1].samples.len() <= w[0].samples.len()));
}

#[test]
fn plan_uses_coarser_levels_for_larger_scales_in_segments() {
    let set = sphere(12000);
    let pyr = Pyramid::build(&set, DEFAULT_FRACTION);
    let scales =
        gls_core::scales::scale_set(0.05, 2.0, 20, gls_core::scales::Spacing::Geometric).unwrap();
    let plan = pyr.plan(&scales);
    assert_eq!(plan[0].level, 0);
    assert!(plan.last().unwrap().level >= 2);
    for k in 1..plan.len() {
        assert!(plan[k].level >= plan[k - 1].level);
        let same = plan[k].level == plan[k - 1].level;
        assert_eq!(plan[k].segment_start, if same { plan[k - 1].segment_start } else { k });
    }
    for (k, p) in plan.iter().enumerate() {
        assert!(pyr.levels[p.level].cell <= pyr.fraction * scales[k]);
        assert!(p.level == 0 || pyr.levels[p.level].samples.len() >= MIN_PLANNED_SAMPLES);
    }
    // the coarsest levels (fewer samples) exist but serve no scale
    assert!(pyr.levels.last().unwrap().samples.len() < MIN_PLANNED_SAMPLES);
    assert!(plan.last().unwrap().level < pyr.levels.len() - 1);
}

#[test]
fn lod_on_a_sphere_keeps_the_curvature() {
    let set = sphere(20000);
    let pyr = Pyramid::build(&set, DEFAULT_FRACTION);
    let scales = [0.3, 0.6, 1.0, 1.5];
    let plan = pyr.plan(&scales);
    assert!(plan[3].level > 0);
    for i in (0..set.len()).step_by(1999) {
        for d in pyr.evaluate_at(&set.positions[i], &scales, &plan) {
            assert!((d.kappa - 0.5).abs() < 0.005, "t {} kappa {}", d.t, d.kappa);
            assert!(d.tau.abs() / d.t < 0.005, "t {} tau {}", d.t, d.tau);
        }
    }
}
