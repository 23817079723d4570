//! Several starts around the tap pose, each refined by the ICP, the winner chosen by the
//! verification score ([`super::verify`]), with the distinct alternatives and an "uncertain"
//! flag when one of them scores nearly as well.
//!
//! Starts: the tap pose, then the tap pose turned by ±[`START_ANGLE_DEG`] about each axis
//! through the taps' centroid on A (the taps fix the break's position better than its
//! orientation: three noisy taps a few centimetres apart leave the rotation uncertain by
//! degrees to tens of degrees). `starts = 1` is [`super::align`] plus the verification.
//!
//! The choice: `contact · exp(−½ (r / σ)²) − penetration`, with `r` the RMS distance between
//! the tapped points of A and where the pose puts the tapped points of B, and `σ` =
//! [`TAP_SIGMA`] of the larger diagonal (the taps' expected imprecision). Contact alone
//! prefers, on a thin-walled sherd, a pose sliding along the wall that touches more than the
//! right one (the real-pair benchmark's Pot: 25° off with twice the contact); the taps say
//! where the break is, and such a pose is far from them.
//!
//! The refined tap pose is kept unless another scores over [`KEEP_TAP_POSE`] times as much
//! (or it has no positive score): on thin walls contact and penetration are noisy (both faces
//! of the wall are near), and on the benchmark ladder's amphora a free choice traded right
//! poses for wrong ones that score up to 4× as much; the wrong basins of the real pairs score
//! 17–75× less than the right one.
//!
//! Cost: one ICP per start (each about as long as [`super::align`]), plus a verification on a
//! ~2 000-point level of B.
use super::fragment::Fragment;
use super::horn::{pose_from_taps, PairsError, Tap};
use super::icp::IcpParams;
use super::pipeline::{refine, Alignment};
use super::rigid::Rigid;
use super::verify::{verify, Verification};

/// The turn of the extra starts.
pub const START_ANGLE_DEG: f64 = 20.0;
/// Most starts: the tap pose and its six turns.
pub const MAX_STARTS: usize = 7;
/// Two refined poses are distinct when they differ by more than this rotation…
pub const DISTINCT_ANGLE_DEG: f64 = 2.0;
/// …or move B's centre by more than this share of the larger diagonal.
pub const DISTINCT_SHIFT: f64 = 0.01;
/// The choice is uncertain when a distinct alternative scores at least this share of the best.
pub const UNCERTAIN_RATIO: f64 = 0.9;
/// Points of B's level the verification runs on.
pub const VERIFY_POINTS: usize = 2000;
/// σ of the tap term, as a share of the larger diagonal.
pub const TAP_SIGMA: f64 = 0.05;
/// Another start replaces the refined tap pose only when it scores more than this many times
/// as much.
pub const KEEP_TAP_POSE: f64 = 5.0;

#[derive(Clone, Debug, PartialEq)]
pub struct Verified {
    /// The winner.
    pub best: Alignment,
    pub verification: Verification,
    /// The winner's choice score (contact weighted by the tap term, minus penetration).
    pub score: f64,
    /// Distinct other refined poses with their verification and choice score, best first
    /// (one may score more than the winner: see [`KEEP_TAP_POSE`]).
    pub alternatives: Vec<(Rigid, Verification, f64)>,
    /// A distinct alternative's choice score is at least [`UNCERTAIN_RATIO`] of the winner's.
    pub uncertain: bool,
    /// Starts refined.
    pub starts: usize,
}

/// The start poses: the tap pose `init`, then turns about `centre` (in A's frame).
pub fn start_poses(init: &Rigid, centre: &[f64; 3], starts: usize) -> Vec<Rigid> {
    let angle = START_ANGLE_DEG.to_radians();
    let mut out = vec![*init];
    for axis in 0..3 {
        for sign in [1.0, -1.0] {
            let mut w = [0.0; 3];
            w[axis] = sign * angle;
            let turn = Rigid::from_rotation_vector(w);
            // x ↦ R (x − c) + c, after the tap pose.
            let rc = turn.rotate(centre);
            let about = Rigid::new(
                turn.rotation,
                [centre[0] - rc[0], centre[1] - rc[1], centre[2] - rc[2]],
            );
            out.push(about.compose(init));
        }
    }
    out.truncate(starts.clamp(1, MAX_STARTS));
    out
}

