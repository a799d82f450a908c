//! The command-line tests, one module per subject, in one test binary (each binary links the
//! library again; one instead of nine saves most of their build, and their tests share the
//! cores without waiting for one another).

#[path = "../common/mod.rs"]
mod common;

mod check;
mod checkpoint;
mod determinism;
mod import;
mod malformed;
mod python;
mod render;
mod scene_errors;
mod view;
