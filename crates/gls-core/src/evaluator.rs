//! One interface for the exact and the level-of-detail GLS evaluators: callers hold a
//! `Box<dyn Evaluator<D>>` made by [`evaluator`] from a [`Mode`] and never switch by hand.
//!
//! - [`crate::multiscale::MultiScale`]: every neighbour of every scale (the exact driver).
//! - [`LodEvaluator`]: a [`Pyramid`] with the positions of the cloud; scale t is fitted on the
//!   coarsest level whose cell is at most `fraction · t` (the plan, derived from the scales on
//!   each call, so it always matches them).
//!
//! Both answer point-major rows (row `i · scales.len() + k` is `points[i]` at scale k).
//!
//! ```
//! use gls_core::evaluator::{evaluator, Mode};
//! use gls_core::point_set::PointSet;
//! // A small grid of the plane z = 0, normals up.
//! let pos: Vec<[f64; 3]> = (0..400).map(|i| [(i % 20) as f64 * 0.05, (i / 20) as f64 * 0.05, 0.0]).collect();
//! let set = PointSet::new(pos, vec![[0.0, 0.0, 1.0]; 400]).unwrap();
//! let scales = [0.2, 0.4];
//! for mode in [Mode::Exact, Mode::Lod { fraction: 0.25 }] {
//!     let ev = evaluator(&set, mode);
//!     let rows = ev.evaluate_points(&[210], &scales);
//!     assert_eq!((rows.len(), ev.levels(&scales).len()), (2, 2));
//!     assert!(rows.iter().all(|d| d.kappa.abs() < 1e-9));
//! }
//! ```

use crate::fit::Descriptor;
use crate::lod::{Pyramid, DEFAULT_FRACTION};
use crate::math::{Real, Vector};
use crate::multiscale::MultiScale;
use crate::point_set::PointSet;
use crate::sums::Sums;

/// How the descriptor is evaluated.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Mode {
    /// Every neighbour of every scale.
    Exact,
    /// Level of detail: scale t fitted on the pyramid level whose cell is at most `fraction · t`.
    Lod { fraction: Real },
}

impl Mode {
    /// Level of detail with [`DEFAULT_FRACTION`].
    pub const LOD: Mode = Mode::Lod { fraction: DEFAULT_FRACTION };

    /// "exact" or "lod".
    pub fn name(self) -> &'static str {
        match self {
            Mode::Exact => "exact",
            Mode::Lod { .. } => "lod",
        }
    }
}

/// A multi-scale GLS evaluator of one point set.
///
/// ```
/// use gls_core::evaluator::{Evaluator, Mode};
/// use gls_core::multiscale::MultiScale;
/// use gls_core::point_set::PointSet;
/// fn curvatures(ev: &dyn Evaluator<2>, scales: &[f64]) -> Vec<f64> {
///     ev.evaluate_at(&[1.0, 0.0], scales).iter().map(|d| d.kappa).collect()
/// }
/// let (pos, nrm): (Vec<[f64; 2]>, Vec<[f64; 2]>) = (0..360).map(|i| {
///     let a = (i as f64).to_radians();
///     ([a.cos(), a.sin()], [a.cos(), a.sin()])
/// }).unzip();
/// let exact = MultiScale::new(&PointSet::new(pos, nrm).unwrap());
/// assert_eq!(exact.mode(), Mode::Exact);
/// assert!(curvatures(&exact, &[0.2, 0.5]).iter().all(|k| (k - 1.0).abs() < 1e-9));
/// ```
pub trait Evaluator<const D: usize>: Send + Sync {
    /// The mode it evaluates in.
    fn mode(&self) -> Mode;
    /// The pyramid level each scale is evaluated on (0: the points themselves; all 0 when exact).
    fn levels(&self, scales: &[Real]) -> Vec<usize>;
    /// Descriptors of the cloud points `points` at every scale (strictly increasing), point-major.
    fn evaluate_points(&self, points: &[usize], scales: &[Real]) -> Vec<Descriptor<D>>;
    /// Descriptors at any position `p` for every scale.
    fn evaluate_at(&self, p: &Vector<D>, scales: &[Real]) -> Vec<Descriptor<D>>;
    /// The neighbourhood sums at `p` for every scale (what [`Evaluator::evaluate_at`] fits).
    fn sums_at(&self, p: &Vector<D>, scales: &[Real]) -> Vec<Sums<D>>;
}

