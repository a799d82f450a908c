//! Explicit time integrators (tiSPHi paper, section 2.2): first-order symplectic Euler,
//! second-order leap-frog in the predictor-corrector form of Bui et al. (2008), and classical
//! fourth-order Runge-Kutta (as in Chalk et al. 2020), and the one-evaluation Verlet scheme of
//! Monaghan (1989) that weakly compressible water codes use. Each is written against two callbacks:
//! `rhs`, which evaluates the rates of the current state, and `constrain`, which projects each
//! updated particle back onto its constraints (the stress return mapping) in the same pass.

pub mod leap_frog;
pub mod rk4;
pub mod symplectic_euler;
pub mod time_step;
pub mod verlet;

use crate::math::Tensor;
use crate::particles::{Kind, Particles, Rates, State};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

pub use leap_frog::leap_frog;
pub use rk4::rk4;
pub use symplectic_euler::symplectic_euler;
pub use verlet::{VerletMemory, verlet};

/// Which integrator advances the simulation.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum IntegratorKind {
    /// Symplectic Euler: a momentum pass and a kinematics pass per step.
    SymplecticEuler,
    /// Leap-frog (predictor-corrector): two force evaluations per step.
    LeapFrog,
    /// Classical Runge-Kutta: four force evaluations per step.
    Rk4,
    /// Verlet (Monaghan 1989): one force evaluation per step.
    Verlet,
}

/// Work arrays of the multi-stage integrators, allocated once.
#[derive(Debug, Default)]
pub struct IntegratorBuffers<const D: usize> {
    /// The state at the start of the step.
    pub base: State<D>,
    /// Rates of the latest evaluation.
    pub rates: Rates<D>,
    /// Weighted sum of stage rates (RK4).
    pub sum: Rates<D>,
    /// Steps taken by the Verlet scheme since the buffers were made (its state `n-1` is `base`).
    pub verlet_steps: u64,
}

impl<const D: usize> IntegratorBuffers<D> {
    /// Buffers for `n` particles and the integrator `kind` (only what it uses is allocated:
    /// symplectic Euler needs no copy of the state, only RK4 a sum of stage rates; for Verlet
    /// the copy is the state of the previous step).
    pub fn new(n: usize, state: &State<D>, kind: IntegratorKind) -> Self {
        IntegratorBuffers {
            base: match kind {
                IntegratorKind::SymplecticEuler => State::default(),
                _ => state.clone(),
            },
            rates: Rates::zeros(n),
            sum: match kind {
                IntegratorKind::Rk4 => Rates::zeros(n),
                _ => Rates::default(),
            },
            verlet_steps: 0,
        }
    }
}

/// Projects one updated particle (kind, material, density, stress, plastic strain) back onto its
/// admissible set, adding the plastic strain the projection implies: the return mapping for soil,
/// the equation of state `sigma = -p(rho) I` (and the density floor of tension-free water) for
/// water.
pub trait Constrain: Fn(Kind, u16, &mut f64, &mut Tensor, &mut f64) + Sync {}

impl<F: Fn(Kind, u16, &mut f64, &mut Tensor, &mut f64) + Sync> Constrain for F {}

/// `state = base + a * rates`, then `constrain`, for the particles whose motion is integrated.
pub fn advance<const D: usize>(
    particles: &mut Particles<D>,
    base: &State<D>,
    a: f64,
    rates: &Rates<D>,
    constrain: &impl Constrain,
) {
    let kinds = &particles.kind;
    let materials = &particles.material;
    let s = &mut particles.state;
    (
        s.x.par_iter_mut(),
        s.v.par_iter_mut(),
        s.rho.par_iter_mut(),
        s.sigma.par_iter_mut(),
        s.eps_eq.par_iter_mut(),
        s.eps_p.par_iter_mut(),
    )
        .into_par_iter()
        .enumerate()
        .with_min_len(crate::parallel::STREAM_CHUNK)
        .for_each(|(i, (x, v, rho, sigma, eps, eps_p))| {
            if kinds[i].is_material() {
                *x = base.x[i] + rates.x[i] * a;
                *v = base.v[i] + rates.v[i] * a;
                *rho = base.rho[i] + rates.rho[i] * a;
                *sigma = base.sigma[i] + rates.sigma[i] * a;
                *eps = base.eps_eq[i] + rates.eps_eq[i] * a;
                *eps_p = base.eps_p[i] + rates.eps_p[i] * a;
                constrain(kinds[i], materials[i], rho, sigma, eps_p);
            }
        });
}

/// `sum = w * rates` (`first`) or `sum += w * rates`.
pub fn accumulate<const D: usize>(sum: &mut Rates<D>, rates: &Rates<D>, w: f64, first: bool) {
    let c = if first { 0.0 } else { 1.0 };
    (
        sum.x.par_iter_mut(),
        sum.v.par_iter_mut(),
        sum.rho.par_iter_mut(),
        sum.sigma.par_iter_mut(),
        sum.eps_eq.par_iter_mut(),
        sum.eps_p.par_iter_mut(),
    )
        .into_par_iter()
        .enumerate()
        .with_min_len(crate::parallel::STREAM_CHUNK)
        .for_each(|(i, (x, v, rho, sigma, eps, eps_p))| {
            *x = *x * c + rates.x[i] * w;
            *v = *v * c + rates.v[i] * w;
            *rho = *rho * c + rates.rho[i] * w;
            *sigma = *sigma * c + rates.sigma[i] * w;
            *eps = *eps * c + rates.eps_eq[i] * w;
            *eps_p = *eps_p * c + rates.eps_p[i] * w;
        });
}

/// Resizes the buffers after the particle count changed.
pub fn ensure_len<const D: usize>(
    buffers: &mut IntegratorBuffers<D>,
    state: &State<D>,
    kind: IntegratorKind,
) {
    if buffers.rates.x.len() != state.len() {
        *buffers = IntegratorBuffers::new(state.len(), state, kind);
    }
}
