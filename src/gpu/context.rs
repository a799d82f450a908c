//! Adapter discovery and the device: what `tisphi devices` lists, and what the passes run on.

use super::Precision;
use crate::shader_types::ShaderStruct;
use std::fmt;
use wgpu::util::DeviceExt;

/// What a pass needs to know of an adapter, and what `tisphi devices` prints.
#[derive(Clone, Debug, PartialEq)]
pub struct AdapterSummary {
    /// The adapter's name.
    pub name: String,
    /// Graphics API it is reached through.
    pub backend: String,
    /// Discrete, integrated, virtual or CPU.
    pub device_type: String,
    /// Driver and its version.
    pub driver: String,
    /// Whether it has `SHADER_F64` (double-precision shaders).
    pub f64: bool,
    /// Whether it has subgroup operations.
    pub subgroups: bool,
    /// Largest storage buffer binding, bytes.
    pub max_storage_binding: u64,
    /// Whether it can run compute shaders at all.
    pub compute: bool,
}

impl fmt::Display for AdapterSummary {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let yes = |b: bool| if b { "yes" } else { "no" };
        write!(
            f,
            "{} ({}, {}; driver {}): compute {}, f64 {}, subgroups {}, storage binding {} MiB",
            self.name,
            self.backend,
            self.device_type,
            self.driver,
            yes(self.compute),
            yes(self.f64),
            yes(self.subgroups),
            self.max_storage_binding >> 20
        )
    }
}

fn summary(adapter: &wgpu::Adapter) -> AdapterSummary {
    let info = adapter.get_info();
    let features = adapter.features();
    let limits = adapter.limits();
    let downlevel = adapter.get_downlevel_capabilities();
    AdapterSummary {
        name: info.name,
        backend: format!("{:?}", info.backend),
        device_type: format!("{:?}", info.device_type),
        driver: format!("{} {}", info.driver, info.driver_info)
            .trim()
            .to_string(),
        f64: features.contains(wgpu::Features::SHADER_F64),
        subgroups: features.contains(wgpu::Features::SUBGROUP),
        max_storage_binding: limits.max_storage_buffer_binding_size,
        compute: downlevel
            .flags
            .contains(wgpu::DownlevelFlags::COMPUTE_SHADERS),
    }
}

/// An instance of the primary backends (Vulkan, Metal, DirectX 12: the ones with compute
/// shaders and f64), or of those `WGPU_BACKEND` names.
fn instance() -> wgpu::Instance {
    let mut descriptor = wgpu::InstanceDescriptor::new_without_display_handle();
    descriptor.backends = wgpu::Backends::PRIMARY;
    wgpu::Instance::new(descriptor.with_env())
}

/// Every adapter the instance sees.
pub fn adapters() -> Vec<AdapterSummary> {
    let instance = instance();
    pollster::block_on(instance.enumerate_adapters(wgpu::Backends::all()))
        .iter()
        .map(summary)
        .collect()
}

/// Why no device could be had.
#[derive(Debug, Clone, PartialEq)]
pub enum GpuError {
    /// No adapter has what the precision needs.
    NoAdapter {
        /// The precision asked for.
        precision: Precision,
        /// The adapters seen, none suitable.
        seen: Vec<AdapterSummary>,
    },
    /// The adapter refused the device.
    Device(String),
    /// A read-back failed.
    ReadBack(String),
    /// The simulation uses what the device passes do not provide yet.
    Unsupported(String),
    /// A particle was outside the region of the device's cell grid.
    OutsideGrid {
        /// Its index.
        index: usize,
    },
}

impl fmt::Display for GpuError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            GpuError::NoAdapter { precision, seen } => {
                write!(f, "no GPU adapter with compute shaders")?;
                if *precision == Precision::F64 {
                    write!(f, " and SHADER_F64")?;
                }
                if seen.is_empty() {
                    write!(
                        f,
                        " (none found; on a machine without a GPU, Mesa's lavapipe provides one: \
                         apt install mesa-vulkan-drivers libvulkan1, then WGPU_BACKEND=vulkan)"
                    )
                } else {
                    let names: Vec<String> = seen.iter().map(|a| a.to_string()).collect();
                    write!(f, "; seen: {}", names.join("; "))
                }
            }
            GpuError::Device(e) => write!(f, "the GPU adapter refused a device: {e}"),
            GpuError::ReadBack(e) => write!(f, "reading back from the GPU failed: {e}"),
            GpuError::Unsupported(why) => write!(f, "{why}"),
            GpuError::OutsideGrid { index } => {
                write!(f, "particle {index} is outside the region of the cell grid")
            }
        }
    }
}

