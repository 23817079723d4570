//! Pertinence of scales (GLS.md "Pertinence"; thesis §4.4.3, Eq. 4.15): the continuous feature
//! function `f_v` of a point and the pertinent scales of its geometric-variation profile v(t).
//!
//! Everything here works on one point's profile: the analysed scales `t_1 < … < t_S` and the
//! values `v(p, t_k)` (NaN where the fit is undefined). Choices, all scale invariant (a uniform
//! scaling of the object and of the scales leaves every result unchanged, since only ratios
//! `t_k / t_1` enter):
//!
//! - **Measure: log t.** `f_v(p) = ∫ tanh(v(p, t)) d(ln t)`, by the trapezoid rule over the
//!   analysed scales, in natural-log units: `f_v ∈ [0, ln(t_S / t_1)]` (0 on a sphere, where v = 0
//!   at every scale). A segment with an undefined end contributes nothing (the fit does not exist
//!   there), so f_v counts variation only where it is measured.
//! - **Normalised log-scale axis**: `x_k = ln(t_k / t_1) / ln(t_S / t_1) ∈ [0, 1]`, the axis on
//!   which the smoothing width σ is given (σ = 0.1, as in the thesis's Figure 4.22).
//! - **Normalised profile**: `v̄_k = (v_k − min v) / (max v − min v)` over the defined scales. A
//!   flat profile (max − min below [`MIN_V_RANGE`], e.g. a sphere, where v is rounding noise) or
//!   fewer than three defined scales has no pertinent scale (μ = 0).
//! - **Smoothing**: `v̄σ(x) = Σ_k G_σ(x − x_k) v̄_k / Σ_k G_σ(x − x_k)` over the defined scales
//!   (Gaussian kernel regression: a Gaussian convolution whose weights are renormalised, so the
//!   ends of the range and undefined scales do not pull the curve towards 0).
//! - **μ**: `μ(x) = (1 − v̄σ(x − Δ)) · v̄σ(x + Δ)` with the offset Δ = σ, evaluated at the analysed
//!   scales. μ ∈ [0, 1]; it is large where a stable stretch (low variation before x) is followed by
//!   a change (high variation after x). For a step of v̄ from 0 to 1 at x₀ it peaks at x₀ with
//!   `Φ(Δ/σ)² ≈ 0.71` (Φ the normal CDF).
//! - **Pertinent scales**: the interior analysed scales where μ has a local maximum
//!   (`μ_k > μ_{k−1}` and `μ_k ≥ μ_{k+1}`) of at least [`MIN_MU`], ranked by μ, strongest first.
//!   The two end scales are never candidates: μ there depends on the variation outside the
//!   analysed range. As the thesis notes, the feature's own size lies in about `[0.6 t, t]` of a
//!   pertinent scale t (90% of the kernel's energy is inside 0.6 t).

use crate::math::Real;

/// Width of the Gaussian smoothing, on the normalised log-scale axis.
pub const SIGMA: Real = 0.1;
/// The offset Δ of μ, on the normalised log-scale axis.
pub const DELTA: Real = SIGMA;
/// The weakest local maximum of μ that counts as a pertinent scale.
pub const MIN_MU: Real = 0.05;
/// Profiles whose v varies by less than this (v is dimension-less) are flat: normalising them
/// would only amplify rounding noise.
pub const MIN_V_RANGE: Real = 1e-9;

/// One pertinent scale of a point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PertinentScale {
    /// Index into the analysed scales.
    pub index: usize,
    pub t: Real,
    pub mu: Real,
}

/// The pertinence analysis of one point's profile.
#[derive(Clone, Debug, PartialEq)]
pub struct Pertinence {
    /// `f_v` (log-t measure, see the module documentation).
    pub feature: Real,
    /// μ at each analysed scale (0 everywhere when the profile has no pertinent scale).
    pub mu: Vec<Real>,
    /// The smoothed normalised profile v̄σ at each analysed scale (0 where μ is 0 everywhere).
    pub smoothed: Vec<Real>,
    /// Pertinent scales, strongest (largest μ) first.
    pub scales: Vec<PertinentScale>,
}

/// `f_v = ∫ tanh(v) d(ln t)` over the analysed scales (trapezoid rule; segments with an
/// undefined end are skipped). `scales` strictly increasing and positive; `v` one value per scale.
pub fn feature_value(scales: &[Real], v: &[Real]) -> Real {
    assert_eq!(scales.len(), v.len(), "feature_value: one v per scale");
    let mut sum = 0.0;
    for k in 1..scales.len() {
        let (a, b) = (v[k - 1], v[k]);
        if a.is_finite() && b.is_finite() {
            sum += 0.5 * (a.tanh() + b.tanh()) * (scales[k] / scales[k - 1]).ln();
        }
    }
    sum
}

