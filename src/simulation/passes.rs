//! The time step as a list of named passes over declared buffers, and the table of what each
//! backend does with each pass.
//!
//! [`STEP`] is the order of the passes of one step; each [`Pass`] declares the buffers it reads
//! and writes ([`Pass::reads`], [`Pass::writes`]), which is what a backend needs to schedule it
//! and what a reader needs to follow the data. The integrator's own stages (rates, updates,
//! constraint) run inside [`Pass::Integrate`], from its stage table
//! ([`crate::integrators::Stage`]). Both backends walk [`STEP`] through one trait
//! ([`StepBackend`], [`run_step`]); [`Pass::on`] says how a backend takes each pass and
//! [`Pass::refusal`] is the one place that says what a backend cannot run.

use super::rates::material_rates;
use super::sleep::update_sleep;
use super::{Physics, Simulation, StepError, check_finite, left_domain};
use crate::boundaries::WallExtrapolation;
use crate::boundaries::collision::enforce_walls;
use crate::boundaries::extrapolation::{BoundaryMotion, WallBuffer, extrapolate_walls};
use crate::boundaries::stress_gradient::StressGradients;
use crate::dynamics::{PairInputs, RatesContext, Terms};
use crate::integrators::{CpuStages, IntegratorBuffers, IntegratorKind, ensure_len, run_stages};
use crate::materials::soil::{
    SoilDensity, densities_from_stress, shepard_density, stress_regularisation,
};
use crate::math::{Tensor, Vector};
use crate::neighbour::{CellGrid, NeighbourList, ReorderPolicy};
use crate::particles::{Kind, Particles, Rates};
use crate::rigid::RigidBody;
use rayon::prelude::*;

/// A buffer a pass reads or writes: a particle field, or a derived structure.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Buffer {
    /// The integrated fields (all of [`crate::particles::State::FIELDS`]).
    State,
    /// One integrated field, by its declared name.
    Field(&'static str),
    /// The fixed per-particle attributes: kind, id, material, volume, mass, wall normal.
    Attributes,
    /// The integrator's work arrays (saved state, rates, sum of rates).
    Integrator,
    /// The cell grid and the neighbour list.
    Neighbours,
    /// The rigid bodies' states.
    Bodies,
    /// The clock, the step counter and the signals that limit the next time step.
    Clock,
}

/// One pass of the time step.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Pass {
    /// Sort the particles by cell so neighbours are near in memory: every `reorder_every`
    /// steps, or when the neighbour list is out of date ([`crate::neighbour::ReorderPolicy`]).
    Reorder,
    /// Every `regularisation.every` steps, filter the soil stress (Nguyen et al. 2017; the
    /// linear fit by default) and, if the soil density follows the stress, set it again.
    RegulariseStress,
    /// For `soil_density = "shepard"`, re-initialise the soil density every `every` steps.
    ShepardDensity,
    /// With `[sleep]`, put to sleep the material at rest far from anything moving and wake what
    /// motion has come near ([`super::sleep`]).
    Sleep,
    /// The time step: adaptive (CFL, force and viscous conditions on the last step) or fixed.
    TimeStep,
    /// The integrator's stage table; each rate evaluation brings the neighbour list up to date,
    /// extrapolates the wall values and evaluates every material's equations; each update is
    /// followed by the return mapping (soil) and the equation of state (water).
    Integrate,
    /// The rigid bodies under the material forces of the step.
    MoveBodies,
    /// Put back any particle that got through a wall face ([`crate::boundaries::collision`]).
    WallBackstop,
    /// Remove the material particles that left the domain through a face without a wall (sand
    /// thrown out of the box), counting them in [`Simulation::escaped`].
    Escape,
    /// Advance the clock; check that every particle is finite, with a positive density.
    Check,
}

/// The passes of one step, in order.
pub const STEP: [Pass; 10] = [
    Pass::Reorder,
    Pass::RegulariseStress,
    Pass::ShepardDensity,
    Pass::Sleep,
    Pass::TimeStep,
    Pass::Integrate,
    Pass::MoveBodies,
    Pass::WallBackstop,
    Pass::Escape,
    Pass::Check,
];

