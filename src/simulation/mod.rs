//! The simulation: particles, their physics, and the time loop that composes neighbour search,
//! wall extrapolation, the right-hand side, the integrator and the stabilisation passes.
//!
//! One step is the list of passes [`STEP`] ([`passes`]): reorder by cell, the periodic stress
//! regularisation and density re-initialisation, the time step, the integrator's stage table
//! (each rate evaluation bringing the neighbour list up to date, extrapolating the wall values
//! and evaluating every material, each update followed by the return mapping and the equation of
//! state), the rigid bodies, the wall backstop and the check that every particle is finite.

mod errors;
mod passes;
pub mod rates;
pub mod settling;
pub mod sleep;
mod snapshot;

pub use errors::{StepError, check_finite};
pub use passes::{BackendKind, Buffer, Execution, Pass, STEP, StepBackend, refusal, run_step};
pub use snapshot::Snapshot;

use crate::boundaries::collision::WallBox;
use crate::boundaries::extrapolation::{WallBuffer, WallSetting};
use crate::boundaries::stress_gradient::StressGradients;
use crate::boundaries::{FaceConditions, WallExtrapolation};
use crate::dynamics::equations::ArtificialViscosity;
use crate::dynamics::{DensityDiffusion, PairInputs};
use crate::integrators::time_step::{
    StepSignals, TimeStepKind, adaptive_time_step, fixed_time_step,
};
use crate::integrators::{IntegratorBuffers, IntegratorKind, VerletMemory};
use crate::kernel::Kernel;
use crate::materials::Material;
use crate::materials::soil::SoilDensity;
use crate::math::{Tensor, Vector};
use crate::neighbour::{CellGrid, NeighbourList, ReorderPolicy};
use crate::particles::{Kind, Particles, PermuteScratch};
use crate::rigid::RigidBody;
use crate::stabilisation::Regularisation;
use errors::left_domain;

/// Physical and numerical parameters of a run.
#[derive(Clone, Debug)]
pub struct Physics<const D: usize> {
    /// Smoothing kernel.
    pub kernel: Kernel,
    /// Initial particle spacing, m.
    pub spacing: f64,
    /// Materials, indexed by `Particles::material`.
    pub materials: Vec<Material>,
    /// Body force per unit mass, m/s^2.
    pub gravity: Vector<D>,
    /// Monaghan artificial viscosity, if enabled.
    pub artificial_viscosity: Option<ArtificialViscosity>,
    /// Non-dimensional damping coefficient `xi` (Nguyen et al. 2017), if enabled.
    pub damping: Option<f64>,
    /// XSPH coefficient, if enabled.
    pub xsph: Option<f64>,
    /// delta-SPH density diffusion of water, if enabled.
    pub density_diffusion: Option<DensityDiffusion>,
    /// Stress regularisation, if enabled.
    pub regularisation: Option<Regularisation>,
    /// What sets the soil density.
    pub soil_density: SoilDensity,
    /// Tangential condition of each wall face.
    pub wall_conditions: FaceConditions,
    /// How the wall and body particles' stress follows from the material.
    pub wall_extrapolation: WallExtrapolation,
    /// The wall faces, for the collision backstop.
    pub walls: WallBox<D>,
    /// Time integrator.
    pub integrator: IntegratorKind,
    /// CFL safety factor.
    pub cfl: f64,
    /// Adaptive or fixed time step.
    pub time_step: TimeStepKind,
    /// Reorder particles by cell every this many steps (with [`ReorderPolicy::Every`]).
    pub reorder_every: u64,
    /// When the particles are reordered by cell.
    pub reorder: ReorderPolicy,
    /// Skin of the neighbour list, m: the list is rebuilt once some particle has moved half of
    /// it.
    pub neighbour_skin: f64,
    /// When material at rest sleeps, if it does ([`sleep`]).
    pub sleep: Option<sleep::SleepSettings>,
}

impl<const D: usize> Physics<D> {
    /// What the walls' extrapolation needs to know of these parameters.
    pub fn wall_setting(&self) -> WallSetting<D> {
        WallSetting {
            conditions: self.wall_conditions,
            gravity: self.gravity,
            rest_density: self.materials.first().map_or(1000.0, |m| m.density()),
            water: self.materials.iter().find_map(|m| m.as_water().copied()),
            extrapolation: self.wall_extrapolation,
        }
    }
}

