//! The rigid pose: a rotation and a translation, `x ↦ R x + t`, read from and written to the
//! 4×4 row-major matrices of the file formats (`[r00 r01 r02 tx, r10 … ty, r20 … tz, 0 0 0 1]`).

use gls_core::linalg::{
    add, cross, dot, mat_mul, mat_t_vec, mat_vec, norm, normalized, scale, sub, transpose, M3, V3,
};

/// `x ↦ rotation · x + translation`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Rigid {
    pub rotation: M3,
    pub translation: V3,
}

impl Default for Rigid {
    fn default() -> Self {
        Rigid::IDENTITY
    }
}

/// Why a 4×4 matrix is not a rigid pose.
#[derive(Clone, Debug, PartialEq)]
pub enum PoseError {
    NonFinite,
    BadLastRow,
    NotARotation { orthonormality_error: f64 },
}

impl std::fmt::Display for PoseError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            PoseError::NonFinite => f.write_str("the matrix has a NaN or infinite entry"),
            PoseError::BadLastRow => {
                f.write_str("the last row of a rigid 4x4 matrix must be 0 0 0 1")
            }
            PoseError::NotARotation { orthonormality_error } => {
                write!(f, "the upper-left 3x3 block is not a rotation (|R^T R - I| = {orthonormality_error:.3e})")
            }
        }
    }
}

impl std::error::Error for PoseError {}

impl Rigid {
    pub const IDENTITY: Rigid = Rigid {
        rotation: [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
        translation: [0.0; 3],
    };

    pub fn new(rotation: M3, translation: V3) -> Rigid {
        Rigid { rotation, translation }
    }

    pub fn translation(t: V3) -> Rigid {
        Rigid { rotation: Rigid::IDENTITY.rotation, translation: t }
    }

    /// The rotation of the unit quaternion `q = (w, x, y, z)` (normalised here), then `t`.
    pub fn from_quaternion(q: [f64; 4], t: V3) -> Rigid {
        let n = (q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]).sqrt();
        let (w, x, y, z) = (q[0] / n, q[1] / n, q[2] / n, q[3] / n);
        let r = [
            [w * w + x * x - y * y - z * z, 2.0 * (x * y - w * z), 2.0 * (x * z + w * y)],
            [2.0 * (x * y + w * z), w * w - x * x + y * y - z * z, 2.0 * (y * z - w * x)],
            [2.0 * (x * z - w * y), 2.0 * (y * z + w * x), w * w - x * x - y * y + z * z],
        ];
        Rigid { rotation: r, translation: t }
    }

    /// The rotation by `|w|` radians about `w / |w|` (Rodrigues), no translation.
    pub fn from_rotation_vector(w: V3) -> Rigid {
        let th = norm(&w);
        if th < 1e-300 {
            return Rigid::IDENTITY;
        }
        let h = 0.5 * th;
        let s = h.sin() / th;
        Rigid::from_quaternion([h.cos(), w[0] * s, w[1] * s, w[2] * s], [0.0; 3])
    }

    /// The smallest rotation taking unit vector `from` to unit vector `to`.
    pub fn rotation_between(from: &V3, to: &V3) -> Rigid {
        let (Some(f), Some(t)) = (normalized(from), normalized(to)) else { return Rigid::IDENTITY };
        let c = dot(&f, &t);
        if c < -1.0 + 1e-12 {
            // 180°: any axis perpendicular to f
            let pick = if f[0].abs() < 0.6 { [1.0, 0.0, 0.0] } else { [0.0, 1.0, 0.0] };
            let axis = normalized(&cross(&f, &pick)).unwrap_or([0.0, 0.0, 1.0]);
            return Rigid::from_quaternion([0.0, axis[0], axis[1], axis[2]], [0.0; 3]);
        }
        let a = cross(&f, &t);
        Rigid::from_quaternion([1.0 + c, a[0], a[1], a[2]], [0.0; 3])
    }

    /// Reads a row-major 4×4 matrix (16 numbers). The 3×3 block must be a rotation within
    /// `1e-4` (then it is re-orthonormalised to the nearest rotation) and the last row 0 0 0 1.
    pub fn from_row_major(m: &[f64]) -> Result<Rigid, PoseError> {
        if m.len() != 16 && m.len() != 12 {
            return Err(PoseError::BadLastRow);
        }
        if m.iter().any(|v| !v.is_finite()) {
            return Err(PoseError::NonFinite);
        }
        if m.len() == 16
            && ((m[12]).abs() > 1e-9
                || m[13].abs() > 1e-9
                || m[14].abs() > 1e-9
                || (m[15] - 1.0).abs() > 1e-9)
        {
            return Err(PoseError::BadLastRow);
        }
        let r = [[m[0], m[1], m[2]], [m[4], m[5], m[6]], [m[8], m[9], m[10]]];
        let rtr = mat_mul(&transpose(&r), &r);
        let mut err: f64 = 0.0;
        for (i, row) in rtr.iter().enumerate() {
            for (j, v) in row.iter().enumerate() {
                err = err.max((v - if i == j { 1.0 } else { 0.0 }).abs());
            }
        }
        if err > 1e-4 || det(&r) < 0.0 {
            return Err(PoseError::NotARotation { orthonormality_error: err });
        }
        Ok(Rigid { rotation: nearest_rotation(&r), translation: [m[3], m[7], m[11]] })
    }

