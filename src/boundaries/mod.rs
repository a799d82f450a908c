//! Fixed walls made of dummy particles (Bui et al. 2008; Adami et al. 2012).
//!
//! [`dummy_walls`] lays several layers of wall particles outside the domain faces that are
//! walls; [`extrapolation`] gives them, at every force evaluation, the velocity and stress the
//! soil field implies at their positions, so that the kernel support of a soil particle near a
//! wall is full and the wall condition (no-slip or free-slip) holds; [`collision`] puts back a
//! particle that got through a wall face all the same.

pub mod collision;
pub mod dummy_walls;
pub mod extrapolation;

use serde::{Deserialize, Serialize};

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
