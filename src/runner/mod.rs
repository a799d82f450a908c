//! Running a scene end to end on the facade ([`crate::world`]): build (or resume), the time loop
//! on the chosen backend with its progress, and the outputs, split by responsibility:
//! [`schedule`] (when to sample, write a frame and stop), [`recorder`] (probe and body
//! histories, frames and checkpoints) and [`report`] (the final state and `run.json`).

mod recorder;
mod report;
mod schedule;
mod sleep_check;
mod start;

use crate::output::checkpoint::read_checkpoint;
use crate::output::vtk::{Frame, frame_of};
use crate::scenes::{Scene, build};
use crate::simulation::{Simulation, StepError};
use crate::world::{DEVICE_BATCH, WorldError, WorldOf};
use recorder::Recorder;
use schedule::Schedule;
use sleep_check::SleepCheck;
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
    /// The saved state to start from is missing or does not fit the scene.
    Start(String),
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
            RunError::Start(e) => write!(f, "cannot start: {e}"),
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

/// Builds the scene (or resumes it from the checkpoint in the output folder), steps it to its
/// end on the chosen backend while recording, and writes the final state and the report.
fn run_dim<const D: usize>(scene: &Scene, options: &RunOptions) -> Result<RunSummary, RunError> {
    let started = Instant::now();
    let out = &options.out_dir;
    std::fs::create_dir_all(out)?;
    let observer: &dyn RunObserver = options.observer.as_deref().unwrap_or(&Stderr);
    let setup = build::<D>(scene);
    let mut sim = setup.simulation;
    let start = if options.resume {
        start::resumed(out)
    } else {
        start::start(scene, &mut sim, out, observer)?
    };
    let mut recorder = Recorder::new(scene, out, &sim, setup.domain);
    if options.resume {
        resume(out, &mut sim)?;
        recorder.resume(sim.bodies.len(), sim.time);
    }
    let counts = report::counts(&sim);
    if !options.resume {
        recorder.write_frame(&sim)?;
        recorder.sample_probes(&mut sim);
        recorder.sample_bodies(&mut sim);
    }
    let mut schedule = Schedule::new(scene, sim.time);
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
    if on_device && observer.view_interval().is_some() {
        observer.note("note: the live view shows runs on the CPU backend only");
    }
    let mut progress = Progress::new(world.simulation().escaped);
    let mut check = SleepCheck::of(scene, schedule.probe_interval);
    if on_device && check.is_some() {
        observer.note(
            "note: the sleep check's run without sleeping goes on the CPU (f64), from the \
             device's state at the start of its window",
        );
    }
    let failure = step_loop(
        &mut world,
        &mut schedule,
        (&mut recorder, &mut check),
        &mut progress,
        observer,
        options,
    )?;
    let mut sim = world.into_simulation();
    // After a failed step the state is not worth a frame or a checkpoint; after an interruption
    // it is, so that the run can be resumed from where it stopped.
    if !matches!(failure, Some(RunError::Simulation { .. })) {
        recorder.sample_unless_done(&mut sim);
        recorder.frame_unless_done(&sim)?;
    }
    recorder.write_histories()?;
    let facts = report::RunFacts {
        name: scene
            .simulation
            .name
            .clone()
            .unwrap_or_else(|| "scene".into()),
        counts,
        dt_range: progress.dt_range,
        final_probes: recorder.final_probes(),
        awake: recorder.awake.clone(),
        sleep_check: check.and_then(|c| c.result),
        on_device,
        start,
        wall_layers: setup.wall_layers,
        wall_seconds: started.elapsed().as_secs_f64(),
    };
    report::finish(out, scene, &sim, facts, failure)
}

/// Restores `sim` from the checkpoint in `out` (a checkpoint may hold fewer particles than the
/// scene builds: those that had left the domain through an open face).
fn resume<const D: usize>(out: &Path, sim: &mut Simulation<D>) -> Result<(), RunError> {
    let path = out.join("checkpoint.bin");
    let c = read_checkpoint::<D>(&path)
        .map_err(|e| RunError::Resume(format!("{}: {e}", path.display())))?;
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
    Ok(())
}

/// What the run tells its observer as it goes: progress, particles removed, the live view; and
/// the range of the time steps taken.
struct Progress {
    dt_range: (f64, f64),
    last_report: Instant,
    steps_at_report: u64,
    escaped_reported: u64,
    last_view: Option<Instant>,
    stepping: bool,
}

