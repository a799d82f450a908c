//! The right-hand side of every particle: each material particle's rates from its own model
//! ([`crate::materials::MaterialModel::rates`]), each rigid-body particle's acceleration from
//! the material around it ([`crate::boundaries::body_force`]); wall particles have none.

use crate::boundaries::body_force::boundary_acceleration;
use crate::dynamics::{PairInputs, ParticleRates, RatesContext, Terms};
use crate::materials::Material;
use crate::neighbour::{CLUSTER, NeighbourList};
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

/// The neighbour pass, compiled once per combination of terms. It takes the particles a
/// cluster of [`CLUSTER`] at a time: a cluster whose particles are all awake particles of one
/// material, and whose union of rows the list keeps ([`NeighbourList::cluster_row`]), takes
/// its model's pair loop over the union where the model has one
/// ([`Material::cluster_rates`]); every other particle takes its own row.
fn rates_pass<const D: usize, const MOMENTUM: bool, const KINEMATICS: bool>(
    particles: &Particles<D>,
    materials: &[Material],
    inputs: &PairInputs<D>,
    neighbours: &NeighbourList<D>,
    ctx: &RatesContext<'_, D>,
    rates: &mut Rates<D>,
) {
    (
        rates.x.par_chunks_mut(CLUSTER),
        rates.v.par_chunks_mut(CLUSTER),
        rates.rho.par_chunks_mut(CLUSTER),
        rates.sigma.par_chunks_mut(CLUSTER),
        rates.eps_eq.par_chunks_mut(CLUSTER),
        rates.eps_p.par_chunks_mut(CLUSTER),
        rates.rho_diffusion.par_chunks_mut(CLUSTER),
        rates.approach.par_chunks_mut(CLUSTER),
    )
        .into_par_iter()
        .enumerate()
        .with_min_len(crate::parallel::NEIGHBOUR_CHUNK / CLUSTER)
        .for_each(
            |(c, (dx, dv, drho, dsigma, deps, deps_p, drho_diffusion, approach))| {
                let first = c * CLUSTER;
                let together = cluster_rates::<D, MOMENTUM, KINEMATICS>(
                    first, particles, materials, inputs, neighbours, ctx,
                );
                for l in 0..dx.len() {
                    let r = match &together {
                        Some(rates) => rates[l],
                        None => particle_rates::<D, MOMENTUM, KINEMATICS>(
                            first + l,
                            particles,
                            materials,
                            inputs,
                            neighbours,
                            ctx,
                        ),
                    };
                    if MOMENTUM {
                        dv[l] = r.v;
                        approach[l] = r.approach;
                    }
                    if KINEMATICS {
                        dx[l] = r.x;
                        drho[l] = r.rho;
                        dsigma[l] = r.sigma;
                        deps[l] = r.eps_eq;
                        deps_p[l] = r.eps_p;
                        drho_diffusion[l] = r.rho_diffusion;
                    }
                }
            },
        );
}

/// The rates of cluster `first..first + CLUSTER` from its model's pair loop over the union of
/// its rows, if its particles are all awake particles of one material, the list keeps its
/// union, and the model has such a loop.
#[inline(always)]
fn cluster_rates<const D: usize, const MOMENTUM: bool, const KINEMATICS: bool>(
    first: usize,
    particles: &Particles<D>,
    materials: &[Material],
    inputs: &PairInputs<D>,
    neighbours: &NeighbourList<D>,
    ctx: &RatesContext<'_, D>,
) -> Option<[ParticleRates<D>; CLUSTER]> {
    let union = neighbours.cluster_row(first / CLUSTER)?;
    let material = particles.material[first];
    let alike = (first..first + CLUSTER)
        .all(|i| particles.integrated(i) && particles.material[i] == material);
    if !alike {
        return None;
    }
    materials[material as usize]
        .cluster_rates::<D, MOMENTUM, KINEMATICS>(first, union, particles, inputs, ctx)
}

/// The rates of particle `i` from its own row: a material particle's from its model, a rigid
/// particle's acceleration from the material around it, zero for the others.
#[inline(always)]
fn particle_rates<const D: usize, const MOMENTUM: bool, const KINEMATICS: bool>(
    i: usize,
    particles: &Particles<D>,
    materials: &[Material],
    inputs: &PairInputs<D>,
    neighbours: &NeighbourList<D>,
    ctx: &RatesContext<'_, D>,
) -> ParticleRates<D> {
    if particles.integrated(i) {
        materials[particles.material[i] as usize]
            .rates::<D, MOMENTUM, KINEMATICS>(i, particles, inputs, neighbours, ctx)
    } else if particles.kind[i] == Kind::Rigid && MOMENTUM {
        let mut r = ParticleRates::zero();
        r.v = boundary_acceleration(i, particles, materials, inputs, neighbours, ctx);
        r
    } else {
        ParticleRates::zero()
    }
}
