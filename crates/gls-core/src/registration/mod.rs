//! Registration of fractured fragments (thesis chapter 5): tapped pairs to a pose, and the
//! real-time weighted ICP that refines it.
//!
//! Convention: a pose maps fragment B's coordinates into fragment A's frame, `a ≈ R b + t`.
//!
//! One concept per file:
//! - [`linalg`]: 3-vectors, 3×3 matrices, symmetric eigen-decomposition, small solves.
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
pub mod linalg;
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
