//! A whole time step on the device: the integrator's stage table ([`crate::integrators`]) run
//! by a backend whose operations are compute passes, the state resident on the device, the time
//! step computed there, and the host reading back only when it asks ([`GpuSimulation::download`]).
//!
//! Each rate evaluation rebuilds the cell list (counting sort, [`GpuGrid`]), extrapolates the
//! boundary values (walls and rigid bodies) and evaluates the equations of each material; each
//! update is followed by the constraint (return mapping, equation of state); every
//! `regularisation_every` steps the stress is filtered (linear fit or Shepard average); each step
//! ends with the rigid bodies' update ([`DeviceBodies`]), the wall backstop, the finiteness
//! check, the reduction of the step signals and the next `dt`.
//!
//! Everything the CPU runs, runs here (soil, water, walls, rigid bodies, the four integrators,
//! soil that sleeps: [`super::sleep`]), except the periodic Shepard re-initialisation of the
//! soil density, which is refused with a message ([`GpuSimulation::new`]). A material particle
//! beyond a face without a wall is removed, as on the CPU (it stays on the device, marked, and is
//! left out of what is read back); the Verlet scheme carries on across such a removal with its
//! two-step rule, where the CPU, its arrays rebuilt, takes an Euler step.
//!
//! With rigid bodies each step is two submissions: the host reads the bodies' force sums and the
//! step's `dt` between them (a few numbers per body) to advance the bodies, as the CPU does.

use super::bodies::DeviceBodies;
use super::constitutive::{material_table, update_source};
use super::context::{Gpu, GpuError, groups};
use super::device::DeviceParticles;
use super::grid::GpuGrid;
use super::params::{
    AccumulateParams, AccumulateSizes, Clock, Count, FinishParams, FinishSizes, GradientParams,
    GradientSizes, RegulariseParams, RegulariseSizes, SearchParams, SearchSizes, SignalParams,
    SignalSizes, UpdateParams, UpdateSizes, WallParams, WallSizes, clock_offset, flags, flags_wgsl,
    xyz,
};
use super::rates::{Module, RatesPass, cell_size, compose, search_parameters, structs, u32_bytes};
use super::sleep::DeviceSleep;
use crate::boundaries::WallExtrapolation;
use crate::boundaries::collision::WallBox;
use crate::boundaries::shaders as boundary_shaders;
use crate::boundaries::stress_gradient::DEVICE_STRIDE as GRADIENT_STRIDE;
use crate::dynamics::Terms;
use crate::integrators::time_step::TimeStepKind;
use crate::integrators::time_step::{LANDING_TOLERANCE, landing_step};
use crate::integrators::verlet::EULER_EVERY;
use crate::integrators::{IntegratorKind, RateSlot, Stage, StageOps, VerletMemory, run_stages};
use crate::kernel::linear_fit::smallest_determinant;
use crate::materials::soil::shaders as soil_shaders;
use crate::materials::water::shaders as water_shaders;
use crate::math::Vector;
use crate::particles::Particles;
use crate::shader_types::ShaderStruct;
use crate::simulation::{BackendKind, Simulation, StepBackend, StepError, refusal, run_step};
use crate::stabilisation::StressFilter;
use std::mem::offset_of;

/// An update of the stage tables, one compute pipeline each (`shaders/update.wgsl`).
#[derive(Clone, Copy, Debug, PartialEq)]
enum Update {
    /// `phi <- base + c dt rates(from)`.
    Advance(f64, RateSlot),
    Kick,
    Drift,
    /// The Verlet rule, or its Euler step.
    Verlet {
        euler: bool,
    },
}

impl Update {
    /// The operation code of `shaders/update.wgsl` and the stage coefficient.
    fn code(self) -> (u32, f64) {
        match self {
            Update::Advance(c, _) => (0, c),
            Update::Kick => (1, 0.0),
            Update::Drift => (2, 0.0),
            Update::Verlet { euler } => (3 + euler as u32, 0.0),
        }
    }

    /// The updates a stage table uses.
    fn of(stages: &[Stage]) -> Vec<Update> {
        let mut out = Vec::new();
        for stage in stages {
            let updates: &[Update] = match *stage {
                Stage::Advance { c, from } => &[Update::Advance(c, from)],
                Stage::Kick => &[Update::Kick],
                Stage::Drift => &[Update::Drift],
                Stage::VerletUpdate => &[
                    Update::Verlet { euler: false },
                    Update::Verlet { euler: true },
                ],
                _ => &[],
            };
            for u in updates {
                if !out.contains(u) {
                    out.push(*u);
                }
            }
        }
        out
    }
}

/// One compute pass with its bindings, dispatched over `items` invocations.
pub(super) struct ComputePass {
    pipeline: wgpu::ComputePipeline,
    bind: wgpu::BindGroup,
    items: usize,
}

impl ComputePass {
    pub(super) fn new(
        gpu: &Gpu,
        label: &str,
        source: &str,
        entry: &str,
        buffers: &[&wgpu::Buffer],
        items: usize,
    ) -> ComputePass {
        let pipeline = gpu.pipeline(label, source, entry);
        let bind = gpu.bind(&pipeline, buffers);
        ComputePass {
            pipeline,
            bind,
            items,
        }
    }

