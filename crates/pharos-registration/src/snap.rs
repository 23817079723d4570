//! The tangible mode's magnet (thesis chapter 5, "Tangible system"; ../shared/docs/
//! REASSEMBLY.md): the user holds B at a hand pose near A; the weighted ICP runs from that pose
//! and, when it reaches a local optimum with enough contact within reach of the hand, the pose
//! "snaps" there.
//!
//! A snap is offered when all hold:
//! - the ICP found pairs (finite RMS);
//! - the verification ([`super::verify`]) finds at least [`MIN_SUPPORT`] of B's points in
//!   contact with A and more contact than penetration (a pose sunk into A is no snap);
//! - the snapped pose is within reach of the hand: turned by at most [`REACH_DEG`] and B's
//!   centre moved by at most [`REACH_SHIFT`] of the larger diagonal. A hand far from the break
//!   does not jump across the scene to some other optimum: it stays where the hand put it.
//!
//! Cost: one ICP (the schedule of [`IcpParams::defaults_for`]) and one verification, the same
//! as a one-start [`super::align_verified`].
use super::fragment::Fragment;
use super::icp::{icp, IcpParams};
use super::rigid::Rigid;
use super::verify::{verify, Verification};

/// Least share of B's points in contact for a snap.
pub const MIN_SUPPORT: f64 = 0.02;
/// Largest turn from the hand pose to the snapped pose.
pub const REACH_DEG: f64 = 25.0;
/// Largest move of B's centre, as a share of the larger diagonal.
pub const REACH_SHIFT: f64 = 0.15;
/// Points of B's level the verification runs on (as the hypotheses').
const VERIFY_POINTS: usize = super::hypotheses::VERIFY_POINTS;

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Snap {
    /// Where the ICP went from the hand pose (B into A's frame), snapped or not.
    pub pose: Rigid,
    /// RMS distance of the last ICP pairs (NaN when none).
    pub rms: f64,
    pub iterations: usize,
    pub verification: Verification,
    /// Turn (degrees) and shift of B's centre (share of the larger diagonal) from the hand.
    pub turn_deg: f64,
    pub shift: f64,
    /// The pose is offered as the snap (see the module doc).
    pub snapped: bool,
}

/// Runs the ICP from the hand pose `hand` (B into A's frame) and decides the snap;
/// `params = None` uses [`IcpParams::defaults_for`].
pub fn snap(a: &Fragment, b: &Fragment, hand: &Rigid, params: Option<&IcpParams>) -> Snap {
    let p = params.copied().unwrap_or_else(|| IcpParams::defaults_for(a, b));
    let r = icp(a, b, hand, &p);
    let verification = verify(a, b, &r.pose, p.d_t, p.o_t, VERIFY_POINTS);
    let turn_deg = hand.rotation_angle_to(&r.pose).to_degrees();
    let shift = hand.displacement_at(&r.pose, &b.centroid()) / a.diag.max(b.diag);
    let snapped = r.rms.is_finite()
        && verification.contact >= MIN_SUPPORT
        && verification.contact > verification.penetration
        && turn_deg <= REACH_DEG
        && shift <= REACH_SHIFT;
    Snap {
        pose: r.pose,
        rms: r.rms,
        iterations: r.iterations,
        verification,
        turn_deg,
        shift,
        snapped,
    }
}
