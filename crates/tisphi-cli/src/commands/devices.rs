//! `tisphi devices`: the GPU adapters wgpu sees and the one each precision would run on.

use std::process::ExitCode;
use tisphi::gpu::{Gpu, Precision};

/// Lists the adapters (or says how to get one) and, for f32 and f64, the adapter its passes
/// would run on or why none can.
pub fn run() -> ExitCode {
    let adapters = tisphi::gpu::adapters();
    if adapters.is_empty() {
        println!(
            "no GPU adapter found (on a machine without a GPU, Mesa's lavapipe provides \
             one: apt install mesa-vulkan-drivers libvulkan1, then WGPU_BACKEND=vulkan)"
        );
    }
    for (i, a) in adapters.iter().enumerate() {
        println!("{i}: {a}");
    }
    for precision in [Precision::F32, Precision::F64] {
        match Gpu::new(precision) {
            Ok(g) => println!("{precision:?} passes would run on: {}", g.adapter.name),
            Err(e) => println!("{precision:?}: {e}"),
        }
    }
    ExitCode::SUCCESS
}
