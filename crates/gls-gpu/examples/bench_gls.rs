//! The GPU / level-of-detail benchmark program (not a test), issue 4:
//!
//! `cargo run --release -p gls-gpu --example bench_gls -- [--cloud FILE] [--subset N]
//!  [--fraction F[,F…]] [--tmax-diag R] [--skip exact-gpu,...]`
//!
//! On `../shared/oracle/clouds/perf_bumpy_noisy_170k.txt` (all points by default), 20 geometric
//! scales from 0.0101 to 33% of the diagonal (Ponca's run A in `../shared/oracle/PERF.md`), side
//! by side in one run: exact CPU (gls_core::multiscale), LOD CPU (gls_core::lod), exact GPU and
//! LOD GPU (gls-gpu on whatever adapter wgpu finds: lavapipe on a machine without a GPU); with
//! several fractions, one LOD CPU row each (the GPU's at the first). Each
//! row prints its wall and process CPU time (lavapipe's threads are this process's threads, so
//! its CPU time counts), the ratio of Ponca's recorded CPU time (692.3 s; wall 907.6 s) to ours,
//! and its error against exact CPU on the stable rows: the share of rows within the LOD target
//! (|Δ(τ/t)|, |Δ(tκ)| ≤ 0.01·max(1, |exact|), |Δφ| ≤ 0.01) and the worst error.

use gls_core::fit::{Descriptor, FitStatus};
use gls_core::lod::{Pyramid, DEFAULT_FRACTION};
use gls_core::math::to_points;
use gls_core::multiscale::MultiScale;
use gls_core::point_set::PointSet;
use gls_core::scales::{scale_set, Spacing};
use gls_gpu::{Evaluator, Gpu, Mode, Prepared};
use pharos_formats::parse_text;
use std::time::Instant;

const PONCA_CPU_S: f64 = 692.3;
const PONCA_WALL_S: f64 = 907.6;
/// The thesis's table (GTX 580): 173k points × 20 scales in 6.3 s.
const THESIS_GTX580_S: f64 = 6.3;

/// User + system CPU seconds of this process (all threads), from /proc/self/stat.
fn cpu_seconds() -> f64 {
    let stat = std::fs::read_to_string("/proc/self/stat").unwrap_or_default();
    let after = stat.rsplit(')').next().unwrap_or("");
    let f: Vec<&str> = after.split_whitespace().collect();
    let tick = |i: usize| f.get(i).and_then(|v| v.parse::<f64>().ok()).unwrap_or(f64::NAN);
    (tick(11) + tick(12)) / 100.0
}

struct Args {
    cloud: String,
    subset: Option<usize>,
    fractions: Vec<f64>,
    tmax_diag: f64,
    skip: Vec<String>,
}

fn args() -> Args {
    let mut a = Args {
        cloud: "../shared/oracle/clouds/perf_bumpy_noisy_170k.txt".into(),
        subset: None,
        fractions: vec![DEFAULT_FRACTION],
        tmax_diag: 0.33,
        skip: Vec::new(),
    };
    let v: Vec<String> = std::env::args().skip(1).collect();
    let mut i = 0;
    while i < v.len() {
        let val = v.get(i + 1).cloned().unwrap_or_default();
        match v[i].as_str() {
            "--cloud" => a.cloud = val,
            "--subset" => a.subset = val.parse().ok(),
            "--fraction" => {
                a.fractions =
                    val.split(',').map(|f| f.parse().expect("--fraction F[,F…]")).collect()
            }
            "--tmax-diag" => a.tmax_diag = val.parse().expect("--tmax-diag R"),
            "--skip" => a.skip = val.split(',').map(String::from).collect(),
            other => panic!("unknown option {other}"),
        }
        i += 2;
    }
    a
}

