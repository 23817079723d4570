//! `pharos pertinence INPUT [--dim 2|3] [--scales FILE | --tmin A --tmax B --count N [--spacing S]]
//! --out OUT.csv`: the continuous feature function f_v and the three strongest pertinent scales
//! of every point (gls_core::pertinence: f_v over log t, μ from the normalised, Gaussian-smoothed
//! v profile).
//!
//! CSV: `idx,f_v,t_1,mu_1,t_2,mu_2,t_3,mu_3`, one row per point in input order; `t_j,mu_j` are
//! the j-th strongest pertinent scale and its μ, both empty when the point has fewer than j.

use crate::analyze::write_file;
use crate::error::CliResult;
use crate::input::read_point_set;
use gls_core::multiscale::MultiScale;
use gls_core::pertinence::pertinence;
use std::fmt::Write as _;
use std::path::PathBuf;

#[derive(clap::Args)]
pub struct Args {
    /// Point set with normals: PLY, OBJ or text `x y z nx ny nz` (`x y nx ny` with --dim 2).
    pub input: PathBuf,
    /// 2 for curves, 3 for surfaces.
    #[arg(long, default_value_t = 3, value_parser = clap::value_parser!(u8).range(2..=3))]
    pub dim: u8,
    /// `--scales FILE | --tmin T --tmax T --count N [--spacing S]` (default: the cloud's set).
    #[command(flatten)]
    pub scale: crate::scale_args::ScaleArgs,
    /// Output CSV.
    #[arg(long)]
    pub out: PathBuf,
}

pub const CSV_HEADER: &str = "idx,f_v,t_1,mu_1,t_2,mu_2,t_3,mu_3";

/// Points evaluated per batch (bounds the memory of the full descriptors).
pub const BATCH: usize = 4096;

pub fn run(a: Args) -> CliResult {
    if a.dim == 2 {
        run_dim::<2>(&a)
    } else {
        run_dim::<3>(&a)
    }
}

fn run_dim<const D: usize>(a: &Args) -> CliResult {
    let (set, _) = read_point_set::<D>(&a.input)?;
    let scales = a.scale.resolve(&set)?;
    let ms = MultiScale::new(&set);
    let s = scales.len();
    let mut out = String::with_capacity(set.len() * 80);
    out.push_str(CSV_HEADER);
    out.push('\n');
    let all: Vec<usize> = (0..set.len()).collect();
    for batch in all.chunks(BATCH) {
        let rows = ms.evaluate_points(batch, &scales);
        for (r, &i) in batch.iter().enumerate() {
            let v: Vec<f64> = rows[r * s..(r + 1) * s].iter().map(|d| d.v).collect();
            let p = pertinence(&scales, &v);
            let _ = write!(out, "{i},{:e}", p.feature);
            for j in 0..3 {
                match p.scales.get(j) {
                    Some(ps) => {
                        let _ = write!(out, ",{:e},{:e}", ps.t, ps.mu);
                    }
                    None => out.push_str(",,"),
                }
            }
            out.push('\n');
        }
    }
    write_file(&a.out, out.as_bytes())
}