    pub(super) fn encode(&self, encoder: &mut wgpu::CommandEncoder) {
        Gpu::dispatch(encoder, &self.pipeline, &self.bind, groups(self.items));
    }

    /// One workgroup.
    fn encode_one(&self, encoder: &mut wgpu::CommandEncoder) {
        Gpu::dispatch(encoder, &self.pipeline, &self.bind, 1);
    }
}

/// A simulation's particles and passes on the device.
pub struct GpuSimulation<const D: usize> {
    /// The device.
    pub gpu: Gpu,
    particles: DeviceParticles,
    grid: GpuGrid,
    /// Whether the cell list recorded last holds the positions as they will be when the next
    /// pass runs: set by a build, cleared by every pass that moves particles, so that the
    /// regularisation, the sleep pass and the first rate evaluation of a step share one build.
    grid_current: std::cell::Cell<bool>,
    walls: ComputePass,
    /// The material's stress gradients beside the boundaries, for the linear extrapolation.
    stress_gradients: Option<ComputePass>,
    rates: RatesPass,
    /// The update kernels of the stage table.
    updates: Vec<(Update, ComputePass)>,
    /// Accumulate kernels by weight and whether first.
    accumulates: Vec<(f64, bool, ComputePass)>,
    stress_filter: ComputePass,
    apply_filtered: ComputePass,
    signals: ComputePass,
    finish: ComputePass,
    flags: wgpu::Buffer,
    clock: wgpu::Buffer,
    bodies: Option<DeviceBodies<D>>,
    sleep: Option<DeviceSleep>,
    gravity: Vector<D>,
    walls_box: WallBox<D>,
    integrator: IntegratorKind,
    /// Steps of the Verlet scheme (its Euler cadence), as on the CPU.
    verlet_steps: u64,
    regularisation_every: Option<u64>,
    filtered_bytes: u64,
    /// The particles in device order, all of them (those removed on the device too).
    mirror: Particles<D>,
    escaped_at_upload: u64,
    wall_collisions_at_upload: u64,
    /// Steps taken on the device.
    pub steps: u64,
}

impl<const D: usize> GpuSimulation<D> {
    /// Uploads `sim` (its particles, bodies, clock, next time step and the Verlet scheme's
    /// memory) to the device.
    pub fn new(gpu: Gpu, sim: &Simulation<D>) -> Result<GpuSimulation<D>, GpuError> {
        if let Some(why) = refusal(BackendKind::Device, sim) {
            return Err(GpuError::Unsupported(why));
        }
        let physics = &sim.physics;
        let p = gpu.precision;
        let n = sim.particles.len();
        let stages = physics.integrator.stages();
        let with_sum = stages.iter().any(|s| matches!(s, Stage::Accumulate { .. }));
        let particles = DeviceParticles::upload(&gpu, &sim.particles, with_sum);
        let verlet = upload_verlet_memory(&gpu, sim, &particles);
        let (lower, upper) = sim.region;
        let x_offset = 0;
        let grid = GpuGrid::new(
            &gpu,
            lower,
            upper,
            cell_size(physics),
            n,
            &particles.state,
            particles.layout.stride,
            x_offset,
        );
        let (search_sizes, search_params) = search_parameters(&particles, physics, &grid, &lower);
        let from_stress = physics.soil_density.from_stress();
        let table = gpu.storage(
            "materials",
            &p.encode(&material_table(&physics.materials, sim.damping_rates())),
        );
        let clock = gpu.real_struct(
            "clock",
            &Clock {
                dt: sim.stable_time_step(),
                time: sim.time,
                last_dt: sim.dt,
                ..Clock::default()
            },
        );
        let bodies = device_bodies(&gpu, sim, &particles, &clock);
        let sleep = physics.sleep.map(|settings| {
            DeviceSleep::new::<D>(
                &gpu,
                &settings,
                &particles,
                (&grid, &search_sizes, &search_params),
                physics.kernel.kind(),
                (sim.bodies.len(), &clock),
            )
        });
        let (walls, stress_gradients) = Self::boundary_passes(
            &gpu,
            sim,
            &particles,
            &grid,
            (&search_sizes, &search_params),
            &bodies,
        );
        let rates = RatesPass::new(
            &gpu,
            &particles,
            &sim.particles,
            physics,
            &grid,
            lower,
            sim.damping_rates(),
        );

        let updates = update_passes::<D>(&gpu, &particles, stages, &table, &clock, from_stress);
        let accumulates = accumulate_passes::<D>(&gpu, &particles, stages);
        let (stress_filter, apply_filtered, filtered_bytes) = regularisation_passes(
            &gpu,
            sim,
            &particles,
            &grid,
            (&search_sizes, &search_params),
            &table,
        );
        let (signals, finish, flag_buffer) = end_of_step_passes(&gpu, sim, &particles, &clock);

        Ok(GpuSimulation {
            gpu,
            particles,
            grid,
            grid_current: std::cell::Cell::new(false),
            walls,
            stress_gradients,
            rates,
            updates,
            accumulates,
            stress_filter,
            apply_filtered,
            signals,
            finish,
            flags: flag_buffer,
            clock,
            bodies,
            sleep,
            gravity: physics.gravity,
            walls_box: physics.walls.clone(),
            integrator: physics.integrator,
            verlet_steps: verlet.map_or(0, |m| m.steps),
            regularisation_every: physics.regularisation.map(|r| r.every),
            filtered_bytes,
            mirror: sim.particles.clone(),
            escaped_at_upload: sim.escaped,
            wall_collisions_at_upload: sim.wall_collisions,
            steps: sim.steps,
        })
    }

