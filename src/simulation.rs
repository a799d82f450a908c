//! The simulation: particles, their physics, and the time loop that composes neighbour search,
//! wall extrapolation, the right-hand side, the integrator and the stabilisation passes.
//!
//! One step:
//! 1. every `reorder_every` steps, sort the particles by cell so neighbours are near in memory;
//! 2. every `regularisation_every` steps, Shepard-filter the soil stress (Nguyen et al. 2017);
//! 3. time step: adaptive (CFL, force and viscous conditions on the current state) or fixed;
//! 4. the integrator, whose every force evaluation brings the neighbour list up to date
//!    (rebuilding the cell list and the Verlet list once some particle has moved half the skin),
//!    extrapolates the wall values and evaluates the right-hand side of every material, then
//!    returns the soil stress to the yield surface and sets the water stress from its equation
//!    of state;
//! 5. put back any particle that got through a wall face ([`crate::boundaries::collision`]);
//! 6. check that every particle is finite and inside the domain.

use crate::boundaries::WallCondition;
use crate::boundaries::collision::{WallBox, enforce_walls};
use crate::boundaries::extrapolation::{
    BoundaryMotion, WallSetting, WallValues, extrapolate_walls,
};
use crate::dynamics::equations::ArtificialViscosity;
use crate::dynamics::{DensityDiffusion, PairInputs, RatesContext, Terms, material_rates};
use crate::integrators::time_step::{
    StepSignals, TimeStepKind, adaptive_time_step, fixed_time_step,
};
use crate::integrators::{
    CpuStages, IntegratorBuffers, IntegratorKind, RateSlot, VerletMemory, ensure_len, run_stages,
};
use crate::kernel::Kernel;
use crate::materials::Material;
use crate::math::{Tensor, Vector};
use crate::neighbour::{CellGrid, NeighbourList};
use crate::output::checkpoint::Checkpoint;
use crate::particles::{Kind, Particles, PermuteScratch, Rates};
use crate::rigid::RigidBody;
use crate::stabilisation::{
    SoilDensity, densities_from_stress, shepard_density, stress_regularisation,
};
use rayon::prelude::*;
use std::fmt;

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
    /// Stress regularisation period in steps, if enabled.
    pub regularisation_every: Option<u64>,
    /// What sets the soil density.
    pub soil_density: SoilDensity,
    /// Tangential wall condition.
    pub wall_condition: WallCondition,
    /// The wall faces, for the collision backstop.
    pub walls: WallBox<D>,
    /// Time integrator.
    pub integrator: IntegratorKind,
    /// CFL safety factor.
    pub cfl: f64,
    /// Adaptive or fixed time step.
    pub time_step: TimeStepKind,
    /// Reorder particles by cell every this many steps.
    pub reorder_every: u64,
    /// Skin of the neighbour list, m: the list is rebuilt once some particle has moved half of
    /// it.
    pub neighbour_skin: f64,
}

/// Why a step could not be completed.
#[derive(Clone, Debug, PartialEq)]
pub enum StepError {
    /// A particle left the region covered by the neighbour grid.
    LeftDomain {
        /// Particle identity.
        id: u32,
        /// Its kind.
        kind: Kind,
        /// Its position.
        position: Vec<f64>,
    },
    /// A field became NaN or infinite.
    NonFinite {
        /// Particle identity.
        id: u32,
        /// Its kind.
        kind: Kind,
        /// Its position (may itself be non-finite).
        position: Vec<f64>,
        /// Which field.
        field: &'static str,
    },
    /// A density fell to zero or below (finite, but no physical state).
    NonPositiveDensity {
        /// Particle identity.
        id: u32,
        /// Its kind.
        kind: Kind,
        /// Its position.
        position: Vec<f64>,
        /// The density, kg/m^3.
        density: f64,
    },
}