/// (share within target on τ/t, tκ, φ; worst of each) over the stable rows of `exact`.
fn errors(got: &[Descriptor<3>], exact: &[Descriptor<3>]) -> ([f64; 3], [f64; 3]) {
    let rel = |a: f64, b: f64| (a - b).abs() / b.abs().max(1.0);
    let (mut within, mut worst, mut rows) = ([0usize; 3], [0.0f64; 3], 0usize);
    for (g, e) in got.iter().zip(exact) {
        if e.status != FitStatus::Stable {
            continue;
        }
        rows += 1;
        let t = e.t;
        let errs = if g.status == FitStatus::Undefined {
            [f64::INFINITY; 3]
        } else {
            [rel(g.tau / t, e.tau / t), rel(t * g.kappa, t * e.kappa), (g.phi - e.phi).abs()]
        };
        for k in 0..3 {
            if errs[k] <= 0.01 {
                within[k] += 1;
            }
            worst[k] = worst[k].max(errs[k]);
        }
    }
    (within.map(|w| 100.0 * w as f64 / rows.max(1) as f64), worst)
}

/// Per scale: the share of stable rows within the target on tκ and the worst tκ error.
fn per_scale(name: &str, got: &[Descriptor<3>], exact: &[Descriptor<3>], s: usize) {
    let mut line = format!("{name} per scale (tκ within %, worst):");
    for k in 0..s {
        let g: Vec<Descriptor<3>> = got.iter().skip(k).step_by(s).copied().collect();
        let e: Vec<Descriptor<3>> = exact.iter().skip(k).step_by(s).copied().collect();
        let (w, wo) = errors(&g, &e);
        line += &format!(" {k}:{:.1}/{:.0e}", w[1], wo[1]);
    }
    println!("{line}");
}

