//! A snapshot of a simulation: everything a run needs to continue exactly as if it had not
//! stopped. `crate::output::checkpoint` writes and reads it as a file.

use crate::integrators::VerletMemory;
use crate::integrators::time_step::StepSignals;
use crate::math::Vector;
use crate::particles::Particles;
use crate::rigid::BodyState;

/// The clock, particles and memory of a run.
pub struct Snapshot<const D: usize> {
    /// Simulated time, s.
    pub time: f64,
    /// Steps taken.
    pub steps: u64,
    /// The last time step, s (the sleep pass's settling times and averaged velocities grow by
    /// it at the next step).
    pub dt: f64,
    /// The particles.
    pub particles: Particles<D>,
    /// The step signals at the checkpoint.
    pub signals: StepSignals,
    /// Wall collisions so far.
    pub wall_collisions: u64,
    /// The Verlet scheme's previous state, for a Verlet run.
    pub verlet: Option<VerletMemory<D>>,
    /// The state of each rigid body.
    pub bodies: Vec<BodyState<D>>,
    /// The positions the neighbour list was built on, if it was valid.
    pub neighbour_list_positions: Option<Vec<Vector<D>>>,
}
