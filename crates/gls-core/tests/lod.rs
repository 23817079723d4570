//! The error of level-of-detail evaluation against exact evaluation, measured (issue 4's target:
//! ≤ 1% error on τ/t and t·κ and ≤ 0.01 on φ for 95% of the (point, scale) rows).
//!
//! "1% error" on the normalised, dimensionless quantities τ/t and t·κ (whose natural size is 1:
//! |τ/t| < 1 inside the ball, t·κ = t/r) is read as `|Δ| ≤ 0.01 · max(1, |exact|)`; φ as
//! `|Δφ| ≤ 0.01`. Rows: every (point, scale) whose exact fit is stable. Clouds: the oracle
//! clouds (their 200 evaluation points and 12 scales) and real scans from `../shared/data`
//! (a fixed stride of points, the default 20 scales to 33% of the diagonal). Each run prints the
//! share of rows within the target, the 95th percentile and the worst of each error, and the
//! share of rows that LOD actually changed (scales on level ≥ 1).
use gls_core::fit::{Descriptor, FitStatus};
use gls_core::lod::{Pyramid, DEFAULT_FRACTION};
use gls_core::math::to_points;
use gls_core::multiscale::MultiScale;
use gls_core::point_set::PointSet;
use gls_core::scales::default_scales;
use pharos_formats::parse_ply;
use pharos_test_support::{oracle_dir, read_cloud, read_list, shared_dir};

const TARGET_SHARE: f64 = 0.95;

/// The fraction under test: `DEFAULT_FRACTION`, or `PHAROS_LOD_FRACTION` to explore others.
fn fraction() -> f64 {
    std::env::var("PHAROS_LOD_FRACTION")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(DEFAULT_FRACTION)
}

struct Report {
    rows: usize,
    lod_rows: usize,
    within: [usize; 3],
    p95: [f64; 3],
    worst: [f64; 3],
}

fn errors<const D: usize>(lod: &Descriptor<D>, exact: &Descriptor<D>) -> [f64; 3] {
    if lod.status == FitStatus::Undefined {
        return [f64::INFINITY; 3];
    }
    let t = exact.t;
    let rel = |a: f64, b: f64| (a - b).abs() / b.abs().max(1.0);
    [
        rel(lod.tau / t, exact.tau / t),
        rel(t * lod.kappa, t * exact.kappa),
        (lod.phi - exact.phi).abs(),
    ]
}

fn measure<const D: usize>(
    label: &str,
    set: &PointSet<D>,
    points: &[usize],
    scales: &[f64],
    fraction: f64,
) -> Report {
    let exact = MultiScale::new(set).evaluate_points(points, scales);
    let pyr = Pyramid::build(set, fraction);
    let plan = pyr.plan(scales);
    let lod = pyr.evaluate_points(&set.positions, points, scales, &plan);
    let s = scales.len();
    let mut errs: [Vec<f64>; 3] = Default::default();
    let mut lod_rows = 0;
    for (r, (l, e)) in lod.iter().zip(&exact).enumerate() {
        if e.status != FitStatus::Stable {
            continue;
        }
        if plan[r % s].level > 0 {
            lod_rows += 1;
        }
        for (k, v) in errors(l, e).into_iter().enumerate() {
            errs[k].push(v);
        }
    }
    let rows = errs[0].len();
    let mut rep = Report { rows, lod_rows, within: [0; 3], p95: [0.0; 3], worst: [0.0; 3] };
    for k in 0..3 {
        rep.within[k] = errs[k].iter().filter(|&&e| e <= 0.01).count();
        errs[k].sort_by(|a, b| a.total_cmp(b));
        rep.p95[k] = errs[k][((rows as f64 * 0.95) as usize).min(rows - 1)];
        rep.worst[k] = *errs[k].last().unwrap();
    }
    let levels: Vec<usize> = plan.iter().map(|p| p.level).collect();
    eprintln!(
        "{label}: {} points × {} scales, {} stable rows ({} on LOD levels; levels {levels:?}, samples per level {:?}) | within target: τ/t {:.2}%, tκ {:.2}%, φ {:.2}% | p95: {:.1e} {:.1e} {:.1e} | worst: {:.1e} {:.1e} {:.1e}",
        points.len(),
        s,
        rows,
        lod_rows,
        pyr.levels.iter().map(|l| l.samples.len()).collect::<Vec<_>>(),
        100.0 * rep.within[0] as f64 / rows as f64,
        100.0 * rep.within[1] as f64 / rows as f64,
        100.0 * rep.within[2] as f64 / rows as f64,
        rep.p95[0],
        rep.p95[1],
        rep.p95[2],
        rep.worst[0],
        rep.worst[1],
        rep.worst[2],
    );
    rep
}

fn assert_target(label: &str, r: &Report) {
    for (k, name) in ["τ/t", "tκ", "φ"].iter().enumerate() {
        let share = r.within[k] as f64 / r.rows as f64;
        assert!(
            share >= TARGET_SHARE,
            "{label}: only {:.2}% of rows within the target on {name}",
            100.0 * share
        );
    }
}

fn oracle<const D: usize>(cloud: &str) {
    let (pos, nrm) = read_cloud::<D>(&oracle_dir().join("clouds").join(format!("{cloud}.txt")));
    let set = PointSet::new(pos, nrm).unwrap();
    let points: Vec<usize> =
        read_list(&oracle_dir().join("clouds").join(format!("{cloud}.eval_idx.txt")));
    let scales: Vec<f64> =
        read_list(&oracle_dir().join("clouds").join(format!("{cloud}.scales.txt")));
    let r = measure(cloud, &set, &points, &scales, fraction());
    assert!(r.lod_rows > r.rows / 3, "{cloud}: LOD must serve the coarse scales");
    assert_target(cloud, &r);
}

fn scan(rel: &str, stride: usize) {
    let bytes = std::fs::read(shared_dir().join("data").join(rel)).unwrap();
    let cloud = parse_ply(&bytes).unwrap();
    let mut set = PointSet::new(
        to_points::<3>(&cloud.positions),
        to_points::<3>(cloud.normals.as_ref().expect("normals")),
    )
    .unwrap();
    set.normalize_normals();
    let scales = default_scales(&set).unwrap();
    let points: Vec<usize> = (0..set.len()).step_by(stride).collect();
    let r = measure(rel, &set, &points, &scales, fraction());
    assert_target(rel, &r);
}

#[test]
fn oracle_sphere() {
    oracle::<3>("sphere");
}

#[test]
fn oracle_plane() {
    oracle::<3>("plane");
}

#[test]
fn oracle_cylinder() {
    oracle::<3>("cylinder");
}

#[test]
fn oracle_torus() {
    oracle::<3>("torus");
}

#[test]
fn oracle_bumpy() {
    oracle::<3>("bumpy");
}

#[test]
fn oracle_curve2d() {
    oracle::<2>("curve2d");
}

#[test]
fn scan_armadillo() {
    scan("libigl_scans/armadillo_normals.ply", 97);
}

#[test]
fn scan_nefertiti() {
    scan("nefertiti/nefertiti_normals.ply", 113);
}

#[test]
fn scan_fracture_fragment() {
    scan("real_fracture_pairs_aafr/Pot/fracture_1_2/objects/obj1_challenge.ply", 71);
}
