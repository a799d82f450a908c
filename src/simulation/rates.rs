//! The right-hand side of every particle: each material particle's rates from its own model
//! ([`crate::materials::MaterialModel::rates`]), each rigid-body particle's acceleration from
//! the material around it ([`crate::boundaries::body_force`]); wall particles have none.

use crate::boundaries::body_force::boundary_acceleration;
use crate::dynamics::{PairInputs, ParticleRates, RatesContext, Terms};
use crate::materials::Material;
use crate::neighbour::NeighbourList;
use crate::particles::{Kind, Particles, Rates};
use rayon::prelude::*;

/// Fills `rates` for every material particle that is awake from the current state (wall values
/// must already be extrapolated and `inputs` updated), and the acceleration of every rigid-body
/// particle from the material; entries of other particles (walls, sleeping material) are
/// zeroed. With [`Terms::Momentum`] or [`Terms::Kinematics`] only those rates are written.
pub fn material_rates<const D: usize>(
    particles: &Particles<D>,
    materials: &[Material],
    inputs: &PairInputs<D>,
    neighbours: &NeighbourList<D>,
    ctx: &RatesContext<'_, D>,
    rates: &mut Rates<D>,
    terms: Terms,
) {
    match terms {
        Terms::All => {
            rates_pass::<D, true, true>(particles, materials, inputs, neighbours, ctx, rates)
        }
        Terms::Momentum => {
            rates_pass::<D, true, false>(particles, materials, inputs, neighbours, ctx, rates)
        }
        Terms::Kinematics => {
            rates_pass::<D, false, true>(particles, materials, inputs, neighbours, ctx, rates)
        }
    }
}

/// The neighbour pass, compiled once per combination of terms.
fn rates_pass<const D: usize, const MOMENTUM: bool, const KINEMATICS: bool>(
    particles: &Particles<D>,
    materials: &[Material],
    inputs: &PairInputs<D>,
    neighbours: &NeighbourList<D>,
    ctx: &RatesContext<'_, D>,
    rates: &mut Rates<D>,
) {
    (
        rates.x.par_iter_mut(),
        rates.v.par_iter_mut(),
        rates.rho.par_iter_mut(),
        rates.sigma.par_iter_mut(),
        rates.eps_eq.par_iter_mut(),
        rates.eps_p.par_iter_mut(),
        rates.rho_diffusion.par_iter_mut(),
        rates.approach.par_iter_mut(),
    )
        .into_par_iter()
        .enumerate()
        .with_min_len(crate::parallel::NEIGHBOUR_CHUNK)
        .for_each(
            |(i, (dx, dv, drho, dsigma, deps, deps_p, drho_diffusion, approach))| {
                let kind = particles.kind[i];
                let r = if particles.integrated(i) {
                    materials[particles.material[i] as usize]
                        .rates::<D, MOMENTUM, KINEMATICS>(i, particles, inputs, neighbours, ctx)
                } else if kind == Kind::Rigid && MOMENTUM {
                    let mut r = ParticleRates::zero();
                    r.v = boundary_acceleration(i, particles, materials, inputs, neighbours, ctx);
                    r
                } else {
                    ParticleRates::zero()
                };
                if MOMENTUM {
                    *dv = r.v;
                    *approach = r.approach;
                }
                if KINEMATICS {
                    *dx = r.x;
                    *drho = r.rho;
                    *dsigma = r.sigma;
                    *deps = r.eps_eq;
                    *deps_p = r.eps_p;
                    *drho_diffusion = r.rho_diffusion;
                }
            },
        );
}
