//! `tisphi new`: a copy of a bundled scene to edit, with the meshes it reads.

use super::report;
use std::path::PathBuf;
use std::process::ExitCode;

/// The arguments of `tisphi new`.
#[derive(clap::Args)]
pub struct Args {
    /// The new scene's file (NAME.toml; a path may lead to it).
    name: PathBuf,
    /// The bundled scene to copy (`tisphi scenes` lists them).
    #[arg(long, value_name = "SCENE")]
    from: String,
    /// Overwrite existing files.
    #[arg(long)]
    force: bool,
}

/// Writes the copy and prints the files written.
pub fn run(args: Args) -> ExitCode {
    report(crate::scenes::new_scene(&args.name, &args.from, args.force))
}
