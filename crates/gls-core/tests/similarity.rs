//! Per-scale and multi-scale dissimilarity, box priors and the compact descriptor tables
//! against their reference definitions.
use gls_core::fit::Descriptor;
use gls_core::fit::FitStatus;
use gls_core::math::Real;
use gls_core::rng::SplitMix64;
use gls_core::similarity::*;

fn descriptor(t: Real, tau: Real, kappa: Real, phi: Real, v: Real) -> Descriptor<3> {
    let mut d = Descriptor::undefined(t, 20);
    if tau.is_finite() {
        d.tau = tau;
        d.kappa = kappa;
        d.phi = phi;
        d.v = v;
        d.status = FitStatus::Stable;
    }
    d
}

#[test]
fn per_scale_dissimilarity_is_the_formula() {
    let t = 0.5;
    let (p, q) = (descriptor(t, 0.01, 2.0, 0.9, 0.0), descriptor(t, -0.02, 1.0, 0.8, 0.0));
    let want = (0.03f64).powi(2) / (t * t) + t * t * 1.0 + 0.01;
    assert!((scale_dissimilarity(&scale_free(&p), &scale_free(&q)) - want).abs() < 1e-15);
    // Scale invariance: the object and the scale scaled by s (τ → sτ, κ → κ/s).
    let s = 13.0;
    let (ps, qs) = (
        descriptor(t * s, 0.01 * s, 2.0 / s, 0.9, 0.0),
        descriptor(t * s, -0.02 * s, 1.0 / s, 0.8, 0.0),
    );
    assert!((scale_dissimilarity(&scale_free(&ps), &scale_free(&qs)) - want).abs() < 1e-14);
}

#[test]
fn box_prior_is_normalised_over_the_interval() {
    let t = [0.1, 0.2, 0.4, 0.8];
    assert_eq!(box_prior(&t, 0.15, 0.5).unwrap(), vec![0.0, 0.5, 0.5, 0.0]);
    assert_eq!(box_prior(&t, 0.1, 0.8).unwrap(), vec![0.25; 4]);
    // Bounds typed from printed scales stay inside.
    assert_eq!(
        box_prior(&t, 0.2 * (1.0 + 1e-12), 0.2 * (1.0 + 1e-12)).unwrap(),
        vec![0.0, 1.0, 0.0, 0.0]
    );
    assert!(box_prior(&t, 0.25, 0.3).is_err());
    assert!(box_prior(&t, 0.5, 0.2).is_err());
    assert_eq!(box_prior_indices(4, 1, 2), vec![0.0, 0.5, 0.5, 0.0]);
    assert_eq!(box_prior_indices(4, 2, 9), vec![0.0, 0.0, 0.5, 0.5]);
    assert_eq!(box_prior_indices(4, 3, 1), vec![0.0; 4]);
}

#[test]
fn undefined_scales_are_left_out_and_the_prior_renormalised() {
    let p = [[0.0, 1.0, 1.0], [0.0, 1.0, 1.0], [0.0, 1.0, 1.0]];
    let q = [[0.0, 0.0, 1.0], [Real::NAN; 3], [0.0, 2.0, 1.0]];
    let h = [1.0 / 3.0; 3];
    assert!((dissimilarity(&p, &q, &h) - 1.0).abs() < 1e-15);
    assert!(dissimilarity(&p, &[[Real::NAN; 3]; 3], &h).is_nan());
    assert_eq!(dissimilarity(&p, &p, &h), 0.0);
}

/// A table of random descriptors (5% undefined), with its rows for the reference.
fn random_table(
    n: usize,
    scales: &[Real],
    seed: u64,
) -> (DescriptorTable, Vec<Vec<Descriptor<3>>>) {
    let mut rng = SplitMix64::new(seed);
    let mut table = DescriptorTable::new(n, scales);
    let mut rows = Vec::new();
    for i in 0..n {
        let row: Vec<Descriptor<3>> = scales
            .iter()
            .map(|&t| {
                let r = |rng: &mut SplitMix64| 2.0 * rng.next_f64() - 1.0;
                if rng.next_f64() < 0.05 {
                    descriptor(t, Real::NAN, 0.0, 0.0, 0.0)
                } else {
                    descriptor(
                        t,
                        0.1 * t * r(&mut rng),
                        r(&mut rng) / t,
                        0.8 + 0.2 * rng.next_f64(),
                        rng.next_f64(),
                    )
                }
            })
            .collect();
        for (k, d) in row.iter().enumerate() {
            table.set(i, k, d);
        }
        rows.push(row);
    }
    (table, rows)
}

