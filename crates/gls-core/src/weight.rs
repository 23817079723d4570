//! The smooth GLS kernel and its scale derivative (GLS.md "Fit at one (p, t)").
//!
//! `w(d, t) = (d²/t² − 1)²` for `d < t`, else 0; `∂w/∂t = 4 d²/t³ · (1 − d²/t²)` (positive:
//! a weight grows with t; the thesis's appendix A prints the opposite sign).
//! Both are polynomials in d², which is what lets the multi-scale driver feed every
//! scale from one traversal: `w = 1 − 2 d²/t² + d⁴/t⁴` and `∂w/∂t = (4/t³)(d² − d⁴/t²)`.

use crate::math::Real;

/// `w(d, t)` from `d² = distance_squared`, with the strict neighbour rule `d < t`.
#[inline]
pub fn weight(distance_squared: Real, t: Real) -> Real {
    if distance_squared < t * t {
        let x = distance_squared / (t * t) - 1.0;
        x * x
    } else {
        0.0
    }
}

/// `∂w/∂t` at fixed d (0 outside the ball, like w).
#[inline]
pub fn weight_dt(distance_squared: Real, t: Real) -> Real {
    if distance_squared < t * t {
        4.0 * distance_squared / (t * t * t) * (1.0 - distance_squared / (t * t))
    } else {
        0.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn kernel_values_and_derivative_against_finite_differences() {
        assert_eq!(weight(0.0, 1.0), 1.0);
        assert_eq!(weight(1.0, 1.0), 0.0);
        assert_eq!(weight(2.0, 1.0), 0.0);
        for &(d2, t) in &[(0.1, 1.0), (0.5, 0.9), (0.01, 0.2), (3.0, 2.0)] {
            let h = 1e-6 * t;
            let fd = (weight(d2, t + h) - weight(d2, t - h)) / (2.0 * h);
            assert!((fd - weight_dt(d2, t)).abs() < 1e-7 * (1.0 + fd.abs()), "d2 {d2} t {t}");
            assert!(weight_dt(d2, t) > 0.0);
        }
    }
}