impl fmt::Display for StepError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            StepError::LeftDomain { id, kind, position } => write!(
                f,
                "{} particle {id} left the domain at position {position:?}",
                kind.name()
            ),
            StepError::NonFinite {
                id,
                kind,
                position,
                field,
            } => write!(
                f,
                "field `{field}` of {} particle {id} became non-finite at position {position:?}",
                kind.name()
            ),
            StepError::NonPositiveDensity {
                id,
                kind,
                position,
                density,
            } => write!(
                f,
                "the density of {} particle {id} fell to {density:e} kg/m^3 at position {position:?}",
                kind.name()
            ),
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
    /// Rigid bodies; body `k` owns the particles of kind `Rigid` whose `material` is `k`.
    pub bodies: Vec<RigidBody<D>>,
    grid: CellGrid<D>,
    neighbours: NeighbourList<D>,
    buffers: IntegratorBuffers<D>,
    wall_buffer: Vec<WallValues<D>>,
    /// Indices of the wall and rigid-body particles.
    boundary_indices: Vec<u32>,
    pair_inputs: PairInputs<D>,
    sigma_buffer: Vec<Tensor>,
    rho_buffer: Vec<f64>,
    scratch: PermuteScratch<D>,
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
            NeighbourList::new(physics.kernel.support_radius(), physics.neighbour_skin);
        let grid = CellGrid::new(lower, upper, 0.5 * neighbours.build_radius());
        let h = physics.kernel.smoothing_length();
        let damping_rates = physics
            .materials
            .iter()
            .map(|m| match (m, physics.damping) {
                (Material::Soil(m), Some(xi)) => {
                    xi * (m.youngs_modulus / (m.density * h * h)).sqrt()
                }
                _ => 0.0,
            })
            .collect();
        let wave_speed = physics
            .materials
            .iter()
            .map(|m| m.wave_speed())
            .fold(0.0, f64::max);
        let viscosity = physics
            .materials
            .iter()
            .map(|m| match m {
                Material::Water(w) => w.viscosity,
                Material::Soil(_) => 0.0,
            })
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
            bodies: Vec::new(),
            grid,
            neighbours,
            buffers,
            wall_buffer: Vec::new(),
            boundary_indices: Vec::new(),
            pair_inputs: PairInputs::default(),
            sigma_buffer: Vec::new(),
            rho_buffer: Vec::new(),
            scratch: PermuteScratch::default(),
            signals,
            damping_rates,
            wave_speed,
            viscosity,
        }
    }

    /// Everything a checkpoint keeps: clock, particles, step signals, the Verlet scheme's
    /// previous state and the positions the neighbour list was built on, so that a run resumed
    /// from it rebuilds the same list and continues bit-identically.
    pub fn checkpoint(&self) -> Checkpoint<D> {
        let verlet = (self.physics.integrator == IntegratorKind::Verlet).then(|| VerletMemory {
            steps: self.buffers.verlet_steps,
            v: self.buffers.base.v.clone(),
            rho: self.buffers.base.rho.clone(),
            sigma: self.buffers.base.sigma.clone(),
        });
        Checkpoint {
            time: self.time,
            steps: self.steps,
            particles: self.particles.clone(),
            signals: self.signals,
            wall_collisions: self.wall_collisions,
            verlet,
            bodies: self.bodies.iter().map(|b| b.state).collect(),
            neighbour_list_positions: self.neighbours.built_on().map(<[_]>::to_vec),
        }
    }

    /// Replaces the particles, the clock, the step signals and the integrator's memory by those of
    /// a checkpoint.
    pub fn restore(&mut self, checkpoint: Checkpoint<D>) {
        let Checkpoint {
            time,
            steps,
            particles,
            signals,
            wall_collisions,
            verlet,
            bodies,
            neighbour_list_positions,
        } = checkpoint;
        self.buffers =
            IntegratorBuffers::new(particles.len(), &particles.state, self.physics.integrator);
        if let Some(memory) = verlet
            && self.physics.integrator == IntegratorKind::Verlet
            && memory.v.len() == particles.len()
        {
            self.buffers.verlet_steps = memory.steps;
            self.buffers.base.v = memory.v;
            self.buffers.base.rho = memory.rho;
            self.buffers.base.sigma = memory.sigma;
        }
        self.particles = particles;
        self.neighbours.invalidate();
        // The list of the checkpointed run, rebuilt on the positions it was built on (a list
        // that cannot be, which a valid checkpoint never asks, is rebuilt at the next step).
        if let Some(x) = neighbour_list_positions
            && x.len() == self.particles.len()
            && self.grid.build(&x).is_ok()
        {
            self.neighbours.build(&self.grid, &x, &self.particles.kind);
        }
        self.time = time;
        self.steps = steps;
        self.signals = signals;
        self.wall_collisions = wall_collisions;
        for (body, state) in self.bodies.iter_mut().zip(bodies) {
            body.state = state;
        }
        self.index_boundaries();
    }

    /// Adds rigid bodies whose particles are already among the particles (kind `Rigid`,
    /// `material` the body's index).
    pub fn set_bodies(&mut self, bodies: Vec<RigidBody<D>>) {
        self.bodies = bodies;
        self.index_boundaries();
    }

    /// Finds the boundary particles and each body's particles at their current indices.
    fn index_boundaries(&mut self) {
        let p = &self.particles;
        self.boundary_indices.clear();
        self.boundary_indices
            .extend((0..p.len() as u32).filter(|&i| !p.kind[i as usize].is_material()));
        for (i, kind) in p.kind.iter().enumerate() {
            if *kind == Kind::Rigid {
                self.bodies[p.material[i] as usize].set_member(p.id[i], i);
            }
        }
    }

    /// The fastest wave speed of the materials at rest, m/s.
    pub fn wave_speed(&self) -> f64 {
        self.wave_speed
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

    /// Advances by one CFL-limited step.
    pub fn step(&mut self) -> Result<(), StepError> {
        let every = self.physics.reorder_every.max(1);
        if self.steps.is_multiple_of(every) {
            self.rebuild_grid()?;
            self.particles
                .permute(self.grid.sorted_indices(), &mut self.scratch);
            if self.physics.integrator == IntegratorKind::Verlet {
                Particles::permute_state(
                    &mut self.buffers.base,
                    self.grid.sorted_indices(),
                    &mut self.scratch,
                );
            }
            self.neighbours.invalidate();
            self.index_boundaries();
        }
        if let Some(n) = self.physics.regularisation_every
            && self.steps > 0
            && self.steps.is_multiple_of(n.max(1))
        {
            self.refresh_neighbours()?;
            stress_regularisation(
                &mut self.particles,
                &self.neighbours,
                &self.physics.kernel,
                &mut self.sigma_buffer,
            );
            if self.physics.soil_density.from_stress() {
                densities_from_stress(&mut self.particles, &self.physics.materials);
            }
        }
        if let SoilDensity::Shepard { every } = self.physics.soil_density
            && self.steps > 0
            && self.steps.is_multiple_of(every.max(1))
        {
            self.refresh_neighbours()?;
            shepard_density(
                &mut self.particles,
                &self.neighbours,
                &self.physics.kernel,
                &mut self.rho_buffer,
            );
        }
        let dt = self.stable_time_step();
        ensure_len(
            &mut self.buffers,
            &self.particles.state,
            self.physics.integrator,
        );
        let Simulation {
            physics,
            particles,
            grid,
            neighbours,
            buffers,
            wall_buffer,
            boundary_indices,
            bodies,
            pair_inputs,
            damping_rates,
            ..
        } = self;
        let wall_setting = WallSetting {
            condition: physics.wall_condition,
            gravity: physics.gravity,
            rest_density: physics.materials.first().map_or(1000.0, |m| m.density()),
            water: physics.materials.iter().find_map(|m| match m {
                Material::Water(w) => Some(*w),
                Material::Soil(_) => None,
            }),
        };
        let ctx = RatesContext {
            kernel: &physics.kernel,
            materials: &physics.materials,
            gravity: physics.gravity,
            artificial_viscosity: physics.artificial_viscosity,
            damping: physics.damping.map(|_| damping_rates.as_slice()),
            xsph_epsilon: physics.xsph,
            density_diffusion: physics.density_diffusion,
        };
        let rhs =
            |p: &mut Particles<D>, rates: &mut Rates<D>, terms: Terms| -> Result<(), StepError> {
                neighbours
                    .update(grid, &p.state.x, &p.kind)
                    .map_err(|e| left_domain(p, e.index))?;
                let bodies = &*bodies;
                extrapolate_walls(
                    p,
                    boundary_indices,
                    neighbours,
                    &physics.kernel,
                    &wall_setting,
                    wall_buffer,
                    |p: &Particles<D>, i: usize| {
                        (p.kind[i] == Kind::Rigid).then(|| {
                            let body = &bodies[p.material[i] as usize];
                            BoundaryMotion {
                                velocity: body.velocity_at(&p.state.x[i]),
                                acceleration: body.state.acceleration,
                            }
                        })
                    },
                );
                pair_inputs.update(p);
                material_rates(p, pair_inputs, neighbours, &ctx, rates, terms);
                Ok(())
            };
        let materials = &physics.materials;
        let density_from_stress = physics.soil_density.from_stress();
        let constrain =
            |kind: Kind, material: u16, rho: &mut f64, sigma: &mut Tensor, eps_p: &mut f64| match (
                kind,
                &materials[material as usize],
            ) {
                (Kind::Soil, Material::Soil(m)) => {
                    *eps_p += m.return_mapping(sigma);
                    if density_from_stress {
                        *rho = m.density_at(sigma, *eps_p);
                    }
                }
                (Kind::Water, Material::Water(w)) => *sigma = w.constrain(rho),
                _ => {}
            };
        run_stages(
            physics.integrator.stages(),
            dt,
            &mut CpuStages {
                particles,
                buffers,
                rhs,
                constrain: &constrain,
            },
        )?;
        let previous_v: &mut [Vector<D>] = if physics.integrator == IntegratorKind::Verlet {
            &mut buffers.base.v
        } else {
            &mut []
        };
        // The bodies, under the material forces of the step (RK4: its weighted stage rates).
        let body_rates = match physics.integrator.body_rates() {
            RateSlot::Latest => &buffers.rates,
            RateSlot::Sum => &buffers.sum,
        };
        for body in bodies.iter_mut() {
            let s = &mut particles.state;
            let (force, moment) = body.resultant(&s.x, |i| body_rates.v[i] * particles.mass[i]);
            body.advance(
                self.time + dt,
                dt,
                force,
                moment,
                &physics.gravity,
                &physics.walls,
                &mut s.x,
                &mut s.v,
            );
        }
        self.wall_collisions += enforce_walls(particles, &physics.walls, previous_v) as u64;
        self.time += dt;
        self.dt = dt;
        self.steps += 1;
        self.signals = check_finite(&self.particles, &self.buffers.rates)?;
        Ok(())
    }
}

