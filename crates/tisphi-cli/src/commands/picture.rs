//! `tisphi picture`: a particle table (`final.csv`) drawn as a PNG coloured by one of its
//! columns.

use crate::picture::{Scale, picture_from_csv};
use std::path::PathBuf;
use std::process::ExitCode;

/// The arguments of `tisphi picture`.
#[derive(clap::Args)]
pub struct Args {
    /// The table.
    csv: PathBuf,
    /// The picture to write.
    #[arg(long)]
    out: PathBuf,
    /// Column to colour by.
    #[arg(long, default_value = "eps_eq")]
    field: String,
    /// Linear colour scale from 0 (default: logarithmic over three decades).
    #[arg(long)]
    linear: bool,
    /// Top of the colour scale (default: the 99th percentile of the soil).
    #[arg(long)]
    max: Option<f64>,
}

/// Draws the picture and says the top of its colour scale (exit status 2 on an error).
pub fn run(args: Args) -> ExitCode {
    let Args {
        csv,
        out,
        field,
        linear,
        max,
    } = args;
    let scale = if linear { Scale::Linear } else { Scale::Log };
    match picture_from_csv(&csv, &out, &field, scale, max, None) {
        Ok(m) => {
            println!("{}: {field} coloured up to {m:.4e}", out.display());
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(2)
        }
    }
}
