//! The built-in analysis object: a curved tablet carrying raised letters, all of it covered by a
//! fine egg-crate texture — features at three scales, in the spirit of the thesis's Figure 4.6
//! (a large smooth shape, a mid-scale engraving, a fine surface pattern). Deterministic, with
//! exact analytic normals.
//!
//! # Geometry (units: the tablet is 2.2 long and 1.0 wide)
//! The surface is a displaced cylinder patch, parametrised by arc length `(u, v)`:
//! - **Base (large scale)**: the cylinder of radius [`BASE_RADIUS`] = 1.5 whose axis is the line
//!   y = 0, z = −1.5 (parallel to x): `B(u, v) = (u, R sin(v/R), R cos(v/R) − R)`, for
//!   `u ∈ [−1.1, 1.1]` ([`HALF_LENGTH`]) and `v ∈ [−0.5, 0.5]` ([`HALF_WIDTH`]). Its apex line is
//!   z = 0; its unit normal `N_B = (0, sin(v/R), cos(v/R))` points outward (+z at the apex).
//!   Curvature 1/1.5 across, 0 along.
//! - **Letters (middle scale)**: "PHAROS", raised by [`LETTER_HEIGHT`] = 0.01 along `N_B`, read
//!   left to right along +x, upright along +y, seen from +z. Each letter is a polyline drawing on
//!   a 4 × 6 grid of cell [`LETTER_GRID`] = 0.06, so a letter box is 0.24 wide and 0.36 tall, the
//!   letters 0.08 apart ([`LETTER_GAP`]), the word 1.84 long, centred at u = v = 0. A stroke's
//!   cross-section is flat (full height) within [`STROKE_CORE`] = 0.012 of its centre line and
//!   falls to 0 at [`STROKE_OUTER`] = 0.024 with a C2 quintic smoothstep: the stroke is
//!   0.024 wide at its top, 0.048 at its foot, 0.036 at half height. Overlapping strokes combine as
//!   `1 − Π(1 − p_i)` (smooth, 1 where any stroke is at full height).
//! - **Texture (fine scale)**: `A sin(2πu/λ) sin(2πv/λ)` along `N_B` everywhere (letters included),
//!   amplitude [`TEXTURE_AMPLITUDE`] = 0.001, wavelength [`TEXTURE_WAVELENGTH`] = 0.025 in both u and
//!   v (bumps 0.0125 across, peak-to-valley 0.002, slope up to 14°).
//!
//! So the surface is `P(u, v) = B(u, v) + d(u, v) N_B(u, v)` with `d = H·letters + texture`, and
//! its normal is `P_u × P_v` normalised, from the exact partial derivatives of `d`
//! (`P_u = B_u + d_u N_B`, `P_v = (1 + d/R) B_v + d_v N_B`): no estimation.
//!
//! # Sampling
//! Points are placed uniformly in `(u, v)` (arc length, hence uniform in area on the base; the
//! area element of the displaced surface grows up to ≈ 2.5 on the steepest letter flanks, which
//! tilt by up to ≈ 65°, so the flanks are sampled up to 2.5 times more sparsely, as a scanner
//! looking from +z would sample them) by
//! the R2 low-discrepancy sequence (Roberts 2018) with a small splitmix64 jitter (seed
//! [`SEED`]), so any `n` gives exactly `n` well-spread points. For the default 200 000 points,
//! the spacing is ≈ 0.0033: 7–8 points across a texture wavelength, ≈ 14 across a stroke foot.
//! The sheet is open (one face of a tablet); its boundary is the rectangle's edge.

use super::SplitMix64;
use gls_core::math::Vector;
use gls_core::point_set::PointSet;

/// The number of points of the demo the CLI writes.
pub const DEFAULT_POINTS: usize = 200_000;
/// Radius of the base cylinder (the large-scale shape).
pub const BASE_RADIUS: f64 = 1.5;
/// u ∈ [−HALF_LENGTH, HALF_LENGTH] (arc length along the cylinder's axis, x).
pub const HALF_LENGTH: f64 = 1.1;
/// v ∈ [−HALF_WIDTH, HALF_WIDTH] (arc length around the cylinder).
pub const HALF_WIDTH: f64 = 0.5;
/// Relief of the letters along the base normal.
pub const LETTER_HEIGHT: f64 = 0.01;
/// One unit of the 4 × 6 letter drawing grid.
pub const LETTER_GRID: f64 = 0.06;
/// Space between two letter boxes.
pub const LETTER_GAP: f64 = 0.08;
/// Half-width of a stroke's flat top.
pub const STROKE_CORE: f64 = 0.012;
/// Half-width of a stroke's foot (the relief is 0 beyond).
pub const STROKE_OUTER: f64 = 0.024;
/// Amplitude of the fine egg-crate texture.
pub const TEXTURE_AMPLITUDE: f64 = 0.001;
/// Wavelength of the fine texture, in u and in v.
pub const TEXTURE_WAVELENGTH: f64 = 0.025;
/// Seed of the sampling jitter.
pub const SEED: u64 = 0x0050_4841_524F_5321; // "PHAROS!"
/// The word written on the tablet.
pub const WORD: &str = "PHAROS";

