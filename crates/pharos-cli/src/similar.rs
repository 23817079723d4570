//! `pharos similar INPUT --point I --tlo T --thi T [--dim 2|3] [--scales FILE | --tmin A --tmax B
//! --count N [--spacing S]] --out OUT.csv`: the multi-scale dissimilarity D from point I to every
//! point (gls_core::similarity), with the box prior over the analysed scales t in [tlo, thi].
//!
//! CSV: `idx,D`, one row per point in input order; `D` is `nan` where no scale of the interval has
//! a defined fit at both points. Only the scales inside the interval are evaluated (D needs no
//! other), in f64.

use crate::analyze::write_file;
use crate::error::{CliError, CliResult};
use crate::input::read_point_set;
use gls_core::multiscale::MultiScale;
use gls_core::similarity::{box_prior, dissimilarity, scale_free};
use std::fmt::Write as _;
use std::path::PathBuf;

#[derive(clap::Args)]
pub struct Args {
    /// Point set with normals: PLY, OBJ or text `x y z nx ny nz` (`x y nx ny` with --dim 2).
    pub input: PathBuf,
    /// The query point (0-based index).
    #[arg(long)]
    pub point: usize,
    /// Lower end of the scale prior (a scale t, inclusive).
    #[arg(long)]
    pub tlo: f64,
    /// Upper end of the scale prior (inclusive).
    #[arg(long)]
    pub thi: f64,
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

pub const CSV_HEADER: &str = "idx,D";

pub fn run(a: Args) -> CliResult {
    if a.dim == 2 {
        run_dim::<2>(&a)
    } else {
        run_dim::<3>(&a)
    }
}

fn run_dim<const D: usize>(a: &Args) -> CliResult {
    let (set, _) = read_point_set::<D>(&a.input)?;
    if a.point >= set.len() {
        return Err(CliError::input(format!(
            "--point {} is out of range (the input has {} points)",
            a.point,
            set.len()
        )));
    }
    let scales = a.scale.resolve(&set)?;
    let h = box_prior(&scales, a.tlo, a.thi).map_err(CliError::input)?;
    // D only needs the scales of the box: evaluate those, with their weights.
    let (inside, weights): (Vec<f64>, Vec<f64>) =
        scales.iter().zip(&h).filter(|(_, &w)| w > 0.0).map(|(&t, &w)| (t, w)).unzip();
    let m = inside.len();
    let ms = MultiScale::new(&set);
    let mut triples: Vec<[f64; 3]> = Vec::with_capacity(set.len() * m);
    let all: Vec<usize> = (0..set.len()).collect();
    for batch in all.chunks(crate::pertinence::BATCH) {
        triples.extend(ms.evaluate_points(batch, &inside).iter().map(scale_free));
    }
    let p = &triples[a.point * m..(a.point + 1) * m];
    let mut out = String::with_capacity(set.len() * 24);
    out.push_str(CSV_HEADER);
    out.push('\n');
    for i in 0..set.len() {
        let d = dissimilarity(p, &triples[i * m..(i + 1) * m], &weights);
        if d.is_nan() {
            let _ = writeln!(out, "{i},nan");
        } else {
            let _ = writeln!(out, "{i},{d:e}");
        }
    }
    write_file(&a.out, out.as_bytes())
}
