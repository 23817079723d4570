//! Verification of a pose of B against A, to choose between refined hypotheses and to say when
//! the choice is uncertain.
//!
//! On a level of B (about `points` points), each point `q = T p` with normal `m = R n` is
//! compared with its nearest point `a` of A (normal `n_a`, pointing out of A's material):
//! - **contact**: `|q − a| ≤ d_T` and `n_a · m ≤ −o_T` (on A's surface, facing it);
//! - **penetration**: the signed depth `(q − a) · n_a < −d_T`: the point lies behind A's
//!   surface, inside A's solid (a free-space violation, as seen from A's normals). Points
//!   farther than a tenth of the larger diagonal from A are neither (a pose sunk deeper has
//!   most of its points nearer).
//!
//! `score = contact − PENETRATION_WEIGHT · penetration`, both as fractions of B's points. A
//! pose that slides off the break loses contact; one sunk into A loses score by penetration
//! even where it touches a lot (the contact support of the ICP alone cannot see that).
//!
//! The sign test assumes A's scan is a closed surface with outward normals: near open scan
//! borders, or across a wall thinner than `d_T` (both sides are then "nearest"), the nearest
//! point is a poor proxy of the inside and points can be miscounted either way.
use super::fragment::Fragment;
use super::rigid::Rigid;
use gls_core::linalg::{dot, sub};

/// λ in `score = contact − λ · penetration`.
pub const PENETRATION_WEIGHT: f64 = 1.0;

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Verification {
    /// Share of B's points in contact with A (within `d_T`, normals opposed).
    pub contact: f64,
    /// Share of B's points inside A's solid by more than `d_T`.
    pub penetration: f64,
    /// `contact − PENETRATION_WEIGHT · penetration`.
    pub score: f64,
}

/// Verifies `pose` (B into A) at threshold `d_t`, normal gate `o_t`, on B's level nearest
/// `points` against A's finest level.
pub fn verify(
    a: &Fragment,
    b: &Fragment,
    pose: &Rigid,
    d_t: f64,
    o_t: f64,
    points: usize,
) -> Verification {
    let la = a.full();
    let lb = b.level_near(points);
    // Wide enough that a sunk B has points within it (deeper ones need not count).
    let band = (3.0 * d_t).max(0.1 * a.diag.max(b.diag));
    let (mut contact, mut inside) = (0usize, 0usize);
    for (i, p) in lb.tree.points.iter().enumerate() {
        let q = pose.apply(p);
        let Some((j, d2)) = la.tree.nearest(&q, band) else { continue };
        let na = la.normals[j];
        let m = pose.rotate(&lb.normals[i]);
        if d2.sqrt() <= d_t && dot(&na, &m) <= -o_t {
            contact += 1;
        }
        if dot(&sub(&q, &la.tree.points[j]), &na) < -d_t {
            inside += 1;
        }
    }
    let n = lb.len().max(1) as f64;
    let (contact, penetration) = (contact as f64 / n, inside as f64 / n);
    Verification { contact, penetration, score: contact - PENETRATION_WEIGHT * penetration }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fragment::{Fragment, DEFAULT_MAX_POINTS};

    /// A square of the plane z = 0 (spacing 0.02) with normal `nz`.
    fn square(nz: f64) -> Fragment {
        let (mut p, mut n) = (Vec::new(), Vec::new());
        for i in 0..60 {
            for j in 0..60 {
                p.push([i as f64 * 0.02 - 0.6, j as f64 * 0.02 - 0.6, 0.0]);
                n.push([0.0, 0.0, nz]);
            }
        }
        Fragment::new(&p, &n, DEFAULT_MAX_POINTS).unwrap()
    }

    #[test]
    fn touching_beats_sliding_off_beats_sinking_in() {
        // A's material below its face (normal +z), B's above (normal −z): they mate at z = 0.
        let (a, b) = (square(1.0), square(-1.0));
        let at = |z: f64| verify(&a, &b, &Rigid::translation([0.0, 0.0, z]), 0.03, 0.7, 2000);
        let (touch, off, sunk) = (at(0.0), at(0.1), at(-0.1));
        assert!(touch.contact > 0.99 && touch.penetration == 0.0, "{touch:?}");
        assert!(off.contact == 0.0 && off.penetration == 0.0, "{off:?}");
        assert!(sunk.contact == 0.0 && sunk.penetration > 0.99, "{sunk:?}");
        assert!(touch.score > off.score && off.score > sunk.score);
        // Same side up (normals not opposed): no contact although the points coincide.
        let same = verify(&a, &square(1.0), &Rigid::translation([0.0; 3]), 0.03, 0.7, 2000);
        assert_eq!(same.contact, 0.0, "{same:?}");
    }
}
