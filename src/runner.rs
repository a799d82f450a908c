//! Running a scene end to end: build, time loop with progress, probes and output files.

use crate::math::to_xyz;
use crate::output::checkpoint::{read_checkpoint, write_checkpoint};
use crate::output::csv::{BODY_COLUMNS, write_bodies, write_particles, write_probes};
use crate::output::vtk::{Frame, frame_of, write_pvd, write_vtu};
use crate::output::write_atomic;
use crate::particles::Kind;
use crate::probes::{Probe, ProbeGeometry};
use crate::scenes::{Scene, build};
use crate::simulation::StepError;
use crate::world::{DEVICE_BATCH, WorldError, WorldOf};
use serde_json::json;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// How to run.
#[derive(Clone)]
pub struct RunOptions {
    /// Output folder.
    pub out_dir: PathBuf,
    /// Told of the run's progress and notes (default: notes on stderr, no progress).
    pub observer: Option<std::sync::Arc<dyn RunObserver>>,
    /// Continue from `checkpoint.bin` in the output folder.
    pub resume: bool,
    /// Set from outside (e.g. on Ctrl-C) to stop the run cleanly after the current step.
    pub stop: Option<std::sync::Arc<std::sync::atomic::AtomicBool>>,
    /// Idle workers poll for work between passes instead of sleeping (faster on a machine of
    /// its own; wasteful when several runs share the cores).
    pub spin: bool,
    /// Where the time steps run.
    pub backend: Backend,
}

impl RunOptions {
    /// A fresh run into `out_dir` on the CPU: no observer (notes on stderr), no resume, no stop
    /// flag, idle workers sleeping.
    pub fn new(out_dir: PathBuf) -> RunOptions {
        RunOptions {
            out_dir,
            observer: None,
            resume: false,
            stop: None,
            spin: false,
            backend: Backend::Cpu,
        }
    }
}

/// What a caller of [`run_scene`] is told while the run goes on (a command line shows a progress
/// bar, a library caller may log).
pub trait RunObserver: Send + Sync {
    /// About twice a second: simulated time, end time, steps per wall second, last time step.
    fn progress(&self, time: f64, end_time: f64, steps_per_second: f64, dt: f64) {
        let _ = (time, end_time, steps_per_second, dt);
    }

    /// Something the user should know (particles removed, the backend chosen).
    fn note(&self, message: &str) {
        eprintln!("{message}");
    }

    /// Wall seconds between looks at the particles for a live view (`None`, the default: the
    /// run never builds a frame for it).
    fn view_interval(&self) -> Option<f64> {
        None
    }

    /// The particles after a step, for a live view (CPU backend). The view may hold the run
    /// (paused) until it replies; [`ViewReply::Step`] asks for the next step's frame at once.
    fn view(&self, frame: Frame) -> ViewReply {
        let _ = frame;
        ViewReply::Go
    }
}

/// What a live view asks of the run after a frame.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ViewReply {
    /// Go on; the next frame after the view interval.
    Go,
    /// One more step, then its frame.
    Step,
}

/// The observer of a run without one: notes on stderr.
struct Stderr;

impl RunObserver for Stderr {}

/// Where the time steps run.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Backend {
    /// The CPU, in f64 (the default).
    #[default]
    Cpu,
    /// A GPU through wgpu, in the scene's `simulation.precision`; an error if there is none or
    /// the scene uses what the GPU passes do not provide yet.
    Gpu,
    /// The GPU if there is one that can run the scene, else the CPU; the run says which.
    Auto,
}

/// Moves `world`'s steps onto the GPU if `backend` asks for it; which backend runs is told to
/// the observer (for `Auto`, why not the GPU).
fn start_backend<const D: usize>(
    world: &mut WorldOf<D>,
    precision: crate::gpu::Precision,
    backend: Backend,
    observer: &dyn RunObserver,
) -> Result<(), RunError> {
    if backend == Backend::Cpu {
        return Ok(());
    }
    match (world.use_gpu(precision), backend) {
        (Ok(()), _) => {
            let adapter = &world.device().expect("just started").gpu.adapter;
            observer.note(&format!("backend: GPU, {precision:?}, on {adapter}"));
            Ok(())
        }
        (Err(e), Backend::Auto) => {
            observer.note(&format!("backend: CPU (no GPU for this scene: {e})"));
            Ok(())
        }
        (Err(e), _) => Err(RunError::Gpu(e.to_string())),
    }
}