    /// The boundary pass (`boundaries/shaders/walls.wgsl`) and, for the linear extrapolation,
    /// the pass of the stress gradients it reads (`boundaries/shaders/stress_gradient.wgsl`).
    fn boundary_passes(
        gpu: &Gpu,
        sim: &Simulation<D>,
        particles: &DeviceParticles,
        grid: &GpuGrid,
        search: (&SearchSizes, &SearchParams),
        bodies: &Option<DeviceBodies<D>>,
    ) -> (ComputePass, Option<ComputePass>) {
        let physics = &sim.physics;
        let water = physics.materials.iter().find_map(|m| m.as_water().copied());
        let linear = physics.wall_extrapolation == WallExtrapolation::Linear;
        let sizes = WallSizes {
            search: *search.0,
            free_slip_faces: physics.wall_conditions.free_slip_bits(),
            water: water.is_some(),
            linear,
        };
        let real = gpu.precision.bytes() as u64;
        let gradients = gpu.zeroed(
            "stress gradients",
            if linear {
                GRADIENT_STRIDE * particles.n as u64 * real
            } else {
                real
            },
        );
        let gradient_pass = linear.then(|| {
            ComputePass::new(
                gpu,
                "stress_gradient",
                &compose::<D>(
                    particles,
                    &[
                        Module::Layout,
                        Module::Kernel(physics.kernel.kind()),
                        Module::Structs(structs::<GradientSizes, GradientParams>()),
                        Module::Search,
                        Module::Wgsl(crate::kernel::shaders::LINEAR_FIT),
                        Module::Wgsl(boundary_shaders::STRESS_GRADIENT),
                    ],
                ),
                "stress_gradient",
                &[
                    &gpu.u32_struct("gradient sizes", &GradientSizes { search: *search.0 }),
                    &gpu.real_struct(
                        "gradient params",
                        &GradientParams {
                            search: *search.1,
                            smallest_determinant: smallest_determinant::<D>(
                                physics.kernel.smoothing_length(),
                            ),
                        },
                    ),
                    &particles.kind_material,
                    &particles.state,
                    &particles.mass,
                    &grid.cell_start,
                    &grid.sorted,
                    &gradients,
                ],
                particles.n,
            )
        });
        let params = WallParams {
            search: *search.1,
            gravity: xyz(&physics.gravity),
            rest_density: physics.materials.first().map_or(1000.0, |m| m.density()),
            water_density: water.map_or(0.0, |w| w.density),
            water_stiffness: water.map_or(0.0, |w| w.stiffness),
            water_exponent: water.map_or(0.0, |w| w.exponent),
        };
        let no_bodies;
        let table = match bodies {
            Some(b) => &b.table,
            None => {
                no_bodies = gpu.zeroed(
                    "no bodies",
                    (super::bodies::BODY_STRIDE * gpu.precision.bytes()) as u64,
                );
                &no_bodies
            }
        };
        let walls = ComputePass::new(
            gpu,
            "walls",
            &compose::<D>(
                particles,
                &[
                    Module::Layout,
                    Module::Kernel(physics.kernel.kind()),
                    Module::Structs(structs::<WallSizes, WallParams>()),
                    Module::Search,
                    Module::Wgsl(water_shaders::EQUATION_OF_STATE),
                    Module::Wgsl(boundary_shaders::WALLS),
                ],
            ),
            "walls",
            &[
                &gpu.u32_struct("wall sizes", &sizes),
                &gpu.real_struct("wall params", &params),
                &particles.kind_material,
                &particles.state,
                &particles.mass,
                &particles.volume,
                &particles.wall_normal,
                &grid.cell_start,
                &grid.sorted,
                table,
                &gradients,
            ],
            particles.n,
        );
        (walls, gradient_pass)
    }

    /// Records the boundary values' pass, after the stress gradients it reads where it has them.
    fn encode_boundaries(&self, encoder: &mut wgpu::CommandEncoder) {
        if let Some(gradients) = &self.stress_gradients {
            gradients.encode(encoder);
        }
        self.walls.encode(encoder);
    }

    /// Waits until the submitted work has run.
    pub fn synchronise(&self) {
        let _ = self.gpu.device.poll(wgpu::PollType::wait_indefinitely());
    }

    /// Bytes of the device buffers that grow with the particle count.
    pub fn device_bytes(&self) -> u64 {
        self.particles.bytes() + self.grid.bytes() + self.filtered_bytes
    }

