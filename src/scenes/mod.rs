//! Scenes: the TOML description of a run ([`schema`]), its loading with command-line overrides
//! and validation ([`load`]), its assembly in Rust ([`builder`]), the geometry and motion of its
//! rigid bodies ([`bodies`]), its size before it is built ([`footprint`]), the ground's
//! surfaces and the weight above each particle ([`terrain`], [`height_map`]), the construction of
//! particles and physics from it ([`build()`]) and the state a run starts from ([`initial_state`]).

pub mod bodies;
pub mod build;
pub mod builder;
pub mod footprint;
pub mod height_map;
pub mod initial_state;
pub mod load;
pub mod schema;
pub mod terrain;

pub use build::{BlockFill, SceneSetup, build};
pub use builder::SceneBuilder;
pub use load::{SceneError, apply_override, load_scene, parse_scene};
pub use schema::Scene;
