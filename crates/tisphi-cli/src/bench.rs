//! `tisphi bench`: wall-clock cost of the time step of the bundled column-collapse, dam-break
//! and plate-drag scenes at several resolutions and thread counts. Prints, per case, particles,
//! threads, ms per step, particle-steps per second, simulated seconds per wall-clock second and
//! resident memory per particle.

use std::time::Instant;
use tisphi::scenes::{build, parse_scene};

/// What to measure.
#[derive(Clone, Debug)]
pub struct BenchOptions {
    /// Thread counts.
    pub threads: Vec<usize>,
    /// Timed steps per case.
    pub steps: u64,
    /// Include the large cases (2D column at 1M and 10M particles, 3D column at 1M).
    pub large: bool,
    /// Integrator name as in scene files (default: each scene's own).
    pub integrator: Option<String>,
    /// Only the cases whose label contains this text.
    pub filter: Option<String>,
    /// Untimed steps before the timed ones (at least 3). The first steps of a scene run on the
    /// initial lattice, where the neighbour search branches predictably; a few thousand steps
    /// put the material in motion and time a representative step.
    pub warm_up: u64,
    /// `KEY=VALUE` overrides applied to every case's scene.
    pub overrides: Vec<String>,
    /// Time the GPU backend in this precision instead of the CPU.
    pub gpu: Option<tisphi::gpu::Precision>,
}

const COLUMN_2D: &str = include_str!("../../../scenes/column_collapse.toml");
const COLUMN_3D: &str = include_str!("../../../scenes/column_collapse_3d.toml");
const DAMBREAK: &str = include_str!("../../../scenes/dambreak.toml");
const PLATE_DRAG: &str = include_str!("../../../scenes/plate_drag.toml");

/// Resident set size of this process in bytes (Linux), if known.
fn resident_bytes() -> Option<f64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmRSS:"))?;
    let kb: f64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb * 1024.0)
}

/// One measured case.
#[derive(Clone, Debug)]
pub struct BenchResult {
    /// Case label.
    pub case: String,
    /// All particles (soil and walls).
    pub particles: usize,
    /// Threads used.
    pub threads: usize,
    /// Milliseconds per step.
    pub ms_per_step: f64,
    /// Particle-steps per second.
    pub particle_steps_per_second: f64,
    /// Simulated seconds per wall-clock second.
    pub simulated_per_wall_second: f64,
    /// Resident memory growth per particle, bytes.
    pub bytes_per_particle: f64,
}

fn measure(
    case: &str,
    text: &str,
    overrides: &[String],
    threads: usize,
    steps: u64,
    warm_up: u64,
    gpu: Option<tisphi::gpu::Precision>,
) -> Result<BenchResult, String> {
    let scene = parse_scene(text, overrides).map_err(|e| e.to_string())?;
    if let Some(precision) = gpu {
        let (particles, seconds, simulated, bytes) = match scene.simulation.dimension {
            2 => time_device_steps::<2>(&scene, precision, steps, warm_up),
            _ => time_device_steps::<3>(&scene, precision, steps, warm_up),
        }?;
        return Ok(BenchResult {
            case: case.to_string(),
            particles,
            threads: 0,
            ms_per_step: 1e3 * seconds / steps as f64,
            particle_steps_per_second: particles as f64 * steps as f64 / seconds,
            simulated_per_wall_second: simulated / seconds,
            bytes_per_particle: bytes,
        });
    }
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| e.to_string())?;
    pool.install(|| {
        let before = resident_bytes();
        let (particles, seconds, simulated, after) =
            tisphi::parallel::with_active_workers(|| match scene.simulation.dimension {
                2 => time_steps::<2>(&scene, steps, warm_up),
                _ => time_steps::<3>(&scene, steps, warm_up),
            })?;
        let bytes = match (before, after) {
            (Some(b), Some(a)) => (a - b).max(0.0) / particles as f64,
            _ => f64::NAN,
        };
        let ms = 1e3 * seconds / steps as f64;
        Ok(BenchResult {
            case: case.to_string(),
            particles,
            threads,
            ms_per_step: ms,
            particle_steps_per_second: particles as f64 * steps as f64 / seconds,
            simulated_per_wall_second: simulated / seconds,
            bytes_per_particle: bytes,
        })
    })
}

fn time_steps<const D: usize>(
    scene: &tisphi::scenes::Scene,
    steps: u64,
    warm_up: u64,
) -> Result<(usize, f64, f64, Option<f64>), String> {
    let mut sim = build::<D>(scene).simulation;
    let n = sim.particles.len();
    for _ in 0..warm_up.max(3) {
        sim.step().map_err(|e| e.to_string())?;
    }
    let after = resident_bytes();
    let t0 = sim.time;
    let t = Instant::now();
    for _ in 0..steps {
        sim.step().map_err(|e| e.to_string())?;
    }
    let el = t.elapsed().as_secs_f64();
    Ok((n, el, sim.time - t0, after))
}

