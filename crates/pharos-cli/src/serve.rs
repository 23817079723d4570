//! `pharos serve`: static hosting of the built app. (Filled by the infra work.)
use crate::error::{CliError, CliResult};

#[derive(clap::Args)]
pub struct Args {
    /// TCP port on localhost.
    #[arg(long, default_value_t = 8080)]
    pub port: u16,
}

pub fn run(_a: Args) -> CliResult {
    Err(CliError::internal("serve: not built yet"))
}