/// A running simulation in `D` dimensions.
pub struct Simulation<const D: usize> {
    /// Parameters.
    pub physics: Physics<D>,
    /// All particles.
    pub particles: Particles<D>,
    /// Simulated time, s.
    pub time: f64,
    /// Steps taken.
    pub steps: u64,
    /// Last time step, s.
    pub dt: f64,
    /// Particles put back onto a wall face by the collision backstop, summed over the steps.
    pub wall_collisions: u64,
    /// Material particles removed after leaving the domain through a face without a wall.
    pub escaped: u64,
    /// Rigid bodies; body `k` owns the particles of kind `Rigid` whose `body` is `k`.
    pub bodies: Vec<RigidBody<D>>,
    /// The region the particles are confined to (that of the cell grid), lower and upper corner.
    pub region: (Vector<D>, Vector<D>),
    grid: CellGrid<D>,
    neighbours: NeighbourList<D>,
    buffers: IntegratorBuffers<D>,
    wall_buffer: WallBuffer<D>,
    /// The material's stress gradients beside the boundaries, for the linear extrapolation.
    stress_gradients: StressGradients<D>,
    /// Indices of the wall and rigid-body particles.
    boundary_indices: Vec<u32>,
    pair_inputs: PairInputs<D>,
    sigma_buffer: Vec<Tensor>,
    rho_buffer: Vec<f64>,
    scratch: PermuteScratch<D>,
    sleep_buffers: sleep::SleepBuffers,
    damping_rates: Vec<f64>,
    wave_speed: f64,
    viscosity: f64,
    /// Maxima of the last step (or of the initial state) that limit the next time step.
    signals: StepSignals,
}

impl<const D: usize> Simulation<D> {
    /// A simulation of `particles` whose motion is confined to `[lower, upper]`.
    pub fn new(
        physics: Physics<D>,
        particles: Particles<D>,
        lower: Vector<D>,
        upper: Vector<D>,
    ) -> Self {
        let neighbours =
            NeighbourList::new(physics.kernel.support_radius(), physics.neighbour_skin)
                .with_clusters(crate::dynamics::lanes::CLUSTERS);
        let grid = CellGrid::new(lower, upper, 0.5 * neighbours.build_radius());
        let h = physics.kernel.smoothing_length();
        let damping_rates = physics
            .materials
            .iter()
            .map(|m| physics.damping.map_or(0.0, |xi| m.damping_rate(xi, h)))
            .collect();
        let wave_speed = physics
            .materials
            .iter()
            .map(|m| m.wave_speed())
            .fold(0.0, f64::max);
        let viscosity = physics
            .materials
            .iter()
            .map(|m| m.viscosity())
            .fold(0.0, f64::max);
        let buffers = IntegratorBuffers::new(particles.len(), &particles.state, physics.integrator);
        let signals = StepSignals::default();
        Simulation {
            physics,
            particles,
            time: 0.0,
            steps: 0,
            dt: 0.0,
            wall_collisions: 0,
            escaped: 0,
            bodies: Vec::new(),
            region: (lower, upper),
            grid,
            neighbours,
            buffers,
            wall_buffer: WallBuffer::default(),
            stress_gradients: StressGradients::default(),
            boundary_indices: Vec::new(),
            pair_inputs: PairInputs::default(),
            sigma_buffer: Vec::new(),
            rho_buffer: Vec::new(),
            scratch: PermuteScratch::default(),
            sleep_buffers: sleep::SleepBuffers::default(),
            signals,
            damping_rates,
            wave_speed,
            viscosity,
        }
    }

    /// Everything a run needs to continue: clock, particles, step signals, the Verlet scheme's
    /// previous state and the positions the neighbour list was built on, so that a run resumed
    /// from it rebuilds the same list and continues bit-identically.
    pub fn snapshot(&self) -> Snapshot<D> {
        let verlet = self.verlet_memory();
        Snapshot {
            time: self.time,
            steps: self.steps,
            dt: self.dt,
            particles: self.particles.clone(),
            signals: self.signals,
            wall_collisions: self.wall_collisions,
            verlet,
            bodies: self.bodies.iter().map(|b| b.state).collect(),
            neighbour_list_positions: self.neighbours.built_on().map(<[_]>::to_vec),
        }
    }

    /// Replaces the particles, the clock, the step signals and the integrator's memory by those of
    /// a snapshot; where this simulation does not sleep, the snapshot's sleeping material wakes.
    pub fn restore(&mut self, snapshot: Snapshot<D>) {
        let Snapshot {
            time,
            steps,
            dt,
            particles,
            signals,
            wall_collisions,
            verlet,
            bodies,
            neighbour_list_positions,
        } = snapshot;
        self.buffers =
            IntegratorBuffers::new(particles.len(), &particles.state, self.physics.integrator);
        self.particles = particles;
        if self.physics.sleep.is_none() {
            // A sleeping run continued without sleeping: no pass would wake what slept.
            self.particles.asleep.fill(false);
            self.particles.quiet_for.fill(0.0);
        }
        if let Some(memory) = verlet {
            self.set_verlet_memory(memory);
        }
        self.neighbours.invalidate();
        // The list of the snapshot's run, rebuilt on the positions it was built on (a list
        // that cannot be, which a valid snapshot never asks, is rebuilt at the next step).
        if let Some(x) = neighbour_list_positions
            && x.len() == self.particles.len()
            && self.grid.build(&x).is_ok()
        {
            self.neighbours.build(&self.grid, &x, &self.particles.kind);
        }
        self.time = time;
        self.steps = steps;
        self.dt = dt;
        self.signals = signals;
        self.wall_collisions = wall_collisions;
        for (body, state) in self.bodies.iter_mut().zip(bodies) {
            body.state = state;
        }
        self.index_boundaries();
    }

