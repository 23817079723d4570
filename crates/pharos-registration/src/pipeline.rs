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
pub fn align(a: &Fragment, b: &Fragment, taps: &[Tap], params: Option<&IcpParams>) -> Result<Alignment, PairsError> {
    let init = pose_from_taps(taps)?;
    let defaults;
    let p = match params {
        Some(p) => p,
        None => {
            defaults = IcpParams::defaults_for(a, b);
            &defaults
        }
    };
    let r = icp(a, b, &init.pose, p);
    Ok(Alignment { pose: r.pose, rms: r.rms, iterations: r.iterations, pairs_used: r.pairs_used, converged: r.converged, from_taps: init })
}
