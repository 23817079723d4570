//! [`read_any`]: the one rule that chooses a file's format from its bytes and its name, used by
//! the command line, the browser (gls-wasm) and the server.
//!
//! The rule, in order:
//! 1. bytes starting with `ply`: PLY, whatever the name;
//! 2. a `.ply` name without that magic: an error ("not a PLY file");
//! 3. `.obj`: OBJ; `.stl`: STL (binary or ascii);
//! 4. a text extension ([`TEXT_EXTENSIONS`]): whitespace or comma separated text;
//! 5. any other name (or none): read as text, and if that fails, an error that says the type
//!    is not supported and why the text reading failed.
//!
//! Extensions are compared without case. Before this module the command line read rule 2 and
//! rule 5 as text (so a `.ply` without magic failed with a text error) and the browser refused
//! rule 5 outright; the merged rule keeps every file either accepted and says "unsupported file
//! type" for what none reads (a DXF drawing, an image).
//!
//! PLY, OBJ and STL are 3D; read with dimension 2 ([`read_any_with_dim`]), their points keep x and y
//! (and nx, ny). Text is read with the dimension asked for.

use crate::{parse_obj, parse_ply, parse_stl, parse_text, Cloud, FormatError};

/// The extensions [`read_any`] reads as text.
pub const TEXT_EXTENSIONS: [&str; 7] = ["xyz", "txt", "pts", "asc", "xyzn", "xyzrgb", "csv"];

/// The format a file was read as.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    Ply,
    Obj,
    Stl,
    Text,
}

impl Format {
    /// "ply", "obj", "stl" or "text".
    pub fn name(self) -> &'static str {
        match self {
            Format::Ply => "ply",
            Format::Obj => "obj",
            Format::Stl => "stl",
            Format::Text => "text",
        }
    }
}

/// Why [`read_any`] failed (without the file name: callers prefix it).
#[derive(Clone, Debug, PartialEq)]
pub enum ReadError {
    /// The format was chosen and its parser refused the bytes.
    Parse(Format, FormatError),
    /// A `.ply` name whose bytes do not start with `ply`.
    NotPly,
    /// An extension that is not PLY, OBJ or text, and the bytes are not readable as text.
    Unsupported { extension: String, as_text: FormatError },
}

impl std::fmt::Display for ReadError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            ReadError::Parse(_, e) => write!(f, "{e}"),
            ReadError::NotPly => f.write_str("not a PLY file (it does not start with 'ply')"),
            ReadError::Unsupported { extension, as_text } => {
                let ext =
                    if extension.is_empty() { String::new() } else { format!(" .{extension}") };
                write!(f, "unsupported file type{ext} (Pharos reads PLY, OBJ, STL and XYZ-like text: .xyz .txt .pts .asc); as text: {as_text}")
            }
        }
    }
}

impl std::error::Error for ReadError {}

/// The lowercase extension of `file_name` (after its last `.`), or "".
pub fn extension(file_name: &str) -> String {
    file_name.rsplit_once('.').map(|(_, e)| e.to_ascii_lowercase()).unwrap_or_default()
}

/// Reads a 3D point cloud by the rule of the module doc.
///
/// ```
/// use pharos_formats::{read_any, Format};
/// let (cloud, format) = read_any(b"0 0 0 0 0 1\n1 0 0 0 0 1\n", "two.xyz").unwrap();
/// assert_eq!((cloud.len(), format), (2, Format::Text));
/// assert!(read_any(b"0\nSECTION\n0\nEOF\n", "part.dxf").unwrap_err().to_string().starts_with("unsupported file type .dxf"));
/// ```
pub fn read_any(bytes: &[u8], file_name: &str) -> Result<(Cloud, Format), ReadError> {
    read_any_with_dim(bytes, file_name, 3)
}

/// [`read_any`] with the dimension of text files (2 or 3); PLY, OBJ and STL read as 2D keep x, y.
pub fn read_any_with_dim(
    bytes: &[u8],
    file_name: &str,
    dim: usize,
) -> Result<(Cloud, Format), ReadError> {
    let ext = extension(file_name);
    let flat = |c: Cloud| if dim == 2 { flatten_to_2d(c) } else { c };
    if bytes.starts_with(b"ply") {
        return parse_ply(bytes)
            .map(|c| (flat(c), Format::Ply))
            .map_err(|e| ReadError::Parse(Format::Ply, e));
    }
    match ext.as_str() {
        "ply" => Err(ReadError::NotPly),
        "obj" => parse_obj(bytes)
            .map(|c| (flat(c), Format::Obj))
            .map_err(|e| ReadError::Parse(Format::Obj, e)),
        "stl" => parse_stl(bytes)
            .map(|c| (flat(c), Format::Stl))
            .map_err(|e| ReadError::Parse(Format::Stl, e)),
        e if TEXT_EXTENSIONS.contains(&e) => parse_text(bytes, dim)
            .map(|c| (c, Format::Text))
            .map_err(|e| ReadError::Parse(Format::Text, e)),
        _ => parse_text(bytes, dim)
            .map(|c| (c, Format::Text))
            .map_err(|as_text| ReadError::Unsupported { extension: ext, as_text }),
    }
}

/// A 3D cloud as 2D: x and y (and nx, ny) kept, colours and triangles unchanged.
pub fn flatten_to_2d(c: Cloud) -> Cloud {
    if c.dim != 3 {
        return c;
    }
    let keep = |v: &[f64]| v.chunks_exact(3).flat_map(|p| [p[0], p[1]]).collect::<Vec<f64>>();
    Cloud {
        dim: 2,
        positions: keep(&c.positions),
        normals: c.normals.as_deref().map(keep),
        colors: c.colors,
        triangles: c.triangles,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_rule_in_order() {
        let ply = b"ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\nproperty float z\nend_header\n1 2 3\n";
        assert_eq!(read_any(ply, "cloud.txt").map(|r| r.1), Ok(Format::Ply));
        assert_eq!(read_any(b"1 2 3\n", "x.PLY"), Err(ReadError::NotPly));
        assert_eq!(read_any(b"v 1 2 3\n", "m.OBJ").map(|r| r.1), Ok(Format::Obj));
        assert_eq!(read_any(b"1 2 3\n", "p.csv").map(|r| r.1), Ok(Format::Text));
        assert_eq!(read_any(b"1 2 3\n", "p.dat").map(|r| r.1), Ok(Format::Text));
        assert_eq!(read_any(b"1 2 3\n", "noext").map(|r| r.1), Ok(Format::Text));
        let e = read_any(b"hello\n", "noext").unwrap_err().to_string();
        assert!(e.starts_with("unsupported file type (Pharos reads"), "{e}");
        let (c, _) = read_any_with_dim(ply, "c.ply", 2).unwrap();
        assert_eq!((c.dim, c.positions), (2, vec![1.0, 2.0]));
        let (c, _) = read_any_with_dim(b"1 2\n3 4\n", "c.xyz", 2).unwrap();
        assert_eq!(c.len(), 2);
    }
}
