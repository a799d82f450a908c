//! The library's tests of the physics and of the scenes, one module per subject, in one test
//! binary: each binary that runs the solver compiles its generic code again, so one binary
//! instead of fifteen saves most of the build of `cargo test`, and its tests share the cores
//! without waiting for one another. The device tests (`gpu_parity.rs`, `gpu_equations.rs`), the
//! allocation count (`no_allocation.rs`, which installs its own allocator) and the source checks
//! (`architecture.rs`) are binaries of their own.

#[path = "../common/mod.rs"]
mod common;

mod builder;
mod column_collapse;
mod consistent_walls;
mod geostatic_and_walls;
mod hydrostatic;
mod regularisation;
mod rft;
mod rigid;
mod settling;
mod slab;
mod sleep;
mod soil_density;
mod terrain;
mod water;
mod world;
