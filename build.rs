//! Whether this machine can be expected to run the tests that need a GPU adapter: the cfg
//! `tisphi_gpu`, under which `tests/gpu_parity.rs` runs its tests and without which `cargo test`
//! reports them as ignored, with the reason. Set where a Vulkan driver manifest is installed
//! (Mesa's lavapipe is one, on any machine), on macOS (Metal) and Windows (DirectX 12), or by
//! `TISPHI_GPU_TESTS=1`; `TISPHI_GPU_TESTS=0` unsets it. `TISPHI_REQUIRE_GPU=1` (set by
//! `.ci/run`) sets it, so that the tests run and fail if no adapter is found.

use std::path::Path;

/// Where the Vulkan loader looks for driver manifests on Linux.
const VULKAN_MANIFESTS: [&str; 2] = ["/usr/share/vulkan/icd.d", "/etc/vulkan/icd.d"];

fn main() {
    println!("cargo::rustc-check-cfg=cfg(tisphi_gpu)");
    println!("cargo::rerun-if-changed=build.rs");
    println!("cargo::rerun-if-env-changed=TISPHI_GPU_TESTS");
    println!("cargo::rerun-if-env-changed=TISPHI_REQUIRE_GPU");
    let mut vulkan = false;
    for dir in VULKAN_MANIFESTS
        .iter()
        .map(Path::new)
        .filter(|d| d.is_dir())
    {
        println!("cargo::rerun-if-changed={}", dir.display());
        vulkan |= std::fs::read_dir(dir)
            .into_iter()
            .flatten()
            .flatten()
            .any(|e| e.path().extension().is_some_and(|x| x == "json"));
    }
    let os = std::env::var("CARGO_CFG_TARGET_OS").unwrap_or_default();
    let expected = vulkan || os == "macos" || os == "windows";
    let setting = std::env::var("TISPHI_GPU_TESTS").ok();
    let required = std::env::var("TISPHI_REQUIRE_GPU").as_deref() == Ok("1");
    let run = required || setting.as_deref().map_or(expected, |s| s == "1");
    if run {
        println!("cargo::rustc-cfg=tisphi_gpu");
    }
}
