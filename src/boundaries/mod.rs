//! The boundary models: fixed walls made of dummy particles (Bui et al. 2008; Adami et al.
//! 2012) and the particles of rigid bodies.
//!
//! [`dummy_walls`] lays several layers of wall particles outside the domain faces that are
//! walls; [`extrapolation`] gives them and the body particles, at every force evaluation, the
//! velocity and stress the material field implies at their positions, so that the kernel support
//! of a material particle near a boundary is full and the boundary condition (no-slip, free-slip
//! or Coulomb) holds; [`body_force`] is the material's force on a body particle; [`collision`]
//! puts back a particle that got through a wall face all the same. `shaders/` holds their
//! device passes.

pub mod body_force;
pub mod collision;
pub mod dummy_walls;
pub mod extrapolation;

use serde::{Deserialize, Serialize};

/// The device shaders of the boundaries.
pub mod shaders {
    /// The `walls` pass: the extrapolated values of the wall and body particles.
    pub const WALLS: &str = include_str!("shaders/walls.wgsl");
    /// The `boundary_rates` pass: the material's force on the body particles.
    pub const BODY_FORCE: &str = include_str!("shaders/boundary_rates.wgsl");
}

/// Tangential condition a wall imposes.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum WallCondition {
    /// Velocity vanishes at the wall.
    #[default]
    NoSlip,
    /// Only the normal velocity vanishes.
    FreeSlip,
}

/// A face of the axis-aligned domain box.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, PartialOrd, Ord)]
#[serde(rename_all = "snake_case")]
pub enum Side {
    /// x = min.
    Left,
    /// x = max.
    Right,
    /// y = min.
    Bottom,
    /// y = max.
    Top,
    /// z = min (3D).
    Back,
    /// z = max (3D).
    Front,
}

impl Side {
    /// The axis the face is normal to and whether it is the upper face.
    pub fn axis_and_upper(self) -> (usize, bool) {
        match self {
            Side::Left => (0, false),
            Side::Right => (0, true),
            Side::Bottom => (1, false),
            Side::Top => (1, true),
            Side::Back => (2, false),
            Side::Front => (2, true),
        }
    }
}
