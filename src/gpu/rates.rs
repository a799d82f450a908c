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
use super::params::{RateParams, RateSizes, SearchParams, SearchSizes, xyz};
use crate::boundaries::shaders as boundary_shaders;
use crate::dynamics::Terms;
use crate::kernel::KernelKind;
use crate::materials::soil::shaders as soil_shaders;
use crate::materials::water::shaders as water_shaders;
use crate::math::Vector;
use crate::particles::{Kind, Particles};
use crate::shader_types::ShaderStruct;
use crate::simulation::Physics;

/// The cell edge of the device grid: that of the CPU list's grid (half its build radius).
pub fn cell_size<const D: usize>(physics: &Physics<D>) -> f64 {
    0.5 * (physics.kernel.support_radius() + physics.neighbour_skin)
}

/// A module of a pass's WGSL source. Every pipeline starts with the precision's prelude and
/// `common.wgsl` ([`Gpu::pipeline`]); a pass names the rest, in order ([`compose`]).
pub enum Module<'a> {
    /// `const DIM` and the state layout of the declared fields (`StateLayout::wgsl`).
    Layout,
    /// `const KERNEL`, the kernel the neighbour passes evaluate (`search.wgsl`).
    Kernel(KernelKind),
    /// The neighbour search over the device cell list (`search.wgsl`).
    Search,
    /// The declarations of the pass's parameter structs ([`ShaderStruct::wgsl`]).
    Structs(String),
    /// Constants generated on the host (the names of a buffer's slots: [`super::params`]).
    Constants(String),
    /// The rows of the material table, for a pass that binds it as `materials`
    /// ([`crate::materials::device_rows_wgsl`]: `soil_row(m)`, `water_row(m)`, ...).
    MaterialRows,
    /// The pair terms of the discrete equations (`equations.wgsl`, those of
    /// [`crate::dynamics::equations`]).
    Equations,
    /// A WGSL source file.
    Wgsl(&'a str),
}

/// The WGSL source of a pass over `particles` in `D` dimensions, its modules in order.
pub fn compose<const D: usize>(particles: &DeviceParticles, modules: &[Module]) -> String {
    let parts: Vec<String> = modules
        .iter()
        .map(|m| match m {
            Module::Layout => format!("const DIM: u32 = {D}u;\n{}", particles.layout.wgsl()),
            Module::Kernel(kind) => {
                let code = match kind {
                    KernelKind::WendlandC2 => 0,
                    KernelKind::CubicSpline => 1,
                };
                format!("const KERNEL: u32 = {code}u;")
            }
            Module::Search => include_str!("shaders/search.wgsl").to_string(),
            Module::Structs(declarations) | Module::Constants(declarations) => declarations.clone(),
            Module::MaterialRows => crate::materials::device_rows_wgsl(),
            Module::Equations => super::equations::SOURCE.to_string(),
            Module::Wgsl(source) => source.to_string(),
        })
        .collect();
    parts.join("\n")
}

/// The declarations of the parameter structs `sizes: S` and `params: P` of a pass.
pub fn structs<S: ShaderStruct<u32>, P: ShaderStruct<f64>>() -> String {
    format!("{}\n{}", S::wgsl(), P::wgsl())
}

/// The neighbour-search parameters of the passes.
pub fn search_parameters<const D: usize>(
    particles: &DeviceParticles,
    physics: &Physics<D>,
    grid: &GpuGrid,
    lower: &Vector<D>,
) -> (SearchSizes, SearchParams) {
    let support = physics.kernel.support_radius();
    let cell = cell_size(physics);
    let reach = (support / cell - 1e-12).ceil().max(1.0) as u32;
    let (dims, ncells) = grid.dims();
    let sizes = SearchSizes {
        n: particles.n as u32,
        dims,
        cells: ncells as u32,
        reach,
    };
    let mut origin = [0.0; 3];
    for a in 0..D {
        origin[a] = lower[a];
    }
    let params = SearchParams {
        origin,
        inverse_cell: 1.0 / cell,
        h: physics.kernel.smoothing_length(),
        support2: support * support,
        kernel_norm: physics.kernel.normalisation(),
    };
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
        let (search_sizes, search_params) = search_parameters(particles, physics, grid, &lower);
        let av = physics.artificial_viscosity;
        let diffusion = physics.density_diffusion;
        let mut sizes = RateSizes {
            search: search_sizes,
            artificial_viscosity: av.is_some(),
            xsph: physics.xsph.is_some(),
            damping: physics.damping.is_some(),
            density_diffusion: diffusion.is_some(),
            hydrostatic_correction: diffusion.is_some_and(|d| d.hydrostatic_correction),
            kinematics_only: false,
        };
        let all = gpu.u32_struct("rate sizes", &sizes);
        sizes.kinematics_only = true;
        let kinematics = gpu.u32_struct("kinematic rate sizes", &sizes);
        let params = RateParams {
            search: search_params,
            gravity: xyz(&physics.gravity),
            alpha: av.map_or(0.0, |a| a.alpha),
            beta: av.map_or(0.0, |a| a.beta),
            xsph_epsilon: physics.xsph.unwrap_or(0.0),
            delta: diffusion.map_or(0.0, |d| d.delta),
        };
        let params = gpu.real_struct("rate params", &params);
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
            let source = compose::<D>(
                particles,
                &[
                    Module::Layout,
                    Module::Kernel(physics.kernel.kind()),
                    Module::Structs(structs::<RateSizes, RateParams>()),
                    Module::Search,
                    Module::MaterialRows,
                    Module::Equations,
                    Module::Wgsl(shared),
                    Module::Wgsl(file),
                ],
            );
            let pipeline = gpu.pipeline(entry, &source, entry);
            let bind = |sizes: &wgpu::Buffer| {
                let mut buffers = vec![
                    sizes,
                    &params,
                    &table,
                    &particles.kind_material,
                    &particles.state,
                    &particles.mass,
                    &grid.cell_start,
                    &grid.sorted,
                    &particles.rates,
                ];
                if kind.is_material() {
                    buffers.push(&particles.asleep);
                }
                gpu.bind(&pipeline, &buffers)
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
