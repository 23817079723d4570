//! `pharos bench gls [--cloud FILE] [--check N]`: the GLS benchmark program (not a test).
//! `pharos bench serve` is [`crate::bench_serve`]'s, `pharos bench snap` [`crate::bench_snap`]'s.
//!
//! On `../shared/oracle/clouds/perf_bumpy_noisy_170k.txt`, all points, 20 geometric scales from
//! 0.0101 to 33% (run A) and 10% (run B) of the diagonal: wall and process CPU time, neighbour
//! visits, and the ratio to Ponca's CPU time recorded in `../shared/oracle/PERF.md`
//! (692.3 s and 92.0 s, same machine kind). The results of `--check` points (fixed stride) are
//! compared with the plain brute-force twin and the largest difference is printed. Run C is the
//! browser's default analysis (the 200k-point analysis demo, its neighbour-budget scales) natively,
//! beside the thesis's GPU time for it.

use crate::error::{CliError, CliResult};
use crate::input::read_point_set;
use gls_core::multiscale::{evaluate_brute_force, MultiScale};
use gls_core::point_set::PointSet;
use gls_core::scales::{budget_scales, scale_set, Spacing};
use std::path::PathBuf;
use std::time::Instant;

#[derive(clap::Args)]
pub struct Args {
    #[command(subcommand)]
    pub which: Which,
}

#[derive(clap::Subcommand)]
pub enum Which {
    /// Multi-scale GLS on the 170k-point perf cloud against Ponca's recorded time.
    Gls {
        #[arg(long, default_value = "../shared/oracle/clouds/perf_bumpy_noisy_170k.txt")]
        cloud: PathBuf,
        /// Points checked against the brute-force twin.
        #[arg(long, default_value_t = 20)]
        check: usize,
        /// Only run A (33%), B (10%) or C (the browser's default on the analysis demo).
        #[arg(long)]
        run: Option<String>,
        /// Evaluate only this many points (fixed stride), for quick comparisons.
        #[arg(long)]
        subset: Option<usize>,
    },
    /// Load on `pharos serve` from many concurrent clients (fragment ranges, scene GETs and PUTs).
    Serve(crate::bench_serve::Args),
    /// The tangible mode's magnet from random hand poses near the solution.
    Snap(crate::bench_snap::Args),
}

/// Ponca's recorded process CPU seconds (PERF.md) for runs A and B.
const PONCA_CPU_S: [(&str, f64, f64, f64); 2] =
    [("A (33% diag)", 0.965142677, 692.3, 3.703e10), ("B (10% diag)", 0.292467478, 92.0, 5.327e9)];

/// User + system CPU seconds of this process, from /proc/self/stat (clock ticks of 1/100 s).
fn cpu_seconds() -> f64 {
    let stat = std::fs::read_to_string("/proc/self/stat").unwrap_or_default();
    let after = stat.rsplit(')').next().unwrap_or("");
    let f: Vec<&str> = after.split_whitespace().collect();
    let tick = |i: usize| f.get(i).and_then(|v| v.parse::<f64>().ok()).unwrap_or(f64::NAN);
    (tick(11) + tick(12)) / 100.0
}

pub fn run(a: Args) -> CliResult {
    let (cloud, check, run, subset) = match a.which {
        Which::Gls { cloud, check, run, subset } => (cloud, check, run, subset),
        Which::Serve(args) => return crate::bench_serve::run(args),
        Which::Snap(args) => return crate::bench_snap::run(args),
    };
    let wants = |name: &str| run.as_deref().is_none_or(|r| name.starts_with(r));
    println!("| run | wall s | CPU s | neighbour visits (ours) | Ponca's visits | CPU ratio Ponca/ours | max |Δ| vs brute force (τ/t, tκ, φ, v) |");
    println!("|---|---|---|---|---|---|---|");
    if PONCA_CPU_S.iter().any(|r| wants(r.0)) {
        let t0 = Instant::now();
        let (set, _) = read_point_set::<3>(&cloud)?;
        eprintln!(
            "cloud {}: {} points, read in {:.2} s",
            cloud.display(),
            set.len(),
            t0.elapsed().as_secs_f64()
        );
        let bench = Bench::new(&set, subset, check);
        for (name, tmax, ponca_cpu, ponca_visits) in PONCA_CPU_S {
            if wants(name) {
                let scales =
                    scale_set(0.0101, tmax, 20, Spacing::Geometric).map_err(CliError::input)?;
                let r = bench.run(&set, &scales)?;
                println!(
                    "| {name} | {:.1} | {:.1} | {:.3e} | {:.3e} | {:.1}× | {:.1e} |",
                    r.wall,
                    r.cpu,
                    r.visits,
                    ponca_visits * bench.share,
                    ponca_cpu * bench.share / r.cpu,
                    r.worst
                );
            }
        }
    }
    if wants(BROWSER_RUN) {
        let set = pharos_demo::analysis_object::analysis_object(DEMO_POINTS);
        let scales = budget_scales(&set, BROWSER_BUDGET).map_err(CliError::input)?;
        let bench = Bench::new(&set, subset, check);
        let r = bench.run(&set, &scales)?;
        println!(
            "| {BROWSER_RUN}, t {:.4} – {:.4} | {:.1} | {:.1} | {:.3e} | | (thesis, GTX 580: 6.3 s for 173k points) | {:.1e} |",
            scales[0],
            scales[scales.len() - 1],
            r.wall,
            r.cpu,
            r.visits,
            r.worst
        );
    }
    Ok(())
}

