//! Symplectic Euler for the stress-velocity system: the velocity is advanced with the forces of
//! the stresses at `t^n`, then the stress, density and position with the kinematics of the new
//! velocity,
//!
//! `v^{n+1} = v^n + dt a(x^n, sigma^n, v^n)`,
//! `sigma^{n+1} = sigma^n + dt sigma_dot(grad v^{n+1})`, `rho^{n+1} = rho^n + dt rho_dot(v^{n+1})`,
//! `x^{n+1} = x^n + dt (v^{n+1} + XSPH(v^{n+1}))`.
//!
//! Updating the stress with the old velocity instead would be explicit Euler for the elastic
//! wave system, which grows without bound; this ordering is the stable, first-order one. It
//! costs two half passes (momentum, then kinematics) instead of one fused evaluation.

use super::{Constrain, Stage};
use crate::dynamics::Terms;
use crate::particles::{Particles, Rates};
use rayon::prelude::*;

/// The stage table.
pub const STAGES: &[Stage] = &[
    Stage::Rates(Terms::Momentum),
    Stage::Kick,
    Stage::Rates(Terms::Kinematics),
    Stage::Drift,
];

/// `v <- v + dt a` for the material particles that are awake.
pub fn kick<const D: usize>(particles: &mut Particles<D>, rates: &Rates<D>, dt: f64) {
    let (kinds, asleep) = (&particles.kind, &particles.asleep);
    particles
        .state
        .v
        .par_iter_mut()
        .enumerate()
        .with_min_len(crate::parallel::STREAM_CHUNK)
        .for_each(|(i, v)| {
            if kinds[i].is_material() && !asleep[i] {
                *v += rates.v[i] * dt;
            }
        });
}

/// Position, density, stress and strains `<- + dt` their rates, then `constrain`, for the
/// material particles that are awake.
pub fn drift<const D: usize>(
    particles: &mut Particles<D>,
    rates: &Rates<D>,
    dt: f64,
    constrain: &impl Constrain,
) {
    let (kinds, materials, asleep) = (&particles.kind, &particles.material, &particles.asleep);
    particles
        .state
        .par_for_each_mut(crate::parallel::STREAM_CHUNK, |i, mut f| {
            if kinds[i].is_material() && !asleep[i] {
                f.add_scaled::<false>(rates, i, dt);
                constrain(kinds[i], materials[i], f.rho, f.sigma, f.eps_p);
            }
        });
}