    /// Records and submits `count` steps, each the passes of [`crate::simulation::STEP`] as the
    /// device takes them ([`crate::simulation::Pass::on`]). Without rigid bodies nothing is read
    /// back; with them each step reads the bodies' force sums and the step's `dt` (a few numbers
    /// per body).
    pub fn advance_steps(&mut self, count: u64) -> Result<(), GpuError> {
        let encoder = self.gpu.encoder();
        let mut step = DeviceStep { sim: self, encoder };
        for _ in 0..count {
            run_step(&mut step, f64::INFINITY)?;
        }
        let DeviceStep { sim, encoder } = step;
        sim.gpu.submit(encoder);
        Ok(())
    }

    /// The device's time and next time step (a read of two numbers).
    pub fn clock(&self) -> Result<(f64, f64), GpuError> {
        let p = self.gpu.precision;
        let clock =
            Clock::from_words(&p.decode(&self.gpu.read(&self.clock, 2 * p.bytes() as u64)?));
        Ok((clock.time, clock.dt))
    }

    /// Steps until the device's time reaches `until`, landing on it (the step that would pass
    /// it shortened, by the rule of [`landing_step`], on the device), or `max_steps` steps;
    /// returns whether `until` is reached. The steps go in batches of at most `batch`, each
    /// covering at most a quarter of the time left at the current `dt`, and between batches
    /// only the clock is read. (The device lands on `until` within a batch but, landed, would go
    /// on: a batch passes `until` only if its mean step exceeds four times the step it started
    /// with.)
    pub fn advance_until(
        &mut self,
        until: f64,
        max_steps: u64,
        batch: u64,
    ) -> Result<bool, GpuError> {
        let p = self.gpu.precision;
        let tolerance = match p {
            super::Precision::F32 => 1e-3,
            super::Precision::F64 => LANDING_TOLERANCE,
        };
        let real = p.bytes() as u64;
        self.gpu.queue.write_buffer(
            &self.clock,
            clock_offset(offset_of!(Clock, until), real),
            &p.encode(&[until, 1.0]),
        );
        let mut taken = 0;
        loop {
            let (time, dt) = self.clock()?;
            let Some((step, last)) = landing_step(until - time, dt, tolerance) else {
                return Ok(true);
            };
            if taken >= max_steps {
                return Ok(false);
            }
            if step != dt {
                self.gpu.queue.write_buffer(
                    &self.clock,
                    clock_offset(offset_of!(Clock, dt), real),
                    &p.encode(&[step]),
                );
            }
            let steps = if last || step != dt {
                1
            } else {
                ((0.25 * (until - time) / dt).floor() as u64)
                    .clamp(1, batch.max(1))
                    .min(max_steps - taken)
            };
            self.advance_steps(steps)?;
            taken += steps;
        }
    }

    /// One evaluation of the right-hand side of the current device state, as the first stage of
    /// a step makes it (cell list, boundary values, the rates of every kind of particle): the
    /// device counterpart of [`Simulation::rates_now`]. The state, with the boundary values, is
    /// read back into `sim`; the rates are returned, [`StateLayout::rate_stride`] reals per
    /// particle in device order.
    ///
    /// [`StateLayout::rate_stride`]: super::layout::StateLayout::rate_stride
    pub fn rates_now(&mut self, sim: &mut Simulation<D>) -> Result<Vec<f64>, StepError> {
        let mut encoder = self.gpu.encoder();
        self.grid.encode(&mut encoder);
        self.encode_boundaries(&mut encoder);
        self.rates.encode(&mut encoder, Terms::All);
        self.gpu.submit(encoder);
        let rates = self
            .particles
            .read_rates(&self.gpu)
            .map_err(|e| StepError::Device(e.to_string()))?;
        self.download(sim)?;
        Ok(rates)
    }

    /// Records the cell list's build, unless the one recorded last still holds.
    fn encode_grid(&self, encoder: &mut wgpu::CommandEncoder) {
        if !self.grid_current.replace(true) {
            self.grid.encode(encoder);
        }
    }

    /// Notes that the passes recorded from here on see particles moved since the last build.
    fn particles_moved(&self) {
        self.grid_current.set(false);
    }

    /// Records the stress regularisation, when due.
    fn encode_regularisation(&self, encoder: &mut wgpu::CommandEncoder) {
        if let Some(every) = self.regularisation_every
            && self.steps > 0
            && self.steps.is_multiple_of(every.max(1))
        {
            self.encode_grid(encoder);
            self.stress_filter.encode(encoder);
            self.apply_filtered.encode(encoder);
        }
    }

    /// Records the integrator's stage table.
    fn encode_integration(&mut self, encoder: &mut wgpu::CommandEncoder) {
        let euler = self.verlet_steps.is_multiple_of(EULER_EVERY);
        let stages = self.integrator.stages();
        if stages.contains(&Stage::VerletUpdate) {
            self.verlet_steps += 1;
        }
        let mut ops = DeviceStages {
            sim: self,
            encoder,
            euler,
        };
        run_stages(stages, &mut ops).expect("device stages do not fail when recorded");
    }

