//! pharos-formats: point-set file formats, parsed from bytes and written to bytes (no I/O
//! here), and [`read_any`], the one rule that picks a file's format (module [`dispatch`]).
//! A new format: one module here, one arm in `dispatch.rs`.
//!
//! CONTRACT (implemented in the submodules):
//! - `parse_ply(bytes) -> Result<Cloud, FormatError>`: ascii, binary_little_endian, binary_big_endian;
//!   the `vertex` element's x y z [nx ny nz] [red green blue] properties, any scalar type, and the
//!   `face` element's `vertex_indices` lists as triangles (polygons fan-triangulated); other
//!   properties and elements (list properties, tristrips, custom elements) skipped correctly.
//! - `parse_text(bytes, dim) -> Result<Cloud, FormatError>`: whitespace text, one point a line:
//!   `x y z [nx ny nz] [r g b]` (dim 3) or `x y [nx ny]` (dim 2); `#` comments and blank lines skipped.
//! - `parse_obj(bytes) -> Result<Cloud, FormatError>`: `v`, `vn`, `f` (normals per vertex from `f v//vn`;
//!   faces fan-triangulated as triangles).
//! - `parse_stl(bytes) -> Result<Cloud, FormatError>`: binary and ascii STL; welded vertices as points,
//!   area-weighted face normals as their normals, facets as triangles over the welded points.
//! - `read_any(bytes, file_name) -> Result<(Cloud, Format), ReadError>`: the format chosen by
//!   content and name (see [`dispatch`]).
//! - `write_ply(cloud, extra) -> Vec<u8>`: binary little-endian PLY with extra float scalar properties.
//!
//! Triangles ([`Cloud::triangles`]: 3 point indices each, in file order) are kept for PLY faces,
//! OBJ `f` and STL facets, and are `None` for text and for meshes without any triangle.
//!
//! Errors say where (line, element, byte offset) and what is wrong, on one line.
//!
//! The parsers never panic and never allocate from a count they have not checked against the
//! bytes available; each module documents its exact rules (column layouts, colour scales).
//! Every parser refuses a file without points, and NaN or infinite positions or normals.
mod cloud;
pub mod dispatch;
mod lines;
mod obj;
mod ply_read;
mod ply_write;
mod stl;
mod text;
pub use cloud::{Cloud, FormatError};
pub use dispatch::{read_any, read_any_with_dim, Format, ReadError, TEXT_EXTENSIONS};
pub use obj::parse_obj;
pub use ply_read::parse_ply;
pub use ply_write::write_ply;
pub use stl::parse_stl;
pub use text::parse_text;
