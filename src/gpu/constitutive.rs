//! The constraint on the device, applied by the update kernel `shaders/update.wgsl`: for soil
//! (`materials/soil/shaders/drucker_prager.wgsl`) the per-particle Drucker-Prager return
//! mapping of [`crate::materials::DruckerPrager::return_mapping`] and, for the default soil
//! density, [`crate::materials::DruckerPrager::density_at`]; for water
//! (`materials/water/shaders/water.wgsl`) the equation of state of
//! [`crate::materials::Water::constrain`]; the material table the shaders read.

use super::context::{Gpu, GpuError, groups};
use super::device::DeviceParticles;
use super::params::{Clock, UpdateParams, UpdateSizes};
use super::rates::{Module, compose, structs};
use crate::materials::soil::shaders as soil_shaders;
use crate::materials::water::shaders as water_shaders;
use crate::materials::{MATERIAL_STRIDE, Material};
use crate::particles::Particles;
use crate::shader_types::ShaderStruct;

/// The material table of the shaders: each model's row ([`Material::device_row`]), its damping
/// rate among them (`damping_rates`, one per material: [`crate::simulation::Simulation::damping_rates`]).
/// A model without a device row is refused before this is built
/// ([`crate::simulation::Pass::refusal`]).
pub fn material_table(materials: &[Material], damping_rates: &[f64]) -> Vec<f64> {
    materials
        .iter()
        .enumerate()
        .flat_map(|(k, m)| {
            m.device_row(damping_rates.get(k).copied().unwrap_or(0.0))
                .unwrap_or([0.0; MATERIAL_STRIDE])
        })
        .collect()
}

/// The source of the update kernel (`shaders/update.wgsl`) with the constraints it applies.
pub fn update_source<const D: usize>(particles: &DeviceParticles) -> String {
    compose::<D>(
        particles,
        &[
            Module::Layout,
            Module::Structs(structs::<UpdateSizes, UpdateParams>()),
            Module::Structs(Clock::wgsl()),
            Module::MaterialRows,
            Module::Wgsl(soil_shaders::CONSTITUTIVE),
            Module::Wgsl(water_shaders::EQUATION_OF_STATE),
            Module::Wgsl(include_str!("shaders/update.wgsl")),
        ],
    )
}

/// The fields the constraint pass writes, read back.
pub struct ConstrainedFields {
    /// Stress, 9 per particle, column-major.
    pub sigma: Vec<f64>,
    /// Equivalent plastic strain.
    pub eps_p: Vec<f64>,
    /// Density.
    pub rho: Vec<f64>,
}

/// The constraint alone, for checking it against the CPU: the integrators' update kernel
/// (`shaders/update.wgsl`, the one the step runs) with a zero step, `phi <- base + 0 k`, so
/// that what it changes is the constraint's doing.
pub struct ConstraintPass<const D: usize> {
    pipeline: wgpu::ComputePipeline,
    bind: wgpu::BindGroup,
    particles: DeviceParticles,
    host: Particles<D>,
}

impl<const D: usize> ConstraintPass<D> {
    /// Uploads the particles.
    pub fn new(
        gpu: &Gpu,
        particles: &Particles<D>,
        materials: &[Material],
        density_from_stress: bool,
    ) -> ConstraintPass<D> {
        let n = particles.len();
        let p = gpu.precision;
        let device = DeviceParticles::upload(gpu, particles, false);
        let sizes = UpdateSizes {
            n: n as u32,
            density_from_stress,
            operation: 0,
        };
        let pipeline = gpu.pipeline("constraint", &update_source::<D>(&device), "update");
        let bind = gpu.bind(
            &pipeline,
            &[
                &gpu.u32_struct("constraint sizes", &sizes),
                &gpu.real_struct("zero step", &UpdateParams { coefficient: 0.0 }),
                &gpu.real_struct("clock", &Clock::default()),
                &device.kind_material,
                &gpu.storage("materials", &p.encode(&material_table(materials, &[]))),
                &device.base,
                &device.rates,
                &device.state,
                &device.asleep,
            ],
        );
        ConstraintPass {
            pipeline,
            bind,
            particles: device,
            host: particles.clone(),
        }
    }

    /// Runs the pass and reads back the fields it writes.
    pub fn run(&mut self, gpu: &Gpu) -> Result<ConstrainedFields, GpuError> {
        let mut encoder = gpu.encoder();
        Gpu::dispatch(
            &mut encoder,
            &self.pipeline,
            &self.bind,
            groups(self.particles.n),
        );
        gpu.submit(encoder);
        self.particles.download(gpu, &mut self.host)?;
        let s = &self.host.state;
        Ok(ConstrainedFields {
            sigma: s.sigma.iter().flat_map(|t| t.iter().copied()).collect(),
            eps_p: s.eps_p.clone(),
            rho: s.rho.clone(),
        })
    }
}