impl std::error::Error for GpuError {}

/// A device and its queue, with the precision its shaders are compiled for.
pub struct Gpu {
    /// The adapter.
    pub adapter: AdapterSummary,
    /// The precision of `real`.
    pub precision: Precision,
    pub(crate) device: wgpu::Device,
    pub(crate) queue: wgpu::Queue,
}

/// Adapter preference: real GPUs before virtual and CPU ones.
fn rank(a: &AdapterSummary) -> u8 {
    match a.device_type.as_str() {
        "DiscreteGpu" => 0,
        "IntegratedGpu" => 1,
        "VirtualGpu" => 2,
        "Cpu" => 3,
        _ => 4,
    }
}

impl Gpu {
    /// The best adapter with compute shaders (and `SHADER_F64` for [`Precision::F64`]).
    pub fn new(precision: Precision) -> Result<Gpu, GpuError> {
        let instance = instance();
        let all = pollster::block_on(instance.enumerate_adapters(wgpu::Backends::all()));
        let mut candidates: Vec<(AdapterSummary, wgpu::Adapter)> = all
            .into_iter()
            .map(|a| (summary(&a), a))
            .filter(|(s, _)| s.compute && (precision == Precision::F32 || s.f64))
            .collect();
        candidates.sort_by_key(|(s, _)| rank(s));
        let Some((summary, adapter)) = candidates.into_iter().next() else {
            return Err(GpuError::NoAdapter {
                precision,
                seen: adapters(),
            });
        };
        let mut features = wgpu::Features::empty();
        if precision == Precision::F64 {
            features |= wgpu::Features::SHADER_F64;
        }
        let (device, queue) = pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
            label: Some("tisphi"),
            required_features: features,
            required_limits: adapter.limits(),
            ..Default::default()
        }))
        .map_err(|e| GpuError::Device(e.to_string()))?;
        Ok(Gpu {
            adapter: summary,
            precision,
            device,
            queue,
        })
    }

    /// The device, for callers that make buffers of their own.
    pub fn device(&self) -> &wgpu::Device {
        &self.device
    }

    /// The queue.
    pub fn queue(&self) -> &wgpu::Queue {
        &self.queue
    }

    /// A compute pipeline from the WGSL `source` (after the precision's prelude), entry `entry`,
    /// its bind group layout derived from the shader.
    pub(crate) fn pipeline(&self, label: &str, source: &str, entry: &str) -> wgpu::ComputePipeline {
        let code = format!(
            "{}\n{}\n{}",
            self.precision.prelude(),
            include_str!("shaders/common.wgsl"),
            source
        );
        let module = self
            .device
            .create_shader_module(wgpu::ShaderModuleDescriptor {
                label: Some(label),
                source: wgpu::ShaderSource::Wgsl(code.into()),
            });
        self.device
            .create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
                label: Some(label),
                layout: None,
                module: &module,
                entry_point: Some(entry),
                compilation_options: Default::default(),
                cache: None,
            })
    }

    /// A storage buffer holding the `u32` struct `value` (a pass's switches and sizes).
    pub(crate) fn u32_struct<T: ShaderStruct<u32>>(&self, label: &str, value: &T) -> wgpu::Buffer {
        self.storage(label, bytemuck::cast_slice(&value.words()))
    }

    /// A storage buffer holding the `real` struct `value`, in the device's precision.
    pub(crate) fn real_struct<T: ShaderStruct<f64>>(&self, label: &str, value: &T) -> wgpu::Buffer {
        self.storage(label, &self.precision.encode(&value.words()))
    }

    /// A storage buffer holding `bytes` (at least 4 bytes, as bindings must not be empty), also
    /// usable as a copy source and destination.
    pub(crate) fn storage(&self, label: &str, bytes: &[u8]) -> wgpu::Buffer {
        let mut data = bytes.to_vec();
        if data.len() < 4 {
            data.resize(4, 0);
        }
        self.device
            .create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some(label),
                contents: &data,
                usage: wgpu::BufferUsages::STORAGE
                    | wgpu::BufferUsages::COPY_SRC
                    | wgpu::BufferUsages::COPY_DST,
            })
    }

    /// A zeroed storage buffer of `bytes` bytes (at least 4).
    pub(crate) fn zeroed(&self, label: &str, bytes: u64) -> wgpu::Buffer {
        self.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some(label),
            size: bytes.max(4).next_multiple_of(4),
            usage: wgpu::BufferUsages::STORAGE
                | wgpu::BufferUsages::COPY_SRC
                | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        })
    }

    /// A bind group of `buffers` at bindings 0, 1, ... of group 0 of `pipeline`.
    pub(crate) fn bind(
        &self,
        pipeline: &wgpu::ComputePipeline,
        buffers: &[&wgpu::Buffer],
    ) -> wgpu::BindGroup {
        let entries: Vec<wgpu::BindGroupEntry> = buffers
            .iter()
            .enumerate()
            .map(|(i, b)| wgpu::BindGroupEntry {
                binding: i as u32,
                resource: b.as_entire_binding(),
            })
            .collect();
        self.device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: None,
            layout: &pipeline.get_bind_group_layout(0),
            entries: &entries,
        })
    }

    /// Records `pipeline` over `groups` workgroups into `encoder`.
    pub(crate) fn dispatch(
        encoder: &mut wgpu::CommandEncoder,
        pipeline: &wgpu::ComputePipeline,
        bind: &wgpu::BindGroup,
        groups: u32,
    ) {
        let mut pass = encoder.begin_compute_pass(&wgpu::ComputePassDescriptor::default());
        pass.set_pipeline(pipeline);
        pass.set_bind_group(0, bind, &[]);
        pass.dispatch_workgroups(groups.clamp(1, 65535), groups.div_ceil(65535).max(1), 1);
    }

    /// A new command encoder.
    pub(crate) fn encoder(&self) -> wgpu::CommandEncoder {
        self.device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor::default())
    }

    /// Submits `encoder`.
    pub(crate) fn submit(&self, encoder: wgpu::CommandEncoder) {
        self.queue.submit([encoder.finish()]);
    }

    /// The first `bytes` bytes of `buffer`, after all submitted work (blocking).
    pub(crate) fn read(&self, buffer: &wgpu::Buffer, bytes: u64) -> Result<Vec<u8>, GpuError> {
        let size = bytes.max(4).next_multiple_of(4);
        let staging = self.staging("read-back", size);
        let mut encoder = self.encoder();
        encoder.copy_buffer_to_buffer(buffer, 0, &staging, 0, size);
        self.submit(encoder);
        Ok(self.read_staging(&staging)?[..bytes as usize].to_vec())
    }

    /// A buffer to copy into and map for reading on the host.
    pub(crate) fn staging(&self, label: &str, bytes: u64) -> wgpu::Buffer {
        self.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some(label),
            size: bytes.max(4).next_multiple_of(4),
            usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        })
    }

    /// The contents of a [`Gpu::staging`] buffer, after all submitted work (blocking); the
    /// buffer is unmapped again, to be reused.
    pub(crate) fn read_staging(&self, staging: &wgpu::Buffer) -> Result<Vec<u8>, GpuError> {
        let slice = staging.slice(..);
        let (tx, rx) = std::sync::mpsc::channel();
        slice.map_async(wgpu::MapMode::Read, move |r| {
            let _ = tx.send(r);
        });
        self.device
            .poll(wgpu::PollType::wait_indefinitely())
            .map_err(|e| GpuError::ReadBack(e.to_string()))?;
        rx.recv()
            .map_err(|e| GpuError::ReadBack(e.to_string()))?
            .map_err(|e| GpuError::ReadBack(e.to_string()))?;
        let data = slice
            .get_mapped_range()
            .map_err(|e| GpuError::ReadBack(e.to_string()))?
            .to_vec();
        staging.unmap();
        Ok(data)
    }

    /// The first `len` `u32`s of `buffer`, after all submitted work (blocking).
    pub(crate) fn read_u32(&self, buffer: &wgpu::Buffer, len: usize) -> Result<Vec<u32>, GpuError> {
        Ok(self
            .read(buffer, 4 * len as u64)?
            .chunks_exact(4)
            .map(|c| u32::from_le_bytes(c.try_into().expect("4 bytes")))
            .collect())
    }
}

/// Workgroup size of every pass.
pub(crate) const WORKGROUP: u32 = 64;

/// Workgroups to cover `n` items, one invocation each.
pub(crate) fn groups(n: usize) -> u32 {
    (n as u32).div_ceil(WORKGROUP)
}
