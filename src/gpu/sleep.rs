//! Soil that sleeps, on the device: the three sweeps of [`update_sleep`] as compute passes
//! (`simulation/sleep/shaders`): the moving particles (the bodies' flags set by the host from
//! [`RigidBody::speed_bound`], a few words per step), `margin` growths of that set by a kernel
//! support over the device cell list, and the settling that puts to sleep or wakes each material
//! particle. The flags live in [`DeviceParticles::asleep`]; the rate, update and filter passes
//! leave a sleeping particle as it is, as the CPU's do.
//!
//! [`update_sleep`]: crate::simulation::sleep::update_sleep

use super::context::Gpu;
use super::device::DeviceParticles;
use super::grid::GpuGrid;
use super::params::{
    Clock, Count, SearchParams, SearchSizes, SleepGrowParams, SleepGrowSizes, SleepParams,
};
use super::rates::{Module, compose, structs, u32_bytes};
use super::step::ComputePass;
use crate::kernel::KernelKind;
use crate::rigid::RigidBody;
use crate::shader_types::ShaderStruct;
use crate::simulation::sleep::{SleepSettings, Zone, shaders};

/// Reals per body in the zones' buffer ([`Zone::words`]): the centre, padded to three, and the
/// square of the radius.
const ZONE_STRIDE: usize = 4;

/// The sleep pass of a simulation on the device.
pub struct DeviceSleep {
    speed: f64,
    body_zone: f64,
    /// 1 for each body whose particles may move at `speed` or faster in the coming step.
    body_moves: wgpu::Buffer,
    /// Each body's zone ([`Zone`]): its centre (three reals) and the square of its radius, 0
    /// for a body that does not move or where the scene keeps no zone.
    zones: wgpu::Buffer,
    moving: ComputePass,
    /// The growths, alternating between the two sets (the first reads the moving set).
    grow: [ComputePass; 2],
    margin: u32,
    /// The settling, reading the set the last growth wrote.
    settle: ComputePass,
}

impl DeviceSleep {
    /// The passes over `particles` with neighbours in `grid`, for `bodies` bodies.
    pub fn new<const D: usize>(
        gpu: &Gpu,
        settings: &SleepSettings,
        particles: &DeviceParticles,
        (grid, search_sizes, search_params): (&GpuGrid, &SearchSizes, &SearchParams),
        kernel: KernelKind,
        (bodies, clock): (usize, &wgpu::Buffer),
    ) -> DeviceSleep {
        let n = particles.n;
        let count = gpu.u32_struct("sleep count", &Count { n: n as u32 });
        let params = gpu.real_struct(
            "sleep params",
            &SleepParams {
                speed2: settings.speed * settings.speed,
                settle_time: settings.settle_time,
                wake_speed2: settings.wake_speed * settings.wake_speed,
                average: settings.average,
            },
        );
        let body_moves = gpu.storage("body moves", &u32_bytes(&vec![0; bodies.max(1)]));
        let zones = gpu.storage(
            "body zones",
            &gpu.precision
                .encode(&vec![0.0; ZONE_STRIDE * bodies.max(1)]),
        );
        let sets = [
            gpu.zeroed("level", 4 * n as u64),
            gpu.zeroed("grown", 4 * n as u64),
        ];
        let moving = ComputePass::new(
            gpu,
            "sleep_moving",
            &compose::<D>(
                particles,
                &[
                    Module::Layout,
                    Module::Structs(structs::<Count, SleepParams>()),
                    Module::Structs(Clock::wgsl()),
                    Module::Wgsl(shaders::MOVING),
                ],
            ),
            "moving",
            &[
                &count,
                &params,
                &particles.kind_material,
                &particles.state,
                &body_moves,
                &particles.asleep,
                &sets[0],
                clock,
                &particles.average_v,
            ],
            n,
        );
        let grow = grow_passes::<D>(
            gpu,
            particles,
            (grid, search_sizes, search_params),
            kernel,
            &sets,
        );
        let margin = settings.margin;
        let settle = ComputePass::new(
            gpu,
            "sleep_settle",
            &compose::<D>(
                particles,
                &[
                    Module::Layout,
                    Module::Structs(structs::<Count, SleepParams>()),
                    Module::Structs(Clock::wgsl()),
                    Module::Wgsl(shaders::SETTLE),
                ],
            ),
            "settle",
            &[
                &count,
                &params,
                &particles.kind_material,
                clock,
                &sets[(margin % 2) as usize],
                &particles.asleep,
                &particles.quiet_for,
                &particles.state,
                &zones,
            ],
            n,
        );
        DeviceSleep {
            speed: settings.speed,
            body_zone: settings.body_zone,
            body_moves,
            zones,
            moving,
            grow,
            margin,
            settle,
        }
    }

    /// Sets the bodies' flags and zones for the step that starts at time `t` (written before
    /// the next submission, which holds that step's sleep pass).
    pub fn set_bodies<const D: usize>(&self, gpu: &Gpu, bodies: &[RigidBody<D>], t: f64) {
        if bodies.is_empty() {
            return;
        }
        let flags: Vec<u32> = bodies
            .iter()
            .map(|b| u32::from(b.speed_bound(t) >= self.speed))
            .collect();
        gpu.queue
            .write_buffer(&self.body_moves, 0, &u32_bytes(&flags));
        if self.body_zone > 0.0 {
            let mut zones = vec![0.0; ZONE_STRIDE * bodies.len()];
            for (k, body) in bodies.iter().enumerate().filter(|(k, _)| flags[*k] == 1) {
                zones[k * ZONE_STRIDE..(k + 1) * ZONE_STRIDE]
                    .copy_from_slice(&Zone::around(body, self.body_zone).words());
            }
            gpu.queue
                .write_buffer(&self.zones, 0, &gpu.precision.encode(&zones));
        }
    }

    /// Records the sweeps (the grid must hold the current positions).
    pub fn encode(&self, encoder: &mut wgpu::CommandEncoder) {
        self.moving.encode(encoder);
        for k in 0..self.margin {
            self.grow[(k % 2) as usize].encode(encoder);
        }
        self.settle.encode(encoder);
    }
}

/// The two growths of the moving set by a kernel support (`grow.wgsl`), from `sets[0]` into
/// `sets[1]` and back.
fn grow_passes<const D: usize>(
    gpu: &Gpu,
    particles: &DeviceParticles,
    (grid, search_sizes, search_params): (&GpuGrid, &SearchSizes, &SearchParams),
    kernel: KernelKind,
    sets: &[wgpu::Buffer; 2],
) -> [ComputePass; 2] {
    let n = particles.n;
    let grow_sizes = gpu.u32_struct(
        "sleep grow sizes",
        &SleepGrowSizes {
            search: *search_sizes,
        },
    );
    let grow_params = gpu.real_struct(
        "sleep grow params",
        &SleepGrowParams {
            search: *search_params,
        },
    );
    let grow_source = compose::<D>(
        particles,
        &[
            Module::Layout,
            Module::Kernel(kernel),
            Module::Structs(structs::<SleepGrowSizes, SleepGrowParams>()),
            Module::Search,
            Module::Wgsl(shaders::GROW),
        ],
    );
    [(0, 1), (1, 0)].map(|(from, to)| {
        ComputePass::new(
            gpu,
            "sleep_grow",
            &grow_source,
            "grow",
            &[
                &grow_sizes,
                &grow_params,
                &particles.kind_material,
                &particles.state,
                &grid.cell_start,
                &grid.sorted,
                &sets[from],
                &sets[to],
            ],
            n,
        )
    })
}
