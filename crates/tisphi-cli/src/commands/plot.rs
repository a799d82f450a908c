//! `tisphi plot`: the probe and body time series of a run drawn to PNG, one chart per quantity,
//! with other runs and reference data overlaid.

use super::report;
use std::path::PathBuf;
use std::process::ExitCode;

/// The arguments of `tisphi plot`.
#[derive(clap::Args)]
pub struct Args {
    /// The run's output folder.
    out_dir: PathBuf,
    /// Reference data FILE[:PROBE[:TIME_SCALE:VALUE_SCALE]] drawn as markers on the chart of
    /// PROBE (default: the probe named like the file's second column; the scales turn the
    /// file's columns into seconds and the probe's unit).
    #[arg(long, value_name = "CSV")]
    reference: Vec<String>,
    /// Another run's output folder, its series overlaid.
    #[arg(long, value_name = "OTHER_OUT_DIR")]
    compare: Vec<PathBuf>,
    /// Where the PNGs go (default: OUT_DIR/plots).
    #[arg(long)]
    to: Option<PathBuf>,
}

/// Draws the charts and prints the files written.
pub fn run(args: Args) -> ExitCode {
    report(crate::plot::plot(
        &args.out_dir,
        &args.compare,
        &args.reference,
        args.to.as_deref(),
    ))
}