    /// Reads the state back into `sim` (particles, clock, step count, next time step, wall
    /// collisions, particles removed beyond an open face); a particle the device found in a
    /// non-physical state is an error naming it.
    pub fn download(&mut self, sim: &mut Simulation<D>) -> Result<(), StepError> {
        let device = |e: GpuError| StepError::Device(e.to_string());
        let gpu = &self.gpu;
        self.particles
            .download(gpu, &mut self.mirror)
            .map_err(device)?;
        let clock = Clock::from_words(
            &gpu.precision.decode(
                &gpu.read(&self.clock, 5 * gpu.precision.bytes() as u64)
                    .map_err(device)?,
            ),
        );
        let flag = gpu.read_u32(&self.flags, flags::COUNT).map_err(device)?;
        sim.time = clock.time;
        sim.dt = clock.dt;
        sim.steps = self.steps;
        sim.wall_collisions = self.wall_collisions_at_upload + flag[flags::WALL_COLLISIONS] as u64;
        sim.set_signals(clock.approach, clock.acceleration);
        let removed = flag[flags::REMOVED] as u64;
        if removed == 0 {
            sim.particles.clone_from(&self.mirror);
        } else {
            let kinds = gpu
                .read_u32(&self.particles.kind_material, self.particles.n)
                .map_err(device)?;
            let keep: Vec<bool> = kinds.iter().map(|k| k & 0xff != REMOVED).collect();
            let mut p = self.mirror.clone();
            p.retain(&keep);
            sim.particles = p;
        }
        sim.escaped = self.escaped_at_upload + removed;
        if let Some(bodies) = &mut self.bodies {
            // The host's bodies take the device's state and add the impulse of the steps since
            // the last download to theirs (which a recorder may have taken meanwhile).
            let mut copies = bodies.bodies.clone();
            for ((copy, device), host) in copies.iter_mut().zip(&mut bodies.bodies).zip(&sim.bodies)
            {
                copy.impulse = host.impulse;
                copy.impulse.add(&device.take_impulse());
            }
            sim.bodies = copies;
        }
        sim.index_boundaries();
        if self.integrator == IntegratorKind::Verlet {
            let mut previous = self.mirror.state.clone();
            self.particles
                .read_state(gpu, &self.particles.base, &mut previous)
                .map_err(device)?;
            let keep: Vec<bool> = if removed == 0 {
                vec![true; previous.len()]
            } else {
                let kinds = gpu
                    .read_u32(&self.particles.kind_material, self.particles.n)
                    .map_err(device)?;
                kinds.iter().map(|k| k & 0xff != REMOVED).collect()
            };
            sim.set_verlet_memory(VerletMemory {
                steps: self.verlet_steps,
                v: keep_where(&previous.v, &keep),
                rho: keep_where(&previous.rho, &keep),
                sigma: keep_where(&previous.sigma, &keep),
            });
        }
        for bad in [flag[flags::NON_PHYSICAL], flag[flags::NON_POSITIVE_DENSITY]] {
            if bad != u32::MAX {
                let rates = crate::particles::Rates::zeros(0);
                return Err(crate::simulation::check_finite(&self.mirror, &rates)
                    .err()
                    .unwrap_or(StepError::Device(format!(
                        "particle {bad} reached a non-physical state on the device"
                    ))));
            }
        }
        if let Some(i) = self.grid.read_outside(gpu).map_err(device)? {
            let p = &self.mirror;
            return Err(StepError::LeftDomain {
                id: p.id[i],
                kind: p.kind[i],
                position: p.state.x[i].iter().copied().collect(),
            });
        }
        Ok(())
    }
}

/// The Verlet scheme's memory of `sim` (the state of the step before), if it has one, written
/// into the device's saved state.
fn upload_verlet_memory<const D: usize>(
    gpu: &Gpu,
    sim: &Simulation<D>,
    particles: &DeviceParticles,
) -> Option<VerletMemory<D>> {
    let verlet = sim.verlet_memory();
    if let Some(memory) = &verlet {
        let mut previous = sim.particles.state.clone();
        previous.v.clone_from(&memory.v);
        previous.rho.clone_from(&memory.rho);
        previous.sigma.clone_from(&memory.sigma);
        gpu.queue.write_buffer(
            &particles.base,
            0,
            &gpu.precision.encode(&particles.layout.pack(&previous)),
        );
    }
    verlet
}

/// The device side of `sim`'s rigid bodies, if it has any, their forces taken from the
/// integrator's body-rate slot.
fn device_bodies<const D: usize>(
    gpu: &Gpu,
    sim: &Simulation<D>,
    particles: &DeviceParticles,
    clock: &wgpu::Buffer,
) -> Option<DeviceBodies<D>> {
    (!sim.bodies.is_empty()).then(|| {
        let rates = match sim.physics.integrator.body_rates() {
            RateSlot::Latest => &particles.rates,
            RateSlot::Sum => &particles.sum,
        };
        DeviceBodies::new(
            gpu,
            &sim.bodies,
            &sim.particles,
            particles,
            rates,
            (clock, sim.time),
        )
    })
}

