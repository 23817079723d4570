//! The `pharos` command. Each subcommand lives in its own module, named after it;
//! this file only dispatches. Errors print one line on stderr and exit with code 2.
use clap::{Parser, Subcommand};

mod align;
mod analyze;
mod backend;
mod bench;
mod bench_serve;
mod bench_snap;
mod demo;
mod demo_analysis;
mod demo_reassembly;
mod error;
mod input;
mod pertinence;
mod scale_args;
mod serve;
mod similar;

#[derive(Parser)]
#[command(
    name = "pharos",
    version,
    about = "Multi-scale point-set analysis (GLS) and fragment reassembly"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// GLS descriptor and scale derivatives of a point set at many scales (CSV or PLY out).
    Analyze(analyze::Args),
    /// Benchmark programs (not tests): `pharos bench gls`, `pharos bench serve`, `pharos bench snap`.
    Bench(bench::Args),
    /// Serve the built web app (and the API) over HTTP.
    Serve(serve::Args),
    /// Align fragment B onto fragment A from tapped point pairs (Horn + ICP).
    Align(align::Args),
    /// Run `align` on every benchmark case below a directory.
    AlignCases(align::CasesArgs),
    /// Write the built-in demo content.
    Demo(demo::Args),
    /// Feature function f_v and the three strongest pertinent scales of every point (CSV).
    Pertinence(pertinence::Args),
    /// Multi-scale dissimilarity D from one point to every point, box prior [tlo, thi] (CSV).
    Similar(similar::Args),
}

fn main() {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Analyze(a) => analyze::run(a),
        Command::Bench(a) => bench::run(a),
        Command::Serve(a) => serve::run(a),
        Command::Align(a) => align::run(a),
        Command::AlignCases(a) => align::run_cases(a),
        Command::Demo(a) => demo::run(a),
        Command::Pertinence(a) => pertinence::run(a),
        Command::Similar(a) => similar::run(a),
    };
    if let Err(e) = result {
        eprintln!("pharos: {e}");
        std::process::exit(e.code);
    }
}
