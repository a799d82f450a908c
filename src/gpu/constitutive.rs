//! The soil constraint pass on the device (`shaders/constitutive.wgsl`): the per-particle
//! Drucker-Prager return mapping of [`DruckerPrager::return_mapping`] and, for the default
//! soil density, [`DruckerPrager::density_at`].

use super::context::{Gpu, GpuError, groups};
use crate::materials::{DruckerPrager, Material};
use crate::particles::Particles;

/// Reals per material in the device table.
const MATERIAL_STRIDE: usize = 8;

/// The material table of the constitutive shaders: per material `alpha_phi`, `alpha_psi`,
/// `k_c`, `G`, `K`, `rho_0` (zeros for water, which the pass skips).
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
            Material::Water(_) => [0.0; MATERIAL_STRIDE],
        })
        .collect()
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

/// Device buffers of the fields the constraint reads and writes, for one set of particles.
pub struct ConstraintPass {
    n: usize,
    pipeline: wgpu::ComputePipeline,
    bind: wgpu::BindGroup,
    /// Stress, 9 reals per particle, column-major.
    pub sigma: wgpu::Buffer,
    /// Equivalent plastic strain.
    pub eps_p: wgpu::Buffer,
    /// Density.
    pub rho: wgpu::Buffer,
}

impl ConstraintPass {
    /// Uploads the particles' kind, material, stress, plastic strain and density.
    pub fn new<const D: usize>(
        gpu: &Gpu,
        particles: &Particles<D>,
        materials: &[Material],
        density_from_stress: bool,
    ) -> ConstraintPass {
        let n = particles.len();
        let p = gpu.precision;
        let u32s = |v: Vec<u32>| -> Vec<u8> { v.iter().flat_map(|x| x.to_le_bytes()).collect() };
        let sizes = gpu.storage(
            "constraint sizes",
            &u32s(vec![n as u32, density_from_stress as u32]),
        );
        let kind = gpu.storage(
            "kind",
            &u32s(particles.kind.iter().map(|&k| k as u32).collect()),
        );
        let material = gpu.storage(
            "material",
            &u32s(particles.material.iter().map(|&m| m as u32).collect()),
        );
        let table = gpu.storage("materials", &p.encode(&material_table(materials)));
        let s = &particles.state;
        let flat: Vec<f64> = s.sigma.iter().flat_map(|t| t.iter().copied()).collect();
        let sigma = gpu.storage("sigma", &p.encode(&flat));
        let eps_p = gpu.storage("eps_p", &p.encode(&s.eps_p));
        let rho = gpu.storage("rho", &p.encode(&s.rho));
        let source = format!(
            "{}\n{}",
            include_str!("shaders/drucker_prager.wgsl"),
            include_str!("shaders/constitutive.wgsl")
        );
        let pipeline = gpu.pipeline("return_mapping", &source, "return_mapping_pass");
        let bind = gpu.bind(
            &pipeline,
            &[&sizes, &kind, &material, &table, &sigma, &eps_p, &rho],
        );
        ConstraintPass {
            n,
            pipeline,
            bind,
            sigma,
            eps_p,
            rho,
        }
    }

    /// Records the pass into `encoder`.
    pub fn encode(&self, encoder: &mut wgpu::CommandEncoder) {
        Gpu::dispatch(encoder, &self.pipeline, &self.bind, groups(self.n));
    }

    /// Runs the pass and reads back the fields it writes.
    pub fn run(&self, gpu: &Gpu) -> Result<ConstrainedFields, GpuError> {
        let mut encoder = gpu.encoder();
        self.encode(&mut encoder);
        gpu.submit(encoder);
        let p = gpu.precision;
        let real = p.bytes() as u64;
        Ok(ConstrainedFields {
            sigma: p.decode(&gpu.read(&self.sigma, 9 * real * self.n as u64)?),
            eps_p: p.decode(&gpu.read(&self.eps_p, real * self.n as u64)?),
            rho: p.decode(&gpu.read(&self.rho, real * self.n as u64)?),
        })
    }
}
