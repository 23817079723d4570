//! `pharos align` and `pharos align-cases`. (Filled by the registration work.)
use crate::error::{CliError, CliResult};

#[derive(clap::Args)]
pub struct Args {}

#[derive(clap::Args)]
pub struct CasesArgs {}

pub fn run(_a: Args) -> CliResult {
    Err(CliError::internal("align: not built yet"))
}

pub fn run_cases(_a: CasesArgs) -> CliResult {
    Err(CliError::internal("align-cases: not built yet"))
}
