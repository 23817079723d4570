//! The neutral result of every parser: positions, optional normals, colours and triangles.

/// A point cloud as read from a file, before it becomes a `gls_core::point_set::PointSet`.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Cloud {
    /// 2 or 3.
    pub dim: usize,
    /// `dim` numbers per point.
    pub positions: Vec<f64>,
    /// `dim` numbers per point, as stored (not renormalised), when the file has them.
    pub normals: Option<Vec<f64>>,
    /// 3 bytes (r, g, b) per point, when the file has them.
    pub colors: Option<Vec<u8>>,
    /// Flat vertex indices, 3 per triangle, into the points (file order), when the file has
    /// faces (PLY `face`, OBJ `f`, STL facets); `None` when it has none, or none with 3 corners.
    pub triangles: Option<Vec<u32>>,
}

impl Cloud {
    pub fn len(&self) -> usize {
        self.positions.len().checked_div(self.dim).unwrap_or(0)
    }
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

/// A parse error: one line saying where and what.
#[derive(Clone, Debug, PartialEq)]
pub struct FormatError {
    pub message: String,
}

impl FormatError {
    pub fn new(message: impl Into<String>) -> Self {
        FormatError { message: message.into() }
    }
}

impl std::fmt::Display for FormatError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.message)
    }
}

impl std::error::Error for FormatError {}
