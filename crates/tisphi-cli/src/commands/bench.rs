//! `tisphi bench`: times steps of the bundled column collapse, dam break and plate drag at
//! several resolutions.

use super::BackendArg;
use crate::bench::{BenchOptions, run_benchmarks};
use std::process::ExitCode;
use tisphi::gpu::Precision;

/// The arguments of `tisphi bench`.
#[derive(clap::Args)]
pub struct Args {
    /// Worker thread counts to measure.
    #[arg(long, value_delimiter = ',', default_value = "1,2")]
    threads: Vec<usize>,
    /// Steps to time per case (after warm-up).
    #[arg(long, default_value_t = 50)]
    steps: u64,
    /// Also run the large cases: the 2D column at 1M and 10M particles, the 3D one at 1M.
    #[arg(long)]
    large: bool,
    /// Integrator of the benchmark (default: each scene's own: leap-frog for the soil
    /// columns, the one of dambreak.toml for the water).
    #[arg(long)]
    integrator: Option<String>,
    /// Only the cases whose label contains this text (e.g. "2D").
    #[arg(long)]
    filter: Option<String>,
    /// Untimed steps before the timed ones: the first steps run on the initial lattice,
    /// which flatters the neighbour search; a few thousand time the material in motion.
    #[arg(long, default_value_t = 3)]
    warm_up: u64,
    /// Override a scalar of every benchmarked scene, as for `run` (e.g.
    /// `--set simulation.neighbour_skin=0.1`).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    set: Vec<String>,
    /// `cpu` (default) or `gpu`: time the device passes (soil scenes only so far).
    #[arg(long, value_enum, default_value = "cpu")]
    backend: BackendArg,
    /// Precision of the GPU benchmark.
    #[arg(long, value_enum, default_value = "f32")]
    precision: PrecisionArg,
}

/// `--precision`.
#[derive(Clone, Copy, Debug, clap::ValueEnum)]
enum PrecisionArg {
    F32,
    F64,
}

/// Runs the benchmarks (exit status 1 on an error); any backend but `cpu` times the GPU.
pub fn run(args: Args) -> ExitCode {
    let precision = match args.precision {
        PrecisionArg::F32 => Precision::F32,
        PrecisionArg::F64 => Precision::F64,
    };
    let gpu = match args.backend {
        BackendArg::Cpu => None,
        _ => Some(precision),
    };
    let options = BenchOptions {
        threads: args.threads,
        steps: args.steps,
        large: args.large,
        integrator: args.integrator,
        filter: args.filter,
        warm_up: args.warm_up,
        overrides: args.set,
        gpu,
    };
    match run_benchmarks(&options) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(1)
        }
    }
}