/// Letter drawings on the 4 × 6 grid (x right, y up), as polylines.
fn letter_polylines(c: char) -> &'static [&'static [(f64, f64)]] {
    match c {
        'P' => {
            &[&[(0.0, 0.0), (0.0, 6.0), (3.0, 6.0), (4.0, 5.0), (4.0, 4.0), (3.0, 3.0), (0.0, 3.0)]]
        }
        'H' => &[&[(0.0, 0.0), (0.0, 6.0)], &[(4.0, 0.0), (4.0, 6.0)], &[(0.0, 3.0), (4.0, 3.0)]],
        'A' => &[&[(0.0, 0.0), (2.0, 6.0), (4.0, 0.0)], &[(0.667, 2.0), (3.333, 2.0)]],
        'R' => &[
            &[(0.0, 0.0), (0.0, 6.0), (3.0, 6.0), (4.0, 5.0), (4.0, 4.0), (3.0, 3.0), (0.0, 3.0)],
            &[(2.0, 3.0), (4.0, 0.0)],
        ],
        'O' => &[&[
            (1.0, 0.0),
            (3.0, 0.0),
            (4.0, 1.0),
            (4.0, 5.0),
            (3.0, 6.0),
            (1.0, 6.0),
            (0.0, 5.0),
            (0.0, 1.0),
            (1.0, 0.0),
        ]],
        'S' => &[&[
            (4.0, 5.0),
            (3.0, 6.0),
            (1.0, 6.0),
            (0.0, 5.0),
            (0.0, 4.0),
            (1.0, 3.0),
            (3.0, 3.0),
            (4.0, 2.0),
            (4.0, 1.0),
            (3.0, 0.0),
            (1.0, 0.0),
            (0.0, 1.0),
        ]],
        _ => &[],
    }
}

/// A stroke segment in (u, v).
#[derive(Clone, Copy, Debug)]
struct Segment {
    a: [f64; 2],
    b: [f64; 2],
}

/// Every stroke segment of [`WORD`] in (u, v), with the word's bounding box (grown by the foot).
fn strokes() -> Vec<Segment> {
    let letters: Vec<char> = WORD.chars().collect();
    let n = letters.len() as f64;
    let box_w = 4.0 * LETTER_GRID;
    let box_h = 6.0 * LETTER_GRID;
    let total = n * box_w + (n - 1.0) * LETTER_GAP;
    let mut out = Vec::new();
    for (i, &c) in letters.iter().enumerate() {
        let u0 = -total / 2.0 + i as f64 * (box_w + LETTER_GAP);
        let v0 = -box_h / 2.0;
        for line in letter_polylines(c) {
            for w in line.windows(2) {
                let map = |p: (f64, f64)| [u0 + p.0 * LETTER_GRID, v0 + p.1 * LETTER_GRID];
                out.push(Segment { a: map(w[0]), b: map(w[1]) });
            }
        }
    }
    out
}

/// Distance from `p` to the segment, and its gradient (zero on the segment itself).
fn segment_distance(s: &Segment, p: [f64; 2]) -> (f64, [f64; 2]) {
    let ab = [s.b[0] - s.a[0], s.b[1] - s.a[1]];
    let ap = [p[0] - s.a[0], p[1] - s.a[1]];
    let l2 = ab[0] * ab[0] + ab[1] * ab[1];
    let t = if l2 > 0.0 { ((ap[0] * ab[0] + ap[1] * ab[1]) / l2).clamp(0.0, 1.0) } else { 0.0 };
    let d = [ap[0] - t * ab[0], ap[1] - t * ab[1]];
    let r = (d[0] * d[0] + d[1] * d[1]).sqrt();
    if r > 0.0 {
        (r, [d[0] / r, d[1] / r])
    } else {
        (0.0, [0.0, 0.0])
    }
}

