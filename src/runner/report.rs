//! What a run leaves when it ends: the particles' final (or failed, or interrupted) state, and
//! `run.json` with the scene, the status and the run's figures.

use super::{RunError, RunSummary};
use crate::output::csv::write_particles;
use crate::output::write_atomic;
use crate::particles::Kind;
use crate::scenes::Scene;
use crate::simulation::Simulation;
use serde_json::json;
use std::path::Path;

/// What the report tells besides the simulation's own state.
pub struct RunFacts {
    /// Scene name.
    pub name: String,
    /// Particle counts by kind name, at the start.
    pub counts: Vec<(String, usize)>,
    /// Smallest and largest time step, s.
    pub dt_range: (f64, f64),
    /// Final probe values by name.
    pub final_probes: Vec<(String, f64)>,
    /// The share of the material awake at each probe time (runs with `[sleep]`).
    pub awake: Vec<(f64, f64)>,
    /// What the sleep check found (`[sleep] check`), once its window has passed.
    pub sleep_check: Option<serde_json::Value>,
    /// Whether the steps ran on the device.
    pub on_device: bool,
    /// Where the state at t = 0 came from: built, a saved state, or settled (with its figures).
    pub start: serde_json::Value,
    /// Layers of wall particles.
    pub wall_layers: usize,
    /// Wall-clock seconds.
    pub wall_seconds: f64,
}

/// The particle counts of `sim` by kind name, the kinds present only.
pub fn counts<const D: usize>(sim: &Simulation<D>) -> Vec<(String, usize)> {
    [Kind::Soil, Kind::Water, Kind::Wall, Kind::Rigid]
        .iter()
        .map(|k| (k.name().to_string(), sim.particles.count(*k)))
        .filter(|(_, c)| *c > 0)
        .collect()
}

/// Writes the particles (`final.csv`, or `interrupted_state.csv` or `failed_state.csv`) and
/// `run.json` into `out`, and returns the summary or the run's failure.
pub fn finish<const D: usize>(
    out: &Path,
    scene: &Scene,
    sim: &Simulation<D>,
    facts: RunFacts,
    failure: Option<RunError>,
) -> Result<RunSummary, RunError> {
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
    write_json(
        &out.join("run.json"),
        &run_json(scene, sim, &facts, &status),
    )?;
    if let Some(e) = failure {
        return Err(e);
    }
    Ok(RunSummary {
        name: facts.name,
        steps: sim.steps,
        time: sim.time,
        wall_seconds: facts.wall_seconds,
        counts: facts.counts,
        dt_range: facts.dt_range,
        final_probes: facts.final_probes,
        wall_collisions: sim.wall_collisions,
        escaped: sim.escaped,
    })
}

/// The content of `run.json`.
fn run_json<const D: usize>(
    scene: &Scene,
    sim: &Simulation<D>,
    facts: &RunFacts,
    status: &str,
) -> serde_json::Value {
    let (dt_min, dt_max) = facts.dt_range;
    json!({
        "version": env!("CARGO_PKG_VERSION"),
        "scene": scene,
        "status": status,
        "particles": facts.counts.iter().cloned().collect::<std::collections::BTreeMap<_, _>>(),
        "steps": sim.steps,
        "time": sim.time,
        "dt_min": if dt_min.is_finite() { dt_min } else { 0.0 },
        "dt_max": dt_max,
        "wall_collisions": sim.wall_collisions,
        "escaped_particles": sim.escaped,
        "backend": if facts.on_device {
            format!("gpu {:?}", scene.simulation.precision)
        } else {
            "cpu".to_string()
        },
        "neighbour_list_builds": sim.neighbours().builds(),
        "smoothing_length": sim.physics.kernel.smoothing_length(),
        "wall_layers": facts.wall_layers,
        "wave_speed": sim.wave_speed(),
        "threads": rayon::current_num_threads(),
        "wall_seconds": facts.wall_seconds,
        "final_probes": facts.final_probes.iter().cloned().collect::<std::collections::BTreeMap<_, _>>(),
        "sleep": sleep_json(facts),
        "start": facts.start,
    })
}

/// What `run.json` says of sleeping: null without `[sleep]`; else the share of the material
/// awake over time (`[time, share]` at each probe time of this invocation) and its mean, and
/// the sleep check's comparison if the scene asked for one.
fn sleep_json(facts: &RunFacts) -> serde_json::Value {
    if facts.awake.is_empty() {
        return serde_json::Value::Null;
    }
    let mean = facts.awake.iter().map(|(_, s)| s).sum::<f64>() / facts.awake.len() as f64;
    json!({
        "mean_awake_share": mean,
        "awake_share": facts.awake.iter().map(|&(t, s)| [t, s]).collect::<Vec<_>>(),
        "check": facts.sleep_check,
    })
}

fn write_json(path: &Path, value: &serde_json::Value) -> std::io::Result<()> {
    write_atomic(path, |w| {
        serde_json::to_writer_pretty(&mut *w, value).map_err(std::io::Error::other)?;
        writeln!(w)
    })
}