impl Pass {
    /// Name, as in logs and profiles.
    pub fn name(self) -> &'static str {
        match self {
            Pass::Reorder => "reorder",
            Pass::RegulariseStress => "regularise_stress",
            Pass::ShepardDensity => "shepard_density",
            Pass::Sleep => "sleep",
            Pass::TimeStep => "time_step",
            Pass::Integrate => "integrate",
            Pass::MoveBodies => "move_bodies",
            Pass::WallBackstop => "wall_backstop",
            Pass::Escape => "escape",
            Pass::Check => "check",
        }
    }

    /// The buffers the pass reads.
    pub fn reads(self) -> &'static [Buffer] {
        use Buffer::*;
        match self {
            Pass::Reorder => &[Field("x")],
            Pass::RegulariseStress => &[Field("x"), Field("sigma"), Field("eps_p"), Attributes],
            Pass::ShepardDensity => &[Field("x"), Field("rho"), Attributes],
            Pass::Sleep => &[Field("x"), Field("v"), Attributes, Bodies, Clock],
            Pass::TimeStep => &[Clock],
            Pass::Integrate => &[State, Attributes, Bodies, Integrator],
            Pass::MoveBodies => &[Field("x"), Attributes, Integrator, Bodies],
            Pass::WallBackstop => &[Field("x"), Field("v"), Integrator],
            Pass::Escape => &[Field("x"), Attributes],
            Pass::Check => &[State, Integrator],
        }
    }

    /// The buffers the pass writes.
    pub fn writes(self) -> &'static [Buffer] {
        use Buffer::*;
        match self {
            Pass::Reorder => &[State, Attributes, Integrator, Neighbours],
            Pass::RegulariseStress => &[Field("sigma"), Field("rho"), Neighbours],
            Pass::ShepardDensity => &[Field("rho"), Neighbours],
            Pass::Sleep => &[Attributes, Neighbours],
            Pass::TimeStep => &[],
            Pass::Integrate => &[State, Integrator, Neighbours],
            Pass::MoveBodies => &[Field("x"), Field("v"), Bodies],
            Pass::WallBackstop => &[Field("x"), Field("v"), Integrator],
            Pass::Escape => &[State, Attributes, Integrator, Neighbours, Clock],
            Pass::Check => &[Clock],
        }
    }
}

/// The backends that walk [`STEP`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BackendKind {
    /// Parallel loops over the host's particle arrays (f64).
    Cpu,
    /// Compute shaders over device-resident buffers (`crate::gpu`, f32 or f64).
    Device,
}

/// How a backend takes a pass.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Execution {
    /// The backend runs the pass in its place in [`STEP`].
    Runs,
    /// The backend does the pass's work within another pass (one kernel doing both).
    Within(Pass),
    /// The backend has no need of the pass.
    NotNeeded,
}

impl Pass {
    /// How `backend` takes the pass. The device rebuilds its cell list at every rate evaluation
    /// (no reordering); its end-of-step kernels put back, remove and check the particles in one
    /// pass and compute the next time step from the maxima they reduce.
    pub fn on(self, backend: BackendKind) -> Execution {
        match (backend, self) {
            (BackendKind::Cpu, _) => Execution::Runs,
            (BackendKind::Device, Pass::Reorder) => Execution::NotNeeded,
            (BackendKind::Device, Pass::TimeStep | Pass::WallBackstop | Pass::Escape) => {
                Execution::Within(Pass::Check)
            }
            (BackendKind::Device, _) => Execution::Runs,
        }
    }

    /// Why `backend` cannot run the pass as `sim` needs it, if it cannot: the message a user
    /// sees.
    pub fn refusal<const D: usize>(
        self,
        backend: BackendKind,
        sim: &Simulation<D>,
    ) -> Option<String> {
        let physics = &sim.physics;
        match (backend, self) {
            (BackendKind::Device, Pass::ShepardDensity) => {
                matches!(physics.soil_density, SoilDensity::Shepard { .. }).then(|| {
                    "the GPU backend does not run soil_density \"shepard\" (the periodic Shepard \
                     re-initialisation of the soil density) yet; \"elastic_strain\" (the default) \
                     and \"continuity\" run"
                        .to_string()
                })
            }
            (BackendKind::Device, Pass::Integrate) => {
                if let Some(body) = sim.bodies.iter().find(|b| b.surface_friction.is_some()) {
                    return Some(format!(
                        "the GPU backend does not run frictional body surfaces (friction_angle of \
                         body `{}`) yet; rough (no-slip) bodies run",
                        body.name
                    ));
                }
                physics
                    .materials
                    .iter()
                    .find(|m| m.device_row(0.0).is_none())
                    .map(|m| {
                        format!(
                            "the GPU backend does not run the material model `{}`",
                            m.name()
                        )
                    })
            }
            _ => None,
        }
    }
}

