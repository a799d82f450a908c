//! The right-hand side on the device: one pass per kind of particle present, each the same
//! rates as its CPU counterpart, the neighbours found in the device cell list ([`GpuGrid`])
//! instead of a Verlet list: soil (`materials/soil/shaders/soil_rates.wgsl`, the soil's
//! [`crate::materials::MaterialModel::rates`]), water (`materials/water/shaders/water_rates.wgsl`)
//! and the particles of rigid bodies (`boundaries/shaders/boundary_rates.wgsl`,
//! [`crate::boundaries::body_force::boundary_acceleration`]).

use super::constitutive::material_table;
use super::context::{Gpu, groups};
use super::device::DeviceParticles;
use super::grid::GpuGrid;
use crate::boundaries::shaders as boundary_shaders;
use crate::dynamics::Terms;
use crate::kernel::KernelKind;
use crate::materials::soil::shaders as soil_shaders;
use crate::materials::water::shaders as water_shaders;
use crate::math::Vector;
use crate::particles::{Kind, Particles};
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

/// The rates of the device particles into their `rates` buffer: a pass for each kind of particle
/// present, in two variants (every rate; the kinematic rates only, for the second half of
/// symplectic Euler, which leaves the acceleration and the approach rate as they are).
pub struct RatesPass {
    n: usize,
    pipelines: Vec<wgpu::ComputePipeline>,
    /// Bind groups by pipeline: every rate, kinematics only.
    binds: Vec<[wgpu::BindGroup; 2]>,
}

impl RatesPass {
    /// The passes over `particles` (`host` the same particles on the host, for their kinds),
    /// their neighbours in `grid` (built on their state), the grid's region starting at `lower`.
    pub fn new<const D: usize>(
        gpu: &Gpu,
        particles: &DeviceParticles,
        host: &Particles<D>,
        physics: &Physics<D>,
        grid: &GpuGrid,
        lower: Vector<D>,
        damping_rates: &[f64],
    ) -> RatesPass {
        let p = gpu.precision;
        let (mut sizes, mut params) = search_parameters(particles, physics, grid, &lower);
        let av = physics.artificial_viscosity;
        let diffusion = physics.density_diffusion;
        sizes.extend([
            av.is_some() as u32,
            physics.xsph.is_some() as u32,
            physics.damping.is_some() as u32,
            diffusion.is_some() as u32,
            diffusion.is_some_and(|d| d.hydrostatic_correction) as u32,
            0,
        ]);
        let all = gpu.storage("rate sizes", &u32_bytes(&sizes));
        sizes[11] = 1;
        let kinematics = gpu.storage("kinematic rate sizes", &u32_bytes(&sizes));
        params.resize(14, 0.0);
        for a in 0..D {
            params[7 + a] = physics.gravity[a];
        }
        params[10] = av.map_or(0.0, |a| a.alpha);
        params[11] = av.map_or(0.0, |a| a.beta);
        params[12] = physics.xsph.unwrap_or(0.0);
        params[13] = diffusion.map_or(0.0, |d| d.delta);
        let params = gpu.storage("rate params", &p.encode(&params));
        let table = material_table(&physics.materials, damping_rates);
        let table = gpu.storage("rate materials", &p.encode(&table));
        let shared = include_str!("shaders/material_rates.wgsl");
        let mut pipelines = Vec::new();
        let mut binds = Vec::new();
        for (kind, entry, file) in [
            (Kind::Soil, "soil_rates", soil_shaders::RATES),
            (Kind::Water, "water_rates", water_shaders::RATES),
            (Kind::Rigid, "boundary_rates", boundary_shaders::BODY_FORCE),
        ] {
            if !host.kind.contains(&kind) {
                continue;
            }
            let source = neighbour_pass_source::<D>(
                particles,
                physics.kernel.kind(),
                &format!("{shared}\n{file}"),
            );
            let pipeline = gpu.pipeline(entry, &source, entry);
            let bind = |sizes: &wgpu::Buffer| {
                gpu.bind(
                    &pipeline,
                    &[
                        sizes,
                        &params,
                        &table,
                        &particles.kind_material,
                        &particles.state,
                        &particles.mass,
                        &grid.cell_start,
                        &grid.sorted,
                        &particles.rates,
                    ],
                )
            };
            binds.push([bind(&all), bind(&kinematics)]);
            pipelines.push(pipeline);
        }
        RatesPass {
            n: particles.n,
            pipelines,
            binds,
        }
    }

    /// Records the passes of `terms` into `encoder` (every rate is written for
    /// [`Terms::Momentum`]: the kinematic ones are written again before they are used).
    pub fn encode(&self, encoder: &mut wgpu::CommandEncoder, terms: Terms) {
        let variant = usize::from(terms == Terms::Kinematics);
        for (pipeline, binds) in self.pipelines.iter().zip(&self.binds) {
            Gpu::dispatch(encoder, pipeline, &binds[variant], groups(self.n));
        }
    }
}

/// Little-endian bytes of `v`.
pub(crate) fn u32_bytes(v: &[u32]) -> Vec<u8> {
    v.iter().flat_map(|x| x.to_le_bytes()).collect()
}
