//! gls-core: the pure geometry of Pharos (no I/O, no GPU, no wasm-bindgen).
//!
//! Modules, one concept each:
//! - [`math`]: the scalar type and small fixed-size vector helpers, generic over the dimension.
//! - [`point_set`]: positions and unit normals in 2D or 3D.
//! - [`kdtree`]: a build-once kd-tree over a point set in flat buffers, with radius queries.
//! - [`dual`]: forward-mode dual numbers for exact scale derivatives.
//! - [`weight`]: the smooth GLS kernel w(d, t) and its scale derivative.
//! - [`sums`]: the weighted sums of one neighbourhood (and their t-derivatives).
//! - [`fit`]: the oriented algebraic sphere fit, its status and the GLS descriptor with exact scale derivatives.
//! - [`multiscale`]: many points × many scales from one traversal at the largest scale.
//! - [`lod`]: the level-of-detail pyramid (points merged per cell) and its multi-scale evaluator for coarse scales.
//! - [`scales`]: scale sets (geometric, quadratic, linear).
//! - [`formats`]: PLY / XYZ text / OBJ parsed from bytes, PLY written to bytes.
//! - [`pertinence`]: the feature function f_v and the pertinent scales of a v profile.
//! - [`similarity`]: per-scale and multi-scale dissimilarity, compact descriptor tables for queries.
pub mod math;
pub mod point_set;
pub mod kdtree;
pub mod weight;
pub mod sums;
pub mod fit;
pub mod multiscale;
pub mod lod;
pub mod scales;
pub mod formats;
pub mod normals;
pub mod demo;
pub mod registration;
pub mod dual;
pub mod pertinence;
pub mod similarity;