/// Why `backend` cannot run a step of `sim`, if it cannot: the first refusal of [`STEP`].
pub fn refusal<const D: usize>(backend: BackendKind, sim: &Simulation<D>) -> Option<String> {
    STEP.iter().find_map(|pass| pass.refusal(backend, sim))
}

/// The work of each pass of [`STEP`], as a backend does it.
pub trait StepBackend {
    /// Error of a pass.
    type Error;
    /// Which backend this is.
    fn kind(&self) -> BackendKind;
    /// [`Pass::Reorder`].
    fn reorder(&mut self) -> Result<(), Self::Error>;
    /// [`Pass::RegulariseStress`].
    fn regularise_stress(&mut self) -> Result<(), Self::Error>;
    /// [`Pass::ShepardDensity`].
    fn shepard_density(&mut self) -> Result<(), Self::Error>;
    /// [`Pass::Sleep`].
    fn sleep(&mut self) -> Result<(), Self::Error>;
    /// [`Pass::TimeStep`]: the step's length, at most `max_dt`.
    fn time_step(&mut self, max_dt: f64) -> f64;
    /// [`Pass::Integrate`].
    fn integrate(&mut self, dt: f64) -> Result<(), Self::Error>;
    /// [`Pass::MoveBodies`].
    fn move_bodies(&mut self, dt: f64) -> Result<(), Self::Error>;
    /// [`Pass::WallBackstop`].
    fn wall_backstop(&mut self);
    /// [`Pass::Escape`].
    fn escape(&mut self);
    /// [`Pass::Check`].
    fn check(&mut self, dt: f64) -> Result<(), Self::Error>;
}

/// One step on `backend`: the passes of [`STEP`] in order, each that the backend runs in its
/// place ([`Pass::on`]); a step of the stable length or `max_dt`, whichever is shorter.
pub fn run_step<B: StepBackend>(backend: &mut B, max_dt: f64) -> Result<(), B::Error> {
    let mut dt = 0.0;
    for pass in STEP {
        if pass.on(backend.kind()) != Execution::Runs {
            continue;
        }
        match pass {
            Pass::Reorder => backend.reorder()?,
            Pass::RegulariseStress => backend.regularise_stress()?,
            Pass::ShepardDensity => backend.shepard_density()?,
            Pass::Sleep => backend.sleep()?,
            Pass::TimeStep => dt = backend.time_step(max_dt),
            Pass::Integrate => backend.integrate(dt)?,
            Pass::MoveBodies => backend.move_bodies(dt)?,
            Pass::WallBackstop => backend.wall_backstop(),
            Pass::Escape => backend.escape(),
            Pass::Check => backend.check(dt)?,
        }
    }
    Ok(())
}

impl<const D: usize> StepBackend for Simulation<D> {
    type Error = StepError;

    fn kind(&self) -> BackendKind {
        BackendKind::Cpu
    }

    fn reorder(&mut self) -> Result<(), StepError> {
        Simulation::reorder(self)
    }

    fn regularise_stress(&mut self) -> Result<(), StepError> {
        Simulation::regularise_stress(self)
    }

    fn shepard_density(&mut self) -> Result<(), StepError> {
        self.reinitialise_density()
    }

    fn sleep(&mut self) -> Result<(), StepError> {
        Simulation::sleep(self)
    }

    fn time_step(&mut self, max_dt: f64) -> f64 {
        self.stable_time_step().min(max_dt)
    }

    fn integrate(&mut self, dt: f64) -> Result<(), StepError> {
        Simulation::integrate(self, dt)
    }

    fn move_bodies(&mut self, dt: f64) -> Result<(), StepError> {
        Simulation::move_bodies(self, dt);
        Ok(())
    }

    fn wall_backstop(&mut self) {
        Simulation::wall_backstop(self)
    }

    fn escape(&mut self) {
        self.remove_escaped()
    }

    fn check(&mut self, dt: f64) -> Result<(), StepError> {
        self.finish_step(dt)
    }
}

impl<const D: usize> Simulation<D> {
    /// [`Pass::Reorder`].
    pub(super) fn reorder(&mut self) -> Result<(), StepError> {
        let due = match self.physics.reorder {
            ReorderPolicy::Every => self.steps.is_multiple_of(self.physics.reorder_every.max(1)),
            ReorderPolicy::WithList => !self.neighbours.holds_for(&self.particles.state.x),
        };
        if !due {
            return Ok(());
        }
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
        Ok(())
    }