fn left_domain<const D: usize>(p: &Particles<D>, index: usize) -> StepError {
    StepError::LeftDomain {
        id: p.id[index],
        kind: p.kind[index],
        position: p.state.x[index].iter().copied().collect(),
    }
}

/// Checks the material particles in one pass: the first (lowest index) with a non-finite field or
/// a non-positive density is an error; otherwise returns the largest acceleration and pair
/// approach rate of the latest rates, for the next time step.
pub fn check_finite<const D: usize>(
    p: &Particles<D>,
    rates: &Rates<D>,
) -> Result<StepSignals, StepError> {
    let s = &p.state;
    let finite = |i: usize| {
        s.x[i].iter().all(|c| c.is_finite())
            && s.v[i].iter().all(|c| c.is_finite())
            && s.sigma[i].iter().all(|c| c.is_finite())
            && s.rho[i].is_finite()
            && s.rho[i] > 0.0
    };
    // Per particle: acceleration^2 and approach rate, of which the largest are kept.
    let none = (usize::MAX, [0.0; 2]);
    let (bad, max) = (0..p.len())
        .into_par_iter()
        .with_min_len(crate::parallel::STREAM_CHUNK)
        .map(|i| {
            if !p.kind[i].is_material() {
                none
            } else if finite(i) {
                let a2 = rates.v.get(i).map_or(0.0, |a| a.norm_squared());
                let approach = rates.approach.get(i).copied().unwrap_or(0.0);
                (usize::MAX, [a2, approach])
            } else {
                (i, [0.0; 2])
            }
        })
        .reduce(
            || none,
            |a, b| (a.0.min(b.0), [a.1[0].max(b.1[0]), a.1[1].max(b.1[1])]),
        );
    if bad == usize::MAX {
        return Ok(StepSignals {
            approach: max[1],
            acceleration: max[0].sqrt(),
        });
    }
    let i = bad;
    let (id, kind, position) = (p.id[i], p.kind[i], s.x[i].iter().copied().collect());
    let field = if !s.x[i].iter().all(|c| c.is_finite()) {
        "position"
    } else if !s.v[i].iter().all(|c| c.is_finite()) {
        "velocity"
    } else if !s.rho[i].is_finite() {
        "density"
    } else if s.rho[i] <= 0.0 {
        return Err(StepError::NonPositiveDensity {
            id,
            kind,
            position,
            density: s.rho[i],
        });
    } else {
        "stress"
    };
    Err(StepError::NonFinite {
        id,
        kind,
        position,
        field,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenes::{build, parse_scene};

    #[test]
    fn a_non_finite_field_is_reported_with_particle_and_field() {
        let scene = parse_scene(
            include_str!("../scenes/hydrostatic.toml"),
            &["simulation.spacing=0.01".into()],
        )
        .unwrap();
        let mut sim = build::<2>(&scene).simulation;
        sim.step().unwrap();
        let i = sim
            .particles
            .kind
            .iter()
            .position(|&k| k == Kind::Soil)
            .unwrap();
        let id = sim.particles.id[i];
        sim.particles.state.sigma[i][(0, 0)] = f64::NAN;
        let rates = Rates::zeros(sim.particles.len());
        match check_finite(&sim.particles, &rates) {
            Err(StepError::NonFinite { id: bad, field, .. }) => {
                assert_eq!(bad, id);
                assert_eq!(field, "stress");
            }
            other => panic!("expected a non-finite error, got {other:?}"),
        }
        sim.particles.state.v[i][1] = f64::INFINITY;
        let e = check_finite(&sim.particles, &rates).unwrap_err();
        assert!(e.to_string().contains("field `velocity`"), "{e}");
        // A negative density is finite but no less a failure.
        sim.particles.state.v[i][1] = 0.0;
        sim.particles.state.sigma[i][(0, 0)] = 0.0;
        sim.particles.state.rho[i] = -1.0;
        let e = check_finite(&sim.particles, &rates).unwrap_err();
        assert_eq!(
            e.to_string(),
            format!(
                "the density of soil particle {id} fell to -1e0 kg/m^3 at position {:?}",
                sim.particles.state.x[i].iter().collect::<Vec<_>>()
            )
        );
    }
}
