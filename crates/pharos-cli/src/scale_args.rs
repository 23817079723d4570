//! The scale options shared by `analyze`, `pertinence` and `similar`:
//! `[--scales FILE | --tmin T --tmax T --count N [--spacing geometric|quadratic|linear]]`,
//! or, with none of them, the default scale set of the cloud (GLS.md "Scales").

use crate::error::CliError;
use crate::input::read_numbers;
use gls_core::point_set::PointSet;
use gls_core::scales::{default_scales, scale_set, validate, Spacing};
use std::path::PathBuf;

#[derive(clap::Args, Debug, Clone)]
pub struct ScaleArgs {
    /// One scale t per line (strictly increasing).
    #[arg(long, conflicts_with_all = ["tmin", "tmax", "count"])]
    pub scales: Option<PathBuf>,
    #[arg(long, requires_all = ["tmax", "count"])]
    pub tmin: Option<f64>,
    #[arg(long, requires_all = ["tmin", "count"])]
    pub tmax: Option<f64>,
    #[arg(long, requires_all = ["tmin", "tmax"])]
    pub count: Option<usize>,
    #[arg(long, default_value = "geometric")]
    pub spacing: Spacing,
}

impl ScaleArgs {
    /// The scales the options name, checked; the cloud's default set when none is given.
    pub fn resolve<const D: usize>(&self, set: &PointSet<D>) -> Result<Vec<f64>, CliError> {
        match (&self.scales, self.tmin, self.tmax, self.count) {
            (Some(f), ..) => {
                let v: Vec<f64> = read_numbers(f, "a number")?;
                validate(&v).map_err(|e| CliError::input(format!("{}: {e}", f.display())))?;
                Ok(v)
            }
            (None, Some(lo), Some(hi), Some(n)) => {
                scale_set(lo, hi, n, self.spacing).map_err(CliError::input)
            }
            _ => default_scales(set).map_err(CliError::input),
        }
    }
}
