//! The state a run starts from: the one the scene builds, the material of a saved state
//! (`simulation.start_from`), or the built one brought to rest first (`[settling]`).

use super::schema::Scene;
use crate::output::checkpoint::read_checkpoint;
use crate::simulation::settling::SettlingReport;
use crate::simulation::{Simulation, StepError};
use std::path::Path;

/// Where a run's state came from.
#[derive(Clone, Debug, PartialEq)]
pub enum Start {
    /// As built.
    Built,
    /// The material of the saved state in this file.
    From(String),
    /// Settled from the built state.
    Settled(SettlingReport),
}

/// Why the starting state could not be made.
#[derive(Debug)]
pub enum StartError {
    /// The saved state cannot be read or does not fit the scene.
    StartFrom(String),
    /// A settling step failed.
    Settling(StepError),
}

impl std::fmt::Display for StartError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            StartError::StartFrom(e) => write!(f, "simulation.start_from: {e}"),
            StartError::Settling(e) => write!(f, "the settling stage failed: {e}"),
        }
    }
}

impl std::error::Error for StartError {}

/// Brings `sim`, just built from `scene`, to the state its run starts from.
pub fn prepare<const D: usize>(
    scene: &Scene,
    sim: &mut Simulation<D>,
) -> Result<Start, StartError> {
    if let Some(file) = &scene.simulation.start_from {
        let saved = read_checkpoint::<D>(Path::new(file))
            .map_err(|e| StartError::StartFrom(format!("{file}: {e}")))?;
        sim.start_from(&saved.particles)
            .map_err(|e| StartError::StartFrom(format!("{file} does not fit the scene: {e}")))?;
        return Ok(Start::From(file.clone()));
    }
    match scene.settling.settings(&scene.blocks) {
        None => Ok(Start::Built),
        Some(settings) => sim
            .settle(&settings)
            .map(Start::Settled)
            .map_err(StartError::Settling),
    }
}
