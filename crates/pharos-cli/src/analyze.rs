//! `pharos analyze`.
use crate::error::CliResult;
#[derive(clap::Args)]
pub struct Args {}
pub fn run(_a: Args) -> CliResult { Ok(()) }
