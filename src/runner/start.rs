//! The state a run starts from ([`crate::scenes::initial_state`]), as the run records it: a
//! settled state is saved as `settled.bin` (which `simulation.start_from` takes) with its figures
//! in `settling.json`, which `run.json` repeats, also in a resumed run.

use super::{RunError, RunObserver};
use crate::output::checkpoint::write_checkpoint;
use crate::output::write_atomic;
use crate::scenes::Scene;
use crate::scenes::initial_state::{Start, StartError, prepare};
use crate::simulation::Simulation;
use serde_json::{Value, json};
use std::path::Path;

/// Brings the built `sim` to its starting state, records a settled one in `out` and tells the
/// observer how the settling went; returns what `run.json` says of the start.
pub fn start<const D: usize>(
    scene: &Scene,
    sim: &mut Simulation<D>,
    out: &Path,
    observer: &dyn RunObserver,
) -> Result<Value, RunError> {
    let start = prepare(scene, sim).map_err(|e| match e {
        StartError::Settling(error) => RunError::Simulation {
            time: sim.time,
            step: sim.steps,
            error,
        },
        other => RunError::Start(other.to_string()),
    })?;
    Ok(match start {
        Start::Built => json!("built"),
        Start::From(file) => json!({ "from": file }),
        Start::Settled(r) => {
            let settled = out.join("settled.bin");
            write_checkpoint(&settled, &sim.snapshot())?;
            let figures = json!({
                "settled": r.settled,
                "duration": r.duration,
                "steps": r.steps,
                "residual": r.residual,
                "kinetic_fraction": scene.settling.kinetic_fraction,
                "largest_displacement": r.largest_displacement,
                "reference_energy": r.reference_energy,
                "file": settled.display().to_string(),
            });
            write_atomic(&out.join("settling.json"), |w| {
                serde_json::to_writer_pretty(&mut *w, &figures).map_err(std::io::Error::other)?;
                writeln!(w)
            })?;
            observer.note(&if r.settled {
                format!(
                    "settled in {:.4} s ({} steps): kinetic energy {:.2e} of the reference, largest displacement {:.3e} m; saved to {}",
                    r.duration,
                    r.steps,
                    r.residual,
                    r.largest_displacement,
                    settled.display()
                )
            } else {
                format!(
                    "warning: not settled by settling.max_time = {} s (kinetic energy {:.2e} of the reference, asked {:.0e}); the run starts from there (saved to {})",
                    scene.settling.max_time,
                    r.residual,
                    scene.settling.kinetic_fraction,
                    settled.display()
                )
            });
            json!({ "settling": figures })
        }
    })
}

/// What a resumed run says of its start: the settling of the run it continues, if it settled.
pub fn resumed(out: &Path) -> Value {
    std::fs::read_to_string(out.join("settling.json"))
        .ok()
        .and_then(|t| serde_json::from_str::<Value>(&t).ok())
        .map_or(
            json!("resumed"),
            |figures| json!({ "resumed": true, "settling": figures }),
        )
}
