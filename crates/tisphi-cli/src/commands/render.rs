//! `tisphi render`: the particle frames of a run (its ParaView output) drawn to PNG, coloured by
//! a field, and animated (GIF, or MP4 through ffmpeg).

use super::report;
use crate::render::{self, Style, View, Which};
use std::path::PathBuf;
use std::process::ExitCode;

/// The arguments of `tisphi render`.
#[derive(clap::Args)]
pub struct Args {
    /// The run's output folder.
    out_dir: PathBuf,
    /// The field to colour by: p, sxx, syy, szz, sxy, rho, eps_eq, eps_p, speed, vx, vy, ...
    #[arg(long, default_value = "eps_eq")]
    field: String,
    /// The frame nearest this time, s (default: the last).
    #[arg(long, conflicts_with = "all")]
    time: Option<f64>,
    /// Every frame.
    #[arg(long)]
    all: bool,
    /// Also an animation of every frame: FILE.gif, or FILE.mp4 (needs ffmpeg).
    #[arg(long, value_name = "FILE")]
    video: Option<PathBuf>,
    /// Frames per second of the animation.
    #[arg(long, default_value_t = 10.0)]
    fps: f64,
    /// Where the PNGs go (default: OUT_DIR/render).
    #[arg(long)]
    to: Option<PathBuf>,
    /// Width of the particle area, pixels.
    #[arg(long, default_value_t = 1000)]
    width: u32,
    /// A 3D run as a slab through the middle of the depth or seen from the side.
    #[arg(long, value_enum, default_value = "slice")]
    view: View,
    /// Logarithmic colour scale over three decades (default for eps_eq and eps_p).
    #[arg(long)]
    log: bool,
    /// Linear colour scale (default for every other field).
    #[arg(long, conflicts_with = "log")]
    linear: bool,
    /// Colour range MIN,MAX (default: the material's 1st to 99th percentile).
    #[arg(long, value_name = "MIN,MAX", value_parser = parse_range, allow_hyphen_values = true)]
    range: Option<(f64, f64)>,
}

/// Draws the frames asked for (the width kept within 100 to 8000 pixels) and prints the files
/// written.
pub fn run(args: Args) -> ExitCode {
    let which = match (args.time, args.all) {
        (Some(t), _) => Which::Time(t),
        (None, true) => Which::All,
        (None, false) => Which::Last,
    };
    let style = Style {
        log: args.log || (!args.linear && matches!(args.field.as_str(), "eps_eq" | "eps_p")),
        field: args.field,
        width: args.width.clamp(100, 8000),
        view: args.view,
        range: args.range,
    };
    report(render::render(
        &args.out_dir,
        which,
        &style,
        args.to.as_deref(),
        args.video.as_deref(),
        args.fps,
    ))
}

/// `MIN,MAX` as two numbers.
fn parse_range(text: &str) -> Result<(f64, f64), String> {
    let parts: Vec<&str> = text.split(',').collect();
    match parts.as_slice() {
        [a, b] => match (a.trim().parse(), b.trim().parse()) {
            (Ok(a), Ok(b)) => Ok((a, b)),
            _ => Err(format!("`{text}` is not two numbers MIN,MAX")),
        },
        _ => Err(format!("`{text}` is not two numbers MIN,MAX")),
    }
}
