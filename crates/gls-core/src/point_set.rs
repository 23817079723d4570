//! Positions and unit normals in `D` dimensions (2 for curves, 3 for surfaces).

use crate::math::{norm, Real, Vector};

/// An oriented point set: `positions[i]` carries the normal `normals[i]`.
///
/// Invariants (checked by [`PointSet::new`]): equal lengths, finite values, non-zero normals.
/// Normals are used as given (Ponca does not renormalise either); callers that read
/// non-unit normals from a file may renormalise them first with [`PointSet::normalize_normals`].
///
/// ```
/// use gls_core::point_set::PointSet;
/// let set = PointSet::new(vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0]], vec![[0.0, 0.0, 1.0]; 2]).unwrap();
/// assert_eq!((set.len(), set.diagonal()), (2, 1.0));
/// assert!(PointSet::new(vec![[0.0; 3]], vec![]).is_err(), "one normal per position");
/// ```
#[derive(Clone, Debug, PartialEq)]
pub struct PointSet<const D: usize> {
    pub positions: Vec<Vector<D>>,
    pub normals: Vec<Vector<D>>,
}

/// Why a point set was refused.
#[derive(Clone, Debug, PartialEq)]
pub enum PointSetError {
    LengthMismatch { positions: usize, normals: usize },
    NonFinite { index: usize },
    ZeroNormal { index: usize },
    Empty,
}

impl std::fmt::Display for PointSetError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            PointSetError::LengthMismatch { positions, normals } => {
                write!(f, "{positions} positions but {normals} normals")
            }
            PointSetError::NonFinite { index } => {
                write!(f, "point {index} has a NaN or infinite coordinate")
            }
            PointSetError::ZeroNormal { index } => write!(f, "point {index} has a zero normal"),
            PointSetError::Empty => write!(f, "the point set is empty"),
        }
    }
}

impl std::error::Error for PointSetError {}

impl<const D: usize> PointSet<D> {
    pub fn new(positions: Vec<Vector<D>>, normals: Vec<Vector<D>>) -> Result<Self, PointSetError> {
        if positions.len() != normals.len() {
            return Err(PointSetError::LengthMismatch {
                positions: positions.len(),
                normals: normals.len(),
            });
        }
        if positions.is_empty() {
            return Err(PointSetError::Empty);
        }
        for (i, (p, n)) in positions.iter().zip(&normals).enumerate() {
            if p.iter().chain(n.iter()).any(|v| !v.is_finite()) {
                return Err(PointSetError::NonFinite { index: i });
            }
            if norm(n) == 0.0 {
                return Err(PointSetError::ZeroNormal { index: i });
            }
        }
        Ok(PointSet { positions, normals })
    }

    pub fn len(&self) -> usize {
        self.positions.len()
    }

    pub fn is_empty(&self) -> bool {
        self.positions.is_empty()
    }

    /// Rescales every normal to unit length.
    pub fn normalize_normals(&mut self) {
        for n in &mut self.normals {
            let l = norm(n);
            for v in n.iter_mut() {
                *v /= l;
            }
        }
    }

    /// Axis-aligned bounding box (min, max).
    pub fn bounding_box(&self) -> (Vector<D>, Vector<D>) {
        let mut lo = [Real::INFINITY; D];
        let mut hi = [Real::NEG_INFINITY; D];
        for p in &self.positions {
            for k in 0..D {
                lo[k] = lo[k].min(p[k]);
                hi[k] = hi[k].max(p[k]);
            }
        }
        (lo, hi)
    }

    /// Length of the bounding-box diagonal.
    pub fn diagonal(&self) -> Real {
        let (lo, hi) = self.bounding_box();
        let mut s = 0.0;
        for k in 0..D {
            s += (hi[k] - lo[k]) * (hi[k] - lo[k]);
        }
        s.sqrt()
    }
}
