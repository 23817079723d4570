//! The matching kernel as the reassembly loop calls it: taps → pose (Horn, or normals for
//! 1–2 pairs) → weighted ICP refinement.

use super::fragment::Fragment;
use super::horn::{pose_from_taps, PairsError, PairsPose, Tap};
use super::icp::{icp, IcpParams};
use super::rigid::Rigid;

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Alignment {
    /// Maps B's coordinates into A's frame.
    pub pose: Rigid,
    pub rms: f64,
    pub iterations: usize,
    pub pairs_used: usize,
    pub converged: bool,
    /// The pose from the taps alone (the ICP's start).
    pub from_taps: PairsPose,
}

/// Taps to pose to refined pose. `params = None` uses [`IcpParams::defaults_for`].
///
/// ```
/// use pharos_registration::{align, Fragment, Rigid, Tap, DEFAULT_MAX_POINTS};
/// // A wavy fracture surface B, and A: its mating side (the same surface, normals opposite:
/// // n_A ≈ −R n_B), moved by a small rigid motion.
/// let (mut pb, mut nb) = (Vec::new(), Vec::new());
/// for i in 0..60 {
///     for j in 0..60 {
///         let (x, y) = (i as f64 / 30.0 - 1.0, j as f64 / 30.0 - 1.0);
///         let (fx, fy) = (0.6 * (3.0 * x).cos(), -0.6 * (3.0 * y).sin());
///         let l = (fx * fx + fy * fy + 1.0).sqrt();
///         pb.push([x, y, 0.2 * (3.0 * x).sin() + 0.2 * (3.0 * y).cos()]);
///         nb.push([-fx / l, -fy / l, 1.0 / l]);
///     }
/// }
/// let truth = Rigid::from_rotation_vector([0.0, 0.0, 0.05]).compose(&Rigid::translation([0.02, -0.01, 0.0]));
/// let pa: Vec<[f64; 3]> = pb.iter().map(|p| truth.apply(p)).collect();
/// let na: Vec<[f64; 3]> = nb.iter().map(|n| truth.rotate(&[-n[0], -n[1], -n[2]])).collect();
/// let a = Fragment::new(&pa, &na, DEFAULT_MAX_POINTS).unwrap();
/// let b = Fragment::new(&pb, &nb, DEFAULT_MAX_POINTS).unwrap();
/// // Three taps, each a little off.
/// let taps: Vec<Tap> = [100, 1900, 3500].iter().map(|&i| {
///     Tap { a: truth.apply(&[pb[i][0] + 0.01, pb[i][1], pb[i][2]]), b: pb[i], normal_a: None, normal_b: None }
/// }).collect();
/// let r = align(&a, &b, &taps, None).unwrap();
/// let moved = r.pose.apply(&pb[1234]);
/// let err: f64 = (0..3).map(|k| (moved[k] - pa[1234][k]).powi(2)).sum::<f64>().sqrt();
/// assert!(err < 1e-3, "{err}");
/// ```
pub fn align(
    a: &Fragment,
    b: &Fragment,
    taps: &[Tap],
    params: Option<&IcpParams>,
) -> Result<Alignment, PairsError> {
    let init = pose_from_taps(taps)?;
    let p = params.copied().unwrap_or_else(|| IcpParams::defaults_for(a, b));
    Ok(refine(a, b, &init, &init.pose, &p))
}

/// The ICP from `start`; `from_taps` is the taps' pose the alignment came from.
pub(crate) fn refine(
    a: &Fragment,
    b: &Fragment,
    from_taps: &PairsPose,
    start: &Rigid,
    p: &IcpParams,
) -> Alignment {
    let r = icp(a, b, start, p);
    Alignment {
        pose: r.pose,
        rms: r.rms,
        iterations: r.iterations,
        pairs_used: r.pairs_used,
        converged: r.converged,
        from_taps: *from_taps,
    }
}
