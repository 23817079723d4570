//! Forward-mode dual numbers `v + d·ε` (ε² = 0): running the fitting code on them gives
//! the value and its exact derivative with respect to one parameter (here the scale t).

use std::ops::{Add, Div, Mul, Neg, Sub};

#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Dual {
    /// The value.
    pub v: f64,
    /// Its derivative.
    pub d: f64,
}

impl Dual {
    pub const ZERO: Dual = Dual { v: 0.0, d: 0.0 };

    pub fn new(v: f64, d: f64) -> Self {
        Dual { v, d }
    }

    pub fn constant(v: f64) -> Self {
        Dual { v, d: 0.0 }
    }

    pub fn sqrt(self) -> Self {
        let s = self.v.sqrt();
        Dual { v: s, d: self.d / (2.0 * s) }
    }
}

impl Add for Dual {
    type Output = Dual;
    #[inline]
    fn add(self, o: Dual) -> Dual {
        Dual { v: self.v + o.v, d: self.d + o.d }
    }
}

impl Sub for Dual {
    type Output = Dual;
    #[inline]
    fn sub(self, o: Dual) -> Dual {
        Dual { v: self.v - o.v, d: self.d - o.d }
    }
}

impl Mul for Dual {
    type Output = Dual;
    #[inline]
    fn mul(self, o: Dual) -> Dual {
        Dual { v: self.v * o.v, d: self.d * o.v + self.v * o.d }
    }
}

impl Mul<f64> for Dual {
    type Output = Dual;
    #[inline]
    fn mul(self, s: f64) -> Dual {
        Dual { v: self.v * s, d: self.d * s }
    }
}

impl Div for Dual {
    type Output = Dual;
    #[inline]
    fn div(self, o: Dual) -> Dual {
        let q = self.v / o.v;
        Dual { v: q, d: (self.d - q * o.d) / o.v }
    }
}

impl Neg for Dual {
    type Output = Dual;
    #[inline]
    fn neg(self) -> Dual {
        Dual { v: -self.v, d: -self.d }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn derivatives_of_a_rational_expression() {
        // f(t) = sqrt(t) * t / (1 + t^2) at t = 2: f' = (3/2 t^{1/2}(1+t^2) - t^{3/2} 2t) / (1+t^2)^2
        let t = Dual::new(2.0, 1.0);
        let f = t.sqrt() * t / (Dual::constant(1.0) + t * t);
        let tv: f64 = 2.0;
        let want =
            (1.5 * tv.sqrt() * (1.0 + tv * tv) - tv.powf(1.5) * 2.0 * tv) / (1.0 + tv * tv).powi(2);
        assert!((f.v - tv.powf(1.5) / 5.0).abs() < 1e-15);
        assert!((f.d - want).abs() < 1e-15);
    }
}
