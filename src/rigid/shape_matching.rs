//! Shape matching (Müller et al. 2005): the rigid transform that best maps a body's rest shape
//! onto a cloud of moved particle positions, in the mass-weighted least-squares sense.
//!
//! With rest offsets `q_i` (from the rest centre of mass) and moved positions `p_i`, the best
//! translation is the centre of mass `c = sum m_i p_i / M`, and the best rotation is the rotational
//! part of `A = sum_i m_i (p_i - c) q_i^T` (its polar decomposition). The goal positions
//! `c + R q_i` are exactly rigid. In 2D the rotation angle is closed-form,
//! `theta = atan2(A_yx - A_xy, A_xx + A_yy)`; in 3D the rotation is extracted iteratively from
//! the previous orientation (Müller et al. 2016, "A robust method to extract the rotational part
//! of deformations", as implemented by `nalgebra`).

use crate::math::{Vector, to_3d};
use nalgebra::{Matrix3, UnitQuaternion, Vector3};

/// The best rigid transform `(c, R)` of rest offsets `rest` onto `moved` (equal masses), with
/// `guess` the previous orientation (3D only).
pub fn best_rigid_transform<const D: usize>(
    rest: &[Vector<D>],
    moved: &[Vector<D>],
    guess: &UnitQuaternion<f64>,
) -> (Vector<D>, UnitQuaternion<f64>) {
    let n = moved.len().max(1) as f64;
    let centre = moved.iter().fold(Vector::<D>::zeros(), |s, p| s + p) / n;
    let mut a = Matrix3::<f64>::zeros();
    for (q, p) in rest.iter().zip(moved) {
        a += to_3d(&(p - centre)) * to_3d(q).transpose();
    }
    let rotation = if D == 2 {
        let theta = (a[(1, 0)] - a[(0, 1)]).atan2(a[(0, 0)] + a[(1, 1)]);
        UnitQuaternion::from_axis_angle(&Vector3::z_axis(), theta)
    } else {
        UnitQuaternion::from_matrix_eps(&a, 1e-15, 100, *guess)
    };
    (centre, rotation)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::rotate;
    use rand::{RngExt, SeedableRng};

    fn cloud<const D: usize>(n: usize, seed: u64) -> Vec<Vector<D>> {
        let mut rng = rand::rngs::StdRng::seed_from_u64(seed);
        let p: Vec<Vector<D>> = (0..n)
            .map(|_| Vector::<D>::from_fn(|_, _| rng.random::<f64>() - 0.5))
            .collect();
        let c = p.iter().fold(Vector::<D>::zeros(), |s, x| s + x) / n as f64;
        p.iter().map(|x| x - c).collect()
    }

    fn check<const D: usize>(axis: Vector3<f64>, angle: f64) {
        let rest = cloud::<D>(200, 3);
        let q = UnitQuaternion::from_axis_angle(&nalgebra::Unit::new_normalize(axis), angle);
        let shift = Vector::<D>::from_fn(|a, _| 0.3 + a as f64);
        let mut rng = rand::rngs::StdRng::seed_from_u64(4);
        // Rotated, shifted and disturbed by noise (a deformation the projection removes).
        let moved: Vec<Vector<D>> = rest
            .iter()
            .map(|r| {
                rotate(&q, r) + shift + Vector::<D>::from_fn(|_, _| 1e-4 * rng.random::<f64>())
            })
            .collect();
        let (c, r) = best_rigid_transform(&rest, &moved, &UnitQuaternion::identity());
        assert!(
            r.angle_to(&q) < 1e-3,
            "{D}D rotation off by {}",
            r.angle_to(&q)
        );
        assert!((c - shift).norm() < 1e-3);
        // The goal positions are exactly rigid: every pairwise distance as at rest.
        let goal: Vec<Vector<D>> = rest.iter().map(|x| c + rotate(&r, x)).collect();
        for i in (0..rest.len()).step_by(7) {
            for j in (0..rest.len()).step_by(11) {
                let d0 = (rest[i] - rest[j]).norm();
                let d = (goal[i] - goal[j]).norm();
                assert!((d - d0).abs() <= 1e-12 * d0.max(1e-3), "{D}D {i}-{j}");
            }
        }
    }

    #[test]
    fn shape_matching_recovers_the_rigid_motion_and_keeps_distances() {
        check::<2>(Vector3::z(), 0.7);
        check::<2>(Vector3::z(), -2.9);
        check::<3>(Vector3::new(1.0, 2.0, -0.5), 1.1);
        check::<3>(Vector3::new(0.0, 0.0, 1.0), 3.0);
    }
}
