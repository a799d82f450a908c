//! `tisphi check`: validates a scene and says what it would build and cost (particles by kind
//! and body, smoothing length, wave speed, the first time step, steps to the end time, memory,
//! and the wall time from a short calibration run), without writing anything. A scene error
//! names the line of the file and the key.

use std::path::Path;
use std::time::Instant;
use tisphi::particles::Kind;
use tisphi::scenes::schema::SurfaceSection;
use tisphi::scenes::{BlockFill, Scene, SceneError, build, load_scene};

/// The segments of a key as errors name it: `bodies[1].radius` -> `bodies`, `1`, `radius`.
fn segments(key: &str) -> Vec<String> {
    key.replace('[', ".")
        .replace(']', "")
        .split('.')
        .filter(|s| !s.is_empty())
        .map(str::to_string)
        .collect()
}

/// The 1-based line of `text` where the key `key` (or the deepest table of it) is written.
pub fn line_of(text: &str, key: &str) -> Option<usize> {
    let want = segments(key);
    if want.is_empty() {
        return None;
    }
    let mut table: Vec<String> = Vec::new();
    let mut arrays: std::collections::BTreeMap<String, usize> = Default::default();
    let mut best: Option<(usize, usize)> = None;
    for (n, raw) in text.lines().enumerate() {
        let line = raw.split('#').next().unwrap_or("").trim();
        let path: Vec<String> =
            if let Some(name) = line.strip_prefix("[[").and_then(|l| l.strip_suffix("]]")) {
                let name = name.trim().to_string();
                let k = arrays
                    .entry(name.clone())
                    .and_modify(|k| *k += 1)
                    .or_insert(0);
                table = segments(&name);
                table.push(k.to_string());
                table.clone()
            } else if let Some(name) = line.strip_prefix('[').and_then(|l| l.strip_suffix(']')) {
                table = segments(name.trim());
                table.clone()
            } else if let Some((k, _)) = line.split_once('=') {
                let mut p = table.clone();
                p.extend(segments(k.trim().trim_matches('"')));
                p
            } else {
                continue;
            };
        let common = path.iter().zip(&want).take_while(|(a, b)| a == b).count();
        if common == want.len() && path.len() == want.len() {
            return Some(n + 1);
        }
        if common == path.len() && best.is_none_or(|(c, _)| common > c) {
            best = Some((common, n + 1));
        }
    }
    best.map(|(_, n)| n)
}

/// An error of the scene file `path`, with the line of its key where it has one.
pub fn describe(path: &Path, e: &SceneError) -> String {
    let line = std::fs::read_to_string(path)
        .ok()
        .and_then(|t| line_of(&t, &e.key));
    match line {
        Some(n) => format!("error in scene {}, line {n}: {e}", path.display()),
        None => format!("error in scene {}: {e}", path.display()),
    }
}

/// Loads and validates a scene for `run` and `check` (a spacing too fine for the machine's
/// memory included), the error with its line.
pub fn load(path: &Path, set: &[String]) -> Result<Scene, String> {
    load_scene(path, set).map_err(|e| describe(path, &e))
}

/// Resident memory of this process, bytes (Linux).
fn resident() -> Option<u64> {
    let statm = std::fs::read_to_string("/proc/self/statm").ok()?;
    let pages: u64 = statm.split_whitespace().nth(1)?.parse().ok()?;
    Some(pages * 4096)
}

fn duration(seconds: f64) -> String {
    if seconds < 120.0 {
        format!("{seconds:.1} s")
    } else if seconds < 7200.0 {
        format!("{:.1} min", seconds / 60.0)
    } else {
        format!("{:.1} h", seconds / 3600.0)
    }
}

/// Builds the scene, times `calibration` seconds of its first steps (at least five steps) and
/// estimates the whole run: the report, line by line. A settling stage is described, not run.
pub fn estimate(scene: &Scene, calibration: f64) -> Result<Vec<String>, String> {
    match scene.simulation.dimension {
        2 => estimate_dim::<2>(scene, calibration),
        _ => estimate_dim::<3>(scene, calibration),
    }
}

