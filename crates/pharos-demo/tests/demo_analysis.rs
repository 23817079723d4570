//! The built-in analysis object: exact count, determinism, unit outward normals that agree with
//! central finite differences of the analytic surface, and the documented feature sizes.
use gls_core::math::{dot, norm, sub};
use pharos_demo::analysis_object::{
    analysis_object, analysis_object_with_letters, sample_parameters, AnalysisSurface, BASE_RADIUS,
    HALF_LENGTH, HALF_WIDTH, LETTER_GAP, LETTER_GRID, LETTER_HEIGHT, STROKE_CORE, STROKE_OUTER,
    TEXTURE_AMPLITUDE, TEXTURE_WAVELENGTH,
};

fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
}

#[test]
fn exact_point_count() {
    for n in [1, 2, 17, 1000, 200_000] {
        assert_eq!(analysis_object(n).len(), n);
    }
}

#[test]
fn deterministic() {
    let a = analysis_object(20_000);
    let b = analysis_object(20_000);
    assert_eq!(a, b);
    // The jittered parameters stay inside the documented rectangle.
    for (u, v) in sample_parameters(50_000) {
        assert!(u.abs() <= HALF_LENGTH && v.abs() <= HALF_WIDTH);
    }
}

#[test]
fn normals_unit_outward_and_equal_to_finite_differences() {
    let s = AnalysisSurface::new();
    let h = 1e-6;
    let mut worst: f64 = 0.0;
    let mut max_area: f64 = 0.0;
    let mut min_cos: f64 = 1.0;
    for (u, v) in sample_parameters(30_000) {
        let p = s.eval(u, v);
        assert!((norm(&p.normal) - 1.0).abs() < 1e-12);
        let nb = [0.0, (v / BASE_RADIUS).sin(), (v / BASE_RADIUS).cos()];
        assert!(dot(&p.normal, &nb) > 0.2, "outward everywhere (steepest flank < 80°)");
        min_cos = min_cos.min(dot(&p.normal, &nb));
        let pu = sub(&s.eval(u + h, v).position, &s.eval(u - h, v).position);
        let pv = sub(&s.eval(u, v + h).position, &s.eval(u, v - h).position);
        let c = cross(pu, pv);
        max_area = max_area.max(norm(&c) / (4.0 * h * h));
        let fd = [c[0] / norm(&c), c[1] / norm(&c), c[2] / norm(&c)];
        let angle = dot(&fd, &p.normal).clamp(-1.0, 1.0).acos();
        worst = worst.max(angle);
    }
    println!(
        "worst angle analytic vs finite differences: {worst:e} rad; largest area element {max_area:.3}; steepest tilt {:.1}°",
        min_cos.acos().to_degrees()
    );
    assert!(worst < 1e-5, "{worst}");
    assert!(max_area < 2.6, "the documented bound on the area element: {max_area}");
}

#[test]
fn positions_lie_on_the_documented_surface() {
    let (pos, nrm, letters) = analysis_object_with_letters(50_000);
    let s = AnalysisSurface::new();
    for ((p, n), (u, v)) in pos.iter().zip(&nrm).zip(sample_parameters(50_000)) {
        let e = s.eval(u, v);
        assert_eq!(*p, e.position);
        assert_eq!(*n, e.normal);
        // Distance to the cylinder axis minus R is the displacement.
        let r = (p[1] * p[1] + (p[2] + BASE_RADIUS).powi(2)).sqrt();
        assert!((r - BASE_RADIUS - e.displacement).abs() < 1e-12);
        assert!(e.displacement <= LETTER_HEIGHT + TEXTURE_AMPLITUDE + 1e-15);
        assert!(e.displacement >= -TEXTURE_AMPLITUDE - 1e-15);
    }
    let on_top =
        letters.iter().filter(|&&l| l >= 1.0 - 1e-12).count() as f64 / letters.len() as f64;
    let off = letters.iter().filter(|&&l| l == 0.0).count() as f64 / letters.len() as f64;
    println!("stroke tops: {on_top:.3} of the points, off the letters: {off:.3}");
    assert!(on_top > 0.02 && on_top < 0.2, "{on_top}");
    assert!(off > 0.7, "{off}");
}

#[test]
fn documented_feature_sizes() {
    let s = AnalysisSurface::new();
    // The crossbar of the H (second letter) is horizontal at grid y = 3 (v = 0), from grid x 0 to 4.
    let box_w = 4.0 * LETTER_GRID;
    let total = 6.0 * box_w + 5.0 * LETTER_GAP;
    let u_mid_h = -total / 2.0 + (box_w + LETTER_GAP) + 2.0 * LETTER_GRID;
    // Scan v across the crossbar: full height over 2·STROKE_CORE, non-zero over 2·STROKE_OUTER.
    let step = 1e-5;
    let (mut top, mut foot) = (0.0, 0.0);
    let mut v = -0.05;
    while v < 0.05 {
        let (l, _) = s.letters(u_mid_h, v);
        if l >= 1.0 {
            top += step;
        }
        if l > 0.0 {
            foot += step;
        }
        v += step;
    }
    assert!((top - 2.0 * STROKE_CORE).abs() < 3e-5, "top width {top}");
    assert!((foot - 2.0 * STROKE_OUTER).abs() < 3e-5, "foot width {foot}");
    // Texture: period TEXTURE_WAVELENGTH in u and v, amplitude TEXTURE_AMPLITUDE.
    for (u, v) in [(0.9, 0.41), (-1.0, -0.45), (0.013, 0.3)] {
        let t = s.texture(u, v).0;
        assert!((s.texture(u + TEXTURE_WAVELENGTH, v).0 - t).abs() < 1e-15);
        assert!((s.texture(u, v + TEXTURE_WAVELENGTH).0 - t).abs() < 1e-15);
    }
    let q = TEXTURE_WAVELENGTH / 4.0;
    assert!((s.texture(q, q).0 - TEXTURE_AMPLITUDE).abs() < 1e-15);
    // Bounding box: 2.2 along x, 2 R sin(0.5/R) across, sagitta plus relief in z.
    let ps = analysis_object(200_000);
    let (lo, hi) = ps.bounding_box();
    println!("bounding box {lo:?} .. {hi:?}");
    assert!((hi[0] - lo[0] - 2.0 * HALF_LENGTH).abs() < 0.01);
    assert!((hi[1] - lo[1] - 2.0 * BASE_RADIUS * (HALF_WIDTH / BASE_RADIUS).sin()).abs() < 0.01);
    let sagitta = BASE_RADIUS * (1.0 - (HALF_WIDTH / BASE_RADIUS).cos());
    assert!(hi[2] - lo[2] < sagitta + LETTER_HEIGHT + 2.0 * TEXTURE_AMPLITUDE + 1e-3);
}