/// The normalised log-scale coordinates `x_k = ln(t_k/t_1) / ln(t_S/t_1)` (all 0 for one scale).
pub fn log_axis(scales: &[Real]) -> Vec<Real> {
    let Some((&first, &last)) = scales.first().zip(scales.last()) else {
        return Vec::new();
    };
    let span = (last / first).ln();
    scales.iter().map(|&t| if span > 0.0 { (t / first).ln() / span } else { 0.0 }).collect()
}

/// Gaussian kernel regression of the samples `(x_k, y_k)` (NaN samples skipped) at `x`.
fn smooth_at(xs: &[Real], ys: &[Real], x: Real, sigma: Real) -> Real {
    let (mut num, mut den) = (0.0, 0.0);
    for (&xk, &yk) in xs.iter().zip(ys) {
        if yk.is_finite() {
            let z = (x - xk) / sigma;
            let g = (-0.5 * z * z).exp();
            num += g * yk;
            den += g;
        }
    }
    if den > 0.0 {
        num / den
    } else {
        0.0
    }
}

/// The whole pertinence analysis of one profile, with the documented σ, Δ and [`MIN_MU`].
pub fn pertinence(scales: &[Real], v: &[Real]) -> Pertinence {
    pertinence_with(scales, v, SIGMA, DELTA)
}