    /// Row-major 16 numbers, last row `0 0 0 1`.
    pub fn to_row_major(&self) -> [f64; 16] {
        let r = &self.rotation;
        let t = &self.translation;
        [
            r[0][0], r[0][1], r[0][2], t[0], r[1][0], r[1][1], r[1][2], t[1], r[2][0], r[2][1],
            r[2][2], t[2], 0.0, 0.0, 0.0, 1.0,
        ]
    }

    /// The 4×4 as nested rows.
    pub fn to_rows(&self) -> [[f64; 4]; 4] {
        let m = self.to_row_major();
        [
            [m[0], m[1], m[2], m[3]],
            [m[4], m[5], m[6], m[7]],
            [m[8], m[9], m[10], m[11]],
            [m[12], m[13], m[14], m[15]],
        ]
    }

    #[inline(always)]
    pub fn apply(&self, p: &V3) -> V3 {
        add(&mat_vec(&self.rotation, p), &self.translation)
    }

    /// Rotates a direction (normals).
    #[inline(always)]
    pub fn rotate(&self, v: &V3) -> V3 {
        mat_vec(&self.rotation, v)
    }

    /// `self ∘ other`: first `other`, then `self`.
    pub fn compose(&self, other: &Rigid) -> Rigid {
        Rigid {
            rotation: mat_mul(&self.rotation, &other.rotation),
            translation: self.apply(&other.translation),
        }
    }

    pub fn inverse(&self) -> Rigid {
        let rt = transpose(&self.rotation);
        Rigid {
            rotation: rt,
            translation: scale(&mat_t_vec(&self.rotation, &self.translation), -1.0),
        }
    }

    /// Rotation angle (radians) of `self.R · other.Rᵀ`.
    pub fn rotation_angle_to(&self, other: &Rigid) -> f64 {
        let d = mat_mul(&self.rotation, &transpose(&other.rotation));
        // atan2 of the skew and symmetric parts: accurate near 0 (acos of the trace is not)
        let c = (d[0][0] + d[1][1] + d[2][2] - 1.0) * 0.5;
        let x = d[2][1] - d[1][2];
        let y = d[0][2] - d[2][0];
        let z = d[1][0] - d[0][1];
        let s = 0.5 * (x * x + y * y + z * z).sqrt();
        s.atan2(c)
    }

    /// Distance between where the two poses put the point `p`.
    pub fn displacement_at(&self, other: &Rigid, p: &V3) -> f64 {
        norm(&sub(&self.apply(p), &other.apply(p)))
    }
}

pub fn det(r: &M3) -> f64 {
    dot(&r[0], &cross(&r[1], &r[2]))
}

/// The rotation nearest to `m` (Frobenius), through the quaternion of Horn's method applied
/// to the columns of `m` (no SVD needed). For `m` already a rotation this returns it.
pub fn nearest_rotation(m: &M3) -> M3 {
    // maximise tr(Rᵀ m) over rotations: the same 4×4 eigenproblem as Horn with S = mᵀ.
    let s = transpose(m);
    let q = super::horn::max_quaternion(&s);
    Rigid::from_quaternion(q, [0.0; 3]).rotation
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn compose_inverse_and_row_major_round_trip() {
        let a = Rigid::from_rotation_vector([0.3, -0.2, 1.1])
            .compose(&Rigid::translation([1.0, 2.0, 3.0]));
        let i = a.compose(&a.inverse());
        assert!(i.rotation_angle_to(&Rigid::IDENTITY) < 1e-12);
        assert!(norm(&i.translation) < 1e-12);
        let b = Rigid::from_row_major(&a.to_row_major()).unwrap();
        assert!(
            b.rotation_angle_to(&a) < 1e-9 && norm(&sub(&b.translation, &a.translation)) < 1e-12
        );
        assert!(Rigid::from_row_major(&[1.0; 16]).is_err());
    }

    #[test]
    fn rotation_between_maps_vectors() {
        for (f, t) in [
            ([1.0, 0.0, 0.0], [0.0, 1.0, 0.0]),
            ([0.0, 0.0, 1.0], [0.0, 0.0, -1.0]),
            ([1.0, 2.0, 3.0], [-1.0, 0.5, 0.2]),
        ] {
            let r = Rigid::rotation_between(&f, &t);
            let got = normalized(&r.rotate(&f)).unwrap();
            let want = normalized(&t).unwrap();
            assert!(norm(&sub(&got, &want)) < 1e-9, "{got:?} {want:?}");
        }
    }
}