/// The browser's default run: the analysis demo object and its neighbour budget
/// (web/src/app/analysis/params.ts).
const BROWSER_RUN: &str = "C (browser default, demo 200k, budget 1500)";
const DEMO_POINTS: usize = 200_000;
const BROWSER_BUDGET: f64 = 1500.0;

/// One cloud's evaluator and the points evaluated.
struct Bench {
    ms: MultiScale<3>,
    points: Vec<usize>,
    share: f64,
    check: usize,
}

/// One run's figures.
struct RunResult {
    wall: f64,
    cpu: f64,
    visits: f64,
    worst: f64,
}

impl Bench {
    fn new(set: &PointSet<3>, subset: Option<usize>, check: usize) -> Self {
        let t1 = Instant::now();
        let ms = MultiScale::new(set);
        eprintln!(
            "kd-tree, layout and node moments ({:.1} MiB): {:.3} s; threads: {}",
            ms.moment_bytes() as f64 / (1 << 20) as f64,
            t1.elapsed().as_secs_f64(),
            threads()
        );
        let stride = subset.map_or(1, |k| (set.len() / k.max(1)).max(1));
        let points: Vec<usize> =
            (0..set.len()).step_by(stride).take(subset.unwrap_or(usize::MAX)).collect();
        if subset.is_some() {
            eprintln!(
                "subset: {} points (stride {stride}); Ponca ratios scaled by the subset's share",
                points.len()
            );
        }
        let share = points.len() as f64 / set.len() as f64;
        Bench { ms, points, share, check }
    }

    /// Evaluates every point at `scales`, timed, and compares `check` of them with the
    /// brute-force twin.
    fn run(&self, set: &PointSet<3>, scales: &[f64]) -> Result<RunResult, CliError> {
        let points = &self.points;
        let (w0, c0) = (Instant::now(), cpu_seconds());
        let rows = self.ms.evaluate_points(points, scales);
        let (wall, cpu) = (w0.elapsed().as_secs_f64(), cpu_seconds() - c0);
        let s = scales.len();
        let visits: usize = rows.chunks(s).map(|r| r[s - 1].n_neighbors).sum();
        let mut worst = 0.0f64;
        let cstride = (points.len() / self.check.max(1)).max(1);
        for r in (0..points.len()).step_by(cstride).take(self.check) {
            let i = points[r];
            let plain = evaluate_brute_force(set, &set.positions[i], scales);
            for (d, p) in rows[r * s..(r + 1) * s].iter().zip(&plain) {
                if d.n_neighbors != p.n_neighbors || d.status != p.status {
                    return Err(CliError::internal(format!("point {i} t {}: neighbour count or status differs from the brute-force twin", d.t)));
                }
                for (a, b) in [
                    (d.tau / d.t, p.tau / p.t),
                    (d.t * d.kappa, p.t * p.kappa),
                    (d.phi, p.phi),
                    (d.v, p.v),
                ] {
                    if a.is_finite() || b.is_finite() {
                        worst = worst.max((a - b).abs());
                    }
                }
            }
        }
        Ok(RunResult { wall, cpu, visits: visits as f64, worst })
    }
}

fn threads() -> usize {
    std::thread::available_parallelism().map_or(1, |n| n.get())
}
