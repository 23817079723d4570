//! The oriented algebraic sphere fit and the GLS descriptor with its exact scale derivatives
//! (GLS.md "Fit at one (p, t)" and "Scale derivatives and geometric variation").
//!
//! From the [`Sums`] of a neighbourhood (local frame centred at p):
//! - `u_q = ½ (Sxn − Sx·Sn/W) / (Sxx − |Sx|²/W)`, `u_l = (Sn − 2 u_q Sx)/W`, `u_c = −(u_l·Sx + u_q Sxx)/W`;
//! - Pratt norm `P = |u_l|² − 4 u_c u_q`;
//! - `τ = u_c/√P`, `η = u_l/|u_l|`, `κ = 2 u_q/√P`, `φ = P` (Ponca's fitness is 1 − P);
//! - `v = (∂τ/∂t)² + (t |∂η/∂t|)² + (t² ∂κ/∂t)²` (Eq. 4.9, α = β = γ = 1).
//!
//! The same code runs on [`Dual`] numbers, so every derivative is exact (no finite differences).
//! Status as in Ponca: undefined when W = 0 or fewer than D neighbours, unstable below 2·D,
//! stable otherwise; we also call a fit undefined when P ≤ 0 or the result is not finite, so
//! that NaN never leaks out as a value of a defined fit. When the denominator
//! `Sxx − |Sx|²/W` vanishes (|·| < 1e-12 · max(Sxx, |Sx|²/W), all neighbours on one point)
//! the fit falls back to a plane (u_q = 0), as Ponca does.

use crate::dual::Dual;
use crate::math::Real;
use crate::sums::Sums;

/// Ponca's `FIT_RESULT` (without `conflict`, which cannot occur here).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum FitStatus {
    Stable,
    Unstable,
    Undefined,
}

impl FitStatus {
    pub fn as_str(self) -> &'static str {
        match self {
            FitStatus::Stable => "stable",
            FitStatus::Unstable => "unstable",
            FitStatus::Undefined => "undefined",
        }
    }

    /// Status from the neighbour count alone (Ponca's thresholds).
    pub fn from_count(count: usize, dim: usize) -> FitStatus {
        if count < dim {
            FitStatus::Undefined
        } else if count < 2 * dim {
            FitStatus::Unstable
        } else {
            FitStatus::Stable
        }
    }

    pub fn is_defined(self) -> bool {
        self != FitStatus::Undefined
    }

    /// The one numeric encoding of a status, used by the wasm rows, the GPU buffers and the
    /// WGSL kernels (`STATUS_*` in shaders/gls_common.wgsl): 0 stable, 1 unstable, 2 undefined.
    ///
    /// ```
    /// use gls_core::fit::FitStatus;
    /// for s in [FitStatus::Stable, FitStatus::Unstable, FitStatus::Undefined] {
    ///     assert_eq!(FitStatus::from_code(s.code()), Some(s));
    /// }
    /// assert_eq!((FitStatus::Stable.code(), FitStatus::Undefined.code()), (0, 2));
    /// ```
    pub const fn code(self) -> u32 {
        match self {
            FitStatus::Stable => 0,
            FitStatus::Unstable => 1,
            FitStatus::Undefined => 2,
        }
    }

    /// The status of a [`FitStatus::code`]; `None` for any other number.
    pub const fn from_code(code: u32) -> Option<FitStatus> {
        match code {
            0 => Some(FitStatus::Stable),
            1 => Some(FitStatus::Unstable),
            2 => Some(FitStatus::Undefined),
            _ => None,
        }
    }
}

/// The GLS descriptor of one (p, t) and its scale derivatives. All values are NaN when
/// `status` is [`FitStatus::Undefined`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Descriptor<const D: usize> {
    pub t: Real,
    /// Signed offset from p to the fitted sphere (a length; > 0 on the side the normals point to).
    pub tau: Real,
    /// Unit normal of the fitted sphere at p.
    pub eta: [Real; D],
    /// Signed curvature (> 0 where the normals diverge).
    pub kappa: Real,
    /// Pratt norm P of the un-normalised fit (≈ 1 on clean data).
    pub phi: Real,
    pub dtau: Real,
    pub deta: [Real; D],
    pub dkappa: Real,
    /// Geometric variation (dimension-less).
    pub v: Real,
    pub n_neighbors: usize,
    pub status: FitStatus,
}

impl<const D: usize> Descriptor<D> {
    pub fn undefined(t: Real, n_neighbors: usize) -> Self {
        let nan = Real::NAN;
        Descriptor {
            t,
            tau: nan,
            eta: [nan; D],
            kappa: nan,
            phi: nan,
            dtau: nan,
            deta: [nan; D],
            dkappa: nan,
            v: nan,
            n_neighbors,
            status: FitStatus::Undefined,
        }
    }