impl Progress {
    fn new(escaped: u64) -> Progress {
        Progress {
            dt_range: (f64::INFINITY, 0.0),
            last_report: Instant::now(),
            steps_at_report: 0,
            escaped_reported: escaped,
            last_view: None,
            stepping: false,
        }
    }

    /// After an advance: the time step's range, a note of particles removed since the last.
    fn advanced<const D: usize>(&mut self, sim: &Simulation<D>, observer: &dyn RunObserver) {
        self.dt_range = (self.dt_range.0.min(sim.dt), self.dt_range.1.max(sim.dt));
        if sim.escaped > self.escaped_reported {
            observer.note(&format!(
                "note: {} material particle(s) left the domain through a face without a wall by t = {:.6} s and were removed ({} in all)",
                sim.escaped - self.escaped_reported,
                sim.time,
                sim.escaped
            ));
            self.escaped_reported = sim.escaped;
        }
    }

    /// The live view's frame when due (asked every step: the view lengthens its interval, or
    /// ends), and the progress about twice a second.
    fn tell<const D: usize>(
        &mut self,
        sim: &Simulation<D>,
        end_time: f64,
        on_device: bool,
        observer: &dyn RunObserver,
    ) {
        if let Some(interval) = observer.view_interval().filter(|_| !on_device)
            && (self.stepping
                || self
                    .last_view
                    .is_none_or(|t| t.elapsed().as_secs_f64() >= interval))
        {
            self.stepping = observer.view(frame_of(&sim.particles, sim.time)) == ViewReply::Step;
            self.last_view = Some(Instant::now());
        }
        let since = self.last_report.elapsed().as_secs_f64();
        if since > 0.5 {
            let steps_per_second = (sim.steps - self.steps_at_report) as f64 / since;
            self.steps_at_report = sim.steps;
            self.last_report = Instant::now();
            observer.progress(sim.time, end_time, steps_per_second, sim.dt);
        }
    }
}

/// Steps `world` to the schedule's end, landing on every probe and frame time and recording
/// there: on the CPU one step at a time, on the device in batches, the state read back once.
/// Returns why the run stopped early, if it did (an output that cannot be written is an error).
fn step_loop<const D: usize>(
    world: &mut WorldOf<D>,
    schedule: &mut Schedule,
    (recorder, check): (&mut Recorder<D>, &mut Option<SleepCheck>),
    progress: &mut Progress,
    observer: &dyn RunObserver,
    options: &RunOptions,
) -> Result<Option<RunError>, RunError> {
    let on_device = world.device().is_some();
    let mut finished = false;
    loop {
        let sim = world.simulation();
        if finished || schedule.over(sim.time, sim.steps) {
            return Ok(None);
        }
        if options
            .stop
            .as_ref()
            .is_some_and(|s| s.load(std::sync::atomic::Ordering::Relaxed))
        {
            return Ok(Some(RunError::Interrupted { time: sim.time }));
        }
        let next_event = schedule.next_event();
        let chunk = if on_device { DEVICE_BATCH } else { 1 };
        let steps_left = (schedule.max_steps - sim.steps).min(chunk);
        let reached = match world.advance_to(next_event, steps_left) {
            Ok(reached) => reached,
            Err(e) => return Ok(Some(stopped(world.simulation(), e))),
        };
        let sim = world.simulation_mut();
        progress.advanced(sim, observer);
        if schedule.due(schedule.next_probe, sim.time, next_event, reached) {
            recorder.sample_probes(sim);
            recorder.sample_bodies(sim);
            schedule.probe_taken(sim.time);
            if let Some(check) = check {
                check.sampled(sim, observer)?;
                let (names, rows) = recorder.bodies();
                check.compare(names, rows, observer);
            }
        }
        if schedule.frame_interval > 0.0
            && schedule.due(schedule.next_frame, sim.time, next_event, reached)
        {
            // The bodies' rows average their loads from row to row: one at every checkpoint,
            // so that a resumed run averages over the same times as the run it continues.
            recorder.sample_bodies_unless_done(sim);
            recorder.write_frame(sim)?;
            recorder.write_histories()?;
            schedule.frame_written(sim.time);
        }
        finished = schedule.due(schedule.end_time, sim.time, next_event, reached);
        progress.tell(sim, schedule.end_time, on_device, observer);
    }
}

/// The run's error for a failed advance of `sim`.
fn stopped<const D: usize>(sim: &Simulation<D>, error: WorldError) -> RunError {
    match error {
        WorldError::Simulation { error, .. } => RunError::Simulation {
            time: sim.time,
            step: sim.steps,
            error,
        },
        other => RunError::Gpu(other.to_string()),
    }
}
