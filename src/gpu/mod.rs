//! The wgpu backend: WGSL compute shaders over device-resident particle buffers.
//!
//! - [`context`]: adapter discovery (`tisphi devices`), device creation with the features the
//!   chosen precision needs, buffer upload and read-back;
//! - [`grid`]: the cell list of the paper on the device, by counting sort: a cell per particle
//!   with an atomic count, an exclusive prefix sum of the counts (a block scan of three levels or
//!   more), an atomic scatter and a per-cell sort of the slots by particle index, so that the
//!   result equals the CPU's stable counting sort ([`crate::neighbour::CellGrid`]) bit for bit;
//! - [`constitutive`]: the material table, the source of the integrators' update kernel, and the
//!   constraint alone for its checks (the Drucker-Prager return mapping and the soil density
//!   from the stress; water's equation of state);
//! - [`equations`]: the pair terms of the discrete equations in WGSL, one function per function
//!   of [`crate::dynamics::equations`], and a kernel runner to check them against the host;
//! - [`rates`]: the right-hand side over the device cell list, a pass per kind of particle: soil
//!   (velocity gradient, momentum with artificial viscosity, XSPH, damping, the Drucker-Prager
//!   stress rate), water (continuity with delta-SPH diffusion, momentum with artificial and
//!   laminar viscosity, XSPH) and the particles of rigid bodies (the material's force on them);
//! - [`bodies`]: the rigid bodies' force and moment reduced on the device, their update on the
//!   host, their particles placed on the device;
//! - [`sleep`]: soil that sleeps, the CPU's sleep pass as three sweeps on the device;
//! - [`step`]: the whole step, the integrator's stage table run by compute passes.
//!
//! Shaders are written once against a scalar type `real`, which the host sets to `f32` on every
//! adapter or to `f64` where the adapter has `SHADER_F64` ([`Precision`]). Vulkan's extended
//! instruction set has no 64-bit `exp`, so the f64 shaders carry their own (`exp_real`, accurate
//! to a few ulp).
//!
//! Each pass is checked against the CPU on the same input (`tests/gpu_parity.rs`), on Mesa's
//! lavapipe where there is no GPU.

pub mod bodies;
pub mod constitutive;
pub mod context;
pub mod device;
pub mod equations;
pub mod grid;
pub mod layout;
pub mod params;
pub mod rates;
pub mod sleep;
pub mod step;

pub use context::{AdapterSummary, Gpu, GpuError, adapters};

use serde::{Deserialize, Serialize};

/// The floating-point type of the device computation.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Precision {
    /// Single precision: every adapter.
    F32,
    /// Double precision: adapters with `SHADER_F64`.
    F64,
}

impl Precision {
    /// Bytes of one `real`.
    pub fn bytes(self) -> usize {
        match self {
            Precision::F32 => 4,
            Precision::F64 => 8,
        }
    }

    /// The WGSL prelude that defines `real` and the functions whose f64 form Vulkan lacks.
    fn prelude(self) -> &'static str {
        match self {
            Precision::F32 => include_str!("shaders/real_f32.wgsl"),
            Precision::F64 => include_str!("shaders/real_f64.wgsl"),
        }
    }

    /// `values` as the bytes of a `real` array.
    pub fn encode(self, values: &[f64]) -> Vec<u8> {
        match self {
            Precision::F32 => values
                .iter()
                .flat_map(|&v| (v as f32).to_le_bytes())
                .collect(),
            Precision::F64 => values.iter().flat_map(|v| v.to_le_bytes()).collect(),
        }
    }

    /// The `real` array in `bytes`, widened to `f64`.
    pub fn decode(self, bytes: &[u8]) -> Vec<f64> {
        match self {
            Precision::F32 => bytes
                .chunks_exact(4)
                .map(|c| f32::from_le_bytes(c.try_into().expect("4 bytes")) as f64)
                .collect(),
            Precision::F64 => bytes
                .chunks_exact(8)
                .map(|c| f64::from_le_bytes(c.try_into().expect("8 bytes")))
                .collect(),
        }
    }
}
