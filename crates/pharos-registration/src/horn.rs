//! Pairs to pose: the weighted closed-form absolute orientation of Horn (unit quaternion),
//! with degenerate tap configurations detected, and the 1–2 pair (or collinear) case solved
//! with the surface normals at the taps (fracture faces face each other: `n_A ≈ −R n_B`).
//!
//! Convention everywhere: the pose maps B's coordinates into A's frame, `a ≈ R b + t`.

use super::rigid::Rigid;
use gls_core::linalg::{add, dot, norm, normalized, scale, sub, sym_eigen, M3, V3};

/// Collinear when the second principal spread of the taps is below this fraction of the first:
/// the rotation about the taps' line is then fixed by noise only.
pub const COLLINEAR_RATIO: f64 = 0.02;
/// Coincident when every tap lies within this fraction of the taps' distance from the origin
/// (plus an absolute floor) of their centroid.
pub const COINCIDENT_RELATIVE: f64 = 1e-9;

/// Why pairs give no pose.
#[derive(Clone, Debug, PartialEq)]
pub enum PairsError {
    NoPairs,
    /// A NaN/inf coordinate or weight, or all weights zero.
    BadInput,
    /// All taps on one fragment coincide: nothing but a translation is known.
    Coincident,
    /// The taps lie on a line: the rotation about it is undetermined (give normals to fix it).
    Collinear,
}

impl std::fmt::Display for PairsError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            PairsError::NoPairs => "no point pairs",
            PairsError::BadInput => {
                "a pair has a non-finite coordinate or the weights are not positive"
            }
            PairsError::Coincident => "the tapped points coincide: the rotation is undetermined",
            PairsError::Collinear => {
                "the tapped points are collinear: the rotation about their line is undetermined"
            }
        })
    }
}

impl std::error::Error for PairsError {}

/// How a pose was obtained from taps.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PairsMethod {
    /// ≥ 3 non-collinear pairs: Horn's closed form on positions.
    Horn,
    /// 2 pairs (or collinear taps): the line through the taps plus the normals.
    LineAndNormals,
    /// 1 pair: the normals oppose, the rotation about the normal is left as the smallest one
    /// (one free degree of freedom).
    OnePairAndNormal,
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PairsPose {
    pub pose: Rigid,
    /// Weighted RMS distance of the pairs after the fit, `|R b + t − a|`.
    pub rms: f64,
    pub method: PairsMethod,
    /// Degrees of freedom left to an arbitrary choice (1 for a single pair, else 0).
    pub free_dof: usize,
}

/// The unit quaternion `(w, x, y, z)` maximising `Σ a·(R b)` given `S[i][j] = Σ w b_i a_j`
/// (the eigenvector of Horn's 4×4 matrix with the largest eigenvalue), and the two largest
/// eigenvalues (their gap measures how well the rotation is determined).
pub fn max_quaternion_with_gap(s: &M3) -> ([f64; 4], f64, f64) {
    let (sxx, sxy, sxz) = (s[0][0], s[0][1], s[0][2]);
    let (syx, syy, syz) = (s[1][0], s[1][1], s[1][2]);
    let (szx, szy, szz) = (s[2][0], s[2][1], s[2][2]);
    let n = [
        [sxx + syy + szz, syz - szy, szx - sxz, sxy - syx],
        [syz - szy, sxx - syy - szz, sxy + syx, szx + sxz],
        [szx - sxz, sxy + syx, -sxx + syy - szz, syz + szy],
        [sxy - syx, szx + sxz, syz + szy, -sxx - syy + szz],
    ];
    let (vals, vecs) = sym_eigen(&n);
    let mut q = vecs[0];
    if q[0] < 0.0 {
        q = [-q[0], -q[1], -q[2], -q[3]];
    }
    (q, vals[0], vals[1])
}

pub fn max_quaternion(s: &M3) -> [f64; 4] {
    max_quaternion_with_gap(s).0
}