/// Stroke cross-section: 1 within the core, C2 quintic fall to 0 at the foot; and its derivative.
fn profile(r: f64) -> (f64, f64) {
    if r <= STROKE_CORE {
        (1.0, 0.0)
    } else if r >= STROKE_OUTER {
        (0.0, 0.0)
    } else {
        let w = STROKE_OUTER - STROKE_CORE;
        let s = (r - STROKE_CORE) / w;
        let smooth = s * s * s * (10.0 + s * (-15.0 + 6.0 * s));
        let dsmooth = 30.0 * s * s * (1.0 - s) * (1.0 - s);
        (1.0 - smooth, -dsmooth / w)
    }
}

/// The analytic surface: positions, exact normals and the displacement terms at any (u, v).
#[derive(Clone, Debug)]
pub struct AnalysisSurface {
    strokes: Vec<Segment>,
    /// (u_min, u_max, v_min, v_max) of the region where some stroke is non-zero.
    word_box: [f64; 4],
}

/// One evaluation of the surface.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SurfacePoint {
    pub position: Vector<3>,
    /// Unit normal, outward (+z at the apex).
    pub normal: Vector<3>,
    /// The letters' relief fraction in [0, 1] (1 on a stroke's flat top).
    pub letter: f64,
    /// The total displacement d along the base normal.
    pub displacement: f64,
}

impl Default for AnalysisSurface {
    fn default() -> Self {
        Self::new()
    }
}

impl AnalysisSurface {
    pub fn new() -> Self {
        let strokes = strokes();
        let mut b = [f64::INFINITY, f64::NEG_INFINITY, f64::INFINITY, f64::NEG_INFINITY];
        for s in &strokes {
            for p in [s.a, s.b] {
                b[0] = b[0].min(p[0] - STROKE_OUTER);
                b[1] = b[1].max(p[0] + STROKE_OUTER);
                b[2] = b[2].min(p[1] - STROKE_OUTER);
                b[3] = b[3].max(p[1] + STROKE_OUTER);
            }
        }
        AnalysisSurface { strokes, word_box: b }
    }

    /// Letter relief fraction L(u, v) ∈ [0, 1] and its gradient (∂L/∂u, ∂L/∂v).
    pub fn letters(&self, u: f64, v: f64) -> (f64, [f64; 2]) {
        let b = &self.word_box;
        if u < b[0] || u > b[1] || v < b[2] || v > b[3] {
            return (0.0, [0.0, 0.0]);
        }
        // Active strokes: p_i > 0. L = 1 − Π(1 − p_i), ∇L = Σ_i ∇p_i Π_{j≠i}(1 − p_j).
        let mut active: [(f64, [f64; 2]); 16] = [(0.0, [0.0, 0.0]); 16];
        let mut m = 0;
        for s in &self.strokes {
            let (r, g) = segment_distance(s, [u, v]);
            if r < STROKE_OUTER && m < active.len() {
                let (p, dp) = profile(r);
                active[m] = (p, [dp * g[0], dp * g[1]]);
                m += 1;
            }
        }
        let mut prod = 1.0;
        for a in &active[..m] {
            prod *= 1.0 - a.0;
        }
        let mut grad = [0.0, 0.0];
        for i in 0..m {
            let mut others = 1.0;
            for (j, a) in active[..m].iter().enumerate() {
                if j != i {
                    others *= 1.0 - a.0;
                }
            }
            grad[0] += active[i].1[0] * others;
            grad[1] += active[i].1[1] * others;
        }
        (1.0 - prod, grad)
    }

    /// The fine texture T(u, v) and its gradient.
    pub fn texture(&self, u: f64, v: f64) -> (f64, [f64; 2]) {
        let k = std::f64::consts::TAU / TEXTURE_WAVELENGTH;
        let (su, cu) = (k * u).sin_cos();
        let (sv, cv) = (k * v).sin_cos();
        let a = TEXTURE_AMPLITUDE;
        (a * su * sv, [a * k * cu * sv, a * k * su * cv])
    }

