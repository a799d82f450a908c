//! The particles resident on the device: the packed integrated fields ([`StateLayout`]), the
//! integrator's saved state, rates and sum of rates, and the per-particle attributes the passes
//! read (kind and material, mass, volume, wall normal) and the sleep flags of soil that sleeps.

use super::context::{Gpu, GpuError};
use super::layout::StateLayout;
use crate::math::Vector;
use crate::particles::Particles;

/// Device buffers of one set of particles.
pub struct DeviceParticles {
    /// Number of particles.
    pub n: usize,
    /// Layout of a particle's record in `state`, `base`, `rates` and `sum`.
    pub layout: StateLayout,
    /// The integrated fields.
    pub state: wgpu::Buffer,
    /// The state at the start of the step.
    pub base: wgpu::Buffer,
    /// Rates of the latest evaluation (`layout.rate_stride()` reals per particle).
    pub rates: wgpu::Buffer,
    /// Weighted sum of stage rates.
    pub sum: wgpu::Buffer,
    /// Mass (a wall particle's follows its extrapolated density).
    pub mass: wgpu::Buffer,
    /// Reference volume.
    pub volume: wgpu::Buffer,
    /// `kind | owner << 8`, the owner the material of a material particle and the body of a
    /// body particle ([`Particles::owner`]).
    pub kind_material: wgpu::Buffer,
    /// Wall normal, `D` reals per particle.
    pub wall_normal: wgpu::Buffer,
    /// 1 where a material particle sleeps ([`Particles::asleep`]), one `u32` per particle.
    pub asleep: wgpu::Buffer,
    /// How long each particle has been at rest, s ([`Particles::quiet_for`]).
    pub quiet_for: wgpu::Buffer,
    /// The averaged velocity of the sleep pass, `D` reals per particle
    /// ([`Particles::average_v`]).
    pub average_v: wgpu::Buffer,
}

impl DeviceParticles {
    /// Uploads the particles; `with_sum`: whether the integrator accumulates stage rates (else
    /// the sum of rates takes no memory).
    pub fn upload<const D: usize>(gpu: &Gpu, p: &Particles<D>, with_sum: bool) -> DeviceParticles {
        let n = p.len();
        let layout = StateLayout::new::<D>();
        let enc = |v: &[f64]| gpu.precision.encode(v);
        let packed = layout.pack(&p.state);
        let state = gpu.storage("state", &enc(&packed));
        let base = gpu.storage("base", &enc(&packed));
        let rate_bytes = (layout.rate_stride() * n * gpu.precision.bytes()) as u64;
        let rates = gpu.zeroed("rates", rate_bytes);
        let sum = gpu.zeroed("sum of rates", if with_sum { rate_bytes } else { 4 });
        let mass = gpu.storage("mass", &enc(&p.mass));
        let volume = gpu.storage("volume", &enc(&p.volume));
        let kind_material: Vec<u8> = (0..n)
            .flat_map(|i| (p.kind[i] as u32 | (p.owner(i) as u32) << 8).to_le_bytes())
            .collect();
        let kind_material = gpu.storage("kind, material", &kind_material);
        let normals: Vec<f64> = p
            .wall_normal
            .iter()
            .flat_map(|v| v.iter().copied())
            .collect();
        let wall_normal = gpu.storage("wall normal", &enc(&normals));
        let asleep: Vec<u32> = p.asleep.iter().map(|&a| u32::from(a)).collect();
        let asleep = gpu.storage("asleep", &super::rates::u32_bytes(&asleep));
        let quiet_for = gpu.storage("quiet for", &enc(&p.quiet_for));
        let average_v: Vec<f64> = p.average_v.iter().flat_map(|v| v.iter().copied()).collect();
        let average_v = gpu.storage("average velocity", &enc(&average_v));
        DeviceParticles {
            n,
            layout,
            state,
            base,
            rates,
            sum,
            mass,
            volume,
            kind_material,
            wall_normal,
            asleep,
            quiet_for,
            average_v,
        }
    }

    /// Bytes of the buffers.
    pub fn bytes(&self) -> u64 {
        [
            &self.state,
            &self.base,
            &self.rates,
            &self.sum,
            &self.mass,
            &self.volume,
            &self.kind_material,
            &self.wall_normal,
            &self.asleep,
            &self.quiet_for,
            &self.average_v,
        ]
        .iter()
        .map(|b| b.size())
        .sum()
    }

    /// Reads the integrated fields, the masses and the sleep flags back into `p` (of the same
    /// particles).
    pub fn download<const D: usize>(
        &self,
        gpu: &Gpu,
        p: &mut Particles<D>,
    ) -> Result<(), GpuError> {
        let real = gpu.precision.bytes() as u64;
        self.read_state(gpu, &self.state, &mut p.state)?;
        p.mass = gpu
            .precision
            .decode(&gpu.read(&self.mass, real * self.n as u64)?);
        let asleep = gpu.read_u32(&self.asleep, self.n)?;
        p.asleep = asleep.iter().map(|&a| a != 0).collect();
        p.quiet_for = gpu
            .precision
            .decode(&gpu.read(&self.quiet_for, real * self.n as u64)?);
        let average_v = gpu
            .precision
            .decode(&gpu.read(&self.average_v, real * (D * self.n) as u64)?);
        p.average_v = average_v
            .chunks_exact(D)
            .map(Vector::<D>::from_column_slice)
            .collect();
        Ok(())
    }

    /// Reads a buffer of state records (`state` or `base`) into `into` (of the same length).
    pub fn read_state<const D: usize>(
        &self,
        gpu: &Gpu,
        buffer: &wgpu::Buffer,
        into: &mut crate::particles::State<D>,
    ) -> Result<(), GpuError> {
        let real = gpu.precision.bytes() as u64;
        let packed = gpu
            .precision
            .decode(&gpu.read(buffer, real * (self.layout.stride * self.n) as u64)?);
        self.layout.unpack(&packed, into);
        Ok(())
    }

    /// The latest rates, read back: `layout.rate_stride()` reals per particle.
    pub fn read_rates(&self, gpu: &Gpu) -> Result<Vec<f64>, GpuError> {
        let bytes = (self.layout.rate_stride() * self.n * gpu.precision.bytes()) as u64;
        Ok(gpu.precision.decode(&gpu.read(&self.rates, bytes)?))
    }
}