fn estimate_dim<const D: usize>(scene: &Scene, calibration: f64) -> Result<Vec<String>, String> {
    let before = resident();
    let setup = build::<D>(scene);
    let mut sim = setup.simulation;
    let s = &scene.simulation;
    let mut lines = vec![format!(
        "{}D{}, spacing {} m, smoothing length h = {:.4e} m ({} x spacing), {:?} kernel, {:?}",
        s.dimension,
        if s.dimension == 2 {
            " plane strain"
        } else {
            ""
        },
        s.spacing,
        s.smoothing_ratio * s.spacing,
        s.smoothing_ratio,
        s.kernel,
        s.integrator
    )];
    let (counts, bodies, wave, dt) = summary(&sim);
    lines.push(format!(
        "particles: {} ({})",
        counts.iter().map(|c| c.1).sum::<usize>(),
        counts
            .iter()
            .map(|(k, n)| format!("{n} {k}"))
            .collect::<Vec<_>>()
            .join(", ")
    ));
    lines.extend(blocks(scene, &setup.blocks));
    for (i, c) in scene.cuts.iter().enumerate() {
        lines.push(format!("  cut {i}: {:?}, left empty", c.shape));
    }
    for (name, n, mass) in &bodies {
        lines.push(format!("  body `{name}`: {n} particles, {mass}"));
    }
    lines.push(format!(
        "wave speed {wave:.4} m/s; first time step {dt:.4e} s ({:?}, CFL {})",
        s.time_step, s.cfl
    ));
    lines.extend(start(scene, dt));
    let steps = (s.end_time / dt).ceil();
    lines.push(format!(
        "end time {} s: about {steps:.0} steps at the first time step{}",
        s.end_time,
        s.max_steps
            .map(|m| format!(" (max_steps {m})"))
            .unwrap_or_default()
    ));
    let steps = s.max_steps.map_or(steps, |m| steps.min(m as f64));
    let (timed, per_step) = calibrate(&mut sim, calibration)?;
    if let (Some(a), Some(b)) = (before, resident()) {
        lines.push(format!(
            "memory: {:.1} MiB ({:.0} bytes per particle)",
            b.saturating_sub(a) as f64 / (1u64 << 20) as f64,
            b.saturating_sub(a) as f64 / sim.particles.len() as f64
        ));
    }
    let wall = per_step * steps;
    lines.push(format!(
        "calibration: {timed} steps in {:.2} s ({:.3} ms per step on {} threads) -> expected wall time {}",
        per_step * timed as f64,
        1e3 * per_step,
        rayon::current_num_threads(),
        duration(wall)
    ));
    Ok(lines)
}

/// A line for each block (layer): its material and particles, its top and its initial stress.
fn blocks(scene: &Scene, fills: &[BlockFill]) -> Vec<String> {
    scene
        .blocks
        .iter()
        .zip(fills)
        .enumerate()
        .map(|(i, (b, f))| {
            let top = match &b.surface {
                None => "box top".to_string(),
                Some(SurfaceSection::Plane { .. }) => "plane".to_string(),
                Some(SurfaceSection::Profile { points }) => format!("profile of {} points", points.len()),
                Some(SurfaceSection::HeightMap { file, .. }) => format!("height map {file}"),
            };
            format!(
                "  block {i} `{}`: {} particles, top: {top}, y = {:.4}..{:.4} m; initial stress {:?}",
                b.material, f.particles, f.top.0, f.top.1, b.initial_stress
            )
        })
        .collect()
}

/// What the run starts from: the built state, a saved one, or a settling stage (not run here).
fn start(scene: &Scene, dt: f64) -> Option<String> {
    if let Some(file) = &scene.simulation.start_from {
        return Some(format!("starts from the saved state {file}"));
    }
    let st = scene.settling.settings(&scene.blocks)?;
    Some(format!(
        "settling stage first: gravity {}, damping {} x critical, until the kinetic energy is under {:.0e} of the potential energy, at most {} s (up to about {:.0} steps at the first time step); saved as settled.bin",
        if st.ramp > 0.0 {
            format!("ramped over {} s", st.ramp)
        } else {
            "whole from the start (the ground starts under its weight)".into()
        },
        st.damping,
        st.kinetic_fraction,
        st.max_time,
        (st.max_time / dt).ceil()
    ))
}

/// Steps taken and seconds per step over `seconds` of steps (at least five), after two untimed.
fn calibrate<const D: usize>(
    sim: &mut tisphi::simulation::Simulation<D>,
    seconds: f64,
) -> Result<(u64, f64), String> {
    let step = |sim: &mut tisphi::simulation::Simulation<D>| {
        sim.step()
            .map_err(|e| format!("the calibration steps failed: {e}"))
    };
    step(sim)?;
    step(sim)?;
    let start = Instant::now();
    let mut timed = 0u64;
    while timed < 5 || (start.elapsed().as_secs_f64() < seconds && timed < 2000) {
        step(sim)?;
        timed += 1;
    }
    Ok((timed, start.elapsed().as_secs_f64() / timed as f64))
}

type Summary = (Vec<(String, usize)>, Vec<(String, usize, String)>, f64, f64);

fn summary<const D: usize>(sim: &tisphi::simulation::Simulation<D>) -> Summary {
    let counts = [Kind::Soil, Kind::Water, Kind::Wall, Kind::Rigid]
        .iter()
        .map(|k| {
            (
                format!("{k:?}").to_lowercase(),
                sim.particles.kind.iter().filter(|x| *x == k).count(),
            )
        })
        .filter(|(_, n)| *n > 0)
        .collect();
    let bodies = sim
        .bodies
        .iter()
        .map(|b| {
            (
                b.name.clone(),
                b.members().len(),
                format!("mass {:.4e} kg{}", b.mass, if D == 2 { "/m" } else { "" }),
            )
        })
        .collect();
    (counts, bodies, sim.wave_speed(), sim.stable_time_step())
}
