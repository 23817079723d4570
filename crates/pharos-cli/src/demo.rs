//! `pharos demo analysis --out FILE.ply` and `pharos demo reassembly --out DIR`.
use crate::error::CliResult;
use std::path::PathBuf;

#[derive(clap::Args)]
pub struct Args {
    #[command(subcommand)]
    pub which: Which,
}

#[derive(clap::Subcommand)]
pub enum Which {
    /// The built-in analysis object (multi-scale features), as one PLY with normals.
    Analysis {
        #[arg(long)]
        out: PathBuf,
    },
    /// The built-in fractured statue: one PLY per fragment plus scene.json.
    Reassembly {
        #[arg(long)]
        out: PathBuf,
    },
}

pub fn run(a: Args) -> CliResult {
    match a.which {
        Which::Analysis { out } => crate::demo_analysis::write(&out),
        Which::Reassembly { out } => crate::demo_reassembly::write(&out),
    }
}
