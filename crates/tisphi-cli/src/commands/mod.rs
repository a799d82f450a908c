//! The commands of `tisphi`, one module each: its arguments (clap) and how it turns them into
//! the work of the other modules, its messages and its exit status: 0 done, 2 a wrong input, 3 a
//! simulation (or a calibration) that failed, 130 a run stopped by Ctrl-C, 1 any other failure.

pub mod bench;
pub mod check;
pub mod devices;
pub mod import_tisphi;
pub mod new;
pub mod picture;
pub mod plot;
pub mod render;
pub mod run;
pub mod scenes;

use std::path::PathBuf;
use std::process::ExitCode;
use tisphi::runner::Backend;

/// `--backend`.
#[derive(Clone, Copy, Debug, clap::ValueEnum)]
pub enum BackendArg {
    Cpu,
    Gpu,
    Auto,
}

impl From<BackendArg> for Backend {
    fn from(b: BackendArg) -> Backend {
        match b {
            BackendArg::Cpu => Backend::Cpu,
            BackendArg::Gpu => Backend::Gpu,
            BackendArg::Auto => Backend::Auto,
        }
    }
}

/// Runs `f` on a worker of a pool of `threads` threads (default: one per core), so that the
/// time loop itself is a worker and parallel passes need no hand-off from an outside thread.
pub fn in_pool<T: Send>(threads: Option<usize>, f: impl FnOnce() -> T + Send) -> T {
    let mut builder = rayon::ThreadPoolBuilder::new();
    if let Some(n) = threads {
        builder = builder.num_threads(n);
    }
    match builder.build() {
        Ok(pool) => pool.install(f),
        Err(e) => {
            eprintln!("warning: cannot start the thread pool ({e}); using the default pool");
            f()
        }
    }
}

/// Prints the files a command wrote, or its error (exit status 2: the input was wrong).
pub fn report(result: Result<Vec<PathBuf>, String>) -> ExitCode {
    match result {
        Ok(files) => {
            for f in files {
                println!("{}", f.display());
            }
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(2)
        }
    }
}