    /// What the Verlet scheme remembers of the previous step (`None` for another integrator).
    pub fn verlet_memory(&self) -> Option<VerletMemory<D>> {
        (self.physics.integrator == IntegratorKind::Verlet).then(|| VerletMemory {
            steps: self.buffers.verlet_steps,
            v: self.buffers.base.v.clone(),
            rho: self.buffers.base.rho.clone(),
            sigma: self.buffers.base.sigma.clone(),
        })
    }

    /// Sets what the Verlet scheme remembers (ignored for another integrator, or for memory of
    /// another number of particles, after which the scheme starts with an Euler step).
    pub fn set_verlet_memory(&mut self, memory: VerletMemory<D>) {
        if self.physics.integrator == IntegratorKind::Verlet
            && memory.v.len() == self.particles.len()
        {
            if self.buffers.base.len() != self.particles.len() {
                self.buffers = IntegratorBuffers::new(
                    self.particles.len(),
                    &self.particles.state,
                    self.physics.integrator,
                );
            }
            self.buffers.verlet_steps = memory.steps;
            self.buffers.base.v = memory.v;
            self.buffers.base.rho = memory.rho;
            self.buffers.base.sigma = memory.sigma;
        }
    }

    /// Adds rigid bodies whose particles are already among the particles (kind `Rigid`,
    /// `body` the body's index).
    pub fn set_bodies(&mut self, bodies: Vec<RigidBody<D>>) {
        self.bodies = bodies;
        self.index_boundaries();
    }

    /// After the particles were renumbered or replaced (here, or by a backend that ran the
    /// steps elsewhere and read them back): finds the boundary particles and each body's
    /// particles at their current indices, and forgets the walls' values kept beside sleeping
    /// material and the pair inputs kept (they are kept by index).
    pub(crate) fn index_boundaries(&mut self) {
        self.wall_buffer.invalidate();
        self.pair_inputs.invalidate();
        let p = &self.particles;
        self.boundary_indices.clear();
        self.boundary_indices
            .extend((0..p.len() as u32).filter(|&i| !p.kind[i as usize].is_material()));
        for (i, kind) in p.kind.iter().enumerate() {
            if *kind == Kind::Rigid {
                self.bodies[p.body[i] as usize].set_member(p.id[i], i);
            }
        }
    }

    /// Sets the maxima of the last step that limit the next time step (a backend that ran the
    /// step elsewhere reports them).
    pub fn set_signals(&mut self, approach: f64, acceleration: f64) {
        self.signals = StepSignals {
            approach,
            acceleration,
        };
    }

    /// The viscous damping rate of each material, 1/s (zero where there is none).
    pub fn damping_rates(&self) -> &[f64] {
        &self.damping_rates
    }

    /// The fastest wave speed of the materials at rest, m/s.
    pub fn wave_speed(&self) -> f64 {
        self.wave_speed
    }

    /// The largest kinematic viscosity of the materials (0 if none), m^2/s, which limits the
    /// time step.
    pub fn viscosity(&self) -> f64 {
        self.viscosity
    }

    /// The time step of the next step: adaptive on the state of the last step, or fixed.
    pub fn stable_time_step(&self) -> f64 {
        let h = self.physics.kernel.smoothing_length();
        match self.physics.time_step {
            TimeStepKind::Adaptive => adaptive_time_step(
                self.physics.cfl,
                h,
                self.wave_speed,
                &self.signals,
                self.viscosity,
            ),
            TimeStepKind::Fixed => fixed_time_step(self.physics.cfl, h, self.wave_speed),
        }
    }

    /// The cell grid as last built: by a rebuild of the neighbour list or by
    /// [`Simulation::rebuild_grid`] (which point queries such as probes call first).
    pub fn grid(&self) -> &CellGrid<D> {
        &self.grid
    }

    /// The neighbour list of the latest force evaluation.
    pub fn neighbours(&self) -> &NeighbourList<D> {
        &self.neighbours
    }

    /// Brings the neighbour list up to date with the current positions (rebuilding the grid
    /// and the list only if some particle has moved more than half the skin).
    pub fn refresh_neighbours(&mut self) -> Result<(), StepError> {
        let particles = &self.particles;
        self.neighbours
            .update(&mut self.grid, &particles.state.x, &particles.kind)
            .map(|_| ())
            .map_err(|e| left_domain(particles, e.index))
    }

    /// Rebuilds the cell list on the current positions.
    pub fn rebuild_grid(&mut self) -> Result<(), StepError> {
        let particles = &self.particles;
        self.grid
            .build(&particles.state.x)
            .map_err(|e| left_domain(particles, e.index))
    }

    /// Advances by one CFL-limited step: the passes of [`STEP`] in order ([`run_step`]).
    pub fn step(&mut self) -> Result<(), StepError> {
        self.step_at_most(f64::INFINITY)
    }

    /// Advances by one step of the stable length or `max_dt`, whichever is shorter (a caller
    /// landing on a given time shortens the last step).
    pub fn step_at_most(&mut self, max_dt: f64) -> Result<(), StepError> {
        run_step(self, max_dt)
    }
}
