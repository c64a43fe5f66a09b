//! The `shrec` command line: generate benchmark volumes, extract isosurfaces,
//! evaluate meshes and run the benchmark suite.

/// `println!` that ignores a closed standard output: `shrec ... | head`
/// must still write its files instead of panicking at the first line the
/// reader no longer takes.
macro_rules! say {
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        let _ = writeln!(std::io::stdout(), $($arg)*);
    }};
}

mod bench;
mod commands;
mod memory;
mod plot;
mod progress;
mod remesh;

use clap::{Parser, Subcommand};
use std::process::ExitCode;

#[derive(Debug, Parser)]
#[command(
    name = "shrec",
    version,
    about = "Sharp isosurface extraction (SHREC) and its measuring instrument"
)]
struct Cli {
    /// Worker threads (default: all cores).
    #[arg(long, global = true)]
    threads: Option<usize>,
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Generate a benchmark volume with exact gradients and its ideal mesh.
    Gen(commands::GenArgs),
    /// Extract an isosurface from a volume (NRRD or InVesalius .inv3).
    Extract(commands::ExtractArgs),
    /// Compute gradients from a scalar volume (central differences or reliable gradients).
    Grad(commands::GradArgs),
    /// Write a scalar volume (NRRD or InVesalius .inv3) as NRRD.
    Convert(commands::ConvertArgs),
    /// Measure a mesh: validity, the sharp-edge degree test and, against an ideal mesh, angle distance.
    Eval(commands::EvalArgs),
    /// Run the benchmark suite and print its tables.
    Suite(commands::SuiteArgs),
    /// Rebuild a triangle mesh through its signed distance with sharp features kept.
    Remesh(remesh::RemeshArgs),
    /// Time every method on one volume (and Flying Edges), or a family over grid sizes.
    Bench(bench::BenchArgs),
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    if let Some(n) = cli.threads {
        if let Err(e) = rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build_global()
        {
            eprintln!("error: cannot start {n} threads: {e}");
            return ExitCode::FAILURE;
        }
    }
    // On a worker of the pool, not beside it: a parallel step called from
    // outside the pool parks this thread and wakes it when done, which the
    // selection's hundreds of small parallel classes paid for each time
    // (0.045 -> 0.021 s on the 200^3 Flange, 2 threads).
    let result = rayon::scope(|_| match cli.command {
        Command::Gen(a) => commands::gen(a),
        Command::Extract(a) => commands::extract(a),
        Command::Grad(a) => commands::grad(a),
        Command::Convert(a) => commands::convert(a),
        Command::Eval(a) => commands::eval(a),
        Command::Suite(a) => commands::suite(a),
        Command::Remesh(a) => remesh::remesh(a),
        Command::Bench(a) => bench::bench(a),
    });
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}