/// What a finished run reports.
#[derive(Clone, Debug)]
pub struct RunSummary {
    /// Scene name.
    pub name: String,
    /// Steps taken.
    pub steps: u64,
    /// Simulated time reached, s.
    pub time: f64,
    /// Wall-clock seconds.
    pub wall_seconds: f64,
    /// Particle counts by kind name.
    pub counts: Vec<(String, usize)>,
    /// Smallest and largest time step, s.
    pub dt_range: (f64, f64),
    /// Final probe values by name.
    pub final_probes: Vec<(String, f64)>,
    /// Particles the wall collision backstop put back onto a wall face, over all steps.
    pub wall_collisions: u64,
    /// Material particles removed after leaving the domain through a face without a wall.
    pub escaped: u64,
}

/// Why a run stopped early.
#[derive(Debug)]
pub enum RunError {
    /// The simulation failed (exit status 3).
    Simulation {
        /// At which simulated time.
        time: f64,
        /// At which step.
        step: u64,
        /// What happened.
        error: StepError,
    },
    /// An output file could not be written.
    Io(std::io::Error),
    /// The GPU backend was asked for and cannot run the scene.
    Gpu(String),
    /// The checkpoint to resume from is missing or does not fit the scene.
    Resume(String),
    /// The run was asked to stop; everything up to that time is written.
    Interrupted {
        /// At which simulated time.
        time: f64,
    },
}

impl std::fmt::Display for RunError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            RunError::Simulation { time, step, error } => {
                write!(
                    f,
                    "simulation stopped at t = {time:.6} s (step {step}): {error}"
                )
            }
            RunError::Io(e) => write!(f, "cannot write output: {e}"),
            RunError::Resume(e) => write!(f, "cannot resume: {e}"),
            RunError::Gpu(e) => write!(f, "cannot run on the GPU: {e}"),
            RunError::Interrupted { time } => write!(
                f,
                "interrupted at t = {time:.6} s; outputs and checkpoint written (continue with --resume)"
            ),
        }
    }
}

impl From<std::io::Error> for RunError {
    fn from(e: std::io::Error) -> Self {
        RunError::Io(e)
    }
}

/// Runs a validated scene, writing its outputs into `options.out_dir`.
pub fn run_scene(scene: &Scene, options: &RunOptions) -> Result<RunSummary, RunError> {
    let run = || match scene.simulation.dimension {
        2 => run_dim::<2>(scene, options),
        3 => run_dim::<3>(scene, options),
        d => unreachable!("validated dimension {d}"),
    };
    if options.spin {
        crate::parallel::with_active_workers(run)
    } else {
        run()
    }
}