/// [`pertinence`] with an explicit smoothing width and offset (normalised log-scale units).
pub fn pertinence_with(scales: &[Real], v: &[Real], sigma: Real, delta: Real) -> Pertinence {
    assert_eq!(scales.len(), v.len(), "pertinence: one v per scale");
    let s = scales.len();
    let feature = feature_value(scales, v);
    let none = Pertinence { feature, mu: vec![0.0; s], smoothed: vec![0.0; s], scales: Vec::new() };
    let defined: Vec<Real> = v.iter().copied().filter(|x| x.is_finite()).collect();
    if defined.len() < 3 {
        return none;
    }
    let lo = defined.iter().copied().fold(Real::INFINITY, Real::min);
    let hi = defined.iter().copied().fold(Real::NEG_INFINITY, Real::max);
    if hi - lo < MIN_V_RANGE {
        return none;
    }
    let xs = log_axis(scales);
    let vbar: Vec<Real> =
        v.iter().map(|&x| if x.is_finite() { (x - lo) / (hi - lo) } else { Real::NAN }).collect();
    let smoothed: Vec<Real> = xs.iter().map(|&x| smooth_at(&xs, &vbar, x, sigma)).collect();
    let mu: Vec<Real> = xs
        .iter()
        .map(|&x| {
            (1.0 - smooth_at(&xs, &vbar, x - delta, sigma))
                * smooth_at(&xs, &vbar, x + delta, sigma)
        })
        .collect();
    let mut found: Vec<PertinentScale> = (1..s.saturating_sub(1))
        .filter(|&k| mu[k] > mu[k - 1] && mu[k] >= mu[k + 1] && mu[k] >= MIN_MU)
        .map(|k| PertinentScale { index: k, t: scales[k], mu: mu[k] })
        .collect();
    found.sort_by(|a, b| b.mu.total_cmp(&a.mu).then(a.index.cmp(&b.index)));
    Pertinence { feature, mu, smoothed, scales: found }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scales::{scale_set, Spacing};

    fn geometric(n: usize) -> Vec<Real> {
        scale_set(0.01, 1.0, n, Spacing::Geometric).unwrap()
    }

    #[test]
    fn feature_value_is_the_log_t_integral_of_tanh_v() {
        let t = geometric(20);
        // Constant v: f_v = tanh(v) · ln(t_S / t_1) exactly (trapezoid is exact on constants).
        let f = feature_value(&t, &[0.5; 20]);
        assert!((f - 0.5f64.tanh() * 100f64.ln()).abs() < 1e-12, "{f}");
        // v = 0 (a sphere): f_v = 0.
        assert_eq!(feature_value(&t, &[0.0; 20]), 0.0);
        // A segment with an undefined end is skipped.
        let mut v = vec![1.0; 20];
        v[0] = Real::NAN;
        let f = feature_value(&t, &v);
        assert!((f - 1f64.tanh() * (t[19] / t[1]).ln()).abs() < 1e-12);
    }

    #[test]
    fn everything_is_scale_invariant() {
        let t = geometric(20);
        let v: Vec<Real> =
            (0..20).map(|k| if k < 12 { 0.01 } else { 0.8 + 0.01 * k as Real }).collect();
        let a = pertinence(&t, &v);
        for s in [1e-3, 7.0, 1e4] {
            let ts: Vec<Real> = t.iter().map(|x| x * s).collect();
            let b = pertinence(&ts, &v);
            assert!((a.feature - b.feature).abs() < 1e-12);
            for (x, y) in a.mu.iter().zip(&b.mu) {
                assert!((x - y).abs() < 1e-12);
            }
            assert_eq!(
                a.scales.iter().map(|p| p.index).collect::<Vec<_>>(),
                b.scales.iter().map(|p| p.index).collect::<Vec<_>>()
            );
        }
    }

    #[test]
    fn a_stable_stretch_followed_by_a_rise_is_pertinent_at_its_end() {
        // 21 scales; v low up to scale 10, then high: the stretch ends at the step.
        let t = geometric(21);
        let v: Vec<Real> = (0..21).map(|k| if k <= 10 { 0.02 } else { 2.0 }).collect();
        let p = pertinence(&t, &v);
        assert!(!p.scales.is_empty(), "{p:?}");
        let best = p.scales[0];
        // The step sits between x = 0.5 and 0.55; μ peaks there (Φ(1)² ≈ 0.71 for Δ = σ).
        assert!((10..=11).contains(&best.index), "{best:?}");
        assert!(best.mu > 0.6 && best.mu < 0.8, "{best:?}");
        assert!(p.mu.iter().all(|&m| (0.0..=1.0).contains(&m)));
    }

    #[test]
    fn two_stable_stretches_give_two_pertinent_scales_ranked_by_mu() {
        // Low, bump at 7, low, big rise from 15: two ends of stable stretches.
        let t = geometric(24);
        let v: Vec<Real> = (0..24)
            .map(|k| match k {
                6..=8 => 0.5,
                16.. => 1.0,
                _ => 0.0,
            })
            .collect();
        let p = pertinence(&t, &v);
        assert!(p.scales.len() >= 2, "{p:?}");
        assert!(p.scales.windows(2).all(|w| w[0].mu >= w[1].mu));
        let idx: Vec<usize> = p.scales.iter().map(|s| s.index).collect();
        assert!(idx.iter().any(|&k| (5..=7).contains(&k)), "{idx:?}");
        assert!(idx.iter().any(|&k| (14..=16).contains(&k)), "{idx:?}");
        // The bigger transition (to 1.0) is the strongest.
        assert!((14..=16).contains(&idx[0]), "{idx:?}");
    }

    #[test]
    fn flat_short_or_undefined_profiles_have_no_pertinent_scale() {
        let t = geometric(10);
        assert!(pertinence(&t, &[0.3; 10]).scales.is_empty());
        // Rounding noise on a sphere is not variation.
        let noise: Vec<Real> = (0..10).map(|k| 1e-20 * ((k * 7) % 5) as Real).collect();
        assert!(pertinence(&t, &noise).scales.is_empty());
        assert!(pertinence(&t[..2], &[0.0, 1.0]).scales.is_empty());
        let mut v = vec![Real::NAN; 10];
        v[3] = 1.0;
        v[4] = 0.0;
        let p = pertinence(&t, &v);
        assert!(p.scales.is_empty() && p.mu.iter().all(|&m| m == 0.0));
        // A monotone decrease (variation dies out) has no "stable then change" point.
        let dec: Vec<Real> = (0..10).map(|k| 1.0 / (1.0 + k as Real)).collect();
        assert!(
            pertinence(&t, &dec).scales.iter().all(|s| s.mu < 0.2),
            "{:?}",
            pertinence(&t, &dec)
        );
    }

    #[test]
    fn undefined_scales_are_skipped_not_zeroed() {
        // Same step profile with the first two scales undefined (too few neighbours).
        let t = geometric(21);
        let mut v: Vec<Real> = (0..21).map(|k| if k <= 10 { 0.02 } else { 2.0 }).collect();
        v[0] = Real::NAN;
        v[1] = Real::NAN;
        let p = pertinence(&t, &v);
        assert!((10..=11).contains(&p.scales[0].index), "{p:?}");
    }
}
