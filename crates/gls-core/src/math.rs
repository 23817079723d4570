//! The scalar type and small fixed-size vector helpers, generic over the dimension `D`.
//!
//! One implementation serves 2D curves and 3D surfaces: points are `[Real; D]`.

/// The scalar of every CPU computation (the GPU twin computes in f32).
pub type Real = f64;

/// A point or vector in `D` dimensions.
pub type Vector<const D: usize> = [Real; D];

/// `a·b + c`, fused where the target has FMA (not in wasm32, where `mul_add` is a slow call).
#[inline(always)]
pub fn mul_add(a: Real, b: Real, c: Real) -> Real {
    #[cfg(target_feature = "fma")]
    {
        a.mul_add(b, c)
    }
    #[cfg(not(target_feature = "fma"))]
    {
        a * b + c
    }
}

#[inline(always)]
pub fn dot<const D: usize>(a: &Vector<D>, b: &Vector<D>) -> Real {
    let mut s = 0.0;
    for k in 0..D {
        s += a[k] * b[k];
    }
    s
}

#[inline(always)]
pub fn sub<const D: usize>(a: &Vector<D>, b: &Vector<D>) -> Vector<D> {
    let mut r = [0.0; D];
    for k in 0..D {
        r[k] = a[k] - b[k];
    }
    r
}

#[inline(always)]
pub fn add<const D: usize>(a: &Vector<D>, b: &Vector<D>) -> Vector<D> {
    let mut r = [0.0; D];
    for k in 0..D {
        r[k] = a[k] + b[k];
    }
    r
}

#[inline(always)]
pub fn scale<const D: usize>(a: &Vector<D>, s: Real) -> Vector<D> {
    let mut r = [0.0; D];
    for k in 0..D {
        r[k] = a[k] * s;
    }
    r
}

#[inline(always)]
pub fn norm_squared<const D: usize>(a: &Vector<D>) -> Real {
    dot(a, a)
}

#[inline(always)]
pub fn norm<const D: usize>(a: &Vector<D>) -> Real {
    dot(a, a).sqrt()
}

/// `a` divided by its length; `None` for a zero or non-finite vector.
pub fn normalized<const D: usize>(a: &Vector<D>) -> Option<Vector<D>> {
    let n = norm(a);
    if n > 0.0 && n.is_finite() {
        Some(scale(a, 1.0 / n))
    } else {
        None
    }
}

/// Squared distance between two points.
#[inline(always)]
pub fn distance_squared<const D: usize>(a: &Vector<D>, b: &Vector<D>) -> Real {
    norm_squared(&sub(a, b))
}

/// Converts a flat slice of `D * n` numbers to points (panics if the length is not a multiple of `D`:
/// callers validate lengths at their boundary).
pub fn to_points<const D: usize>(flat: &[Real]) -> Vec<Vector<D>> {
    assert_eq!(flat.len() % D, 0, "flat buffer length is not a multiple of the dimension");
    flat.chunks_exact(D)
        .map(|c| {
            let mut p = [0.0; D];
            p.copy_from_slice(c);
            p
        })
        .collect()
}