/// The update kernels of a stage table (`shaders/update.wgsl`), one per operation it uses.
fn update_passes<const D: usize>(
    gpu: &Gpu,
    particles: &DeviceParticles,
    stages: &[Stage],
    table: &wgpu::Buffer,
    clock: &wgpu::Buffer,
    density_from_stress: bool,
) -> Vec<(Update, ComputePass)> {
    let n = particles.n;
    let source = update_source::<D>(particles);
    Update::of(stages)
        .into_iter()
        .map(|u| {
            let (code, c) = u.code();
            let rates = match u {
                Update::Advance(_, RateSlot::Sum) => &particles.sum,
                _ => &particles.rates,
            };
            let kernel = ComputePass::new(
                gpu,
                "update",
                &source,
                "update",
                &[
                    &gpu.u32_struct(
                        "update sizes",
                        &UpdateSizes {
                            n: n as u32,
                            density_from_stress,
                            operation: code,
                        },
                    ),
                    &gpu.real_struct("coefficient", &UpdateParams { coefficient: c }),
                    clock,
                    &particles.kind_material,
                    table,
                    &particles.base,
                    rates,
                    &particles.state,
                    &particles.asleep,
                ],
                n,
            );
            (u, kernel)
        })
        .collect()
}

/// The accumulation kernels of a stage table (`shaders/accumulate.wgsl`), by weight and whether
/// first.
fn accumulate_passes<const D: usize>(
    gpu: &Gpu,
    particles: &DeviceParticles,
    stages: &[Stage],
) -> Vec<(f64, bool, ComputePass)> {
    let reals = particles.n * particles.layout.rate_stride();
    let sizes = gpu.u32_struct(
        "accumulate sizes",
        &AccumulateSizes {
            reals: reals as u32,
        },
    );
    let source = compose::<D>(
        particles,
        &[
            Module::Layout,
            Module::Structs(structs::<AccumulateSizes, AccumulateParams>()),
            Module::Wgsl(include_str!("shaders/accumulate.wgsl")),
        ],
    );
    stages
        .iter()
        .filter_map(|stage| match *stage {
            Stage::Accumulate { w, first } => Some((w, first)),
            _ => None,
        })
        .map(|(w, first)| {
            let kernel = ComputePass::new(
                gpu,
                "accumulate",
                &source,
                "accumulate",
                &[
                    &sizes,
                    &gpu.real_struct(
                        "weight",
                        &AccumulateParams {
                            weight: w,
                            first: first as u32 as f64,
                        },
                    ),
                    &particles.rates,
                    &particles.sum,
                ],
                reals,
            );
            (w, first, kernel)
        })
        .collect()
}

/// The stress filter (`materials/soil/shaders/regularise.wgsl`) and its application
/// (`shaders/apply_filtered.wgsl`), and the bytes of their work buffer.
fn regularisation_passes<const D: usize>(
    gpu: &Gpu,
    sim: &Simulation<D>,
    particles: &DeviceParticles,
    grid: &GpuGrid,
    (search_sizes, search_params): (&SearchSizes, &SearchParams),
    table: &wgpu::Buffer,
) -> (ComputePass, ComputePass, u64) {
    let p = gpu.precision;
    let n = particles.n;
    let linear = sim
        .physics
        .regularisation
        .is_some_and(|r| r.filter == StressFilter::Linear);
    let sizes = RegulariseSizes {
        search: *search_sizes,
        density_from_stress: sim.physics.soil_density.from_stress(),
        linear,
    };
    let filtered = gpu.zeroed("filtered", (10 * n * p.bytes()) as u64);
    let filter = ComputePass::new(
        gpu,
        "filter_stress",
        &compose::<D>(
            particles,
            &[
                Module::Layout,
                Module::Kernel(sim.physics.kernel.kind()),
                Module::Structs(structs::<RegulariseSizes, RegulariseParams>()),
                Module::Search,
                Module::MaterialRows,
                Module::Wgsl(soil_shaders::CONSTITUTIVE),
                Module::Wgsl(crate::kernel::shaders::LINEAR_FIT),
                Module::Wgsl(soil_shaders::REGULARISE),
            ],
        ),
        "filter_stress",
        &[
            &gpu.u32_struct("regularise sizes", &sizes),
            &gpu.real_struct(
                "regularise params",
                &RegulariseParams {
                    search: *search_params,
                    smallest_determinant: smallest_determinant::<D>(
                        sim.physics.kernel.smoothing_length(),
                    ),
                },
            ),
            table,
            &particles.kind_material,
            &particles.state,
            &particles.mass,
            &grid.cell_start,
            &grid.sorted,
            &filtered,
            &particles.asleep,
        ],
        n,
    );
    let apply = ComputePass::new(
        gpu,
        "apply_filtered",
        &compose::<D>(
            particles,
            &[
                Module::Layout,
                Module::Structs(Count::wgsl()),
                Module::Wgsl(include_str!("shaders/apply_filtered.wgsl")),
            ],
        ),
        "apply",
        &[
            &gpu.u32_struct("apply sizes", &Count { n: n as u32 }),
            &particles.kind_material,
            &filtered,
            &particles.state,
        ],
        n,
    );
    (filter, apply, filtered.size())
}

