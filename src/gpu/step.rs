//! A whole time step on the device: the integrator's stage table ([`crate::integrators`]) run
//! by a backend whose operations are compute passes, the state resident on the device, the time
//! step computed there, and the host reading back only when it asks ([`GpuSimulation::download`]).
//!
//! Each rate evaluation rebuilds the cell list (counting sort, [`GpuGrid`]), extrapolates the
//! wall values and evaluates the soil equations; each update is followed by the return mapping;
//! every `regularisation_every` steps the stress is Shepard-filtered; each step ends with the
//! wall backstop, the finiteness check, the reduction of the step signals and the next `dt`.
//!
//! What runs here so far: soil (Drucker-Prager) between fixed dummy walls, with artificial
//! viscosity, XSPH, damping, stress regularisation and the default soil density, integrated by
//! leap-frog or RK4. A scene with water, rigid bodies, another integrator or soil density is
//! refused with a message naming what is missing ([`GpuSimulation::new`]). A material particle
//! beyond a face without a wall is removed, as on the CPU (it stays on the device, marked, and
//! is left out of what is read back).

use super::constitutive::material_table;
use super::context::{Gpu, GpuError, groups};
use super::device::DeviceParticles;
use super::grid::GpuGrid;
use super::rates::{SoilRatesPass, cell_size, constants, neighbour_pass_source, search_parameters};
use crate::boundaries::WallCondition;
use crate::dynamics::Terms;
use crate::integrators::time_step::TimeStepKind;
use crate::integrators::{IntegratorKind, RateSlot, StageOps, run_stages};
use crate::materials::Material;
use crate::particles::Particles;
use crate::simulation::{Simulation, StepError};
use crate::stabilisation::SoilDensity;

fn u32_bytes(v: &[u32]) -> Vec<u8> {
    v.iter().flat_map(|x| x.to_le_bytes()).collect()
}

/// What keeps a simulation off the device, if anything.
pub fn unsupported<const D: usize>(sim: &Simulation<D>) -> Option<String> {
    let physics = &sim.physics;
    let mut missing = Vec::new();
    if physics
        .materials
        .iter()
        .any(|m| matches!(m, Material::Water(_)))
    {
        missing.push("water".to_string());
    }
    if !sim.bodies.is_empty() {
        missing.push("rigid bodies".to_string());
    }
    if !matches!(
        physics.integrator,
        IntegratorKind::LeapFrog | IntegratorKind::Rk4
    ) {
        missing.push(format!("the {:?} integrator", physics.integrator));
    }
    if physics.soil_density != SoilDensity::ElasticStrain {
        missing.push(format!("soil_density {:?}", physics.soil_density));
    }
    (!missing.is_empty()).then(|| {
        format!(
            "the GPU backend does not run {} yet (it runs soil between fixed walls, leap-frog or RK4)",
            missing.join(", ")
        )
    })
}

/// One compute pass with its bindings, dispatched over `items` invocations.
struct ComputePass {
    pipeline: wgpu::ComputePipeline,
    bind: wgpu::BindGroup,
    items: usize,
}