    /// [`Pass::RegulariseStress`].
    pub(super) fn regularise_stress(&mut self) -> Result<(), StepError> {
        let Some(regularisation) = self.physics.regularisation else {
            return Ok(());
        };
        if self.steps == 0 || !self.steps.is_multiple_of(regularisation.every.max(1)) {
            return Ok(());
        }
        self.refresh_neighbours()?;
        stress_regularisation(
            &mut self.particles,
            &self.neighbours,
            &self.physics.kernel,
            regularisation.filter,
            &mut self.sigma_buffer,
        );
        if self.physics.soil_density.from_stress() {
            densities_from_stress(&mut self.particles, &self.physics.materials);
        }
        Ok(())
    }

    /// [`Pass::ShepardDensity`].
    pub(super) fn reinitialise_density(&mut self) -> Result<(), StepError> {
        let SoilDensity::Shepard { every } = self.physics.soil_density else {
            return Ok(());
        };
        if self.steps == 0 || !self.steps.is_multiple_of(every.max(1)) {
            return Ok(());
        }
        self.refresh_neighbours()?;
        shepard_density(
            &mut self.particles,
            &self.neighbours,
            &self.physics.kernel,
            &mut self.rho_buffer,
        );
        Ok(())
    }

    /// [`Pass::Sleep`].
    pub(super) fn sleep(&mut self) -> Result<(), StepError> {
        let Some(settings) = self.physics.sleep else {
            return Ok(());
        };
        self.refresh_neighbours()?;
        update_sleep(
            &mut self.particles,
            &self.neighbours,
            self.physics.kernel.support_radius(),
            &self.bodies,
            &settings,
            (self.time, self.dt),
            &mut self.sleep_buffers,
        );
        Ok(())
    }

    /// [`Pass::Integrate`]: the integrator's stage table on the CPU backend.
    pub(super) fn integrate(&mut self, dt: f64) -> Result<(), StepError> {
        ensure_len(
            &mut self.buffers,
            &self.particles.state,
            self.physics.integrator,
        );
        let (mut rhs, particles, buffers) = self.right_hand_side();
        let physics = rhs.physics;
        let rates =
            |p: &mut Particles<D>, r: &mut Rates<D>, terms: Terms| rhs.evaluate(p, r, terms);
        let materials = &physics.materials;
        let density_from_stress = physics.soil_density.from_stress();
        let constrain =
            |kind: Kind, material: u16, rho: &mut f64, sigma: &mut Tensor, eps_p: &mut f64| {
                if kind.is_material() {
                    materials[material as usize].constrain(rho, sigma, eps_p, density_from_stress);
                }
            };
        run_stages(
            physics.integrator.stages(),
            &mut CpuStages {
                particles,
                buffers,
                rhs: rates,
                constrain: &constrain,
                dt,
            },
        )
    }

    /// The rates of the current state as the integrator's first evaluation of a step sees them
    /// (neighbour list brought up to date, wall values extrapolated into the wall particles, every
    /// material's equations): the CPU reference of the device passes.
    pub fn rates_now(&mut self) -> Result<Rates<D>, StepError> {
        let mut rates = Rates::zeros(self.particles.len());
        let (mut rhs, particles, _) = self.right_hand_side();
        rhs.evaluate(particles, &mut rates, Terms::All)?;
        Ok(rates)
    }

    /// The right-hand side, borrowing what it needs, beside the particles and the integrator's
    /// buffers that it is applied to.
    fn right_hand_side(
        &mut self,
    ) -> (
        RightHandSide<'_, D>,
        &mut Particles<D>,
        &mut crate::integrators::IntegratorBuffers<D>,
    ) {
        let Simulation {
            physics,
            particles,
            grid,
            neighbours,
            buffers,
            wall_buffer,
            stress_gradients,
            boundary_indices,
            bodies,
            pair_inputs,
            damping_rates,
            ..
        } = self;
        (
            RightHandSide {
                physics,
                grid,
                neighbours,
                wall_buffer,
                stress_gradients,
                boundary_indices,
                bodies,
                pair_inputs,
                damping_rates,
            },
            particles,
            buffers,
        )
    }

