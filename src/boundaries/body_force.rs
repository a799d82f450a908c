//! The force of the material on a boundary particle (a particle of a rigid body): the momentum
//! equation (paper eq. 6) evaluated at the boundary particle over its material neighbours, with
//! each pair written exactly as the material particle's own equation writes it (stress form for
//! soil, pressure form with Monaghan viscosity and laminar viscosity for water, the sound speed
//! of the material). Every pair term is then antisymmetric, `m_b a_b` from `f` is minus `m_f a_f`
//! from `b`, and the body receives the exact reaction of what it does to the soil and water.

use crate::dynamics::equations::{approach_rate, regularised_inverse_square};
use crate::dynamics::{BoundarySums, PairInputs, RatesContext};
use crate::materials::{BoundaryPair, Material};
use crate::math::Vector;
use crate::neighbour::NeighbourList;
use crate::particles::Particles;

/// Acceleration of boundary particle `b` from the stresses of its material neighbours (no body
/// force), each pair in the form of the neighbour's model ([`Material::add_reaction`]):
/// multiplied by the particle's mass, the force the material exerts on it.
#[inline(always)]
pub fn boundary_acceleration<const D: usize>(
    b: usize,
    particles: &Particles<D>,
    materials: &[Material],
    inputs: &PairInputs<D>,
    neighbours: &NeighbourList<D>,
    ctx: &RatesContext<'_, D>,
) -> Vector<D> {
    let s = &particles.state;
    let h = ctx.kernel.smoothing_length();
    let (vb, rho_b) = (s.v[b], s.rho[b]);
    let inv_rho_b = 1.0 / rho_b;
    let mut sums = BoundarySums::<D>::zero();
    neighbours.for_each_neighbour(b, &s.x, |f, r_bf, r2| {
        let r = r2.sqrt();
        let (_, factor) = ctx.kernel.value_and_gradient_factor(r);
        let v_bf = vb - s.v[f];
        let inv_r2 = regularised_inverse_square(r2, h);
        let pair = BoundaryPair {
            f,
            m_f: particles.mass[f],
            grad_w: r_bf * factor,
            factor,
            r2,
            inv_r2,
            approach: approach_rate(&v_bf, &r_bf, h, inv_r2),
            inv_rho_bf: 2.0 / (rho_b + s.rho[f]),
            inv_rho_b,
            v_bf,
        };
        materials[particles.material[f] as usize].add_reaction(&pair, inputs, ctx, &mut sums);
    });
    sums.acceleration(
        &inputs.stress_over_rho2[b],
        inputs.packed[b].pressure_over_rho2,
    )
}
