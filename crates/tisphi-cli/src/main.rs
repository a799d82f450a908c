//! The `tisphi` command line.

mod bench;
mod check;
mod import;
mod picture;
mod plot;
mod render;
mod scenes;
mod view;

use bench::{BenchOptions, run_benchmarks};
use clap::{Parser, Subcommand};
use picture::{Scale, picture_from_csv};
use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use tisphi::runner::{Backend, RunError, RunObserver, RunOptions, run_scene};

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
    Run {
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
    },
    /// Draw a particle table (final.csv) as a PNG coloured by one of its columns.
    Picture {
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
    },
    /// Draw the particle frames of a run (its ParaView output) to PNG, coloured by a field, and
    /// animate them (GIF, or MP4 through ffmpeg).
    Render {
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
        view: render::View,
        /// Logarithmic colour scale over three decades (default for eps_eq and eps_p).
        #[arg(long)]
        log: bool,
        /// Linear colour scale (default for every other field).
        #[arg(long, conflicts_with = "log")]
        linear: bool,
        /// Colour range MIN,MAX (default: the material's 1st to 99th percentile).
        #[arg(long, value_name = "MIN,MAX", value_parser = parse_range, allow_hyphen_values = true)]
        range: Option<(f64, f64)>,
    },
    /// Plot the probe and body time series of a run to PNG, one chart per quantity, with other
    /// runs and reference data overlaid.
    Plot {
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
    },
    /// Validate a scene and say what it would build and cost: particles, smoothing length,
    /// wave speed, time step, steps, memory, and the wall time from a short calibration run.
    Check {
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
    },
    /// List the bundled scenes, one line each.
    Scenes,
    /// Write a copy of a bundled scene to edit (with the meshes it reads).
    New {
        /// The new scene's file (NAME.toml; a path may lead to it).
        name: PathBuf,
        /// The bundled scene to copy (`tisphi scenes` lists them).
        #[arg(long, value_name = "SCENE")]
        from: String,
        /// Overwrite existing files.
        #[arg(long)]
        force: bool,
    },
    /// Convert a scene file of the original tiSPHi (JSON) to the equivalent TOML scene, listing
    /// the fields it leaves out.
    #[command(name = "import-tisphi")]
    ImportTisphi {
        /// The original scene (JSON).
        file: PathBuf,
        /// The TOML scene to write (default: the JSON file's name with .toml, here).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Overwrite an existing file.
        #[arg(long)]
        force: bool,
    },
    /// List the GPU adapters wgpu sees (the backends `WGPU_BACKEND` allows) and their features.
    Devices,
    /// Time steps of the bundled column collapse, dam break and plate drag at several
    /// resolutions.
    Bench {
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
    },
}

