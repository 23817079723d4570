//! Registration of fractured fragments (thesis chapter 5): tapped pairs to a pose, and the
//! real-time weighted ICP that refines it.
//!
//! Convention: a pose maps fragment B's coordinates into fragment A's frame, `a ≈ R b + t`.
//!
//! One concept per file:
//! - [`rigid`]: the rigid pose and its 4×4 row-major form.
//! - [`horn`]: weighted Horn (unit quaternion) from ≥ 3 pairs, degeneracy detection, and the
//!   1–2 pair case solved with the normals at the taps.
//! - [`sphere_tree`]: kd-tree with a bounding sphere per node: nearest neighbour and
//!   hierarchy-vs-hierarchy contact detection.
//! - [`continuity`]: continuity constraints for eroded pieces (marked skin, drawn lines).
//! - [`downsample`]: voxel-grid downsampling for matching.
//! - [`fragment`]: a fragment prepared for matching (points, normals, tree, size figures).
//! - [`weights`]: the smooth pair weights `f_d`, `f_n`, `B(d, c, α)`.
//! - [`shape`]: GLS-assisted matching: each point's curvature `t·κ` at the pair's scales and
//!   the pair weight factor from the two sides' dissimilarity.
//! - [`icp`]: the weighted ICP with its coarse-to-fine schedule and minimisers.
//! - [`pipeline`]: taps → Horn → ICP.
//! - [`verify`]: the verification score of a pose (contact with opposed normals, minus the
//!   share of B inside A's solid).
//! - [`hypotheses`]: several starts around the tap pose, refined, chosen by verification,
//!   with the distinct alternatives and an "uncertain" flag (`pharos align-cases --starts`).
//!
//! ## Choices (the figures behind them: BENCHMARKS.md "Registration")
//! - Minimiser: the symmetric point-to-plane step (plane normal `n_a − R n_b`) is the default.
//!   Point-to-point by quaternion (the thesis) creeps along sliding directions: its steps shrink
//!   before it arrives, so the step test stops it early; a point-to-point term in the plane
//!   step only slowed convergence (default weight 0).
//! - Schedule: `d_T` from 8 % of the diagonal, halving to max(1.2 % of the diagonal, 2 point
//!   spacings); the thesis's single stage at the final threshold fails from an interpenetrating
//!   start (no pairs within `d_T`: the pose does not move), the schedule recovers it.
//! - Resolution: coarse stages run on a ~2 000-point level of each fragment, the last one on a
//!   ~8 000-point level.
//! - Two hypotheses (schedules starting at 8 % and at the final `d_T`), the larger contact
//!   support `Σ B(d, c, α)` wins.
//! - `o_T` = 0.7, `α` = 0.8.
//! - Known failure: a thin-walled part (the amphora of the ladder): its coarse-stage optimum is
//!   biased at large `d_T`, and its fine basin is narrow.
pub mod continuity;
pub mod downsample;
pub mod fragment;
pub mod horn;
pub mod hypotheses;
pub mod icp;
pub mod pipeline;
pub mod rigid;
pub mod shape;
pub mod snap;
pub mod sphere_tree;
pub mod verify;
pub mod weights;

pub use continuity::{align_continuity, Continuity, LineMark, Marks, SkinMark};
pub use fragment::{Fragment, FragmentError, DEFAULT_MAX_POINTS};
pub use horn::{horn, pose_from_taps, PairsError, PairsMethod, PairsPose, Tap};
pub use hypotheses::{align_verified, Verified};
pub use icp::{icp, icp_traced, IcpParams, IcpResult, IterationReport, Minimizer};
pub use pipeline::{align, Alignment};
pub use rigid::Rigid;
pub use snap::{snap, Snap};
pub use verify::{verify, Verification};

#[cfg(test)]
mod tests;
