//! How a rigid body moves: every degree of freedom either follows a prescribed velocity or
//! responds to the forces on the body; or the whole body follows a table of positions and angles.
//!
//! Degrees of freedom are numbered `0..3` for translation along x, y, z and `3..6` for rotation
//! about x, y, z (in 2D only x, y and the rotation about z exist).

use crate::math::Vector;
use nalgebra::{UnitQuaternion, Vector3};

/// Prescribed velocity as a function of time: linear between `(t, v)` rows, held beyond the
/// first and last rows (one row is a constant velocity; two rows at one time are a jump).
#[derive(Clone, Debug, PartialEq)]
pub struct Schedule<const D: usize> {
    rows: Vec<(f64, Vector<D>)>,
}

impl<const D: usize> Schedule<D> {
    /// A schedule from rows sorted by time (at least one).
    pub fn new(rows: Vec<(f64, Vector<D>)>) -> Self {
        assert!(!rows.is_empty(), "a schedule needs a row");
        Schedule { rows }
    }

    /// A constant velocity.
    pub fn constant(v: Vector<D>) -> Self {
        Schedule {
            rows: vec![(0.0, v)],
        }
    }

    /// The velocity at time `t`.
    pub fn at(&self, t: f64) -> Vector<D> {
        let rows = &self.rows;
        if t <= rows[0].0 {
            return rows[0].1;
        }
        for w in rows.windows(2) {
            let ((t0, v0), (t1, v1)) = (w[0], w[1]);
            if t <= t1 {
                return if t1 > t0 {
                    v0 + (v1 - v0) * ((t - t0) / (t1 - t0))
                } else {
                    v1
                };
            }
        }
        rows[rows.len() - 1].1
    }
}

/// A table of body poses: at each time the centre-of-mass position and the rotation vector
/// (axis times angle, rad; in 2D the angle about z), interpolated linearly.
#[derive(Clone, Debug, PartialEq)]
pub struct Trajectory<const D: usize> {
    rows: Vec<(f64, Vector<D>, Vector3<f64>)>,
}

impl<const D: usize> Trajectory<D> {
    /// A trajectory from rows with strictly increasing times (at least one).
    pub fn new(rows: Vec<(f64, Vector<D>, Vector3<f64>)>) -> Self {
        assert!(!rows.is_empty(), "a trajectory needs a row");
        Trajectory { rows }
    }

    /// Pose `(position, orientation)` and velocities `(linear, angular)` at time `t`: the
    /// segment's interpolation and its slopes (zero velocity outside the table).
    pub fn at(&self, t: f64) -> (Vector<D>, UnitQuaternion<f64>, Vector<D>, Vector3<f64>) {
        let rows = &self.rows;
        let pose = |k: usize| {
            (
                rows[k].1,
                UnitQuaternion::from_scaled_axis(rows[k].2),
                Vector::<D>::zeros(),
                Vector3::zeros(),
            )
        };
        if t <= rows[0].0 {
            return pose(0);
        }
        for w in rows.windows(2) {
            let ((t0, x0, r0), (t1, x1, r1)) = (w[0], w[1]);
            if t <= t1 {
                let s = (t - t0) / (t1 - t0);
                let q0 = UnitQuaternion::from_scaled_axis(r0);
                let q1 = UnitQuaternion::from_scaled_axis(r1);
                // Rotation from q0 to q1 about a fixed axis, at a constant rate.
                let step = (q1 * q0.inverse()).scaled_axis();
                let q = UnitQuaternion::from_scaled_axis(step * s) * q0;
                let x = x0 + (x1 - x0) * s;
                return (x, q, (x1 - x0) / (t1 - t0), step / (t1 - t0));
            }
        }
        pose(rows.len() - 1)
    }
}

/// How a body moves.
#[derive(Clone, Debug, PartialEq)]
pub enum Motion<const D: usize> {
    /// Each degree of freedom listed in `free` responds to the forces (with the prescribed
    /// values as its initial velocity); the others follow `velocity` and `angular_velocity`.
    Driven {
        /// Velocity of the centre of mass.
        velocity: Schedule<D>,
        /// Angular velocity, rad/s (3D vector; in 2D only z).
        angular_velocity: Vector3<f64>,
        /// Which of the six degrees of freedom are free.
        free: [bool; 6],
    },
    /// The pose follows a table.
    Table(Trajectory<D>),
}

impl<const D: usize> Motion<D> {
    /// Whether translation along axis `a` (0..3) or rotation about axis `a - 3` (3..6) is free.
    pub fn is_free(&self, dof: usize) -> bool {
        match self {
            Motion::Driven { free, .. } => free[dof],
            Motion::Table(_) => false,
        }
    }
}

/// Parses a degree-of-freedom name (`x`, `y`, `z`, `rx`, `ry`, `rz`).
pub fn dof_index(name: &str) -> Option<usize> {
    ["x", "y", "z", "rx", "ry", "rz"]
        .iter()
        .position(|&n| n == name)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn schedule_interpolates_holds_and_jumps() {
        let s = Schedule::<2>::new(vec![
            (0.0, Vector::<2>::new(0.0, 0.0)),
            (1.0, Vector::<2>::new(2.0, -1.0)),
            (2.0, Vector::<2>::new(2.0, -1.0)),
            (2.0, Vector::<2>::new(0.5, 0.0)),
        ]);
        assert_eq!(s.at(-1.0), Vector::<2>::zeros());
        assert!((s.at(0.25) - Vector::<2>::new(0.5, -0.25)).norm() < 1e-15);
        assert_eq!(s.at(1.5), Vector::<2>::new(2.0, -1.0));
        assert_eq!(s.at(2.0 + 1e-12), Vector::<2>::new(0.5, 0.0));
        assert_eq!(s.at(9.0), Vector::<2>::new(0.5, 0.0));
    }

    #[test]
    fn trajectory_gives_pose_and_slopes() {
        let t = Trajectory::<2>::new(vec![
            (0.0, Vector::<2>::new(0.0, 1.0), Vector3::zeros()),
            (2.0, Vector::<2>::new(1.0, 0.0), Vector3::new(0.0, 0.0, 1.0)),
        ]);
        let (x, q, v, w) = t.at(0.5);
        assert!((x - Vector::<2>::new(0.25, 0.75)).norm() < 1e-15);
        assert!((q.angle() - 0.25).abs() < 1e-14);
        assert!((v - Vector::<2>::new(0.5, -0.5)).norm() < 1e-15);
        assert!((w - Vector3::new(0.0, 0.0, 0.5)).norm() < 1e-15);
        assert_eq!(dof_index("rz"), Some(5));
        assert_eq!(dof_index("w"), None);
    }
}
