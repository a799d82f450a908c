//! The Verlet scheme of Monaghan (1989), as used by DualSPHysics: one force evaluation per step,
//!
//! `x^{n+1} = x^n + dt x_dot^n + dt^2/2 a^n`,
//! `phi^{n+1} = phi^{n-1} + 2 dt phi_dot^n` for velocity, density and stress,
//!
//! which is the explicit midpoint (leap-frog) rule over two steps: neutrally stable for the
//! acoustic waves that make explicit Euler grow. Its even and odd steps can drift apart, so every
//! `euler_every` steps (and on the first step, when there is no `phi^{n-1}`) the fields take an
//! Euler step `phi^{n+1} = phi^n + dt phi_dot^n` instead (Monaghan 1989; DualSPHysics uses 40).
//! A two-step rule of this kind amplifies diffusive terms (its parasitic root grows by about
//! `1 + k dt` per step for a decay rate `k`): with delta-SPH density diffusion and a fixed step it
//! blew up within 0.1 s in every dam break tried. The diffusion is therefore lagged, as in
//! leap-frog ocean and atmosphere models: `rho^{n+1} = rho^{n-1} + 2 dt (C^n + D^{n-1})`, `C` the
//! continuity rate and `D` the diffusion, which is stable for `2 k dt < 1`; the buffer keeps
//! `rho^n + 2 dt D^n` in place of `rho^n`.
//! The accumulated strains always take the Euler step. Second-order in time between
//! the Euler steps with a constant `dt`; with a varying `dt` the two-step rule uses the current one.
//!
//! The previous state lives in the integrator buffers; checkpoints keep it as [`VerletMemory`]
//! so that a resumed run continues bit-identically.

use super::{Constrain, IntegratorBuffers, Stage};
use crate::dynamics::Terms;
use crate::math::{Tensor, Vector};
use crate::particles::Particles;
use rayon::prelude::*;

/// The stage table: one evaluation, then the two-step update ([`update`]).
pub const STAGES: &[Stage] = &[Stage::Rates(Terms::All), Stage::VerletUpdate];

/// Steps between Euler steps, the value of Monaghan (1989) and DualSPHysics.
pub const EULER_EVERY: u64 = 40;

/// What the scheme remembers between steps: the fields of step `n-1` (the density with the lagged
/// diffusion added) and the number of steps taken, which sets the Euler cadence.
#[derive(Clone, Debug, PartialEq)]
pub struct VerletMemory<const D: usize> {
    /// Steps taken since the scheme started.
    pub steps: u64,
    /// Velocities of the previous step.
    pub v: Vec<Vector<D>>,
    /// Densities of the previous step plus `2 dt` times their diffusion rate.
    pub rho: Vec<f64>,
    /// Stresses of the previous step.
    pub sigma: Vec<Tensor>,
}

/// The update of one step of length `dt` from the rates of the current state (in
/// `buffers.rates`) and the previous state (in `buffers.base`, which it replaces by the current
/// one), then `constrain`.
pub fn update<const D: usize>(
    particles: &mut Particles<D>,
    buffers: &mut IntegratorBuffers<D>,
    dt: f64,
    constrain: &impl Constrain,
) {
    let euler = buffers.verlet_steps.is_multiple_of(EULER_EVERY);
    buffers.verlet_steps += 1;
    let rates = &buffers.rates;
    let previous = &mut buffers.base;
    let (kinds, asleep) = (&particles.kind, &particles.asleep);
    let materials = &particles.material;
    let s = &mut particles.state;
    let half_dt2 = 0.5 * dt * dt;
    (
        (s.x.par_iter_mut(), s.v.par_iter_mut(), s.rho.par_iter_mut()),
        (
            s.sigma.par_iter_mut(),
            s.eps_eq.par_iter_mut(),
            s.eps_p.par_iter_mut(),
        ),
        (
            previous.v.par_iter_mut(),
            previous.rho.par_iter_mut(),
            previous.sigma.par_iter_mut(),
        ),
    )
        .into_par_iter()
        .enumerate()
        .with_min_len(crate::parallel::STREAM_CHUNK)
        .for_each(
            |(i, ((x, v, rho), (sigma, eps, eps_p), (v_old, rho_old, sigma_old)))| {
                if !kinds[i].is_material() || asleep[i] {
                    return;
                }
                *x += rates.x[i] * dt + rates.v[i] * half_dt2;
                let (v_now, rho_now, sigma_now) = (*v, *rho, *sigma);
                let diffusion = rates.rho_diffusion[i];
                if euler {
                    *v += rates.v[i] * dt;
                    *rho += rates.rho[i] * dt;
                    *sigma += rates.sigma[i] * dt;
                } else {
                    *v = *v_old + rates.v[i] * (2.0 * dt);
                    *rho = *rho_old + (rates.rho[i] - diffusion) * (2.0 * dt);
                    *sigma = *sigma_old + rates.sigma[i] * (2.0 * dt);
                }
                *v_old = v_now;
                *rho_old = rho_now + diffusion * (2.0 * dt);
                *sigma_old = sigma_now;
                *eps += rates.eps_eq[i] * dt;
                *eps_p += rates.eps_p[i] * dt;
                constrain(kinds[i], materials[i], rho, sigma, eps_p);
            },
        );
}