    /// This descriptor if every value is finite, else the undefined one at its scale: a fit
    /// that overflowed never leaks a NaN or an infinity as a value.
    pub fn finite_or_undefined(self) -> Self {
        let finite = [self.tau, self.kappa, self.phi, self.dtau, self.dkappa, self.v]
            .iter()
            .chain(self.eta.iter())
            .chain(self.deta.iter())
            .all(|x| x.is_finite());
        if finite {
            self
        } else {
            Descriptor::undefined(self.t, self.n_neighbors)
        }
    }
}

/// The un-normalised algebraic sphere `u_c + u_l·x + u_q |x|²` in the local frame, with t-derivatives.
#[derive(Clone, Copy, Debug)]
pub struct AlgebraicSphere<const D: usize> {
    pub uc: Dual,
    pub ul: [Dual; D],
    pub uq: Dual,
}

/// Oriented sphere fit (Guennebaud & Gross) on the sums. `None` when W = 0 or the plane
/// fallback has no gradient.
pub fn fit_sphere<const D: usize>(s: &Sums<D>) -> Option<AlgebraicSphere<D>> {
    if !(s.w.v > 0.0) {
        return None;
    }
    let inv_w = Dual::constant(1.0) / s.w;
    let sx_sn = dot_dual(&s.sx, &s.sn);
    let sx_sx = dot_dual(&s.sx, &s.sx);
    let num = s.sxn - sx_sn * inv_w;
    let den1 = sx_sx * inv_w;
    let den = s.sxx - den1;
    let uq = if den.v.abs() < 1e-12 * s.sxx.v.max(den1.v) { Dual::ZERO } else { num / den * 0.5 };
    let mut ul = [Dual::ZERO; D];
    for k in 0..D {
        ul[k] = (s.sn[k] - s.sx[k] * uq * 2.0) * inv_w;
    }
    let uc = -(dot_dual(&ul, &s.sx) + uq * s.sxx) * inv_w;
    if dot_dual(&ul, &ul).v == 0.0 && uq.v == 0.0 {
        return None;
    }
    Some(AlgebraicSphere { uc, ul, uq })
}

/// The descriptor at scale `t` from the neighbourhood sums.
///
/// ```
/// use gls_core::fit::{descriptor, FitStatus};
/// use gls_core::sums::Sums;
/// // A circle of radius 1 in 2D, 720 points, outward normals; fitted at (1, 0), scale 0.5.
/// let (pos, nrm): (Vec<[f64; 2]>, Vec<[f64; 2]>) = (0..720).map(|i| {
///     let a = i as f64 * std::f64::consts::TAU / 720.0;
///     ([a.cos(), a.sin()], [a.cos(), a.sin()])
/// }).unzip();
/// let d = descriptor(&Sums::brute_force(&pos, &nrm, &[1.0, 0.0], 0.5), 0.5);
/// assert_eq!(d.status, FitStatus::Stable);
/// assert!((d.kappa - 1.0).abs() < 1e-9 && d.tau.abs() < 1e-9 && (d.phi - 1.0).abs() < 1e-9);
/// ```
pub fn descriptor<const D: usize>(s: &Sums<D>, t: Real) -> Descriptor<D> {
    let status = FitStatus::from_count(s.count, D);
    if !status.is_defined() {
        return Descriptor::undefined(t, s.count);
    }
    let Some(sphere) = fit_sphere(s) else {
        return Descriptor::undefined(t, s.count);
    };
    let AlgebraicSphere { uc, ul, uq } = sphere;
    let pratt = dot_dual(&ul, &ul) - uc * uq * 4.0;
    if !(pratt.v > 0.0) {
        return Descriptor::undefined(t, s.count);
    }
    let sqrt_p = pratt.sqrt();
    let tau = uc / sqrt_p;
    let kappa = uq * 2.0 / sqrt_p;
    let ul_norm = dot_dual(&ul, &ul).sqrt();
    let mut eta = [0.0; D];
    let mut deta = [0.0; D];
    let mut deta2 = 0.0;
    for k in 0..D {
        let e = ul[k] / ul_norm;
        eta[k] = e.v;
        deta[k] = e.d;
        deta2 += e.d * e.d;
    }
    let v = tau.d * tau.d + t * t * deta2 + (t * t * kappa.d).powi(2);
    let d = Descriptor {
        t,
        tau: tau.v,
        eta,
        kappa: kappa.v,
        phi: pratt.v,
        dtau: tau.d,
        deta,
        dkappa: kappa.d,
        v,
        n_neighbors: s.count,
        status,
    };
    d.finite_or_undefined()
}

#[inline]
fn dot_dual<const D: usize>(a: &[Dual; D], b: &[Dual; D]) -> Dual {
    let mut s = Dual::ZERO;
    for k in 0..D {
        s = s + a[k] * b[k];
    }
    s
}
