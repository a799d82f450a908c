//! `tisphi check`: validates a scene and says what it would build and cost.

use super::in_pool;
use crate::check;
use std::path::PathBuf;
use std::process::ExitCode;

/// The arguments of `tisphi check`.
#[derive(clap::Args)]
pub struct Args {
    /// The scene (TOML).
    scene: PathBuf,
    /// Override a scalar of the scene, as for `run`.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    set: Vec<String>,
    /// Worker threads (default: all cores), as the run would use.
    #[arg(long)]
    threads: Option<usize>,
    /// Seconds of calibration steps.
    #[arg(long, default_value_t = 2.0)]
    calibration: f64,
}

/// Loads the scene (exit status 2 on a scene error), says it is valid, then prints the estimate
/// of `--calibration` seconds of steps on `--threads` workers (exit status 3 where they fail).
pub fn run(args: Args) -> ExitCode {
    let loaded = match check::load(&args.scene, &args.set) {
        Ok(s) => s,
        Err(e) => {
            eprintln!("{e}");
            return ExitCode::from(2);
        }
    };
    println!("scene {}: valid", args.scene.display());
    let estimate = in_pool(args.threads, || {
        tisphi::parallel::with_active_workers(|| check::estimate(&loaded, args.calibration))
    });
    match estimate {
        Ok(lines) => {
            for line in lines {
                println!("  {line}");
            }
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(3)
        }
    }
}
