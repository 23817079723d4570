//! Point-set file formats, parsed from bytes and written to bytes (no I/O here).
//!
//! CONTRACT (implemented in the submodules):
//! - `parse_ply(bytes) -> Result<Cloud, FormatError>`: ascii, binary_little_endian, binary_big_endian;
//!   the `vertex` element's x y z [nx ny nz] [red green blue] properties, any scalar type; other
//!   properties and elements (faces, list properties, tristrips, custom elements) skipped correctly.
//! - `parse_text(bytes, dim) -> Result<Cloud, FormatError>`: whitespace text, one point a line:
//!   `x y z [nx ny nz] [r g b]` (dim 3) or `x y [nx ny]` (dim 2); `#` comments and blank lines skipped.
//! - `parse_obj(bytes) -> Result<Cloud, FormatError>`: `v`, `vn`, `f` (normals per vertex from `f v//vn`).
//! - `write_ply(cloud, extra) -> Vec<u8>`: binary little-endian PLY with extra float scalar properties.
//! Errors say where (line, element, byte offset) and what is wrong, on one line.
mod cloud;
pub use cloud::{Cloud, FormatError};