fn run_dim<const D: usize>(scene: &Scene, options: &RunOptions) -> Result<RunSummary, RunError> {
    let started = Instant::now();
    let name = scene
        .simulation
        .name
        .clone()
        .unwrap_or_else(|| "scene".into());
    let out = &options.out_dir;
    std::fs::create_dir_all(out)?;
    let setup = build::<D>(scene);
    let mut sim = setup.simulation;
    let geo = ProbeGeometry {
        lower: setup.domain.0,
        upper: setup.domain.1,
        spacing: sim.physics.spacing,
        gravity: sim.physics.gravity,
    };
    let probes: Vec<Probe<D>> = scene
        .probes
        .iter()
        .map(|s| Probe::from_section(s, &sim.particles))
        .collect();
    let probe_names: Vec<String> = scene.probes.iter().map(|p| p.name().to_string()).collect();
    let mut rows: Vec<(f64, Vec<f64>)> = Vec::new();
    let body_names: Vec<String> = sim.bodies.iter().map(|b| b.name.clone()).collect();
    let mut body_rows: Vec<(f64, Vec<f64>)> = Vec::new();
    let mut frames: Vec<(f64, String)> = Vec::new();
    if options.resume {
        let path = out.join("checkpoint.bin");
        let c = read_checkpoint::<D>(&path)
            .map_err(|e| RunError::Resume(format!("{}: {e}", path.display())))?;
        // A checkpoint may hold fewer particles than the scene builds: those that had left the
        // domain through an open face.
        if c.particles.len() > sim.particles.len() {
            return Err(RunError::Resume(format!(
                "{} holds {} particles, the scene builds {}",
                path.display(),
                c.particles.len(),
                sim.particles.len()
            )));
        }
        let escaped = (sim.particles.len() - c.particles.len()) as u64;
        sim.restore(c);
        sim.escaped = escaped;
        rows = read_probe_rows(&out.join("probes.csv"), sim.time);
        body_rows = read_body_rows(&out.join("bodies.csv"), sim.bodies.len(), sim.time);
        frames = read_pvd_frames(&out.join("particles.pvd"), sim.time);
    }
    let counts: Vec<(String, usize)> = [Kind::Soil, Kind::Water, Kind::Wall, Kind::Rigid]
        .iter()
        .map(|k| (k.name().to_string(), sim.particles.count(*k)))
        .filter(|(_, c)| *c > 0)
        .collect();

    let end_time = scene.simulation.end_time;
    let max_steps = scene.simulation.max_steps.unwrap_or(u64::MAX);
    let frame_interval = scene.output.interval;
    let probe_interval = scene
        .output
        .probe_interval
        .unwrap_or(if frame_interval > 0.0 {
            frame_interval / 10.0
        } else {
            end_time / 100.0
        });
    let write_frame = |sim: &mut crate::simulation::Simulation<D>,
                       frames: &mut Vec<(f64, String)>|
     -> std::io::Result<()> {
        write_checkpoint(&out.join("checkpoint.bin"), &sim.checkpoint())?;
        if !scene.output.vtk {
            return Ok(());
        }
        let file = format!("particles_{:05}.vtu", frames.len());
        write_vtu(&out.join(&file), &sim.particles, sim.time)?;
        frames.push((sim.time, file));
        write_pvd(&out.join("particles.pvd"), frames)
    };
    let sample_bodies = |sim: &crate::simulation::Simulation<D>,
                         body_rows: &mut Vec<(f64, Vec<f64>)>| {
        if sim.bodies.is_empty() {
            return;
        }
        let mut values = Vec::with_capacity(sim.bodies.len() * BODY_COLUMNS.len());
        for b in &sim.bodies {
            let s = &b.state;
            values.extend(to_xyz(&s.position));
            values.extend(to_xyz(&s.velocity));
            values.extend(to_xyz(&s.force));
            values.extend(s.moment.iter());
            values.extend(s.orientation.scaled_axis().iter());
            values.extend(s.angular_velocity.iter());
        }
        body_rows.push((sim.time, values));
    };
    let sample = |sim: &mut crate::simulation::Simulation<D>, rows: &mut Vec<(f64, Vec<f64>)>| {
        if probes.is_empty() || sim.rebuild_grid().is_err() {
            return;
        }
        let values = probes
            .iter()
            .map(|p| p.sample(&sim.particles, sim.grid(), &sim.physics.kernel, &geo))
            .collect();
        rows.push((sim.time, values));
    };
    if !options.resume {
        write_frame(&mut sim, &mut frames)?;
        sample(&mut sim, &mut rows);
        sample_bodies(&sim, &mut body_rows);
    }

    let observer: &dyn RunObserver = options.observer.as_deref().unwrap_or(&Stderr);
    let next_after = |t: f64, interval: f64| {
        if interval > 0.0 {
            ((t / interval + 1e-9).floor() + 1.0) * interval
        } else {
            f64::INFINITY
        }
    };
    let mut next_frame = next_after(sim.time, frame_interval);
    let mut next_probe = next_after(sim.time, probe_interval);
    let mut dt_range = (f64::INFINITY, 0.0f64);
    let mut last_report = Instant::now();
    let mut steps_at_report = 0u64;
    let mut steps_per_second;
    let eps = 1e-12 * end_time;
    let mut world = WorldOf::new(sim);
    start_backend(
        &mut world,
        scene.simulation.precision,
        options.backend,
        observer,
    )?;
    let on_device = world.device().is_some();
    if !on_device && scene.simulation.precision == crate::gpu::Precision::F32 {
        observer.note(
            "note: the CPU computes in f64; simulation.precision = \"f32\" applies to the GPU",
        );
    }
    let mut escaped_reported = world.simulation().escaped;
    let mut finished = false;
    if on_device && observer.view_interval().is_some() {
        observer.note("note: the live view shows runs on the CPU backend only");
    }
    let mut last_view: Option<Instant> = None;
    let mut stepping = false;
    let failure = loop {
        let sim = world.simulation();
        if finished || sim.time >= end_time - eps || sim.steps >= max_steps {
            break None;
        }
        if options
            .stop
            .as_ref()
            .is_some_and(|s| s.load(std::sync::atomic::Ordering::Relaxed))
        {
            break Some(RunError::Interrupted { time: sim.time });
        }
        // Towards the next probe, frame or the end, landing on it: on the CPU one step at a
        // time, on the device in batches, the state read back once.
        let mut next_event = next_probe.min(end_time);
        if frame_interval > 0.0 {
            next_event = next_event.min(next_frame);
        }
        let chunk = if on_device { DEVICE_BATCH } else { 1 };
        let steps_left = (max_steps - sim.steps).min(chunk);
        let reached = match world.advance_to(next_event, steps_left) {
            Ok(reached) => reached,
            Err(e) => {
                let sim = world.simulation();
                break Some(match e {
                    WorldError::Simulation { error, .. } => RunError::Simulation {
                        time: sim.time,
                        step: sim.steps,
                        error,
                    },
                    other => RunError::Gpu(other.to_string()),
                });
            }
        };
        let sim = world.simulation_mut();
        let due = |t: f64, now: f64| (reached && t <= next_event) || now >= t - eps;
        dt_range = (dt_range.0.min(sim.dt), dt_range.1.max(sim.dt));
        if sim.escaped > escaped_reported {
            observer.note(&format!(
                "note: {} material particle(s) left the domain through a face without a wall by t = {:.6} s and were removed ({} in all)",
                sim.escaped - escaped_reported,
                sim.time,
                sim.escaped
            ));
            escaped_reported = sim.escaped;
        }
        if due(next_probe, sim.time) {
            sample(sim, &mut rows);
            sample_bodies(sim, &mut body_rows);
            next_probe = next_after(sim.time, probe_interval);
        }
        if frame_interval > 0.0 && due(next_frame, sim.time) {
            write_frame(sim, &mut frames)?;
            write_probes(&out.join("probes.csv"), &probe_names, &rows)?;
            if !body_names.is_empty() {
                write_bodies(&out.join("bodies.csv"), &body_names, &body_rows)?;
            }
            next_frame = next_after(sim.time, frame_interval);
        }
        finished = due(end_time, sim.time);
        // Asked every step: the view lengthens its interval, or ends (None).
        if let Some(interval) = observer.view_interval().filter(|_| !on_device)
            && (stepping || last_view.is_none_or(|t| t.elapsed().as_secs_f64() >= interval))
        {
            stepping = observer.view(frame_of(&sim.particles, sim.time)) == ViewReply::Step;
            last_view = Some(Instant::now());
        }
        let since = last_report.elapsed().as_secs_f64();
        if since > 0.5 {
            steps_per_second = (sim.steps - steps_at_report) as f64 / since;
            steps_at_report = sim.steps;
            last_report = Instant::now();
            observer.progress(sim.time, end_time, steps_per_second, sim.dt);
        }
    };
    let backend_gpu = on_device;
    let mut sim = world.into_simulation();
    // After a failed step the state is not worth a frame or a checkpoint; after an interruption
    // it is, so that the run can be resumed from where it stopped.
    let healthy = !matches!(failure, Some(RunError::Simulation { .. }));
    if healthy && rows.last().is_none_or(|(t, _)| *t < sim.time) {
        sample(&mut sim, &mut rows);
    }
    if healthy && body_rows.last().is_none_or(|(t, _)| *t < sim.time) {
        sample_bodies(&sim, &mut body_rows);
    }
    if healthy && frames.last().is_none_or(|(t, _)| *t < sim.time) {
        write_frame(&mut sim, &mut frames)?;
    }
    write_probes(&out.join("probes.csv"), &probe_names, &rows)?;
    if !body_names.is_empty() {
        write_bodies(&out.join("bodies.csv"), &body_names, &body_rows)?;
    }
    let wall_seconds = started.elapsed().as_secs_f64();
    let final_probes: Vec<(String, f64)> = rows
        .last()
        .map(|(_, v)| probe_names.iter().cloned().zip(v.iter().copied()).collect())
        .unwrap_or_default();
    let status = match &failure {
        None => "finished".to_string(),
        Some(e @ RunError::Interrupted { .. }) => format!("stopped: {e}"),
        Some(e) => format!("failed: {e}"),
    };
    let final_name = match &failure {
        None => "final.csv",
        Some(RunError::Interrupted { .. }) => "interrupted_state.csv",
        Some(_) => "failed_state.csv",
    };
    write_particles(&out.join(final_name), &sim.particles)?;
    let report = json!({
        "version": env!("CARGO_PKG_VERSION"),
        "scene": scene,
        "status": status,
        "particles": counts.iter().cloned().collect::<std::collections::BTreeMap<_, _>>(),
        "steps": sim.steps,
        "time": sim.time,
        "dt_min": if dt_range.0.is_finite() { dt_range.0 } else { 0.0 },
        "dt_max": dt_range.1,
        "wall_collisions": sim.wall_collisions,
        "escaped_particles": sim.escaped,
        "backend": if backend_gpu { format!("gpu {:?}", scene.simulation.precision) } else { "cpu".to_string() },
        "neighbour_list_builds": sim.neighbours().builds(),
        "smoothing_length": sim.physics.kernel.smoothing_length(),
        "wall_layers": setup.wall_layers,
        "wave_speed": sim.wave_speed(),
        "threads": rayon::current_num_threads(),
        "wall_seconds": wall_seconds,
        "final_probes": final_probes.iter().cloned().collect::<std::collections::BTreeMap<_, _>>(),
    });
    write_json(&out.join("run.json"), &report)?;
    if let Some(e) = failure {
        return Err(e);
    }
    Ok(RunSummary {
        name,
        steps: sim.steps,
        time: sim.time,
        wall_seconds,
        counts,
        dt_range,
        final_probes,
        wall_collisions: sim.wall_collisions,
        escaped: sim.escaped,
    })
}