/// Taps → starts → ICP each → verification; `params = None` uses [`IcpParams::defaults_for`].
pub fn align_verified(
    a: &Fragment,
    b: &Fragment,
    taps: &[Tap],
    params: Option<&IcpParams>,
    starts: usize,
) -> Result<Verified, PairsError> {
    let init = pose_from_taps(taps)?;
    let p = &params.copied().unwrap_or_else(|| IcpParams::defaults_for(a, b));
    let n = taps.len().max(1) as f64;
    let mut centre = [0.0; 3];
    for t in taps {
        for k in 0..3 {
            centre[k] += t.a[k] / n;
        }
    }
    let poses = start_poses(&init.pose, &centre, starts);
    let sigma = TAP_SIGMA * a.diag.max(b.diag);
    let choice = |pose: &Rigid, v: &Verification| {
        let r2 = taps
            .iter()
            .map(|t| {
                let q = pose.apply(&t.b);
                (0..3).map(|k| (q[k] - t.a[k]).powi(2)).sum::<f64>()
            })
            .sum::<f64>()
            / n;
        v.contact * (-0.5 * r2 / (sigma * sigma)).exp() - v.penetration
    };
    let mut refined: Vec<(Alignment, Verification, f64)> = poses
        .iter()
        .map(|start| {
            let alignment = refine(a, b, &init, start, p);
            let v = verify(a, b, &alignment.pose, p.d_t, p.o_t, VERIFY_POINTS);
            let c = choice(&alignment.pose, &v);
            (alignment, v, c)
        })
        .collect();
    // The refined tap pose first unless another start is clearly better, then best first.
    let tap = refined[0].2;
    let clearly_better = |c: f64| if tap > 0.0 { c > KEEP_TAP_POSE * tap } else { c > tap };
    if refined[1..].iter().any(|r| clearly_better(r.2)) {
        refined.sort_by(|x, y| y.2.total_cmp(&x.2));
    } else {
        refined[1..].sort_by(|x, y| y.2.total_cmp(&x.2));
    }
    let centre_b = b.centroid();
    let shift = DISTINCT_SHIFT * a.diag.max(b.diag);
    let mut kept: Vec<(Alignment, Verification, f64)> = Vec::new();
    for (al, v, c) in refined {
        let distinct = kept.iter().all(|(k, _, _)| {
            k.pose.rotation_angle_to(&al.pose) > DISTINCT_ANGLE_DEG.to_radians()
                || k.pose.displacement_at(&al.pose, &centre_b) > shift
        });
        if distinct {
            kept.push((al, v, c));
        }
    }
    let (best, verification, score) = kept.remove(0);
    let alternatives: Vec<(Rigid, Verification, f64)> =
        kept.into_iter().map(|(al, v, c)| (al.pose, v, c)).collect();
    let uncertain =
        score > 0.0 && alternatives.first().is_some_and(|alt| alt.2 >= UNCERTAIN_RATIO * score);
    Ok(Verified { best, verification, score, alternatives, uncertain, starts: poses.len() })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fragment::DEFAULT_MAX_POINTS;

    #[test]
    fn starts_are_the_tap_pose_and_its_turns_about_the_centre() {
        let init = Rigid::translation([1.0, 2.0, 3.0]);
        let c = [0.5, -1.0, 2.0];
        let poses = start_poses(&init, &c, MAX_STARTS);
        assert_eq!(poses.len(), MAX_STARTS);
        assert_eq!(poses[0], init);
        let b_at_c = init.inverse().apply(&c); // the point of B the tap pose puts on c
        for p in &poses[1..] {
            let angle = p.rotation_angle_to(&init).to_degrees();
            assert!((angle - START_ANGLE_DEG).abs() < 1e-9, "{angle}");
            assert!(p.displacement_at(&init, &b_at_c) < 1e-12, "the turns keep the centre");
        }
        assert_eq!(start_poses(&init, &c, 0).len(), 1);
    }

    /// The wavy mating surfaces of the pipeline's example: every start lands on the truth, so
    /// there is no distinct alternative and no doubt.
    #[test]
    fn a_clear_break_is_found_from_every_start_and_is_not_uncertain() {
        let (mut pb, mut nb) = (Vec::new(), Vec::new());
        for i in 0..60 {
            for j in 0..60 {
                let (x, y) = (i as f64 / 30.0 - 1.0, j as f64 / 30.0 - 1.0);
                let (fx, fy) = (0.6 * (3.0 * x).cos(), -0.6 * (3.0 * y).sin());
                let l = (fx * fx + fy * fy + 1.0).sqrt();
                pb.push([x, y, 0.2 * (3.0 * x).sin() + 0.2 * (3.0 * y).cos()]);
                nb.push([-fx / l, -fy / l, 1.0 / l]);
            }
        }
        let truth = Rigid::from_rotation_vector([0.0, 0.0, 0.05])
            .compose(&Rigid::translation([0.02, -0.01, 0.0]));
        let pa: Vec<[f64; 3]> = pb.iter().map(|p| truth.apply(p)).collect();
        let na: Vec<[f64; 3]> = nb.iter().map(|n| truth.rotate(&[-n[0], -n[1], -n[2]])).collect();
        let a = Fragment::new(&pa, &na, DEFAULT_MAX_POINTS).unwrap();
        let b = Fragment::new(&pb, &nb, DEFAULT_MAX_POINTS).unwrap();
        let taps: Vec<Tap> = [100, 1900, 3500]
            .iter()
            .map(|&i| Tap {
                a: truth.apply(&[pb[i][0] + 0.01, pb[i][1], pb[i][2]]),
                b: pb[i],
                normal_a: None,
                normal_b: None,
            })
            .collect();
        let v = align_verified(&a, &b, &taps, None, MAX_STARTS).unwrap();
        assert_eq!(v.starts, MAX_STARTS);
        let err = v.best.pose.displacement_at(&truth, &pb[1234]);
        assert!(err < 1e-3, "{err}");
        assert!(
            v.verification.contact > 0.9 && v.verification.penetration < 0.01,
            "{:?}",
            v.verification
        );
        assert!(!v.uncertain, "{:?}", v.alternatives);
        for (_, _, alt) in &v.alternatives {
            assert!(*alt <= KEEP_TAP_POSE * v.score);
        }
    }
}
