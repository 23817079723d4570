//! The smooth pair weights of the thesis (eq. 5.1, 5.2 and their combination), so that pairs
//! fade in and out instead of popping at the thresholds:
//!
//! - distance: `f_d(d) = ((d/d_T)² − 1)²` for `0 ≤ d ≤ d_T`, else 0;
//! - normals (fracture faces face each other), `c = n_a · n_b` in one frame:
//!   `f_n(c) = (((1 + c)/(1 − o_T))² − 1)²` for `−1 ≤ c ≤ −o_T`, else 0;
//! - combined: `B(d, c, α) = exp(−α / f_d) · exp(−(1 − α) / f_n) / exp(−1)` in `[0, 1]`;
//!   a zero of `f_d` or `f_n` rejects the pair (weight 0).

/// Distance decay `f_d`.
#[inline(always)]
pub fn f_d(d: f64, d_t: f64) -> f64 {
    if !(d >= 0.0) || d > d_t {
        return 0.0;
    }
    let x = d / d_t;
    let u = x * x - 1.0;
    u * u
}

/// Normal-coherence decay `f_n`, from `c = n_a · n_b` (−1 for exactly opposite normals).
#[inline(always)]
pub fn f_n(c: f64, o_t: f64) -> f64 {
    if !(c >= -1.0 - 1e-12) || c > -o_t {
        return 0.0;
    }
    let x = (1.0 + c).max(0.0) / (1.0 - o_t);
    let u = x * x - 1.0;
    u * u
}

/// The combined weight `B(d, c, α)`, in `[0, 1]`, 0 when either decay is 0.
#[inline(always)]
pub fn combined(fd: f64, fnn: f64, alpha: f64) -> f64 {
    if fd <= 0.0 || fnn <= 0.0 {
        return 0.0;
    }
    (1.0 - alpha / fd - (1.0 - alpha) / fnn).exp()
}

/// `B(d, c, α)` from the distance and the normals' dot product.
#[inline(always)]
pub fn pair_weight(d: f64, c: f64, d_t: f64, o_t: f64, alpha: f64) -> f64 {
    combined(f_d(d, d_t), f_n(c, o_t), alpha)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn weights_are_one_at_perfect_contact_and_fade_to_zero() {
        assert!((pair_weight(0.0, -1.0, 1.0, 0.5, 0.5) - 1.0).abs() < 1e-12);
        assert_eq!(pair_weight(1.0, -1.0, 1.0, 0.5, 0.5), 0.0);
        assert_eq!(pair_weight(0.2, -0.4, 1.0, 0.5, 0.5), 0.0);
        assert_eq!(pair_weight(0.2, 0.9, 1.0, 0.5, 0.5), 0.0);
        // continuity at the thresholds: weight tends to 0 as d → d_T and c → −o_T
        assert!(pair_weight(0.999, -1.0, 1.0, 0.5, 0.5) < 1e-10);
        assert!(pair_weight(0.0, -0.5001, 1.0, 0.5, 0.5) < 1e-10);
        // monotone in d
        let mut last = 2.0;
        for k in 0..20 {
            let w = pair_weight(k as f64 * 0.05, -0.95, 1.0, 0.5, 0.5);
            assert!(w <= last && (0.0..=1.0).contains(&w));
            last = w;
        }
        // α = 1: distance only (normals only gate), α = 0: normals only
        assert!((pair_weight(0.0, -0.6, 1.0, 0.5, 1.0) - 1.0).abs() < 1e-12);
        assert!((pair_weight(0.5, -1.0, 1.0, 0.5, 0.0) - 1.0).abs() < 1e-12);
    }
}