/// Weighted centroid and the principal spreads (square roots of the covariance eigenvalues,
/// decreasing) with their directions.
fn spread(p: &[V3], w: &[f64]) -> (V3, [f64; 3], [V3; 3]) {
    let sw: f64 = w.iter().sum();
    let mut c = [0.0; 3];
    for (x, &wi) in p.iter().zip(w) {
        c = add(&c, &scale(x, wi));
    }
    c = scale(&c, 1.0 / sw);
    let mut cov = [[0.0; 3]; 3];
    for (x, &wi) in p.iter().zip(w) {
        let d = sub(x, &c);
        for i in 0..3 {
            for j in 0..3 {
                cov[i][j] += wi * d[i] * d[j];
            }
        }
    }
    for row in cov.iter_mut() {
        for v in row.iter_mut() {
            *v /= sw;
        }
    }
    let (vals, vecs) = sym_eigen(&cov);
    (c, [vals[0].max(0.0).sqrt(), vals[1].max(0.0).sqrt(), vals[2].max(0.0).sqrt()], vecs)
}

fn check_input(a: &[V3], b: &[V3], w: &[f64]) -> Result<(), PairsError> {
    if a.is_empty() || a.len() != b.len() || w.len() != a.len() {
        return Err(if a.is_empty() { PairsError::NoPairs } else { PairsError::BadInput });
    }
    let finite = a.iter().chain(b).all(|p| p.iter().all(|v| v.is_finite()));
    if !finite || w.iter().any(|v| !v.is_finite() || *v < 0.0) || w.iter().sum::<f64>() <= 0.0 {
        return Err(PairsError::BadInput);
    }
    Ok(())
}

fn weighted_rms(pose: &Rigid, a: &[V3], b: &[V3], w: &[f64]) -> f64 {
    let mut s = 0.0;
    let mut sw = 0.0;
    for ((pa, pb), &wi) in a.iter().zip(b).zip(w) {
        let d = sub(&pose.apply(pb), pa);
        s += wi * dot(&d, &d);
        sw += wi;
    }
    (s / sw).sqrt()
}

/// Classifies the taps of one fragment: coincident, collinear or fine.
fn degeneracy(p: &[V3], w: &[f64]) -> Option<PairsError> {
    let (c, sd, _) = spread(p, w);
    let floor = COINCIDENT_RELATIVE * (1.0 + norm(&c));
    if sd[0] <= floor {
        return Some(PairsError::Coincident);
    }
    if p.len() < 3 || sd[1] <= COLLINEAR_RATIO * sd[0] {
        return Some(PairsError::Collinear);
    }
    None
}

/// Weighted Horn from ≥ 3 pairs `(a_k, b_k)` (A frame, B frame): the rigid `T` minimising
/// `Σ w_k |T b_k − a_k|²`. `weights = None` means all 1. Coincident or collinear taps (on
/// either fragment) are reported as errors instead of returning an arbitrary rotation.
pub fn horn(a: &[V3], b: &[V3], weights: Option<&[f64]>) -> Result<PairsPose, PairsError> {
    let ones;
    let w = match weights {
        Some(w) => w,
        None => {
            ones = vec![1.0; a.len()];
            &ones
        }
    };
    check_input(a, b, w)?;
    if let Some(e) = degeneracy(a, w).or_else(|| degeneracy(b, w)) {
        return Err(e);
    }
    let pose = horn_unchecked(a, b, w);
    Ok(PairsPose {
        rms: weighted_rms(&pose, a, b, w),
        pose,
        method: PairsMethod::Horn,
        free_dof: 0,
    })
}

/// Horn without the degeneracy checks (used inside ICP where thousands of pairs are spread).
pub fn horn_unchecked(a: &[V3], b: &[V3], w: &[f64]) -> Rigid {
    let sw: f64 = w.iter().sum();
    let mut ca = [0.0; 3];
    let mut cb = [0.0; 3];
    for ((pa, pb), &wi) in a.iter().zip(b).zip(w) {
        for k in 0..3 {
            ca[k] += wi * pa[k];
            cb[k] += wi * pb[k];
        }
    }
    ca = scale(&ca, 1.0 / sw);
    cb = scale(&cb, 1.0 / sw);
    let mut s = [[0.0; 3]; 3];
    for ((pa, pb), &wi) in a.iter().zip(b).zip(w) {
        let da = sub(pa, &ca);
        let db = sub(pb, &cb);
        for i in 0..3 {
            for j in 0..3 {
                s[i][j] += wi * db[i] * da[j];
            }
        }
    }
    let q = max_quaternion(&s);
    let r = Rigid::from_quaternion(q, [0.0; 3]);
    let t = sub(&ca, &r.rotate(&cb));
    Rigid::new(r.rotation, t)
}

