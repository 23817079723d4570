//! `pharos demo analysis|reassembly`. (Filled by the demo work.)
use crate::error::{CliError, CliResult};

#[derive(clap::Args)]
pub struct Args {}

pub fn run(_a: Args) -> CliResult {
    Err(CliError::internal("demo: not built yet"))
}