fn main() {
    let a = args();
    let t0 = Instant::now();
    let bytes = std::fs::read(&a.cloud).unwrap_or_else(|e| panic!("{}: {e}", a.cloud));
    let cloud = parse_text(&bytes, 3).expect("x y z nx ny nz text");
    let set = PointSet::new(
        to_points::<3>(&cloud.positions),
        to_points::<3>(cloud.normals.as_ref().expect("normals")),
    )
    .unwrap();
    let tmax = a.tmax_diag * set.diagonal();
    let scales = scale_set(0.0101, tmax, 20, Spacing::Geometric).unwrap();
    let stride = a.subset.map_or(1, |k| (set.len() / k.max(1)).max(1));
    let points: Vec<usize> =
        (0..set.len()).step_by(stride).take(a.subset.unwrap_or(usize::MAX)).collect();
    let share = points.len() as f64 / set.len() as f64;
    println!("cloud {}: {} points (read in {:.2} s); {} evaluated; 20 scales {:.4}..{:.4} ({}% of the diagonal); LOD fractions {:?}", a.cloud, set.len(), t0.elapsed().as_secs_f64(), points.len(), scales[0], tmax, a.tmax_diag * 100.0, a.fractions);
    println!("threads: {}", std::thread::available_parallelism().map_or(1, |n| n.get()));
    if a.subset.is_some() {
        println!("subset: Ponca's times scaled by the subset's share ({share:.4})");
    }

    // (mode, wall s, CPU s, (within %, worst) against exact).
    type Row = (String, f64, f64, Option<([f64; 3], [f64; 3])>);
    let mut rows: Vec<Row> = Vec::new();
    let time = |f: &mut dyn FnMut() -> Vec<Descriptor<3>>| {
        let (w0, c0) = (Instant::now(), cpu_seconds());
        let r = f();
        (r, w0.elapsed().as_secs_f64(), cpu_seconds() - c0)
    };

    // Exact CPU (the reference of every error column).
    let skip_exact = a.skip.iter().any(|s| s == "exact-cpu");
    let (exact, w, c) = if skip_exact {
        (Vec::new(), 0.0, 0.0)
    } else {
        time(&mut || MultiScale::new(&set).evaluate_points(&points, &scales))
    };
    if !skip_exact {
        rows.push(("exact CPU (multiscale, f64)".into(), w, c, None));
    }
    let errors = |got: &[Descriptor<3>], exact: &[Descriptor<3>]| {
        if exact.is_empty() {
            ([f64::NAN; 3], [f64::NAN; 3])
        } else {
            errors(got, exact)
        }
    };
    let per_scale = |name: &str, got: &[Descriptor<3>], exact: &[Descriptor<3>], s: usize| {
        if !exact.is_empty() {
            per_scale(name, got, exact, s)
        }
    };

    // LOD CPU, pyramid build included, at each fraction.
    for &fraction in &a.fractions {
        let (lod, w, c) = time(&mut || {
            let b0 = Instant::now();
            let pyr = Pyramid::build(&set, fraction);
            let plan = pyr.plan(&scales);
            println!(
                "LOD pyramid (fraction {fraction}): {} levels, samples {:?}, built in {:.3} s; levels per scale {:?}",
                pyr.levels.len(),
                pyr.levels.iter().map(|l| l.samples.len()).collect::<Vec<_>>(),
                b0.elapsed().as_secs_f64(),
                plan.iter().map(|p| p.level).collect::<Vec<_>>()
            );
            pyr.evaluate_points(&set.positions, &points, &scales, &plan)
        });
        let name = format!("LOD CPU (f64, fraction {fraction})");
        rows.push((name.clone(), w, c, Some(errors(&lod, &exact))));
        per_scale(&name, &lod, &exact, scales.len());
    }

    match Gpu::acquire_blocking() {
        Err(e) => println!("no GPU adapter ({e}): GPU rows skipped"),
        Ok(gpu) => {
            println!("GPU adapter: {}", gpu.describe());
            let ev = Evaluator::new(&gpu);
            println!(
                "workgroup {} invocations, chunk {} points",
                ev.moments.workgroup,
                ev.chunk_size(&gpu, scales.len())
            );
            for (name, mode, key) in [
                ("exact GPU (f32)", Mode::Exact, "exact-gpu"),
                ("LOD GPU (f32)", Mode::Lod { fraction: a.fractions[0] }, "lod-gpu"),
            ] {
                if a.skip.iter().any(|s| s == key) {
                    println!("{name}: skipped (--skip {key})");
                    continue;
                }
                let (got, w, c) = time(&mut || {
                    let prepared = Prepared::new(&gpu, &set, mode).expect("upload");
                    prepared
                        .evaluate_blocking(&gpu, &ev, &set, &points, &scales)
                        .expect("GPU evaluation")
                });
                rows.push((name.into(), w, c, Some(errors(&got, &exact))));
                per_scale(name, &got, &exact, scales.len());
            }
        }
    }

    println!();
    println!("| mode | wall s | CPU s | Ponca CPU / ours CPU | Ponca wall / ours wall | within target τ/t, tκ, φ (% of stable rows) | worst Δ τ/t, tκ, φ |");
    println!("|---|---|---|---|---|---|---|");
    for (name, w, c, e) in &rows {
        let (within, worst) = match e {
            Some((wi, wo)) => (
                format!("{:.2}, {:.2}, {:.2}", wi[0], wi[1], wi[2]),
                format!("{:.1e}, {:.1e}, {:.1e}", wo[0], wo[1], wo[2]),
            ),
            None => ("(reference)".into(), "-".into()),
        };
        println!(
            "| {name} | {w:.2} | {c:.2} | {:.0}× | {:.0}× | {within} | {worst} |",
            PONCA_CPU_S * share / c,
            PONCA_WALL_S * share / w
        );
    }
    println!();
    println!("Thesis (GTX 580, 2011): 173k points × 20 scales in {THESIS_GTX580_S} s; Ponca (PERF.md, 2 vCPU): {PONCA_CPU_S} s CPU, {PONCA_WALL_S} s wall.");
}
