//! `tisphi import-tisphi`: a scene file of the original tiSPHi (JSON) converted to the
//! equivalent TOML scene, listing the fields it leaves out.

use std::path::PathBuf;
use std::process::ExitCode;

/// The arguments of `tisphi import-tisphi`.
#[derive(clap::Args)]
pub struct Args {
    /// The original scene (JSON).
    file: PathBuf,
    /// The TOML scene to write (default: the JSON file's name with .toml, here).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Overwrite an existing file.
    #[arg(long)]
    force: bool,
}

/// Writes the converted scene and prints its path and the fields not mapped (exit status 2 on
/// an error).
pub fn run(args: Args) -> ExitCode {
    match crate::import::import(&args.file, args.out.as_deref(), args.force) {
        Ok((path, ignored)) => {
            println!("{}", path.display());
            for i in ignored {
                println!("  not mapped: {i}");
            }
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(2)
        }
    }
}
