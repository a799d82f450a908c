//! The `tisphi` command line: the arguments parsed (clap) and handed to the command they name,
//! one module each under [`commands`].

mod bench;
mod check;
mod commands;
mod import;
mod picture;
mod plot;
mod render;
mod scenes;
mod view;

use clap::{Parser, Subcommand};
use std::process::ExitCode;

#[derive(Parser)]
#[command(
    name = "tisphi",
    version,
    about = "SPH of granular ground and the bodies that move through it"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Run a scene file.
    Run(commands::run::Args),
    /// Draw a particle table (final.csv) as a PNG coloured by one of its columns.
    Picture(commands::picture::Args),
    /// Draw the particle frames of a run (its ParaView output) to PNG, coloured by a field, and
    /// animate them (GIF, or MP4 through ffmpeg).
    Render(commands::render::Args),
    /// Plot the probe and body time series of a run to PNG, one chart per quantity, with other
    /// runs and reference data overlaid.
    Plot(commands::plot::Args),
    /// Validate a scene and say what it would build and cost: particles, smoothing length,
    /// wave speed, time step, steps, memory, and the wall time from a short calibration run.
    Check(commands::check::Args),
    /// List the bundled scenes, one line each.
    Scenes,
    /// Write a copy of a bundled scene to edit (with the meshes and height maps it reads).
    New(commands::new::Args),
    /// Convert a scene file of the original tiSPHi (JSON) to the equivalent TOML scene, listing
    /// the fields it leaves out.
    #[command(name = "import-tisphi")]
    ImportTisphi(commands::import_tisphi::Args),
    /// List the GPU adapters wgpu sees (the backends `WGPU_BACKEND` allows) and their features.
    Devices,
    /// Time steps of the bundled column collapse, dam break and plate drag at several
    /// resolutions.
    Bench(commands::bench::Args),
}

fn main() -> ExitCode {
    match Cli::parse().command {
        Command::Run(args) => commands::run::run(args),
        Command::Picture(args) => commands::picture::run(args),
        Command::Render(args) => commands::render::run(args),
        Command::Plot(args) => commands::plot::run(args),
        Command::Check(args) => commands::check::run(args),
        Command::Scenes => commands::scenes::run(),
        Command::New(args) => commands::new::run(args),
        Command::ImportTisphi(args) => commands::import_tisphi::run(args),
        Command::Devices => commands::devices::run(),
        Command::Bench(args) => commands::bench::run(args),
    }
}