    /// Position and exact normal at (u, v) (any real u, v; the demo samples the documented ranges).
    pub fn eval(&self, u: f64, v: f64) -> SurfacePoint {
        let r = BASE_RADIUS;
        let (l, gl) = self.letters(u, v);
        let (t, gt) = self.texture(u, v);
        let d = LETTER_HEIGHT * l + t;
        let du = LETTER_HEIGHT * gl[0] + gt[0];
        let dv = LETTER_HEIGHT * gl[1] + gt[1];
        let (s, c) = (v / r).sin_cos();
        let nb = [0.0, s, c];
        let position = [u, (r + d) * s, (r + d) * c - r];
        // P_u = B_u + d_u N_B with B_u = (1, 0, 0); P_v = (1 + d/R) B_v + d_v N_B with B_v = (0, c, −s).
        let pu = [1.0, du * nb[1], du * nb[2]];
        let k = 1.0 + d / r;
        let pv = [0.0, k * c + dv * s, -k * s + dv * c];
        let n = [
            pu[1] * pv[2] - pu[2] * pv[1],
            pu[2] * pv[0] - pu[0] * pv[2],
            pu[0] * pv[1] - pu[1] * pv[0],
        ];
        let len = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
        SurfacePoint {
            position,
            normal: [n[0] / len, n[1] / len, n[2] / len],
            letter: l,
            displacement: d,
        }
    }
}

/// The `(u, v)` parameters of the `n` demo points: R2 sequence plus a jitter of at most ±0.3 of
/// the mean spacing per axis (splitmix64, seed [`SEED`]), mapped onto the parameter rectangle.
pub fn sample_parameters(n: usize) -> Vec<(f64, f64)> {
    // R2: α = (1/g, 1/g²), g the plastic number (the real root of x³ = x + 1).
    let g = 1.324_717_957_244_746_f64;
    let (a1, a2) = (1.0 / g, 1.0 / (g * g));
    let mut rng = SplitMix64::new(SEED);
    let (lu, lv) = (2.0 * HALF_LENGTH, 2.0 * HALF_WIDTH);
    let spacing = (lu * lv / n.max(1) as f64).sqrt();
    let (ju, jv) = (0.3 * spacing / lu, 0.3 * spacing / lv);
    (0..n)
        .map(|i| {
            let x = (0.5 + a1 * i as f64).fract();
            let y = (0.5 + a2 * i as f64).fract();
            let x = (x + ju * (2.0 * rng.next_f64() - 1.0)).rem_euclid(1.0);
            let y = (y + jv * (2.0 * rng.next_f64() - 1.0)).rem_euclid(1.0);
            (-HALF_LENGTH + lu * x, -HALF_WIDTH + lv * y)
        })
        .collect()
}

/// The demo object with `n_points` points (use [`DEFAULT_POINTS`]) and exact unit normals.
/// Panics when `n_points` is 0 (a point set is never empty).
pub fn analysis_object(n_points: usize) -> PointSet<3> {
    let (positions, normals, _) = analysis_object_with_letters(n_points);
    PointSet::new(positions, normals).expect("the analytic surface is finite with unit normals")
}

/// [`analysis_object`] plus each point's letter relief fraction in [0, 1] (the ground truth of
/// the middle-scale feature: 0 off the letters, 1 on a stroke's flat top).
pub fn analysis_object_with_letters(n_points: usize) -> (Vec<Vector<3>>, Vec<Vector<3>>, Vec<f64>) {
    assert!(n_points > 0, "analysis_object: n_points must be at least 1");
    let surface = AnalysisSurface::new();
    let params = sample_parameters(n_points);
    let mut positions = Vec::with_capacity(n_points);
    let mut normals = Vec::with_capacity(n_points);
    let mut letters = Vec::with_capacity(n_points);
    for (u, v) in params {
        let s = surface.eval(u, v);
        positions.push(s.position);
        normals.push(s.normal);
        letters.push(s.letter);
    }
    (positions, normals, letters)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn profile_is_c1_at_both_ends() {
        let e = 1e-9;
        assert!((profile(STROKE_CORE + e).0 - 1.0).abs() < 1e-12);
        assert!(profile(STROKE_CORE + e).1.abs() < 1e-6);
        assert!(profile(STROKE_OUTER - e).0.abs() < 1e-12);
        assert!(profile(STROKE_OUTER - e).1.abs() < 1e-6);
    }

    #[test]
    fn word_fits_on_the_tablet() {
        let s = AnalysisSurface::new();
        let b = s.word_box;
        assert!(
            b[0] > -HALF_LENGTH && b[1] < HALF_LENGTH && b[2] > -HALF_WIDTH && b[3] < HALF_WIDTH,
            "{b:?}"
        );
        assert!(s.strokes.len() > 30);
    }
}
