//! The weighted sums of one neighbourhood and their t-derivatives (GLS.md "Fit at one (p, t)").
//!
//! In the local frame centred at the evaluation point p (`x_i = q_i − p`):
//! `W = Σ w_i`, `Sx = Σ w_i x_i`, `Sn = Σ w_i n_i`, `Sxn = Σ w_i (x_i·n_i)`, `Sxx = Σ w_i |x_i|²`,
//! each held as a [`Dual`] whose derivative part uses `∂w_i/∂t` (the neighbour set is fixed:
//! w and ∂w/∂t both vanish at d = t, so this is the true derivative).

use crate::dual::Dual;
use crate::math::{dot, sub, Real, Vector};
use crate::weight::{weight, weight_dt};

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sums<const D: usize> {
    pub w: Dual,
    pub sx: [Dual; D],
    pub sn: [Dual; D],
    pub sxn: Dual,
    pub sxx: Dual,
    /// Number of neighbours with w > 0 (d < t), the evaluation point included when it is a cloud point.
    pub count: usize,
}

impl<const D: usize> Default for Sums<D> {
    fn default() -> Self {
        Sums {
            w: Dual::ZERO,
            sx: [Dual::ZERO; D],
            sn: [Dual::ZERO; D],
            sxn: Dual::ZERO,
            sxx: Dual::ZERO,
            count: 0,
        }
    }
}

impl<const D: usize> Sums<D> {
    /// Adds one neighbour given in local coordinates `x` with normal `n`, at scale `t`.
    /// A neighbour with `|x| >= t` adds nothing.
    pub fn add_local(&mut self, x: &Vector<D>, n: &Vector<D>, t: Real) {
        let d2 = dot(x, x);
        let w = weight(d2, t);
        if w <= 0.0 {
            return;
        }
        let dw = weight_dt(d2, t);
        let wd = Dual::new(w, dw);
        self.w = self.w + wd;
        for k in 0..D {
            self.sx[k] = self.sx[k] + wd * x[k];
            self.sn[k] = self.sn[k] + wd * n[k];
        }
        self.sxn = self.sxn + wd * dot(x, n);
        self.sxx = self.sxx + wd * d2;
        self.count += 1;
    }

    /// The plain twin of the multi-scale driver: every point of the cloud, one by one.
    pub fn brute_force(
        positions: &[Vector<D>],
        normals: &[Vector<D>],
        p: &Vector<D>,
        t: Real,
    ) -> Self {
        let mut s = Sums::default();
        for (q, n) in positions.iter().zip(normals) {
            s.add_local(&sub(q, p), n, t);
        }
        s
    }
}