/// The end of a step: the backstop, removal, check and signal reduction
/// (`shaders/signals.wgsl`) and the clock (`shaders/finish.wgsl`), with the flags they report.
fn end_of_step_passes<const D: usize>(
    gpu: &Gpu,
    sim: &Simulation<D>,
    particles: &DeviceParticles,
    clock: &wgpu::Buffer,
) -> (ComputePass, ComputePass, wgpu::Buffer) {
    let p = gpu.precision;
    let n = particles.n;
    let physics = &sim.physics;
    let walls_box = &physics.walls;
    let mut faces = 0u32;
    for a in 0..D {
        for (side, walled) in walls_box.faces[a].iter().enumerate() {
            if *walled {
                faces |= 1 << (2 * a + side);
            }
        }
    }
    let box_params = SignalParams {
        lower: xyz(&walls_box.lower),
        upper: xyz(&walls_box.upper),
        largest: match p {
            super::Precision::F32 => f32::MAX as f64,
            super::Precision::F64 => f64::MAX,
        },
    };
    let flag_buffer = gpu.storage("flags", &u32_bytes(&flags::INITIAL));
    let workgroups = groups(n) as usize;
    let partials = gpu.zeroed("partials", (2 * workgroups.max(1) * p.bytes()) as u64);
    let maxima = include_str!("shaders/maxima.wgsl");
    let signals = ComputePass::new(
        gpu,
        "signals",
        &compose::<D>(
            particles,
            &[
                Module::Layout,
                Module::Structs(structs::<SignalSizes, SignalParams>()),
                Module::Constants(flags_wgsl()),
                Module::Wgsl(maxima),
                Module::Wgsl(include_str!("shaders/signals.wgsl")),
            ],
        ),
        "signals",
        &[
            &gpu.u32_struct(
                "signal sizes",
                &SignalSizes {
                    n: n as u32,
                    walled_faces: faces,
                },
            ),
            &gpu.real_struct("signal params", &box_params),
            &particles.kind_material,
            &particles.state,
            &particles.rates,
            &flag_buffer,
            &partials,
        ],
        n,
    );
    let fixed = physics.time_step == TimeStepKind::Fixed;
    let finish = ComputePass::new(
        gpu,
        "finish",
        &compose::<D>(
            particles,
            &[
                Module::Structs(structs::<FinishSizes, FinishParams>()),
                Module::Structs(Clock::wgsl()),
                Module::Wgsl(maxima),
                Module::Wgsl(include_str!("shaders/finish.wgsl")),
            ],
        ),
        "finish",
        &[
            &gpu.u32_struct(
                "finish sizes",
                &FinishSizes {
                    partials: workgroups as u32,
                    fixed,
                },
            ),
            &gpu.real_struct(
                "finish params",
                &FinishParams {
                    cfl: physics.cfl,
                    h: physics.kernel.smoothing_length(),
                    wave_speed: sim.wave_speed(),
                    viscosity: sim.viscosity(),
                    fixed_dt: crate::integrators::time_step::fixed_time_step(
                        physics.cfl,
                        physics.kernel.smoothing_length(),
                        sim.wave_speed(),
                    ),
                },
            ),
            &partials,
            clock,
        ],
        1,
    );
    (signals, finish, flag_buffer)
}

/// The entries of `values` whose `keep` is true.
fn keep_where<T: Copy>(values: &[T], keep: &[bool]) -> Vec<T> {
    values
        .iter()
        .zip(keep)
        .filter_map(|(v, k)| k.then_some(*v))
        .collect()
}

/// The kind code of a particle removed on the device (signals.wgsl).
const REMOVED: u32 = 255;

/// One step's passes recorded into a command encoder, submitted where the host must read
/// (the bodies' force sums).
struct DeviceStep<'a, const D: usize> {
    sim: &'a mut GpuSimulation<D>,
    encoder: wgpu::CommandEncoder,
}

