//! `pharos demo analysis --out FILE.ply [--points N]` and `pharos demo reassembly --out DIR`.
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
        /// Points of the object (the browser's `?demo=N`; default 200 000).
        #[arg(long)]
        points: Option<usize>,
    },
    /// The built-in fractured statue: one PLY per fragment plus scene.json.
    Reassembly {
        #[arg(long)]
        out: PathBuf,
    },
}

pub fn run(a: Args) -> CliResult {
    match a.which {
        Which::Analysis { out, points } => crate::demo_analysis::write(&out, points),
        Which::Reassembly { out } => crate::demo_reassembly::write(&out),
    }
}
