//! Wall collision: the kinematic backstop of the dummy-particle walls (the "enforced collision"
//! boundary of the original tiSPHi code, combined with its dummy particles).
//!
//! Dummy walls stop material by the pressure the material builds against them. A particle whose
//! pressure is zero (a thin jet climbing a wall, a splash) meets no such resistance and can drift
//! through the wall layers (measured in `dambreak.toml`: 1-2 spacings at the right wall during
//! the run-up). After each step, a material particle found beyond a wall face is put back on the
//! face and loses its velocity into the wall (a perfectly plastic impact); its tangential
//! velocity is kept. Particles inside the domain are never touched.

use super::Side;
use crate::math::Vector;
use crate::particles::Particles;
use rayon::prelude::*;

/// The wall faces of the axis-aligned domain box.
#[derive(Clone, Debug, PartialEq)]
pub struct WallBox<const D: usize> {
    /// Lower corner of the domain.
    pub lower: Vector<D>,
    /// Upper corner of the domain.
    pub upper: Vector<D>,
    /// Which faces are walls: `[axis][0 = lower face, 1 = upper face]`.
    pub faces: [[bool; 2]; 3],
}

impl<const D: usize> WallBox<D> {
    /// The box `[lower, upper]` with walls on `sides`.
    pub fn new(lower: Vector<D>, upper: Vector<D>, sides: &[Side]) -> Self {
        let mut faces = [[false; 2]; 3];
        for s in sides {
            let (axis, upper_face) = s.axis_and_upper();
            faces[axis][usize::from(upper_face)] = true;
        }
        WallBox {
            lower,
            upper,
            faces,
        }
    }

    /// Moves particle position `x` back onto any wall face it has crossed and removes the
    /// velocity components `v` (and `v_previous`, a multi-step integrator's earlier velocity)
    /// that point through that face. Returns whether anything changed.
    #[inline(always)]
    pub fn collide(
        &self,
        x: &mut Vector<D>,
        v: &mut Vector<D>,
        mut v_previous: Option<&mut Vector<D>>,
    ) -> bool {
        let mut hit = false;
        for a in 0..D {
            if self.faces[a][0] && x[a] < self.lower[a] {
                x[a] = self.lower[a];
                v[a] = v[a].max(0.0);
                if let Some(p) = v_previous.as_deref_mut() {
                    p[a] = p[a].max(0.0);
                }
                hit = true;
            }
            if self.faces[a][1] && x[a] > self.upper[a] {
                x[a] = self.upper[a];
                v[a] = v[a].min(0.0);
                if let Some(p) = v_previous.as_deref_mut() {
                    p[a] = p[a].min(0.0);
                }
                hit = true;
            }
        }
        hit
    }
}

/// Applies [`WallBox::collide`] to every material particle; `previous_v` is the earlier velocity
/// a multi-step integrator keeps (empty if none). Returns the number of particles put back.
pub fn enforce_walls<const D: usize>(
    particles: &mut Particles<D>,
    walls: &WallBox<D>,
    previous_v: &mut [Vector<D>],
) -> usize {
    let kinds = &particles.kind;
    let s = &mut particles.state;
    if previous_v.len() == s.x.len() {
        (
            s.x.par_iter_mut(),
            s.v.par_iter_mut(),
            previous_v.par_iter_mut(),
        )
            .into_par_iter()
            .enumerate()
            .with_min_len(crate::parallel::STREAM_CHUNK)
            .map(|(i, (x, v, p))| kinds[i].is_material() && walls.collide(x, v, Some(p)))
            .filter(|&hit| hit)
            .count()
    } else {
        s.x.par_iter_mut()
            .zip(s.v.par_iter_mut())
            .enumerate()
            .with_min_len(crate::parallel::STREAM_CHUNK)
            .map(|(i, (x, v))| kinds[i].is_material() && walls.collide(x, v, None))
            .filter(|&hit| hit)
            .count()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::Tensor;
    use crate::particles::Kind;

    #[test]
    fn particles_beyond_a_wall_face_are_put_back_without_their_normal_velocity() {
        let walls = WallBox::<2>::new(
            Vector::<2>::new(0.0, 0.0),
            Vector::<2>::new(1.0, 1.0),
            &[Side::Left, Side::Right, Side::Bottom],
        );
        let mut p = Particles::<2>::default();
        let cases = [
            // (position, velocity): inside; through the right face moving out; through the
            // floor-left corner; above the open top (no wall there).
            ([0.5, 0.5], [1.0, -1.0]),
            ([1.02, 0.3], [2.0, 0.5]),
            ([-0.01, -0.02], [-1.0, -3.0]),
            ([0.5, 1.1], [0.0, 1.0]),
        ];
        for (x, v) in cases {
            p.push(
                Kind::Water,
                0,
                Vector::<2>::from(x),
                Vector::<2>::from(v),
                1000.0,
                1e-4,
                Tensor::zeros(),
                Vector::<2>::zeros(),
            );
        }
        let mut previous = vec![Vector::<2>::new(3.0, 0.0); 4];
        assert_eq!(enforce_walls(&mut p, &walls, &mut previous), 2);
        let s = &p.state;
        assert_eq!(
            (s.x[0], s.v[0]),
            (Vector::<2>::new(0.5, 0.5), Vector::<2>::new(1.0, -1.0))
        );
        assert_eq!(
            (s.x[1], s.v[1]),
            (Vector::<2>::new(1.0, 0.3), Vector::<2>::new(0.0, 0.5))
        );
        assert_eq!(
            (s.x[2], s.v[2]),
            (Vector::<2>::new(0.0, 0.0), Vector::<2>::new(0.0, 0.0))
        );
        assert_eq!(
            (s.x[3], s.v[3]),
            (Vector::<2>::new(0.5, 1.1), Vector::<2>::new(0.0, 1.0))
        );
        // The earlier velocity of a multi-step integrator loses its outward part too.
        assert_eq!(previous[1], Vector::<2>::new(0.0, 0.0));
        assert_eq!(previous[2], Vector::<2>::new(3.0, 0.0));
        assert_eq!(previous[0], Vector::<2>::new(3.0, 0.0));
    }
}
