//! gls-core: the Growing Least Squares maths of Pharos and its spatial index (no I/O, no GPU,
//! no wasm-bindgen). File formats live in `pharos-formats`, registration in
//! `pharos-registration`, demo content in `pharos-demo`.
//!
//! Modules, one concept each:
//! - [`math`]: the scalar type and small fixed-size vector helpers, generic over the dimension.
//! - [`linalg`]: 3×3 matrices, the symmetric eigen-decomposition (cyclic Jacobi), small solves.
//! - [`rng`]: splitmix64, the fixed-seed generator of every generated sample.
//! - [`point_set`]: positions and unit normals in 2D or 3D.
//! - [`kdtree`]: a build-once kd-tree over a point set in flat buffers, with radius queries.
//! - [`dual`]: forward-mode dual numbers for exact scale derivatives.
//! - [`weight`]: the smooth GLS kernel w(d, t) and its scale derivative.
//! - [`sums`]: the weighted sums of one neighbourhood (and their t-derivatives).
//! - [`fit`]: the oriented algebraic sphere fit, its status and the GLS descriptor with exact
//!   scale derivatives.
//! - [`multiscale`]: many points × many scales from one traversal at the largest scale.
//! - [`node_moments`]: the exact far field of kd-tree nodes (their polynomial moments).
//! - [`lod`]: the level-of-detail pyramid (points merged per cell) and its multi-scale
//!   evaluator for coarse scales.
//! - [`evaluator`]: the one interface of the exact and the level-of-detail evaluators, and the
//!   mode that chooses between them.
//! - [`scales`]: scale sets (geometric, quadratic, linear).
//! - [`normals`]: normal estimation (PCA) and orientation (MST propagation).
//! - [`pertinence`]: the feature function f_v and the pertinent scales of a v profile.
//! - [`splat_radius`]: the radius of each point's splat (the distance to its k-th neighbour).
//! - [`similarity`]: per-scale and multi-scale dissimilarity, compact descriptor tables for
//!   queries.
pub mod dual;
pub mod evaluator;
pub mod fit;
pub mod kdtree;
pub mod linalg;
pub mod lod;
pub mod math;
pub mod multiscale;
pub mod node_moments;
pub mod normals;
pub mod pertinence;
pub mod point_set;
pub mod rng;
pub mod scales;
pub mod similarity;
pub mod splat_radius;
pub mod sums;
pub mod weight;