    /// [`Pass::MoveBodies`]: each body under the material forces of the step (RK4: its weighted
    /// stage rates), its particles moved with it.
    pub(super) fn move_bodies(&mut self, dt: f64) {
        let body_rates = self.buffers.slot(self.physics.integrator.body_rates());
        let particles = &mut self.particles;
        for body in self.bodies.iter_mut() {
            let s = &mut particles.state;
            let (force, moment) = body.resultant(&s.x, |i| body_rates.v[i] * particles.mass[i]);
            body.advance(
                self.time + dt,
                dt,
                force,
                moment,
                &self.physics.gravity,
                &self.physics.walls,
                &mut s.x,
                &mut s.v,
            );
        }
    }

    /// [`Pass::WallBackstop`].
    pub(super) fn wall_backstop(&mut self) {
        let previous_v: &mut [Vector<D>] = if self.physics.integrator == IntegratorKind::Verlet {
            &mut self.buffers.base.v
        } else {
            &mut []
        };
        self.wall_collisions +=
            enforce_walls(&mut self.particles, &self.physics.walls, previous_v) as u64;
    }

    /// [`Pass::Escape`]: a material particle beyond an open face of the domain is removed (the
    /// grid reaches a support radius and more beyond the domain, so it cannot have left the grid
    /// within the step). The integrator's buffers are rebuilt for the new count (a Verlet run
    /// takes an Euler step next).
    pub(super) fn remove_escaped(&mut self) {
        let walls = &self.physics.walls;
        if (0..D).all(|a| walls.faces[a][0] && walls.faces[a][1]) {
            return;
        }
        let p = &self.particles;
        let outside = |i: usize| {
            p.kind[i].is_material()
                && (0..D).any(|a| {
                    let x = p.state.x[i][a];
                    (!walls.faces[a][0] && x < walls.lower[a])
                        || (!walls.faces[a][1] && x > walls.upper[a])
                })
        };
        let leaving = (0..p.len())
            .into_par_iter()
            .with_min_len(crate::parallel::STREAM_CHUNK)
            .filter(|&i| outside(i))
            .count();
        if leaving == 0 {
            return;
        }
        let keep: Vec<bool> = (0..p.len()).map(|i| !outside(i)).collect();
        self.particles.retain(&keep);
        self.escaped += leaving as u64;
        self.buffers = IntegratorBuffers::new(
            self.particles.len(),
            &self.particles.state,
            self.physics.integrator,
        );
        self.neighbours.invalidate();
        self.index_boundaries();
    }

    /// [`Pass::Check`].
    pub(super) fn finish_step(&mut self, dt: f64) -> Result<(), StepError> {
        self.time += dt;
        self.dt = dt;
        self.steps += 1;
        self.signals = check_finite(&self.particles, &self.buffers.rates)?;
        Ok(())
    }
}

/// What one evaluation of the right-hand side reads and reuses besides the particles.
struct RightHandSide<'a, const D: usize> {
    physics: &'a Physics<D>,
    grid: &'a mut CellGrid<D>,
    neighbours: &'a mut NeighbourList<D>,
    wall_buffer: &'a mut WallBuffer<D>,
    stress_gradients: &'a mut StressGradients<D>,
    boundary_indices: &'a [u32],
    bodies: &'a [RigidBody<D>],
    pair_inputs: &'a mut PairInputs<D>,
    damping_rates: &'a [f64],
}