#[test]
fn the_table_query_matches_the_reference() {
    let scales: Vec<Real> = (0..12).map(|k| 0.01 * 1.4f64.powi(k)).collect();
    let (table, rows) = random_table(3000, &scales, 0x5EED_0001);
    println!("seed 0x5EED_0001, 3000 points, 12 scales");
    for (p, lo, hi) in [(0, 0, 11), (17, 2, 5), (2999, 11, 11), (1234, 0, 0)] {
        let h = box_prior_indices(scales.len(), lo, hi);
        let fast = table.dissimilarity_from(p, &h);
        let tp: Vec<[Real; 3]> = rows[p].iter().map(scale_free).collect();
        let mut worst: Real = 0.0;
        for (i, row) in rows.iter().enumerate() {
            let tq: Vec<[Real; 3]> = row.iter().map(scale_free).collect();
            let want = dissimilarity(&tp, &tq, &h);
            let got = fast[i] as Real;
            if want.is_nan() {
                assert!(got.is_nan(), "point {i}: {got} for NaN");
            } else {
                worst = worst.max((got - want).abs() / want.max(1e-6));
            }
        }
        assert!(worst < 1e-5, "query {p} [{lo}, {hi}]: worst relative error {worst}");
        assert_eq!(
            fast[p],
            if h.iter().zip(&rows[p]).any(|(&w, d)| w > 0.0 && d.status.is_defined()) {
                0.0
            } else {
                f32::NAN
            }
        );
    }
}

#[test]
fn the_table_keeps_fields_per_scale_and_feature_values() {
    let scales = [0.1, 0.2, 0.4];
    let mut table = DescriptorTable::new(2, &scales);
    let rows: Vec<Descriptor<3>> =
        (0..6).map(|r| descriptor(scales[r % 3], 0.01, 3.0, 0.9, r as Real)).collect();
    table.set_rows(0, &rows);
    assert_eq!(table.field(Field::V, 1), &[1.0, 4.0]);
    assert_eq!(table.field(Field::KappaT, 2), &[1.2f32, 1.2f32]);
    assert_eq!(table.profile(1, Field::V), vec![3.0, 4.0, 5.0]);
    let f = table.feature_values();
    let want = gls_core::pertinence::feature_value(&scales, &[0.0, 1.0, 2.0]);
    assert!((f[0] as Real - want).abs() < 1e-6);
    assert_eq!(Field::from_index(3), Some(Field::V));
    assert_eq!(Field::from_index(4), None);
}

#[test]
fn feature_values_equal_the_feature_value_of_each_profile() {
    // 400 points × 12 geometric scales, v in (−3, 3) with undefined rows here and there: the
    // streamed table sum is the per-profile sum, to the bit.
    let scales: Vec<Real> = (0..12).map(|k| 0.01 * 1.3f64.powi(k)).collect();
    let mut rng = SplitMix64::new(11);
    let mut table = DescriptorTable::new(400, &scales);
    let mut profiles = vec![vec![0.0; scales.len()]; 400];
    let mut rows = Vec::new();
    for profile in profiles.iter_mut() {
        for (k, &t) in scales.iter().enumerate() {
            let undefined = rng.next_f64() < 0.1;
            let v = 6.0 * rng.next_f64() - 3.0;
            let d = descriptor(t, if undefined { Real::NAN } else { 0.01 }, 1.0, 0.5, v);
            profile[k] = d.v as f32 as Real;
            rows.push(d);
        }
    }
    table.set_rows(0, &rows);
    let f = table.feature_values();
    for (i, profile) in profiles.iter().enumerate() {
        let want = gls_core::pertinence::feature_value(&scales, profile) as f32;
        assert_eq!(f[i].to_bits(), want.to_bits(), "point {i}: {} vs {want}", f[i]);
    }
}
