//! `pharos analyze INPUT [--dim 2|3] [--scales FILE | --tmin T --tmax T --count N [--spacing S]]
//! [--points FILE] [--backend cpu|gpu] [--mode exact|lod] --out OUT.csv|OUT.ply`: the GLS descriptor
//! and its scale derivatives (every engine writes the same columns; see backend.rs).
//!
//! CSV: `idx,t,tau,eta_x,eta_y,eta_z,kappa,phi,dtau,deta_x,deta_y,deta_z,dkappa,v,n_neighbors,status`
//! (2D drops the `_z` columns), rows by `--points` order then by scale; undefined rows hold `nan`.
//! PLY: the input points with per-scale float properties `tau_sNN kappa_sNN phi_sNN v_sNN`
//! (NN = 00-based scale index; NaN where undefined).

use crate::error::{CliError, CliResult};
use crate::input::{read_numbers, read_point_set};
use gls_core::fit::Descriptor;
use pharos_formats::{write_ply, Cloud};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

#[derive(clap::Args)]
pub struct Args {
    /// Point set with normals: text `x y z nx ny nz` (`x y nx ny` with --dim 2) or PLY.
    pub input: PathBuf,
    /// 2 for curves, 3 for surfaces.
    #[arg(long, default_value_t = 3, value_parser = clap::value_parser!(u8).range(2..=3))]
    pub dim: u8,
    /// `--scales FILE | --tmin T --tmax T --count N [--spacing S]` (default: the cloud's set).
    #[command(flatten)]
    pub scale: crate::scale_args::ScaleArgs,
    /// One 0-based point index per line (default: all points).
    #[arg(long)]
    pub points: Option<PathBuf>,
    /// Output: `.csv` or `.ply`.
    #[arg(long)]
    pub out: PathBuf,
    /// --backend cpu|gpu --mode exact|lod [--lod-fraction F] (same output for every engine).
    #[command(flatten)]
    pub engine: crate::backend::EngineArgs,
}

pub fn run(a: Args) -> CliResult {
    if a.dim == 2 {
        run_dim::<2>(&a)
    } else {
        run_dim::<3>(&a)
    }
}

fn run_dim<const D: usize>(a: &Args) -> CliResult {
    let (set, cloud) = read_point_set::<D>(&a.input)?;
    let scales = a.scale.resolve(&set)?;
    let points: Vec<usize> = match &a.points {
        Some(f) => {
            let v: Vec<usize> = read_numbers(f, "a point index")?;
            if let Some((line, &bad)) = v.iter().enumerate().find(|(_, &i)| i >= set.len()) {
                return Err(CliError::input(format!(
                    "{}: entry {}: index {bad} is out of range (the input has {} points)",
                    f.display(),
                    line + 1,
                    set.len()
                )));
            }
            v
        }
        None => (0..set.len()).collect(),
    };
    let rows = crate::backend::evaluate(&set, &points, &scales, &a.engine)?;
    let ext = a.out.extension().and_then(|e| e.to_str()).unwrap_or("").to_ascii_lowercase();
    let bytes = match ext.as_str() {
        "csv" => csv(&points, &rows).into_bytes(),
        "ply" => ply(&cloud, &points, &rows, scales.len()),
        _ => {
            return Err(CliError::input(format!(
                "{}: the output must end in .csv or .ply",
                a.out.display()
            )))
        }
    };
    write_file(&a.out, &bytes)
}

pub fn write_file(path: &Path, bytes: &[u8]) -> CliResult {
    std::fs::write(path, bytes)
        .map_err(|e| CliError::internal(format!("{}: cannot write: {e}", path.display())))
}

/// `f64` as the CSV writes it: shortest round-trip digits, `nan` for NaN.
fn num(out: &mut String, v: f64) {
    if v.is_nan() {
        out.push_str("nan");
    } else {
        let _ = write!(out, "{v:e}");
    }
}

pub fn csv_header(dim: usize) -> &'static str {
    if dim == 2 {
        "idx,t,tau,eta_x,eta_y,kappa,phi,dtau,deta_x,deta_y,dkappa,v,n_neighbors,status"
    } else {
        "idx,t,tau,eta_x,eta_y,eta_z,kappa,phi,dtau,deta_x,deta_y,deta_z,dkappa,v,n_neighbors,status"
    }
}

fn csv<const D: usize>(points: &[usize], rows: &[Descriptor<D>]) -> String {
    let s = if points.is_empty() { 1 } else { rows.len() / points.len() };
    let mut out = String::with_capacity(rows.len() * 200);
    out.push_str(csv_header(D));
    out.push('\n');
    for (r, d) in rows.iter().enumerate() {
        let _ = write!(out, "{}", points[r / s]);
        let mut vals = vec![d.t, d.tau];
        vals.extend(d.eta);
        vals.extend([d.kappa, d.phi, d.dtau]);
        vals.extend(d.deta);
        vals.extend([d.dkappa, d.v]);
        for v in vals {
            out.push(',');
            num(&mut out, v);
        }
        let _ = writeln!(out, ",{},{}", d.n_neighbors, d.status.as_str());
    }
    out
}

fn ply<const D: usize>(
    cloud: &Cloud,
    points: &[usize],
    rows: &[Descriptor<D>],
    s: usize,
) -> Vec<u8> {
    let n = cloud.len();
    let mut cols: Vec<(String, Vec<f32>)> = Vec::new();
    for k in 0..s {
        for name in ["tau", "kappa", "phi", "v"] {
            cols.push((format!("{name}_s{k:02}"), vec![f32::NAN; n]));
        }
    }
    for (r, d) in rows.iter().enumerate() {
        let (i, k) = (points[r / s], r % s);
        for (c, v) in [d.tau, d.kappa, d.phi, d.v].into_iter().enumerate() {
            cols[4 * k + c].1[i] = v as f32;
        }
    }
    let extra: Vec<(&str, &[f32])> = cols.iter().map(|(n, v)| (n.as_str(), v.as_slice())).collect();
    write_ply(cloud, &extra)
}
