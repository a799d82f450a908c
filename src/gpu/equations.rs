//! The pair terms of the discrete equations on the device: `shaders/equations.wgsl`, one WGSL
//! function per function of [`crate::dynamics::equations`] (of the same name, its arguments in
//! the same order, the same operations in the same order), which the rate passes call
//! ([`super::rates`]); and [`run_kernel`], which runs a small kernel over them, to check each
//! term against the host's (`tests/gpu_equations.rs`).

use super::context::{Gpu, GpuError, groups};

/// The WGSL of the terms ([`super::rates::Module::Equations`]).
pub const SOURCE: &str = include_str!("shaders/equations.wgsl");

/// Runs the WGSL `source`, entry point `entry`, over `invocations` invocations (numbered by
/// `linear_index` of `common.wgsl`) in `dim` dimensions, `source` placed after `const DIM`, the
/// terms ([`SOURCE`]) and the bindings `input: array<real>` (`input`, in the device's precision)
/// and `output: array<real>` (`outputs` reals, zeroed), and reads `output` back.
pub fn run_kernel(
    gpu: &Gpu,
    dim: usize,
    source: &str,
    entry: &str,
    input: &[f64],
    outputs: usize,
    invocations: usize,
) -> Result<Vec<f64>, GpuError> {
    let code = format!(
        "const DIM: u32 = {dim}u;\n{SOURCE}\n\
         @group(0) @binding(0) var<storage, read> input: array<real>;\n\
         @group(0) @binding(1) var<storage, read_write> output: array<real>;\n{source}"
    );
    let pipeline = gpu.pipeline(entry, &code, entry);
    let p = gpu.precision;
    let bytes = (outputs * p.bytes()) as u64;
    let input = gpu.storage("kernel input", &p.encode(input));
    let output = gpu.zeroed("kernel output", bytes);
    let bind = gpu.bind(&pipeline, &[&input, &output]);
    let mut encoder = gpu.encoder();
    Gpu::dispatch(&mut encoder, &pipeline, &bind, groups(invocations));
    gpu.submit(encoder);
    Ok(p.decode(&gpu.read(&output, bytes)?))
}