/// Probe rows of an earlier run up to time `until`.
fn read_probe_rows(path: &Path, until: f64) -> Vec<(f64, Vec<f64>)> {
    let Ok(text) = std::fs::read_to_string(path) else {
        return Vec::new();
    };
    text.lines()
        .skip(1)
        .filter_map(|line| {
            let mut values = line
                .split(',')
                .map(|v| v.trim().parse::<f64>().unwrap_or(f64::NAN));
            let t = values.next()?;
            (t <= until * (1.0 + 1e-12)).then(|| (t, values.collect()))
        })
        .collect()
}

/// Rows of an earlier `bodies.csv` (`bodies` bodies per time) up to time `until`, each row the
/// values of all bodies at one time.
fn read_body_rows(path: &Path, bodies: usize, until: f64) -> Vec<(f64, Vec<f64>)> {
    let Ok(text) = std::fs::read_to_string(path) else {
        return Vec::new();
    };
    let mut rows: Vec<(f64, Vec<f64>)> = Vec::new();
    for line in text.lines().skip(1) {
        let mut fields = line.split(',');
        let Some(t) = fields.next().and_then(|v| v.trim().parse::<f64>().ok()) else {
            continue;
        };
        if t > until * (1.0 + 1e-12) {
            break;
        }
        let values = fields
            .skip(1)
            .map(|v| v.trim().parse::<f64>().unwrap_or(f64::NAN));
        match rows.last_mut() {
            Some((last, row)) if *last == t && row.len() < bodies * BODY_COLUMNS.len() => {
                row.extend(values)
            }
            _ => rows.push((t, values.collect())),
        }
    }
    rows
}

/// Frames listed in an earlier `.pvd` up to time `until`.
fn read_pvd_frames(path: &Path, until: f64) -> Vec<(f64, String)> {
    let Ok(text) = std::fs::read_to_string(path) else {
        return Vec::new();
    };
    let attr = |line: &str, name: &str| -> Option<String> {
        let start = line.find(&format!("{name}=\""))? + name.len() + 2;
        let end = start + line[start..].find('"')?;
        Some(line[start..end].to_string())
    };
    text.lines()
        .filter_map(|l| {
            let t: f64 = attr(l, "timestep")?.parse().ok()?;
            let file = attr(l, "file")?;
            (t <= until * (1.0 + 1e-12)).then_some((t, file))
        })
        .collect()
}

fn write_json(path: &Path, value: &serde_json::Value) -> std::io::Result<()> {
    write_atomic(path, |w| {
        serde_json::to_writer_pretty(&mut *w, value).map_err(std::io::Error::other)?;
        writeln!(w)
    })
}