impl ComputePass {
    fn new(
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

    fn encode(&self, encoder: &mut wgpu::CommandEncoder) {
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
    walls: ComputePass,
    soil: SoilRatesPass,
    /// Advance kernels by stage coefficient and rate slot.
    advances: Vec<(f64, RateSlot, ComputePass)>,
    /// Accumulate kernels by weight and whether first.
    accumulates: Vec<(f64, bool, ComputePass)>,
    shepard: ComputePass,
    apply_filtered: ComputePass,
    signals: ComputePass,
    finish: ComputePass,
    flags: wgpu::Buffer,
    clock: wgpu::Buffer,
    integrator: IntegratorKind,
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
    /// Uploads `sim` (its particles, clock and next time step) to the device.
    pub fn new(gpu: Gpu, sim: &Simulation<D>) -> Result<GpuSimulation<D>, GpuError> {
        if let Some(why) = unsupported(sim) {
            return Err(GpuError::Unsupported(why));
        }
        let physics = &sim.physics;
        let p = gpu.precision;
        let n = sim.particles.len();
        let with_sum = physics
            .integrator
            .stages()
            .iter()
            .any(|s| matches!(s, crate::integrators::Stage::Accumulate { .. }));
        let particles = DeviceParticles::upload(&gpu, &sim.particles, with_sum);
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
        let header = constants::<D>(&particles);
        let with = |file: &str| format!("{header}\n{file}");
        let dp = include_str!("shaders/drucker_prager.wgsl");
        let (search_sizes, search_params) = search_parameters(&particles, physics, &grid, &lower);
        let from_stress = physics.soil_density.from_stress() as u32;
        let table = gpu.storage("materials", &p.encode(&material_table(&physics.materials)));

        // Walls.
        let mut sizes = search_sizes.clone();
        sizes.push((physics.wall_condition == WallCondition::FreeSlip) as u32);
        let mut params = search_params.clone();
        params.resize(11, 0.0);
        for a in 0..D {
            params[7 + a] = physics.gravity[a];
        }
        params[10] = physics.materials.first().map_or(1000.0, |m| m.density());
        let walls = ComputePass::new(
            &gpu,
            "walls",
            &neighbour_pass_source::<D>(
                &particles,
                physics.kernel.kind(),
                include_str!("shaders/walls.wgsl"),
            ),
            "walls",
            &[
                &gpu.storage("wall sizes", &u32_bytes(&sizes)),
                &gpu.storage("wall params", &p.encode(&params)),
                &particles.kind_material,
                &particles.state,
                &particles.mass,
                &particles.volume,
                &particles.wall_normal,
                &grid.cell_start,
                &grid.sorted,
            ],
            n,
        );
        let soil = SoilRatesPass::new(&gpu, &particles, physics, &grid, lower);

        // The updates of the stage table.
        let clock = gpu.zeroed("clock", 5 * p.bytes() as u64);
        let advance_source = format!("{header}\n{dp}\n{}", include_str!("shaders/advance.wgsl"));
        let advance_sizes = gpu.storage("advance sizes", &u32_bytes(&[n as u32, from_stress]));
        let mut advances = Vec::new();
        let mut accumulates = Vec::new();
        let accumulate_sizes = gpu.storage(
            "accumulate sizes",
            &u32_bytes(&[(n * (particles.layout.stride + 1)) as u32]),
        );
        for stage in physics.integrator.stages() {
            match *stage {
                crate::integrators::Stage::Advance { c, from } => {
                    if advances.iter().any(|(c2, f2, _)| *c2 == c && *f2 == from) {
                        continue;
                    }
                    let rates = match from {
                        RateSlot::Latest => &particles.rates,
                        RateSlot::Sum => &particles.sum,
                    };
                    let kernel = ComputePass::new(
                        &gpu,
                        "advance",
                        &advance_source,
                        "advance",
                        &[
                            &advance_sizes,
                            &gpu.storage("coefficient", &p.encode(&[c])),
                            &clock,
                            &particles.kind_material,
                            &table,
                            &particles.base,
                            rates,
                            &particles.state,
                        ],
                        n,
                    );
                    advances.push((c, from, kernel));
                }
                crate::integrators::Stage::Accumulate { w, first } => {
                    let kernel = ComputePass::new(
                        &gpu,
                        "accumulate",
                        &with(include_str!("shaders/accumulate.wgsl")),
                        "accumulate",
                        &[
                            &accumulate_sizes,
                            &gpu.storage("weight", &p.encode(&[w, first as u32 as f64])),
                            &particles.rates,
                            &particles.sum,
                        ],
                        n * (particles.layout.stride + 1),
                    );
                    accumulates.push((w, first, kernel));
                }
                _ => {}
            }
        }

        // Stress regularisation.
        let mut sizes = search_sizes.clone();
        sizes.push(from_stress);
        let filtered = gpu.zeroed("filtered", (10 * n * p.bytes()) as u64);
        let shepard = ComputePass::new(
            &gpu,
            "shepard_stress",
            &neighbour_pass_source::<D>(
                &particles,
                physics.kernel.kind(),
                &format!("{dp}\n{}", include_str!("shaders/regularise.wgsl")),
            ),
            "shepard_stress",
            &[
                &gpu.storage("regularise sizes", &u32_bytes(&sizes)),
                &gpu.storage("regularise params", &p.encode(&search_params)),
                &table,
                &particles.kind_material,
                &particles.state,
                &particles.mass,
                &grid.cell_start,
                &grid.sorted,
                &filtered,
            ],
            n,
        );
        let apply_filtered = ComputePass::new(
            &gpu,
            "apply_filtered",
            &with(include_str!("shaders/apply_filtered.wgsl")),
            "apply",
            &[
                &gpu.storage("apply sizes", &u32_bytes(&[n as u32])),
                &particles.kind_material,
                &filtered,
                &particles.state,
            ],
            n,
        );

        // End of step.
        let walls_box = &physics.walls;
        let mut faces = 0u32;
        for a in 0..D {
            for (side, walled) in walls_box.faces[a].iter().enumerate() {
                if *walled {
                    faces |= 1 << (2 * a + side);
                }
            }
        }
        let mut box_params = vec![0.0; 7];
        for a in 0..D {
            box_params[a] = walls_box.lower[a];
            box_params[3 + a] = walls_box.upper[a];
        }
        box_params[6] = match p {
            super::Precision::F32 => f32::MAX as f64,
            super::Precision::F64 => f64::MAX,
        };
        let flags = gpu.zeroed("flags", 16);
        let workgroups = groups(n) as usize;
        let partials_bytes = (2 * workgroups.max(1) * p.bytes()) as u64;
        let partials = gpu.zeroed("partials", partials_bytes);
        let signals = ComputePass::new(
            &gpu,
            "signals",
            &with(&format!(
                "{}\n{}",
                include_str!("shaders/maxima.wgsl"),
                include_str!("shaders/signals.wgsl")
            )),
            "signals",
            &[
                &gpu.storage("signal sizes", &u32_bytes(&[n as u32, faces])),
                &gpu.storage("signal params", &p.encode(&box_params)),
                &particles.kind_material,
                &particles.state,
                &particles.rates,
                &flags,
                &partials,
            ],
            n,
        );
        let wave_speed = sim.wave_speed();
        let finish = ComputePass::new(
            &gpu,
            "finish",
            &format!(
                "{}\n{}",
                include_str!("shaders/maxima.wgsl"),
                include_str!("shaders/finish.wgsl")
            ),
            "finish",
            &[
                &gpu.storage(
                    "finish sizes",
                    &u32_bytes(&[
                        workgroups as u32,
                        (physics.time_step == TimeStepKind::Fixed) as u32,
                    ]),
                ),
                &gpu.storage(
                    "finish params",
                    &p.encode(&[physics.cfl, physics.kernel.smoothing_length(), wave_speed]),
                ),
                &partials,
                &clock,
            ],
            1,
        );
        gpu.queue.write_buffer(
            &clock,
            0,
            &p.encode(&[sim.stable_time_step(), sim.time, 0.0, 0.0, 0.0]),
        );
        gpu.queue
            .write_buffer(&flags, 0, &u32_bytes(&[u32::MAX, 0, u32::MAX, 0]));
        Ok(GpuSimulation {
            gpu,
            particles,
            grid,
            walls,
            soil,
            advances,
            accumulates,
            shepard,
            apply_filtered,
            signals,
            finish,
            flags,
            clock,
            integrator: physics.integrator,
            regularisation_every: physics.regularisation_every,
            filtered_bytes: filtered.size() + partials_bytes,
            mirror: sim.particles.clone(),
            escaped_at_upload: sim.escaped,
            wall_collisions_at_upload: sim.wall_collisions,
            steps: sim.steps,
        })
    }

    /// Waits until the submitted work has run.
    pub fn synchronise(&self) {
        let _ = self.gpu.device.poll(wgpu::PollType::wait_indefinitely());
    }

    /// Bytes of the device buffers that grow with the particle count.
    pub fn device_bytes(&self) -> u64 {
        self.particles.bytes() + self.grid.bytes() + self.filtered_bytes
    }

    /// Records and submits `count` steps; nothing is read back.
    pub fn advance_steps(&mut self, count: u64) {
        let mut encoder = self.gpu.encoder();
        for _ in 0..count {
            self.encode_step(&mut encoder);
        }
        self.gpu.submit(encoder);
    }

    fn encode_step(&mut self, encoder: &mut wgpu::CommandEncoder) {
        if let Some(every) = self.regularisation_every
            && self.steps > 0
            && self.steps.is_multiple_of(every.max(1))
        {
            self.grid.encode(encoder);
            self.shepard.encode(encoder);
            self.apply_filtered.encode(encoder);
        }
        let mut stages = DeviceStages { sim: self, encoder };
        let stages_table = stages.sim.integrator.stages();
        run_stages(stages_table, &mut stages).expect("device stages do not fail when recorded");
        self.signals.encode(encoder);
        self.finish.encode_one(encoder);
        self.steps += 1;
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
        let clock = gpu.precision.decode(
            &gpu.read(&self.clock, 5 * gpu.precision.bytes() as u64)
                .map_err(device)?,
        );
        let flags = gpu.read_u32(&self.flags, 4).map_err(device)?;
        sim.time = clock[1];
        sim.dt = clock[0];
        sim.steps = self.steps;
        sim.wall_collisions = self.wall_collisions_at_upload + flags[1] as u64;
        sim.set_signals(clock[4], clock[3]);
        let removed = flags[3] as u64;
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
        for bad in [flags[0], flags[2]] {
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

/// The kind code of a particle removed on the device (signals.wgsl).
const REMOVED: u32 = 255;

/// The stage operations as compute passes recorded into one command encoder.
struct DeviceStages<'a, const D: usize> {
    sim: &'a GpuSimulation<D>,
    encoder: &'a mut wgpu::CommandEncoder,
}

impl<const D: usize> StageOps for DeviceStages<'_, D> {
    type Error = GpuError;

    fn save_base(&mut self) {
        let p = &self.sim.particles;
        self.encoder
            .copy_buffer_to_buffer(&p.state, 0, &p.base, 0, None);
    }

    fn rates(&mut self, terms: Terms) -> Result<(), GpuError> {
        debug_assert_eq!(terms, Terms::All);
        self.sim.grid.encode(self.encoder);
        self.sim.walls.encode(self.encoder);
        self.sim.soil.encode(self.encoder);
        Ok(())
    }

    fn advance(&mut self, c: f64, from: RateSlot) {
        if let Some((_, _, k)) = self
            .sim
            .advances
            .iter()
            .find(|(c2, f2, _)| *c2 == c && *f2 == from)
        {
            k.encode(self.encoder);
        }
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
        unreachable!("refused by GpuSimulation::new")
    }

    fn drift(&mut self) {
        unreachable!("refused by GpuSimulation::new")
    }

    fn verlet_update(&mut self) {
        unreachable!("refused by GpuSimulation::new")
    }
}
