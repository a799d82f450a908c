//! The constraint on the device, applied by the update kernel `shaders/update.wgsl`: for soil
//! (`shaders/drucker_prager.wgsl`) the per-particle Drucker-Prager return mapping of
//! [`DruckerPrager::return_mapping`] and, for the default soil density,
//! [`DruckerPrager::density_at`]; for water (`shaders/water.wgsl`) the equation of state of
//! [`crate::materials::Water::constrain`]; the material table the shaders read.

use super::context::{Gpu, GpuError, groups};
use super::device::DeviceParticles;
use super::rates::{constants, u32_bytes};
use crate::materials::{DruckerPrager, Material};
use crate::particles::Particles;

/// Reals per material in the device table.
pub const MATERIAL_STRIDE: usize = 8;

/// The material table of the shaders: per soil `alpha_phi`, `alpha_psi`, `k_c`, `G`, `K`,
/// `rho_0`, per water `rho_0`, `B`, `gamma`, 1 if tension is allowed, `nu`; two entries left for
/// the rate passes (wave speed, damping rate).
pub fn material_table(materials: &[Material]) -> Vec<f64> {
    materials
        .iter()
        .flat_map(|m| match m {
            Material::Soil(DruckerPrager {
                density,
                shear_modulus,
                bulk_modulus,
                alpha_phi,
                alpha_psi,
                k_c,
                ..
            }) => [
                *alpha_phi,
                *alpha_psi,
                *k_c,
                *shear_modulus,
                *bulk_modulus,
                *density,
                0.0,
                0.0,
            ],
            Material::Water(w) => [
                w.density,
                w.stiffness,
                w.exponent,
                f64::from(u8::from(w.tension)),
                w.viscosity,
                0.0,
                0.0,
                0.0,
            ],
        })
        .collect()
}

/// The source of the update kernel (`shaders/update.wgsl`) with the constraints it applies.
pub fn update_source<const D: usize>(particles: &DeviceParticles) -> String {
    format!(
        "{}\n{}\n{}\n{}",
        constants::<D>(particles),
        include_str!("shaders/drucker_prager.wgsl"),
        include_str!("shaders/water.wgsl"),
        include_str!("shaders/update.wgsl")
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
        let sizes = u32_bytes(&[n as u32, density_from_stress as u32, 0]);
        let pipeline = gpu.pipeline("constraint", &update_source::<D>(&device), "update");
        let bind = gpu.bind(
            &pipeline,
            &[
                &gpu.storage("constraint sizes", &sizes),
                &gpu.storage("zero step", &p.encode(&[0.0])),
                &gpu.storage("clock", &p.encode(&[0.0; 5])),
                &device.kind_material,
                &gpu.storage("materials", &p.encode(&material_table(materials))),
                &device.base,
                &device.rates,
                &device.state,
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