impl<const D: usize> StepBackend for DeviceStep<'_, D> {
    type Error = GpuError;

    fn kind(&self) -> BackendKind {
        BackendKind::Device
    }

    fn reorder(&mut self) -> Result<(), GpuError> {
        Ok(())
    }

    fn regularise_stress(&mut self) -> Result<(), GpuError> {
        self.sim.encode_regularisation(&mut self.encoder);
        Ok(())
    }

    /// Refused before the upload ([`crate::simulation::Pass::refusal`]) where it would act.
    fn shepard_density(&mut self) -> Result<(), GpuError> {
        Ok(())
    }

    /// The bodies' flags from the host, the cell list of the current positions and the three
    /// sweeps ([`DeviceSleep`]).
    fn sleep(&mut self) -> Result<(), GpuError> {
        let sim = &*self.sim;
        let Some(sleep) = &sim.sleep else {
            return Ok(());
        };
        if let Some(bodies) = &sim.bodies {
            sleep.set_bodies(&sim.gpu, &bodies.bodies, bodies.time);
        }
        sim.encode_grid(&mut self.encoder);
        sleep.encode(&mut self.encoder);
        Ok(())
    }

    /// The device keeps its `dt` in its clock, set by the last step's end ([`Pass::Check`]).
    ///
    /// [`Pass::Check`]: crate::simulation::Pass::Check
    fn time_step(&mut self, _max_dt: f64) -> f64 {
        0.0
    }

    fn integrate(&mut self, _dt: f64) -> Result<(), GpuError> {
        self.sim.encode_integration(&mut self.encoder);
        Ok(())
    }

    /// The bodies' force sums on the device, their update on the host, their particles placed
    /// on the device.
    fn move_bodies(&mut self, _dt: f64) -> Result<(), GpuError> {
        let sim = &mut *self.sim;
        let Some(bodies) = &mut sim.bodies else {
            return Ok(());
        };
        bodies.encode_sums(&mut self.encoder, sim.gpu.precision.bytes() as u64);
        let encoder = std::mem::replace(&mut self.encoder, sim.gpu.encoder());
        sim.gpu.submit(encoder);
        bodies.advance(&sim.gpu, &mut sim.mirror, &sim.gravity, &sim.walls_box)?;
        bodies.encode_place(&mut self.encoder);
        sim.particles_moved();
        Ok(())
    }

    fn wall_backstop(&mut self) {}

    fn escape(&mut self) {}

    /// The backstop, the removal beyond open faces, the finiteness check and the reduction of
    /// the step's maxima (`signals.wgsl`), then the clock and the next `dt` (`finish.wgsl`).
    fn check(&mut self, _dt: f64) -> Result<(), GpuError> {
        self.sim.signals.encode(&mut self.encoder);
        self.sim.particles_moved();
        self.sim.finish.encode_one(&mut self.encoder);
        self.sim.steps += 1;
        Ok(())
    }
}

/// The stage operations as compute passes recorded into one command encoder.
struct DeviceStages<'a, const D: usize> {
    sim: &'a GpuSimulation<D>,
    encoder: &'a mut wgpu::CommandEncoder,
    /// Whether a Verlet update of this step is its Euler step.
    euler: bool,
}

impl<const D: usize> DeviceStages<'_, D> {
    fn update(&mut self, which: Update) {
        let (_, pass) = self
            .sim
            .updates
            .iter()
            .find(|(u, _)| *u == which)
            .expect("every update of the stage table has its kernel");
        pass.encode(self.encoder);
        self.sim.particles_moved();
    }
}

impl<const D: usize> StageOps for DeviceStages<'_, D> {
    type Error = GpuError;

    fn save_base(&mut self) {
        let p = &self.sim.particles;
        self.encoder
            .copy_buffer_to_buffer(&p.state, 0, &p.base, 0, None);
    }

    fn rates(&mut self, terms: Terms) -> Result<(), GpuError> {
        self.sim.encode_grid(self.encoder);
        self.sim.encode_boundaries(self.encoder);
        self.sim.rates.encode(self.encoder, terms);
        Ok(())
    }

    fn advance(&mut self, c: f64, from: RateSlot) {
        self.update(Update::Advance(c, from));
    }

    fn accumulate(&mut self, w: f64, first: bool) {
        if let Some((_, _, k)) = self
            .sim
            .accumulates
            .iter()
            .find(|(w2, f2, _)| *w2 == w && *f2 == first)
        {
            k.encode(self.encoder);
        }
    }

    fn kick(&mut self) {
        self.update(Update::Kick);
    }

    fn drift(&mut self) {
        self.update(Update::Drift);
    }

    fn verlet_update(&mut self) {
        let euler = self.euler;
        self.update(Update::Verlet { euler });
    }
}

#[cfg(test)]
mod tests {
    use crate::scenes::{build, parse_scene};
    use crate::simulation::{BackendKind, refusal};

    #[test]
    fn a_frictional_body_surface_is_refused_by_name_and_a_rough_one_runs() {
        let text = std::fs::read_to_string(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/scenes/plate_drag.toml"
        ))
        .unwrap();
        let rough = parse_scene(&text, &["simulation.spacing=0.004".to_string()]).unwrap();
        let device = BackendKind::Device;
        assert_eq!(refusal(device, &build::<2>(&rough).simulation), None);
        assert_eq!(
            refusal(BackendKind::Cpu, &build::<2>(&rough).simulation),
            None
        );
        let smooth = text.replacen("[[bodies]]\n", "[[bodies]]\nfriction_angle = 10.0\n", 1);
        let smooth = parse_scene(&smooth, &["simulation.spacing=0.004".to_string()]).unwrap();
        let sim = build::<2>(&smooth).simulation;
        let why = refusal(device, &sim).expect("refused");
        assert!(why.contains("friction_angle of body `plate`"), "{why}");
        assert_eq!(refusal(BackendKind::Cpu, &sim), None);
    }
}