/// A tapped pair: the point on A, the point on B, and their normals when known.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Tap {
    pub a: V3,
    pub b: V3,
    pub normal_a: Option<V3>,
    pub normal_b: Option<V3>,
}

/// The pose from user taps. ≥ 3 well-spread pairs: Horn. With 1 or 2 pairs, or collinear
/// taps, the normals at the taps supply the missing degrees of freedom (`n_A ≈ −R n_B`);
/// without normals those cases are reported ([`PairsError::Collinear`] / [`PairsError::Coincident`]).
pub fn pose_from_taps(taps: &[Tap]) -> Result<PairsPose, PairsError> {
    if taps.is_empty() {
        return Err(PairsError::NoPairs);
    }
    let a: Vec<V3> = taps.iter().map(|t| t.a).collect();
    let b: Vec<V3> = taps.iter().map(|t| t.b).collect();
    let w = vec![1.0; taps.len()];
    check_input(&a, &b, &w)?;
    let horn_err = if taps.len() >= 3 {
        match horn(&a, &b, Some(&w)) {
            Ok(p) => return Ok(p),
            Err(e) => e,
        }
    } else if taps.len() == 2 {
        if degeneracy(&a, &w) == Some(PairsError::Coincident)
            || degeneracy(&b, &w) == Some(PairsError::Coincident)
        {
            PairsError::Coincident
        } else {
            PairsError::Collinear
        }
    } else {
        PairsError::Coincident
    };
    // normals: all of them must be known and finite, non-zero
    let mut na = Vec::with_capacity(taps.len());
    let mut nb = Vec::with_capacity(taps.len());
    for t in taps {
        match (t.normal_a.and_then(|n| normalized(&n)), t.normal_b.and_then(|n| normalized(&n))) {
            (Some(x), Some(y)) => {
                na.push(x);
                nb.push(y);
            }
            _ => return Err(horn_err),
        }
    }
    let (ca, sa, dirs_a) = spread(&a, &w);
    let (cb, sb, dirs_b) = spread(&b, &w);
    let extent = sa[0].max(sb[0]);
    let floor = COINCIDENT_RELATIVE * (1.0 + norm(&ca).max(norm(&cb)));
    let coincident = sa[0] <= floor || sb[0] <= floor;
    // mean normals, as the one-pair direction constraint when the taps coincide
    let mut mna = [0.0; 3];
    let mut mnb = [0.0; 3];
    for (x, y) in na.iter().zip(&nb) {
        mna = add(&mna, x);
        mnb = add(&mnb, y);
    }
    let (Some(mna), Some(mnb)) = (normalized(&mna), normalized(&mnb)) else { return Err(horn_err) };
    let (rotation, method, free) = if coincident {
        // rotate n_B onto −n_A by the smallest rotation; the twist about n_A is free.
        let r = Rigid::rotation_between(&mnb, &scale(&mna, -1.0));
        (r, PairsMethod::OnePairAndNormal, 1)
    } else {
        // Wahba on direction vectors: the taps' line (oriented consistently on both sides)
        // with weight of the taps' extent, and every normal pair scaled to the same length.
        let la = dirs_a[0];
        let mut lb = dirs_b[0];
        // orient lb so that the projections of corresponding taps increase together
        let mut s = 0.0;
        for (pa, pb) in a.iter().zip(&b) {
            s += dot(&sub(pa, &ca), &la) * dot(&sub(pb, &cb), &lb);
        }
        if s < 0.0 {
            lb = scale(&lb, -1.0);
        }
        let mut m = [[0.0; 3]; 3];
        let mut acc = |vb: &V3, va: &V3, wt: f64| {
            for i in 0..3 {
                for j in 0..3 {
                    m[i][j] += wt * vb[i] * va[j];
                }
            }
        };
        acc(&lb, &la, taps.len() as f64);
        for (x, y) in na.iter().zip(&nb) {
            acc(y, &scale(x, -1.0), 1.0);
        }
        let _ = extent;
        let q = max_quaternion(&m);
        (Rigid::from_quaternion(q, [0.0; 3]), PairsMethod::LineAndNormals, 0)
    };
    let t = sub(&ca, &rotation.rotate(&cb));
    let pose = Rigid::new(rotation.rotation, t);
    Ok(PairsPose { rms: weighted_rms(&pose, &a, &b, &w), pose, method, free_dof: free })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pose() -> Rigid {
        Rigid::from_rotation_vector([0.4, -1.2, 2.0])
            .compose(&Rigid::translation([3.0, -7.0, 11.0]))
    }

    #[test]
    fn horn_is_exact_on_noise_free_pairs() {
        let t = pose();
        let b: Vec<V3> = vec![
            [0.0, 0.0, 0.0],
            [10.0, 0.0, 1.0],
            [0.0, 8.0, -2.0],
            [3.0, 4.0, 9.0],
            [-5.0, 2.0, 1.0],
        ];
        let a: Vec<V3> = b.iter().map(|p| t.apply(p)).collect();
        for n in 3..=5 {
            let r = horn(&a[..n], &b[..n], None).unwrap();
            assert!(r.pose.rotation_angle_to(&t) < 1e-10, "n={n}");
            assert!(norm(&sub(&r.pose.translation, &t.translation)) < 1e-9);
            assert!(r.rms < 1e-9);
        }
        // weights: a heavily weighted exact subset wins over an outlier
        let mut a2 = a.clone();
        a2[4] = add(&a2[4], &[5.0, 0.0, 0.0]);
        let r = horn(&a2, &b, Some(&[1.0, 1.0, 1.0, 1.0, 1e-12])).unwrap();
        assert!(r.pose.rotation_angle_to(&t) < 1e-6);
    }

    #[test]
    fn degenerate_taps_are_reported() {
        let t = pose();
        let line: Vec<V3> =
            vec![[0.0, 0.0, 0.0], [1.0, 1.0, 1.0], [2.0, 2.0, 2.0], [5.0, 5.0, 5.0]];
        let al: Vec<V3> = line.iter().map(|p| t.apply(p)).collect();
        assert_eq!(horn(&al, &line, None).unwrap_err(), PairsError::Collinear);
        let same: Vec<V3> = vec![[1.0, 2.0, 3.0]; 3];
        assert_eq!(horn(&same, &same, None).unwrap_err(), PairsError::Coincident);
        assert_eq!(horn(&[], &[], None).unwrap_err(), PairsError::NoPairs);
        let taps: Vec<Tap> = al
            .iter()
            .zip(&line)
            .map(|(a, b)| Tap { a: *a, b: *b, normal_a: None, normal_b: None })
            .collect();
        assert_eq!(pose_from_taps(&taps).unwrap_err(), PairsError::Collinear);
        let bad = [Tap { a: [f64::NAN, 0.0, 0.0], b: [0.0; 3], normal_a: None, normal_b: None }];
        assert_eq!(pose_from_taps(&bad).unwrap_err(), PairsError::BadInput);
    }

    #[test]
    fn one_and_two_pairs_use_the_normals() {
        let t = pose();
        // fracture face of B: normal +z at the taps; on A it must be −R n_B.
        let nb = [0.0, 0.0, 1.0];
        let na = scale(&t.rotate(&nb), -1.0);
        let b1 = [1.0, 2.0, 0.0];
        let b2 = [6.0, -1.0, 0.5];
        let two = [
            Tap { a: t.apply(&b1), b: b1, normal_a: Some(na), normal_b: Some(nb) },
            Tap { a: t.apply(&b2), b: b2, normal_a: Some(na), normal_b: Some(nb) },
        ];
        let r = pose_from_taps(&two).unwrap();
        assert_eq!(r.method, PairsMethod::LineAndNormals);
        assert!(r.pose.rotation_angle_to(&t) < 1e-9, "{}", r.pose.rotation_angle_to(&t));
        assert!(r.rms < 1e-9);
        let one = pose_from_taps(&two[..1]).unwrap();
        assert_eq!((one.method, one.free_dof), (PairsMethod::OnePairAndNormal, 1));
        assert!(one.rms < 1e-9);
        let got = one.pose.rotate(&nb);
        assert!(norm(&add(&got, &na)) < 1e-9);
        // collinear taps with normals are solved too
        let b3 = add(&b1, &scale(&sub(&b2, &b1), 0.3));
        let mut three = two.to_vec();
        three.push(Tap { a: t.apply(&b3), b: b3, normal_a: Some(na), normal_b: Some(nb) });
        let r3 = pose_from_taps(&three).unwrap();
        assert_eq!(r3.method, PairsMethod::LineAndNormals);
        assert!(r3.pose.rotation_angle_to(&t) < 1e-9);
    }
}
