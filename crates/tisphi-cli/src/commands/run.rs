//! `tisphi run`: runs a scene file with a progress bar (and, with `--view`, a live view),
//! draws `final.png` and prints a one-line summary of the run.

use super::{BackendArg, in_pool};
use crate::picture::{Scale, picture_from_csv};
use crate::{check, view};
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use tisphi::runner::{RunError, RunObserver, RunOptions, RunSummary, run_scene};
use tisphi::scenes::Scene;

/// The arguments of `tisphi run`.
#[derive(clap::Args)]
pub struct Args {
    /// The scene (TOML).
    scene: PathBuf,
    /// Output folder (default: out/<scene name>).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Override a scalar of the scene by its dotted path, e.g. simulation.spacing=0.004.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    set: Vec<String>,
    /// Worker threads (default: all cores).
    #[arg(long)]
    threads: Option<usize>,
    /// No progress bar.
    #[arg(long)]
    quiet: bool,
    /// Continue from the checkpoint of an earlier run in the output folder.
    #[arg(long)]
    resume: bool,
    /// Let idle worker threads sleep between parallel passes instead of polling for work:
    /// slower on a machine of its own, kinder when several runs share the cores.
    #[arg(long)]
    no_spin: bool,
    /// Where the time steps run: `cpu` (f64), `gpu` (wgpu, in the scene's
    /// `simulation.precision`; `tisphi devices` lists the adapters) or `auto` (the GPU if one
    /// can run the scene, else the CPU, saying which).
    #[arg(long, value_enum, default_value = "cpu")]
    backend: BackendArg,
    /// Show the particles in a window as the run advances (Space pause, N step, F colour
    /// field, S screenshot, Q close); without a display the run goes on without it.
    #[arg(long)]
    view: bool,
    /// The field the view shows first.
    #[arg(long, default_value = "eps_eq", requires = "view")]
    view_field: String,
    /// Refreshes of the view per second.
    #[arg(long, default_value_t = 10.0, requires = "view")]
    view_fps: f64,
    /// Save the last picture the view showed to this PNG when the run ends.
    #[arg(long, value_name = "FILE", requires = "view")]
    view_screenshot: Option<PathBuf>,
}

/// Loads the scene, runs it in a pool of `--threads` workers and reports how it went: exit
/// status 2 for a scene error, 3 for a failed simulation, 130 when stopped by Ctrl-C, 1 for any
/// other error (`final.png` that cannot be drawn included).
pub fn run(args: Args) -> ExitCode {
    let scene = match check::load(&args.scene, &args.set) {
        Ok(s) => s,
        Err(e) => {
            eprintln!("{e}");
            return ExitCode::from(2);
        }
    };
    let name = scene.simulation.name.clone().unwrap_or_default();
    let out_dir = args
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from("out").join(&name));
    let bar = progress_bar(args.quiet);
    let stop = stop_on_interrupt();
    let viewer = start_viewer(&args, &scene, &out_dir, stop.clone());
    let observers = Arc::new(Observers {
        progress: bar.clone(),
        viewer,
    });
    let options = RunOptions {
        out_dir: out_dir.clone(),
        observer: Some(observers.clone()),
        resume: args.resume,
        stop: Some(stop),
        spin: !args.no_spin,
        backend: args.backend.into(),
    };
    let result = in_pool(args.threads, || run_scene(&scene, &options));
    if let Some(v) = &observers.viewer {
        v.finish();
    }
    bar.0.finish_and_clear();
    if result.is_ok()
        && scene.output.png
        && let Err(e) = final_picture(&out_dir, scene.simulation.spacing)
    {
        eprintln!(
            "error: cannot draw {}: {e}",
            out_dir.join("final.png").display()
        );
        return ExitCode::from(1);
    }
    match result {
        Ok(s) => {
            println!("{}", summary_line(&s, &out_dir));
            ExitCode::SUCCESS
        }
        Err(e @ RunError::Interrupted { .. }) => {
            eprintln!("{e}");
            ExitCode::from(130)
        }
        Err(e @ RunError::Simulation { .. }) => {
            eprintln!(
                "error: {e}; results written so far are kept in {}",
                out_dir.display()
            );
            ExitCode::from(3)
        }
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(1)
        }
    }
}

/// With `--view`, the live view of the run (none, with a note, where there is no display).
fn start_viewer(
    args: &Args,
    scene: &Scene,
    out_dir: &Path,
    stop: Arc<AtomicBool>,
) -> Option<view::Viewer> {
    if args.view && std::env::var_os("DISPLAY").is_none() {
        eprintln!("note: no display (DISPLAY is unset): the run goes on without the view");
        return None;
    }
    args.view.then(|| {
        view::Viewer::start(view::Setup {
            out: out_dir.to_path_buf(),
            name: scene.simulation.name.clone().unwrap_or_default(),
            spacing: scene.simulation.spacing,
            field: args.view_field.clone(),
            fps: args.view_fps,
            last_picture: args.view_screenshot.clone(),
            domain: (
                [scene.domain.min[0], scene.domain.min[1]],
                [scene.domain.max[0], scene.domain.max[1]],
            ),
            stop,
        })
    })
}

