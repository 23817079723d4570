//! Multi-scale dissimilarity and similarity queries (GLS.md "Dissimilarity and similarity
//! queries"; thesis §4.1.3, Eq. 4.10–4.11).
//!
//! - Per-scale dissimilarity of two points at one scale t:
//!   `d_pq(t) = (τ_p − τ_q)²/t² + t²(κ_p − κ_q)² + (φ_p − φ_q)²`, i.e. the squared distance of the
//!   dimension-less triples `(τ/t, tκ, φ)` ([`scale_free`]); η is ignored (rotation invariance).
//! - Multi-scale: `D_pq = Σ_i d_pq(t_i) h(t_i)` with the **box prior** h: `h_i = 1/m` for the m
//!   analysed scales inside the user's interval, 0 elsewhere ([`box_prior`]).
//! - **Undefined fits**: a scale where p's or q's fit is undefined (NaN) is left out and the
//!   prior is renormalised over the remaining scales of the interval; when none remains, D is NaN
//!   (never "similar").
//! - **Local variation**: the thesis also refines the prior with the local geometric variation.
//!   We do not: h is exactly the box the user chose, so the highlighted set depends only on what
//!   the user set, and the batch twin (`pharos similar`) needs nothing but the interval. v is
//!   shown beside it (profile panel, pertinent scales) to help the user place the box.
//!
//! [`dissimilarity`] is the plain f64 reference; [`DescriptorTable`] keeps the fields compactly
//! (f32, scale-major: one contiguous array per scale and field) so that a query over every point
//! is a few streaming passes ([`DescriptorTable::dissimilarity_from`]), tested against the
//! reference.

use crate::fit::Descriptor;
use crate::math::Real;

/// The dimension-less fields of the per-scale dissimilarity: `(τ/t, tκ, φ)`.
pub fn scale_free<const D: usize>(d: &Descriptor<D>) -> [Real; 3] {
    [d.tau / d.t, d.t * d.kappa, d.phi]
}

/// `d_pq(t)` from the dimension-less triples of p and q at the same scale (NaN if either is).
pub fn scale_dissimilarity(p: &[Real; 3], q: &[Real; 3]) -> Real {
    (p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2) + (p[2] - q[2]).powi(2)
}

/// The box prior over the analysed scales: `1/m` on the m scales with `tlo ≤ t ≤ thi`
/// (a relative tolerance of 1e-9 keeps a bound typed from a printed scale inside), 0 elsewhere.
/// Fails when the interval holds no analysed scale.
pub fn box_prior(scales: &[Real], tlo: Real, thi: Real) -> Result<Vec<Real>, String> {
    if tlo.is_nan() || thi.is_nan() || tlo > thi {
        return Err(format!(
            "the scale interval [{tlo}, {thi}] is empty (tlo must be at most thi)"
        ));
    }
    let inside = |t: Real| t >= tlo * (1.0 - 1e-9) && t <= thi * (1.0 + 1e-9);
    let m = scales.iter().filter(|&&t| inside(t)).count();
    if m == 0 {
        let range = match (scales.first(), scales.last()) {
            (Some(a), Some(b)) => format!("{a} to {b}"),
            _ => "none".into(),
        };
        return Err(format!(
            "no analysed scale lies in [{tlo}, {thi}] (the scales run from {range})"
        ));
    }
    Ok(scales.iter().map(|&t| if inside(t) { 1.0 / m as Real } else { 0.0 }).collect())
}

/// The box prior over the scale indices `lo..=hi` (clamped to the `s` scales; empty → all zero).
pub fn box_prior_indices(s: usize, lo: usize, hi: usize) -> Vec<Real> {
    let hi = hi.min(s.saturating_sub(1));
    if s == 0 || lo > hi {
        return vec![0.0; s];
    }
    let w = 1.0 / (hi - lo + 1) as Real;
    (0..s).map(|k| if (lo..=hi).contains(&k) { w } else { 0.0 }).collect()
}

/// The reference `D_pq = Σ_i d_pq(t_i) h_i` from the triples of p and q at every scale, with
/// undefined scales left out and h renormalised over the rest (NaN when nothing remains).
pub fn dissimilarity(p: &[[Real; 3]], q: &[[Real; 3]], h: &[Real]) -> Real {
    assert!(
        p.len() == h.len() && q.len() == h.len(),
        "dissimilarity: one triple and one weight per scale"
    );
    let (mut sum, mut weight) = (0.0, 0.0);
    for k in 0..h.len() {
        if h[k] > 0.0 {
            let d = scale_dissimilarity(&p[k], &q[k]);
            if d.is_finite() {
                sum += h[k] * d;
                weight += h[k];
            }
        }
    }
    if weight > 0.0 {
        sum / weight
    } else {
        Real::NAN
    }
}

/// The stored fields of a [`DescriptorTable`], in storage order.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(u32)]
pub enum Field {
    /// τ/t
    TauOverT = 0,
    /// tκ
    KappaT = 1,
    /// φ
    Phi = 2,
    /// v
    V = 3,
}

impl Field {
    pub const ALL: [Field; 4] = [Field::TauOverT, Field::KappaT, Field::Phi, Field::V];

    pub fn from_index(i: u32) -> Option<Field> {
        Field::ALL.get(i as usize).copied()
    }
}

const FIELDS: usize = 4;

/// Descriptors of n points at S scales, compact: f32, one contiguous array of n values per
/// (scale, field), fields `(τ/t, tκ, φ, v)` ([`Field`]); NaN where undefined or not yet stored.
/// 16 bytes per (point, scale): 64 MB for 200k points × 20 scales.
#[derive(Clone, Debug)]
pub struct DescriptorTable {
    n: usize,
    scales: Vec<Real>,
    data: Vec<f32>,
}

