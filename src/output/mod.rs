//! What a run writes: ParaView frames (`.vtu` + `.pvd`), `final.csv`, `probes.csv`, `run.json`
//! and a picture. Every file is written to a temporary name and renamed into place, so a
//! reader (or a crash) never sees half a file.

pub mod atomic;
pub mod checkpoint;
pub mod columns;
pub mod csv;
pub mod vtk;

pub use atomic::write_atomic;