/// The line that sums a finished run up: steps, end time, wall time, particles by kind, the
/// range of the time step, wall collisions and escaped particles, the output folder and the
/// final value of each probe.
fn summary_line(s: &RunSummary, out_dir: &Path) -> String {
    let counts: Vec<String> = s.counts.iter().map(|(k, n)| format!("{n} {k}")).collect();
    let probes: Vec<String> = s
        .final_probes
        .iter()
        .map(|(k, v)| format!("{k} = {v:.5e}"))
        .collect();
    let mut collisions = if s.wall_collisions > 0 {
        format!("; {} wall collisions", s.wall_collisions)
    } else {
        String::new()
    };
    if s.escaped > 0 {
        collisions += &format!("; {} left the domain", s.escaped);
    }
    format!(
        "{}: {} steps to t = {:.4} s in {:.1} s ({} particles: {}; dt {:.3e}..{:.3e} s{}) -> {}{}{}",
        s.name,
        s.steps,
        s.time,
        s.wall_seconds,
        s.counts.iter().map(|c| c.1).sum::<usize>(),
        counts.join(", "),
        s.dt_range.0,
        s.dt_range.1,
        collisions,
        out_dir.display(),
        if probes.is_empty() { "" } else { "; " },
        probes.join(", ")
    )
}

/// A flag raised by Ctrl-C (SIGINT/SIGTERM): the run then stops after the current step and
/// writes its outputs and checkpoint.
fn stop_on_interrupt() -> Arc<AtomicBool> {
    let flag = Arc::new(AtomicBool::new(false));
    let f = flag.clone();
    if let Err(e) = ctrlc::set_handler(move || f.store(true, Ordering::Relaxed)) {
        eprintln!("warning: Ctrl-C will not stop the run cleanly: {e}");
    }
    flag
}

/// The progress of a run, as a bar on stderr (hidden with `--quiet`).
#[derive(Clone)]
struct Progress(indicatif::ProgressBar);

impl RunObserver for Progress {
    fn progress(&self, time: f64, end_time: f64, steps_per_second: f64, dt: f64) {
        self.0.set_position((1000.0 * time / end_time) as u64);
        self.0.set_message(format!(
            "{time:.4} / {end_time} s, {steps_per_second:.0} steps/s, dt = {dt:.2e} s"
        ));
    }

    fn note(&self, message: &str) {
        self.0.suspend(|| eprintln!("{message}"));
    }
}

/// The progress bar and, with `--view`, the live view.
struct Observers {
    /// The progress bar.
    progress: Arc<Progress>,
    /// The live view, with `--view` and a display.
    viewer: Option<view::Viewer>,
}

impl RunObserver for Observers {
    fn progress(&self, time: f64, end_time: f64, steps_per_second: f64, dt: f64) {
        self.progress.progress(time, end_time, steps_per_second, dt);
    }

    fn note(&self, message: &str) {
        self.progress.note(message);
    }

    fn view_interval(&self) -> Option<f64> {
        self.viewer.as_ref().and_then(view::Viewer::interval)
    }

    fn view(&self, frame: tisphi::output::vtk::Frame) -> tisphi::runner::ViewReply {
        match &self.viewer {
            Some(v) => v.show(frame),
            None => tisphi::runner::ViewReply::Go,
        }
    }
}

/// A progress bar of a thousand ticks over the simulated time, hidden with `quiet`.
fn progress_bar(quiet: bool) -> Arc<Progress> {
    let bar = if quiet {
        indicatif::ProgressBar::hidden()
    } else {
        let b = indicatif::ProgressBar::new(1000);
        b.set_style(
            indicatif::ProgressStyle::with_template(
                "{spinner} [{elapsed_precise}] {bar:30} t = {msg} ETA {eta}",
            )
            .expect("valid template"),
        );
        b
    };
    Arc::new(Progress(bar))
}

/// Draws `final.png` of a finished run from its `final.csv` (soil coloured by its equivalent
/// strain on a logarithmic scale, a scene of water alone by its pressure) and records the colour
/// range in `run.json`.
fn final_picture(out: &Path, spacing: f64) -> Result<(), String> {
    let table = out.join("final.csv");
    let text = std::fs::read_to_string(&table).map_err(|e| e.to_string())?;
    let soil = text
        .lines()
        .skip(1)
        .any(|l| l.split(',').nth(1) == Some("soil"));
    let png = out.join("final.png");
    let (name, range) = if soil {
        let max = picture_from_csv(&table, &png, "eps_eq", Scale::Log, None, Some(spacing))?;
        ("final_png_eps_eq_log_range", [max / 1000.0, max])
    } else {
        let max = picture_from_csv(&table, &png, "p", Scale::Linear, None, Some(spacing))?;
        ("final_png_pressure_range_pa", [0.0, max])
    };
    let report = out.join("run.json");
    let mut json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&report).map_err(|e| e.to_string())?)
            .map_err(|e| e.to_string())?;
    json["final_png_colour_range"] = serde_json::json!({ name: range });
    tisphi::output::write_atomic(&report, |w| {
        serde_json::to_writer_pretty(&mut *w, &json).map_err(std::io::Error::other)?;
        writeln!(w)
    })
    .map_err(|e| e.to_string())
}