/// The evaluator of `set` in `mode` (panics for a LOD fraction that is not positive and finite:
/// callers validate it at their boundary).
pub fn evaluator<const D: usize>(set: &PointSet<D>, mode: Mode) -> Box<dyn Evaluator<D>> {
    match mode {
        Mode::Exact => Box::new(MultiScale::new(set)),
        Mode::Lod { fraction } => Box::new(LodEvaluator::new(set, fraction)),
    }
}

impl<const D: usize> Evaluator<D> for MultiScale<D> {
    fn mode(&self) -> Mode {
        Mode::Exact
    }
    fn levels(&self, scales: &[Real]) -> Vec<usize> {
        vec![0; scales.len()]
    }
    fn evaluate_points(&self, points: &[usize], scales: &[Real]) -> Vec<Descriptor<D>> {
        MultiScale::evaluate_points(self, points, scales)
    }
    fn evaluate_at(&self, p: &Vector<D>, scales: &[Real]) -> Vec<Descriptor<D>> {
        MultiScale::evaluate_at(self, p, scales)
    }
    fn sums_at(&self, p: &Vector<D>, scales: &[Real]) -> Vec<Sums<D>> {
        MultiScale::sums_at(self, p, scales)
    }
}

/// The level-of-detail evaluator: the pyramid of a point set and the set's positions (queries
/// by point index), built once.
///
/// ```
/// use gls_core::evaluator::{Evaluator, LodEvaluator};
/// use gls_core::point_set::PointSet;
/// // 2000 points of the unit sphere (Fibonacci lattice), outward normals.
/// let n = 2000;
/// let pos: Vec<[f64; 3]> = (0..n).map(|i| {
///     let z = 1.0 - 2.0 * (i as f64 + 0.5) / n as f64;
///     let (r, a) = ((1.0 - z * z).sqrt(), i as f64 * 2.399963229728653);
///     [r * a.cos(), r * a.sin(), z]
/// }).collect();
/// let set = PointSet::new(pos.clone(), pos).unwrap();
/// let lod = LodEvaluator::new(&set, 0.25);
/// let scales = [0.2, 0.5, 0.9];
/// assert!(lod.levels(&scales)[2] > 0, "the largest scale runs on a merged level");
/// for d in lod.evaluate_points(&[0, 1000], &scales) {
///     assert!((d.kappa - 1.0).abs() < 0.02, "κ = {} at t = {}", d.kappa, d.t);
/// }
/// ```
#[derive(Clone, Debug)]
pub struct LodEvaluator<const D: usize> {
    pub pyramid: Pyramid<D>,
    pub positions: Vec<Vector<D>>,
}

impl<const D: usize> LodEvaluator<D> {
    /// [`Pyramid::build`] of `set` with `fraction`, and its positions.
    pub fn new(set: &PointSet<D>, fraction: Real) -> Self {
        LodEvaluator { pyramid: Pyramid::build(set, fraction), positions: set.positions.clone() }
    }
}

impl<const D: usize> Evaluator<D> for LodEvaluator<D> {
    fn mode(&self) -> Mode {
        Mode::Lod { fraction: self.pyramid.fraction }
    }
    fn levels(&self, scales: &[Real]) -> Vec<usize> {
        self.pyramid.plan(scales).iter().map(|p| p.level).collect()
    }
    fn evaluate_points(&self, points: &[usize], scales: &[Real]) -> Vec<Descriptor<D>> {
        self.pyramid.evaluate_points(&self.positions, points, scales, &self.pyramid.plan(scales))
    }
    fn evaluate_at(&self, p: &Vector<D>, scales: &[Real]) -> Vec<Descriptor<D>> {
        self.pyramid.evaluate_at(p, scales, &self.pyramid.plan(scales))
    }
    fn sums_at(&self, p: &Vector<D>, scales: &[Real]) -> Vec<Sums<D>> {
        self.pyramid.sums_at(p, scales, &self.pyramid.plan(scales))
    }
}
