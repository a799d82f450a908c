//! The soil right-hand side on the device (`shaders/soil_rates.wgsl`): the same rates as
//! [`crate::dynamics::granular::soil_rates`], its neighbours found in the device cell list
//! ([`GpuGrid`]) instead of a Verlet list.

use super::constitutive::material_table;
use super::context::{Gpu, groups};
use super::device::DeviceParticles;
use super::grid::GpuGrid;
use crate::kernel::KernelKind;
use crate::materials::Material;
use crate::math::Vector;
use crate::simulation::Physics;

/// The cell edge of the device grid: that of the CPU list's grid (half its build radius).
pub fn cell_size<const D: usize>(physics: &Physics<D>) -> f64 {
    0.5 * (physics.kernel.support_radius() + physics.neighbour_skin)
}

/// The WGSL constants every pass over the state shares: dimension and state layout.
pub fn constants<const D: usize>(particles: &DeviceParticles) -> String {
    format!("const DIM: u32 = {D}u;\n{}", particles.layout.wgsl())
}

/// The source of a neighbour pass: the constants, the kernel, the shared search functions and
/// its own file.
pub fn neighbour_pass_source<const D: usize>(
    particles: &DeviceParticles,
    kernel: KernelKind,
    pass: &str,
) -> String {
    let kernel = match kernel {
        KernelKind::WendlandC2 => 0,
        KernelKind::CubicSpline => 1,
    };
    format!(
        "{}\nconst KERNEL: u32 = {kernel}u;\n{}\n{pass}",
        constants::<D>(particles),
        include_str!("shaders/search.wgsl")
    )
}

/// The neighbour-search parameters of the passes: `sizes` (u32: n, dims (3), cell count, cell
/// reach) and `params` (reals: origin (3), inverse cell size, h, support radius^2, kernel
/// normalisation), each followed by a pass's own entries.
pub fn search_parameters<const D: usize>(
    particles: &DeviceParticles,
    physics: &Physics<D>,
    grid: &GpuGrid,
    lower: &Vector<D>,
) -> (Vec<u32>, Vec<f64>) {
    let support = physics.kernel.support_radius();
    let cell = cell_size(physics);
    let reach = (support / cell - 1e-12).ceil().max(1.0) as u32;
    let (dims, ncells) = grid.dims();
    let sizes = vec![
        particles.n as u32,
        dims[0],
        dims[1],
        dims[2],
        ncells as u32,
        reach,
    ];
    let mut params = vec![0.0; 7];
    for a in 0..D {
        params[a] = lower[a];
    }
    params[3] = 1.0 / cell;
    params[4] = physics.kernel.smoothing_length();
    params[5] = support * support;
    params[6] = physics.kernel.normalisation();
    (sizes, params)
}

/// The soil rates of the device particles into their `rates` buffer.
pub struct SoilRatesPass {
    n: usize,
    pipeline: wgpu::ComputePipeline,
    bind: wgpu::BindGroup,
}

impl SoilRatesPass {
    /// The pass over `particles`, their neighbours in `grid` (built on their state), the grid's
    /// region starting at `lower`.
    pub fn new<const D: usize>(
        gpu: &Gpu,
        particles: &DeviceParticles,
        physics: &Physics<D>,
        grid: &GpuGrid,
        lower: Vector<D>,
    ) -> SoilRatesPass {
        let p = gpu.precision;
        let (mut sizes, mut params) = search_parameters(particles, physics, grid, &lower);
        let av = physics.artificial_viscosity;
        sizes.extend([
            av.is_some() as u32,
            physics.xsph.is_some() as u32,
            physics.damping.is_some() as u32,
        ]);
        let sizes: Vec<u8> = sizes.iter().flat_map(|v| v.to_le_bytes()).collect();
        let sizes = gpu.storage("soil sizes", &sizes);
        params.resize(13, 0.0);
        for a in 0..D {
            params[7 + a] = physics.gravity[a];
        }
        params[10] = av.map_or(0.0, |a| a.alpha);
        params[11] = av.map_or(0.0, |a| a.beta);
        params[12] = physics.xsph.unwrap_or(0.0);
        let params = gpu.storage("soil params", &p.encode(&params));
        let mut table = material_table(&physics.materials);
        let hh = physics.kernel.smoothing_length().powi(2);
        for (k, m) in physics.materials.iter().enumerate() {
            table[8 * k + 6] = m.wave_speed();
            if let (Material::Soil(m), Some(xi)) = (m, physics.damping) {
                table[8 * k + 7] = xi * (m.youngs_modulus / (m.density * hh)).sqrt();
            }
        }
        let table = gpu.storage("soil materials", &p.encode(&table));
        let source = neighbour_pass_source::<D>(
            particles,
            physics.kernel.kind(),
            include_str!("shaders/soil_rates.wgsl"),
        );
        let pipeline = gpu.pipeline("soil_rates", &source, "soil_rates");
        let bind = gpu.bind(
            &pipeline,
            &[
                &sizes,
                &params,
                &table,
                &particles.kind_material,
                &particles.state,
                &particles.mass,
                &grid.cell_start,
                &grid.sorted,
                &particles.rates,
            ],
        );
        SoilRatesPass {
            n: particles.n,
            pipeline,
            bind,
        }
    }

    /// Records the pass into `encoder`.
    pub fn encode(&self, encoder: &mut wgpu::CommandEncoder) {
        Gpu::dispatch(encoder, &self.pipeline, &self.bind, groups(self.n));
    }
}