impl<const D: usize> RightHandSide<'_, D> {
    /// Brings the neighbour list up to date, extrapolates the wall values and evaluates the
    /// `terms` of every material into `rates`.
    fn evaluate(
        &mut self,
        p: &mut Particles<D>,
        rates: &mut Rates<D>,
        terms: Terms,
    ) -> Result<(), StepError> {
        let physics = self.physics;
        self.neighbours
            .update(self.grid, &p.state.x, &p.kind)
            .map_err(|e| left_domain(p, e.index))?;
        let wall_setting = physics.wall_setting();
        if physics.wall_extrapolation == WallExtrapolation::Linear {
            self.stress_gradients.compute(
                p,
                self.neighbours,
                &physics.kernel,
                self.boundary_indices,
            );
        }
        let bodies = self.bodies;
        extrapolate_walls(
            p,
            self.boundary_indices,
            self.neighbours,
            &physics.kernel,
            &wall_setting,
            self.stress_gradients,
            self.wall_buffer,
            |p: &Particles<D>, i: usize| {
                (p.kind[i] == Kind::Rigid).then(|| {
                    let body = &bodies[p.body[i] as usize];
                    BoundaryMotion {
                        velocity: body.velocity_at(&p.state.x[i]),
                        acceleration: body.state.acceleration,
                        friction: body.surface_friction,
                    }
                })
            },
        );
        self.pair_inputs.refresh(p, self.neighbours);
        let ctx = RatesContext {
            kernel: &physics.kernel,
            gravity: physics.gravity,
            artificial_viscosity: physics.artificial_viscosity,
            damping: physics.damping.map(|_| self.damping_rates),
            xsph_epsilon: physics.xsph,
            density_diffusion: physics.density_diffusion,
        };
        material_rates(
            p,
            &physics.materials,
            self.pair_inputs,
            self.neighbours,
            &ctx,
            rates,
            terms,
        );
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::particles::State;
    use crate::scenes::{build, parse_scene};

    /// The coarse column collapse for `steps` steps, sorting by `reorder`: the positions by
    /// particle identity at the end, the list builds, and how many steps found the list out of
    /// date at their start, each of which is checked to have left the particles in the cell
    /// order of the positions the step started from.
    fn column_sorted(reorder: &str, steps: usize) -> (Vec<Vector<2>>, u64, usize) {
        let overrides = [
            "simulation.spacing=0.01".to_string(),
            format!("simulation.reorder={reorder}"),
        ];
        let text = include_str!("../../scenes/column_collapse.toml");
        let mut sim = build::<2>(&parse_scene(text, &overrides).unwrap()).simulation;
        let mut out_of_date = 0;
        for _ in 0..steps {
            let due = !sim.neighbours.holds_for(&sim.particles.state.x);
            let mut start = vec![Vector::<2>::zeros(); sim.particles.len()];
            for (x, &id) in sim.particles.state.x.iter().zip(&sim.particles.id) {
                start[id as usize] = *x;
            }
            sim.step().unwrap();
            if due && sim.physics.reorder == ReorderPolicy::WithList {
                out_of_date += 1;
                let in_new_order: Vec<_> = sim
                    .particles
                    .id
                    .iter()
                    .map(|&id| start[id as usize])
                    .collect();
                let mut grid = sim.grid.clone();
                grid.build(&in_new_order).unwrap();
                let sorted = grid
                    .sorted_indices()
                    .iter()
                    .enumerate()
                    .all(|(k, &i)| i as usize == k);
                assert!(
                    sorted,
                    "step {}: the list was out of date, the particles not sorted",
                    sim.steps
                );
            }
        }
        let mut x = vec![Vector::<2>::zeros(); sim.particles.len()];
        for (xi, &id) in sim.particles.state.x.iter().zip(&sim.particles.id) {
            x[id as usize] = *xi;
        }
        (x, sim.neighbours.builds(), out_of_date)
    }

    /// `reorder = "with_list"` sorts the particles at every step that finds the neighbour list
    /// out of date, and costs no build of its own, where a sort every 20 steps forces most of
    /// the builds; the two runs differ only in the order of their sums.
    #[test]
    fn sorting_with_the_list_costs_no_build_of_its_own() {
        let steps = 800;
        let (x_every, builds_every, _) = column_sorted("every", steps);
        let (x_with, builds_with, sorts) = column_sorted("with_list", steps);
        let moved = x_every
            .iter()
            .zip(&x_with)
            .map(|(a, b)| (a - b).norm())
            .fold(0.0, f64::max);
        println!(
            "{steps} steps: {builds_every} builds sorting every 20 steps, {builds_with} sorting with the list ({sorts} sorts); positions within {moved:.2e} m"
        );
        assert!(sorts > 0 && sorts as u64 <= builds_with);
        assert!(
            builds_with * 2 < builds_every,
            "{builds_with} against {builds_every}"
        );
        assert!(moved < 1e-6, "positions apart by {moved} m");
    }

    /// The declared buffers name only declared fields, and every integrated field is written by
    /// some pass.
    #[test]
    fn passes_declare_known_fields() {
        let known = |name: &str| State::<2>::FIELDS.iter().any(|f| f.name == name);
        for pass in STEP {
            for b in pass.reads().iter().chain(pass.writes()) {
                if let Buffer::Field(name) = b {
                    assert!(known(name), "{}: unknown field {name}", pass.name());
                }
            }
        }
        for f in State::<2>::FIELDS {
            assert!(
                STEP.iter().any(|p| p
                    .writes()
                    .iter()
                    .any(|b| *b == Buffer::State || *b == Buffer::Field(f.name))),
                "no pass writes {}",
                f.name
            );
        }
    }
}
