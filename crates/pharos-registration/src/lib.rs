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
//! - [`downsample`]: voxel-grid downsampling for matching.
//! - [`fragment`]: a fragment prepared for matching (points, normals, tree, size figures).
//! - [`weights`]: the smooth pair weights `f_d`, `f_n`, `B(d, c, α)`.
//! - [`icp`]: the weighted ICP with its coarse-to-fine schedule and minimisers.
//! - [`pipeline`]: taps → Horn → ICP.
//!
//! ## Choices, as measured on the benchmark ladder
//! (`make_fixtures.py ladder --per-shape 6 --points 30000`, 72 cases; `pharos align-cases DIR
//! --out est.json` then `score.py DIR est.json`; the ladder is a benchmark, not a test.)
//! - Minimiser: the symmetric point-to-plane step (plane normal `n_a − R n_b`) is the default.
//!   Point-to-point by quaternion (the thesis) creeps along sliding directions: its steps shrink
//!   before it arrives, so the step test stops it early (1.1° off on the synthetic slab test,
//!   where both plane variants reach < 0.01° in 4–5 iterations); on the ladder, with the
//!   same schedule and hypotheses, point-to-point scores easy 100 | 100, medium 75 | 92, hard
//!   21 | 33 at 50 ms, point-to-plane 100 | 100, 96 | 96, 62.5 | 75 and symmetric
//!   100 | 100, 96 | 96, 62.5 | 83 at 16.5 ms (strict | loose %). A point-to-point term in the
//!   plane step only slowed convergence (default weight 0).
//! - Schedule: `d_T` from 8 % of the diagonal, halving to max(1.2 % of the diagonal, 2 point
//!   spacings); the thesis's single stage at the final threshold fails from an interpenetrating
//!   start (no pairs within `d_T`: the pose does not move), the schedule recovers it. On the
//!   ladder alone the schedule matters little (one hypothesis: schedule 100 | 100, 92 | 92,
//!   62.5 | 79; final threshold only 100 | 100, 96 | 96, 58 | 79), hence the two hypotheses.
//! - Resolution: coarse stages run on a ~2 000-point level of each fragment, the last one on a
//!   ~8 000-point level (30 000-point fragments): 10× faster than full resolution, same scores.
//! - Two hypotheses (schedules starting at 8 % and at the final `d_T`), the larger contact
//!   support `Σ B(d, c, α)` wins: medium 92 → 96 % strict for 2.3× the time.
//! - `o_T` = 0.7, `α` = 0.8: α 0.8 and 10-iteration coarse stages were slightly better on
//!   hard (1 case) and twice as fast as α 0.5 with 30-iteration stages.
//! - Result (strict 2°/1 % | loose 5°/2 %): easy 100 | 100, medium 96 | 96, hard 62.5 | 83;
//!   median 16.6 ms native, 17.6 ms in wasm on one thread (node 20), per alignment from the taps.
//!   The thin-walled amphora is what fails (5 of 6 hard, 1 medium): its coarse-stage optimum is
//!   biased at large `d_T`, and its fine basin is narrow.
pub mod rigid;
pub mod horn;
pub mod sphere_tree;
pub mod downsample;
pub mod fragment;
pub mod weights;
pub mod icp;
pub mod pipeline;

pub use fragment::{Fragment, FragmentError, DEFAULT_MAX_POINTS};
pub use horn::{horn, pose_from_taps, PairsError, PairsMethod, PairsPose, Tap};
pub use icp::{icp, icp_traced, IcpParams, IcpResult, IterationReport, Minimizer};
pub use pipeline::{align, Alignment};
pub use rigid::Rigid;

#[cfg(test)]
mod tests;