impl DescriptorTable {
    /// An empty table (every value NaN) for `n` points at `scales`.
    pub fn new(n: usize, scales: &[Real]) -> Self {
        DescriptorTable {
            n,
            scales: scales.to_vec(),
            data: vec![f32::NAN; n * scales.len() * FIELDS],
        }
    }

    pub fn len(&self) -> usize {
        self.n
    }

    pub fn is_empty(&self) -> bool {
        self.n == 0
    }

    pub fn scales(&self) -> &[Real] {
        &self.scales
    }

    fn offset(&self, k: usize, f: Field) -> usize {
        (k * FIELDS + f as usize) * self.n
    }

    /// Stores point `i`'s descriptor at scale index `k`.
    pub fn set<const D: usize>(&mut self, i: usize, k: usize, d: &Descriptor<D>) {
        let v = scale_free(d);
        let o = self.offset(k, Field::TauOverT);
        let n = self.n;
        self.data[o + i] = v[0] as f32;
        self.data[o + n + i] = v[1] as f32;
        self.data[o + 2 * n + i] = v[2] as f32;
        self.data[o + 3 * n + i] = d.v as f32;
    }

    /// Stores point `i`'s dimension-less values at scale index `k` directly.
    pub fn set_values(
        &mut self,
        i: usize,
        k: usize,
        tau_over_t: f32,
        kappa_t: f32,
        phi: f32,
        v: f32,
    ) {
        let o = self.offset(k, Field::TauOverT);
        let n = self.n;
        self.data[o + i] = tau_over_t;
        self.data[o + n + i] = kappa_t;
        self.data[o + 2 * n + i] = phi;
        self.data[o + 3 * n + i] = v;
    }

    /// Stores point-major rows (`rows[r * S + k]` is point `first + r` at scale k), as returned by
    /// [`crate::multiscale::MultiScale::evaluate_points`] for consecutive points.
    pub fn set_rows<const D: usize>(&mut self, first: usize, rows: &[Descriptor<D>]) {
        let s = self.scales.len();
        for (r, d) in rows.iter().enumerate() {
            self.set(first + r / s, r % s, d);
        }
    }

    /// The n values of one field at scale index `k`.
    pub fn field(&self, f: Field, k: usize) -> &[f32] {
        let o = self.offset(k, f);
        &self.data[o..o + self.n]
    }

    /// One point's value of `f` at every scale.
    pub fn profile(&self, i: usize, f: Field) -> Vec<Real> {
        (0..self.scales.len()).map(|k| self.field(f, k)[i] as Real).collect()
    }

    /// Point `i`'s `(τ/t, tκ, φ)` at every scale.
    pub fn triples(&self, i: usize) -> Vec<[Real; 3]> {
        (0..self.scales.len())
            .map(|k| {
                [Field::TauOverT, Field::KappaT, Field::Phi].map(|f| self.field(f, k)[i] as Real)
            })
            .collect()
    }

    /// `f_v` of every point ([`crate::pertinence::feature_value`], the same sum in the same
    /// order), streamed scale by scale: each tanh and each ln(t_k/t_{k−1}) is taken once (the
    /// browser computes this for 200k points × 20 scales when an analysis ends).
    pub fn feature_values(&self) -> Vec<f32> {
        let tanh_of = |k: usize| -> Vec<Real> {
            self.field(Field::V, k)
                .iter()
                .map(|&v| if v.is_finite() { (v as Real).tanh() } else { Real::NAN })
                .collect()
        };
        let mut sum = vec![0.0; self.n];
        let mut prev = if self.scales.is_empty() { Vec::new() } else { tanh_of(0) };
        for k in 1..self.scales.len() {
            let step = (self.scales[k] / self.scales[k - 1]).ln();
            let cur = tanh_of(k);
            for ((o, &a), &b) in sum.iter_mut().zip(&prev).zip(&cur) {
                if a.is_finite() && b.is_finite() {
                    *o += 0.5 * (a + b) * step;
                }
            }
            prev = cur;
        }
        sum.into_iter().map(|f| f as f32).collect()
    }

    /// `D` from the query point `p` to every point, with the prior `h` (one weight per scale),
    /// undefined scales handled as in [`dissimilarity`]. Streams over the scales with `h > 0`.
    pub fn dissimilarity_from(&self, p: usize, h: &[Real]) -> Vec<f32> {
        assert_eq!(h.len(), self.scales.len(), "dissimilarity_from: one weight per scale");
        assert!(p < self.n, "dissimilarity_from: point {p} out of range");
        let mut sum = vec![0.0f32; self.n];
        let mut weight = vec![0.0f32; self.n];
        for (k, &hk) in h.iter().enumerate() {
            if hk.is_nan() || hk <= 0.0 {
                continue;
            }
            let (a, b, c) = (
                self.field(Field::TauOverT, k),
                self.field(Field::KappaT, k),
                self.field(Field::Phi, k),
            );
            let (ap, bp, cp) = (a[p], b[p], c[p]);
            if !(ap.is_finite() && bp.is_finite() && cp.is_finite()) {
                continue;
            }
            let hk = hk as f32;
            for i in 0..self.n {
                let (da, db, dc) = (a[i] - ap, b[i] - bp, c[i] - cp);
                let d = da * da + db * db + dc * dc;
                // NaN (an undefined fit of point i) fails the comparison and adds nothing.
                let ok = d <= f32::MAX;
                sum[i] += if ok { hk * d } else { 0.0 };
                weight[i] += if ok { hk } else { 0.0 };
            }
        }
        sum.iter().zip(&weight).map(|(&s, &w)| if w > 0.0 { s / w } else { f32::NAN }).collect()
    }
}