/// Runs `f` on a worker of a pool of `threads` threads (default: one per core), so that the
/// time loop itself is a worker and parallel passes need no hand-off from an outside thread.
fn in_pool<T: Send>(threads: Option<usize>, f: impl FnOnce() -> T + Send) -> T {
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

/// `--precision`.
#[derive(Clone, Copy, Debug, clap::ValueEnum)]
enum PrecisionArg {
    F32,
    F64,
}

/// `--backend`.
#[derive(Clone, Copy, Debug, clap::ValueEnum)]
enum BackendArg {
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
    progress: Arc<Progress>,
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
fn final_picture(out: &std::path::Path, spacing: f64) -> Result<(), String> {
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

/// Prints the files a command wrote, or its error (exit status 2: the input was wrong).
fn report(result: Result<Vec<PathBuf>, String>) -> ExitCode {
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

fn main() -> ExitCode {
    let cli = Cli::parse();
    match cli.command {
        Command::Run {
            scene,
            out,
            set,
            threads,
            quiet,
            resume,
            no_spin,
            backend,
            view,
            view_field,
            view_fps,
            view_screenshot,
        } => {
            let scene_data = match check::load(&scene, &set) {
                Ok(s) => s,
                Err(e) => {
                    eprintln!("{e}");
                    return ExitCode::from(2);
                }
            };
            let name = scene_data.simulation.name.clone().unwrap_or_default();
            let out_dir = out.unwrap_or_else(|| PathBuf::from("out").join(&name));
            let bar = progress_bar(quiet);
            let stop = stop_on_interrupt();
            let viewer = if view && std::env::var_os("DISPLAY").is_none() {
                eprintln!("note: no display (DISPLAY is unset): the run goes on without the view");
                None
            } else {
                view.then(|| {
                    view::Viewer::start(view::Setup {
                        out: out_dir.clone(),
                        name: name.clone(),
                        spacing: scene_data.simulation.spacing,
                        field: view_field,
                        fps: view_fps,
                        last_picture: view_screenshot,
                        domain: (
                            [scene_data.domain.min[0], scene_data.domain.min[1]],
                            [scene_data.domain.max[0], scene_data.domain.max[1]],
                        ),
                        stop: stop.clone(),
                    })
                })
            };
            let observers = Arc::new(Observers {
                progress: bar.clone(),
                viewer,
            });
            let options = RunOptions {
                out_dir: out_dir.clone(),
                observer: Some(observers.clone()),
                resume,
                stop: Some(stop),
                spin: !no_spin,
                backend: backend.into(),
            };
            let result = in_pool(threads, || run_scene(&scene_data, &options));
            if let Some(v) = &observers.viewer {
                v.finish();
            }
            bar.0.finish_and_clear();
            if result.is_ok()
                && scene_data.output.png
                && let Err(e) = final_picture(&out_dir, scene_data.simulation.spacing)
            {
                eprintln!(
                    "error: cannot draw {}: {e}",
                    out_dir.join("final.png").display()
                );
                return ExitCode::from(1);
            }
            match result {
                Ok(s) => {
                    let counts: Vec<String> =
                        s.counts.iter().map(|(k, n)| format!("{n} {k}")).collect();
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
                    println!(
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
                    );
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
        Command::Picture {
            csv,
            out,
            field,
            linear,
            max,
        } => {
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
        Command::Render {
            out_dir,
            field,
            time,
            all,
            video,
            fps,
            to,
            width,
            view,
            log,
            linear,
            range,
        } => {
            let which = match (time, all) {
                (Some(t), _) => render::Which::Time(t),
                (None, true) => render::Which::All,
                (None, false) => render::Which::Last,
            };
            let style = render::Style {
                log: log || (!linear && matches!(field.as_str(), "eps_eq" | "eps_p")),
                field,
                width: width.clamp(100, 8000),
                view,
                range,
            };
            report(render::render(
                &out_dir,
                which,
                &style,
                to.as_deref(),
                video.as_deref(),
                fps,
            ))
        }
        Command::Plot {
            out_dir,
            reference,
            compare,
            to,
        } => report(plot::plot(&out_dir, &compare, &reference, to.as_deref())),
        Command::Check {
            scene,
            set,
            threads,
            calibration,
        } => {
            let loaded = match check::load(&scene, &set) {
                Ok(s) => s,
                Err(e) => {
                    eprintln!("{e}");
                    return ExitCode::from(2);
                }
            };
            println!("scene {}: valid", scene.display());
            let estimate = in_pool(threads, || {
                tisphi::parallel::with_active_workers(|| check::estimate(&loaded, calibration))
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
        Command::Scenes => {
            print!("{}", scenes::list());
            ExitCode::SUCCESS
        }
        Command::New { name, from, force } => report(scenes::new_scene(&name, &from, force)),
        Command::ImportTisphi { file, out, force } => {
            match import::import(&file, out.as_deref(), force) {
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
        Command::Devices => {
            let adapters = tisphi::gpu::adapters();
            if adapters.is_empty() {
                println!(
                    "no GPU adapter found (on a machine without a GPU, Mesa's lavapipe provides \
                     one: apt install mesa-vulkan-drivers libvulkan1, then WGPU_BACKEND=vulkan)"
                );
            }
            for (i, a) in adapters.iter().enumerate() {
                println!("{i}: {a}");
            }
            for precision in [tisphi::gpu::Precision::F32, tisphi::gpu::Precision::F64] {
                match tisphi::gpu::Gpu::new(precision) {
                    Ok(g) => println!("{precision:?} passes would run on: {}", g.adapter.name),
                    Err(e) => println!("{precision:?}: {e}"),
                }
            }
            ExitCode::SUCCESS
        }
        Command::Bench {
            threads,
            steps,
            large,
            integrator,
            filter,
            warm_up,
            set,
            backend,
            precision,
        } => {
            let precision = match precision {
                PrecisionArg::F32 => tisphi::gpu::Precision::F32,
                PrecisionArg::F64 => tisphi::gpu::Precision::F64,
            };
            let gpu = match backend {
                BackendArg::Cpu => None,
                _ => Some(precision),
            };
            let options = BenchOptions {
                threads,
                steps,
                large,
                integrator,
                filter,
                warm_up,
                overrides: set,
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
    }
}
