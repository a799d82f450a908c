//! The soil right-hand side on the device (`shaders/soil_rates.wgsl`): the same rates as
//! [`crate::dynamics::granular::soil_rates`], its neighbours found in the device cell list
//! ([`GpuGrid`]) instead of a Verlet list.

use super::constitutive::material_table;
use super::context::{Gpu, GpuError, groups};
use super::grid::GpuGrid;
use crate::kernel::KernelKind;
use crate::math::Vector;
use crate::particles::Particles;
use crate::simulation::Physics;

/// Reals per particle of the rates buffer: x (D), v (D), rho, sigma (9), eps_eq, eps_p, approach.
pub fn rate_stride(d: usize) -> usize {
    2 * d + 13
}

/// The soil rates of one set of particles, with the buffers it reads.
pub struct SoilRatesPass {
    n: usize,
    pipeline: wgpu::ComputePipeline,
    bind: wgpu::BindGroup,
    /// The cell list the neighbour loops read.
    pub grid: GpuGrid,
    /// The rates, [`rate_stride`] reals per particle (zero for other kinds).
    pub rates: wgpu::Buffer,
}

impl SoilRatesPass {
    /// Uploads the particles (as they are: the wall values already extrapolated) and the
    /// physics, over the region `[lower, upper]`.
    pub fn new<const D: usize>(
        gpu: &Gpu,
        particles: &Particles<D>,
        physics: &Physics<D>,
        lower: Vector<D>,
        upper: Vector<D>,
    ) -> SoilRatesPass {
        let n = particles.len();
        let p = gpu.precision;
        let s = &particles.state;
        let flat =
            |v: &[Vector<D>]| -> Vec<f64> { v.iter().flat_map(|x| x.iter().copied()).collect() };
        let x = gpu.storage("x", &p.encode(&flat(&s.x)));
        let v = gpu.storage("v", &p.encode(&flat(&s.v)));
        let rho_mass: Vec<f64> = (0..n).flat_map(|i| [s.rho[i], particles.mass[i]]).collect();
        let rho_mass = gpu.storage("rho, mass", &p.encode(&rho_mass));
        let sigma: Vec<f64> = s.sigma.iter().flat_map(|t| t.iter().copied()).collect();
        let sigma = gpu.storage("sigma", &p.encode(&sigma));
        let kind_material: Vec<u8> = (0..n)
            .flat_map(|i| {
                (particles.kind[i] as u32 | (particles.material[i] as u32) << 8).to_le_bytes()
            })
            .collect();
        let kind_material = gpu.storage("kind, material", &kind_material);
        // The cell list of the CPU simulation: cells of half the list's build radius, which
        // is no smaller than the support radius.
        let support = physics.kernel.support_radius();
        let cell = 0.5 * (support + physics.neighbour_skin);
        let grid = GpuGrid::new(gpu, lower, upper, cell, n, &x);
        let reach = (support / cell - 1e-12).ceil().max(1.0) as u32;
        let h = physics.kernel.smoothing_length();
        let (dims, ncells) = grid.dims();
        let av = physics.artificial_viscosity;
        let sizes: Vec<u8> = [
            n as u32,
            dims[0],
            dims[1],
            dims[2],
            ncells as u32,
            reach,
            match physics.kernel.kind() {
                KernelKind::WendlandC2 => 0,
                KernelKind::CubicSpline => 1,
            },
            av.is_some() as u32,
            physics.xsph.is_some() as u32,
            physics.damping.is_some() as u32,
        ]
        .iter()
        .flat_map(|v| v.to_le_bytes())
        .collect();
        let sizes = gpu.storage("soil sizes", &sizes);
        let mut params = vec![0.0; 13];
        for a in 0..D {
            params[a] = lower[a];
            params[7 + a] = physics.gravity[a];
        }
        params[3] = 1.0 / cell;
        params[4] = h;
        params[5] = support * support;
        params[6] = physics.kernel.normalisation();
        params[10] = av.map_or(0.0, |a| a.alpha);
        params[11] = av.map_or(0.0, |a| a.beta);
        params[12] = physics.xsph.unwrap_or(0.0);
        let params = gpu.storage("soil params", &p.encode(&params));
        let mut table = material_table(&physics.materials);
        let hh = h * h;
        for (k, m) in physics.materials.iter().enumerate() {
            table[8 * k + 6] = m.wave_speed();
            if let (crate::materials::Material::Soil(m), Some(xi)) = (m, physics.damping) {
                table[8 * k + 7] = xi * (m.youngs_modulus / (m.density * hh)).sqrt();
            }
        }
        let table = gpu.storage("soil materials", &p.encode(&table));
        let rates = gpu.zeroed("rates", (rate_stride(D) * n * p.bytes()) as u64);
        let source = format!(
            "const DIM: u32 = {D}u;\n{}",
            include_str!("shaders/soil_rates.wgsl")
        );
        let pipeline = gpu.pipeline("soil_rates", &source, "soil_rates");
        let bind = gpu.bind(
            &pipeline,
            &[
                &sizes,
                &params,
                &table,
                &kind_material,
                &x,
                &v,
                &rho_mass,
                &sigma,
                &grid.cell_start,
                &grid.sorted,
                &rates,
            ],
        );
        SoilRatesPass {
            n,
            pipeline,
            bind,
            grid,
            rates,
        }
    }

    /// Records the pass (the rates of the current buffers) into `encoder`.
    pub fn encode(&self, encoder: &mut wgpu::CommandEncoder) {
        Gpu::dispatch(encoder, &self.pipeline, &self.bind, groups(self.n));
    }

    /// Builds the cell list, evaluates the rates and reads them back.
    pub fn run<const D: usize>(&self, gpu: &Gpu) -> Result<Vec<f64>, GpuError> {
        self.grid
            .build(gpu)?
            .map_err(|e| GpuError::OutsideGrid { index: e.index })?;
        let mut encoder = gpu.encoder();
        self.encode(&mut encoder);
        gpu.submit(encoder);
        let bytes = (rate_stride(D) * self.n * gpu.precision.bytes()) as u64;
        Ok(gpu.precision.decode(&gpu.read(&self.rates, bytes)?))
    }
}