/// Runs the benchmark table and prints it.
/// As [`time_steps`] on the device: the steps are submitted in one batch and timed to the end of
/// their execution; the memory is that of the device buffers per particle.
fn time_device_steps<const D: usize>(
    scene: &tisphi::scenes::Scene,
    precision: tisphi::gpu::Precision,
    steps: u64,
    warm_up: u64,
) -> Result<(usize, f64, f64, f64), String> {
    use tisphi::gpu::step::GpuSimulation;
    let mut sim = build::<D>(scene).simulation;
    let n = sim.particles.len();
    let gpu = tisphi::gpu::Gpu::new(precision).map_err(|e| e.to_string())?;
    let mut device = GpuSimulation::new(gpu, &sim).map_err(|e| e.to_string())?;
    device
        .advance_steps(warm_up.max(3))
        .map_err(|e| e.to_string())?;
    device.download(&mut sim).map_err(|e| e.to_string())?;
    let t0 = sim.time;
    let t = Instant::now();
    device.advance_steps(steps).map_err(|e| e.to_string())?;
    device.synchronise();
    let el = t.elapsed().as_secs_f64();
    device.download(&mut sim).map_err(|e| e.to_string())?;
    Ok((
        n,
        el,
        sim.time - t0,
        device.device_bytes() as f64 / n as f64,
    ))
}

pub fn run_benchmarks(options: &BenchOptions) -> Result<(), String> {
    let with_spacing = |dx: f64| {
        let mut o = vec![format!("simulation.spacing={dx}")];
        if let Some(i) = &options.integrator {
            o.push(format!("simulation.integrator={i}"));
        }
        o.extend(options.overrides.iter().cloned());
        o
    };
    let mut cases: Vec<(String, &str, Vec<String>, u64)> = Vec::new();
    for dx in [0.004, 0.002, 0.001] {
        cases.push((
            format!("column 2D dx={dx}"),
            COLUMN_2D,
            with_spacing(dx),
            options.steps,
        ));
    }
    for dx in [0.005, 0.0025] {
        cases.push((
            format!("column 3D dx={dx}"),
            COLUMN_3D,
            with_spacing(dx),
            (options.steps / 5).max(3),
        ));
    }
    for (dx, steps) in [
        (0.02, options.steps),
        (0.01, options.steps / 2),
        (0.005, options.steps / 5),
    ] {
        cases.push((
            format!("dambreak 2D dx={dx}"),
            DAMBREAK,
            with_spacing(dx),
            steps.max(3),
        ));
    }
    for (dx, label, steps) in [
        (0.00044, "100k", options.steps / 5),
        (0.00022, "400k", options.steps / 20),
    ] {
        cases.push((
            format!("plate drag 2D dx={dx} ({label})"),
            PLATE_DRAG,
            with_spacing(dx),
            steps.max(3),
        ));
    }
    if options.large {
        let steps = (options.steps / 20).max(3);
        for (label, text, dx) in [
            ("column 2D dx=0.00014 (1M)", COLUMN_2D, 0.00014),
            ("column 2D dx=0.0000443 (10M)", COLUMN_2D, 0.0000443),
            ("column 3D dx=0.001 (1M)", COLUMN_3D, 0.001),
        ] {
            cases.push((label.into(), text, with_spacing(dx), steps));
        }
    }
    println!(
        "{:<28} {:>10} {:>7} {:>11} {:>16} {:>12} {:>12}",
        "case",
        "particles",
        "threads",
        "ms/step",
        "particle-steps/s",
        "sim s/wall s",
        "bytes/part."
    );
    if let Some(f) = &options.filter {
        cases.retain(|c| c.0.contains(f.as_str()));
    }
    let threads = if options.gpu.is_some() {
        vec![0]
    } else {
        options.threads.clone()
    };
    for (case, text, overrides, steps) in &cases {
        for &threads in &threads {
            let r = measure(
                case,
                text,
                overrides,
                threads,
                *steps,
                options.warm_up,
                options.gpu,
            )?;
            println!(
                "{:<28} {:>10} {:>7} {:>11.3} {:>16.3e} {:>12.4} {:>12.0}",
                r.case,
                r.particles,
                r.threads,
                r.ms_per_step,
                r.particle_steps_per_second,
                r.simulated_per_wall_second,
                r.bytes_per_particle
            );
        }
    }
    Ok(())
}
