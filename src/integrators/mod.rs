//! Explicit time integrators (tiSPHi paper, section 2.2): first-order symplectic Euler,
//! second-order leap-frog in the predictor-corrector form of Bui et al. (2008), classical
//! fourth-order Runge-Kutta (as in Chalk et al. 2020), and the one-evaluation Verlet scheme of
//! Monaghan (1989) that weakly compressible water codes use.
//!
//! Each integrator is a *stage table*: a fixed list of [`Stage`]s over a few operations on the
//! state `phi`, a saved copy `base`, the latest rates `k` and a weighted sum of rates `s`:
//!
//! | stage | effect |
//! |---|---|
//! | `SaveBase` | `base <- phi` |
//! | `Rates(terms)` | `k <- f(phi)` (all equations, or only the momentum or kinematic ones) |
//! | `Advance { c, from }` | `phi <- base + c dt k` (or `s`), then the constraint `P` |
//! | `Accumulate { w, first }` | `s <- w k` (first) or `s <- s + w k` |
//! | `Kick` | `v <- v + dt k_v` |
//! | `Drift` | `x, rho, sigma, eps <- + dt k`, then `P` |
//! | `VerletUpdate` | the two-step rule of [`verlet`] |
//!
//! where `P` projects each updated particle onto its admissible set: the stress return mapping
//! for soil, the equation of state for water. A backend executes the operations
//! ([`StageOps`]); [`run_stages`] walks a table. The CPU backend ([`CpuStages`]) runs them as
//! parallel loops over the particle arrays.

pub mod leap_frog;
pub mod rk4;
pub mod symplectic_euler;
pub mod time_step;
pub mod verlet;

use crate::dynamics::Terms;
use crate::math::Tensor;
use crate::particles::{Kind, Particles, Rates, State};
use serde::{Deserialize, Serialize};

pub use verlet::VerletMemory;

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

impl IntegratorKind {
    /// The integrator's stage table.
    pub fn stages(self) -> &'static [Stage] {
        match self {
            IntegratorKind::SymplecticEuler => symplectic_euler::STAGES,
            IntegratorKind::LeapFrog => leap_frog::STAGES,
            IntegratorKind::Rk4 => rk4::STAGES,
            IntegratorKind::Verlet => verlet::STAGES,
        }
    }

    /// Which rates the forces on the rigid bodies are taken from at the end of a step: the
    /// weighted sum of the stage rates for RK4, the latest evaluation otherwise.
    pub fn body_rates(self) -> RateSlot {
        match self {
            IntegratorKind::Rk4 => RateSlot::Sum,
            _ => RateSlot::Latest,
        }
    }
}

/// A set of rates an [`Stage::Advance`] reads.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RateSlot {
    /// The rates of the latest evaluation, `k`.
    Latest,
    /// The weighted sum of stage rates, `s`.
    Sum,
}

/// One operation of an integrator's stage table (see the module documentation).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Stage {
    /// `base <- phi`.
    SaveBase,
    /// Evaluates the rates of the current state.
    Rates(Terms),
    /// `phi <- base + c dt rates`, then the constraint.
    Advance {
        /// Fraction of the step.
        c: f64,
        /// Which rates.
        from: RateSlot,
    },
    /// `s <- w k` (`first`) or `s <- s + w k`.
    Accumulate {
        /// Weight.
        w: f64,
        /// Whether this starts the sum.
        first: bool,
    },
    /// `v <- v + dt k_v` for the material particles.
    Kick,
    /// `x, rho, sigma, eps_eq, eps_p <- + dt k`, then the constraint.
    Drift,
    /// The Verlet scheme's update of every field from `k` and the previous step.
    VerletUpdate,
}

/// The operations a backend provides to run a stage table, for a step of the length `dt` the
/// backend holds (on a GPU it is computed, and stays, on the device).
pub trait StageOps {
    /// Error of a rate evaluation.
    type Error;
    /// `base <- phi`.
    fn save_base(&mut self);
    /// `k <- f(phi)`.
    fn rates(&mut self, terms: Terms) -> Result<(), Self::Error>;
    /// `phi <- base + c dt rates(from)`, then the constraint.
    fn advance(&mut self, c: f64, from: RateSlot);
    /// `s <- w k` or `s <- s + w k`.
    fn accumulate(&mut self, w: f64, first: bool);
    /// `v <- v + dt k_v`.
    fn kick(&mut self);
    /// The kinematic fields `<- + dt k`, then the constraint.
    fn drift(&mut self);
    /// The Verlet update.
    fn verlet_update(&mut self);
}

/// Runs one step of the stage table `stages` on a backend.
pub fn run_stages<B: StageOps>(stages: &[Stage], backend: &mut B) -> Result<(), B::Error> {
    for stage in stages {
        match *stage {
            Stage::SaveBase => backend.save_base(),
            Stage::Rates(terms) => backend.rates(terms)?,
            Stage::Advance { c, from } => backend.advance(c, from),
            Stage::Accumulate { w, first } => backend.accumulate(w, first),
            Stage::Kick => backend.kick(),
            Stage::Drift => backend.drift(),
            Stage::VerletUpdate => backend.verlet_update(),
        }
    }
    Ok(())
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
    /// Buffers for `n` particles and the integrator `kind` (only what its table uses is
    /// allocated: a copy of the state if it saves or remembers one, the sum if it accumulates;
    /// for Verlet the copy is the state of the previous step).
    pub fn new(n: usize, state: &State<D>, kind: IntegratorKind) -> Self {
        let stages = kind.stages();
        let uses = |f: fn(&Stage) -> bool| stages.iter().any(f);
        IntegratorBuffers {
            base: if uses(|s| matches!(s, Stage::SaveBase | Stage::VerletUpdate)) {
                state.clone()
            } else {
                State::default()
            },
            rates: Rates::zeros(n),
            sum: if uses(|s| matches!(s, Stage::Accumulate { .. })) {
                Rates::zeros(n)
            } else {
                Rates::default()
            },
            verlet_steps: 0,
        }
    }

    /// The rates of a slot.
    pub fn slot(&self, slot: RateSlot) -> &Rates<D> {
        match slot {
            RateSlot::Latest => &self.rates,
            RateSlot::Sum => &self.sum,
        }
    }
}

/// Projects one updated particle (kind, material, density, stress, plastic strain) back onto its
/// admissible set, adding the plastic strain the projection implies: the return mapping for soil,
/// the equation of state `sigma = -p(rho) I` (and the density floor of tension-free water) for
/// water.
pub trait Constrain: Fn(Kind, u16, &mut f64, &mut Tensor, &mut f64) + Sync {}

impl<F: Fn(Kind, u16, &mut f64, &mut Tensor, &mut f64) + Sync> Constrain for F {}

/// The CPU backend of the stage operations: parallel loops over the particle arrays; `rhs`
/// evaluates the rates (neighbour search, walls, material equations) into the buffer it is given.
pub struct CpuStages<'a, const D: usize, R, C> {
    /// The particles whose state is advanced.
    pub particles: &'a mut Particles<D>,
    /// The integrator's work arrays.
    pub buffers: &'a mut IntegratorBuffers<D>,
    /// The right-hand side.
    pub rhs: R,
    /// The constraint.
    pub constrain: &'a C,
    /// The step, s.
    pub dt: f64,
}

impl<const D: usize, E, R, C> StageOps for CpuStages<'_, D, R, C>
where
    R: FnMut(&mut Particles<D>, &mut Rates<D>, Terms) -> Result<(), E>,
    C: Constrain,
{
    type Error = E;

    fn save_base(&mut self) {
        self.buffers.base.copy_from(&self.particles.state);
    }

    fn rates(&mut self, terms: Terms) -> Result<(), E> {
        (self.rhs)(self.particles, &mut self.buffers.rates, terms)
    }

    fn advance(&mut self, c: f64, from: RateSlot) {
        let rates = self.buffers.slot(from);
        let a = c * self.dt;
        advance(self.particles, &self.buffers.base, a, rates, self.constrain);
    }

    fn accumulate(&mut self, w: f64, first: bool) {
        accumulate(&mut self.buffers.sum, &self.buffers.rates, w, first);
    }

    fn kick(&mut self) {
        symplectic_euler::kick(self.particles, &self.buffers.rates, self.dt);
    }

    fn drift(&mut self) {
        symplectic_euler::drift(self.particles, &self.buffers.rates, self.dt, self.constrain);
    }

    fn verlet_update(&mut self) {
        verlet::update(self.particles, self.buffers, self.dt, self.constrain);
    }
}

/// `state = base + a * rates`, then `constrain`, for the particles whose motion is integrated
/// (material that is awake).
pub fn advance<const D: usize>(
    particles: &mut Particles<D>,
    base: &State<D>,
    a: f64,
    rates: &Rates<D>,
    constrain: &impl Constrain,
) {
    let (kinds, materials, asleep) = (&particles.kind, &particles.material, &particles.asleep);
    particles
        .state
        .par_for_each_mut(crate::parallel::STREAM_CHUNK, |i, mut f| {
            if kinds[i].is_material() && !asleep[i] {
                f.advance_from(base, rates, i, a);
                constrain(kinds[i], materials[i], f.rho, f.sigma, f.eps_p);
            }
        });
}

/// `sum = w * rates` (`first`) or `sum += w * rates`.
pub fn accumulate<const D: usize>(sum: &mut Rates<D>, rates: &Rates<D>, w: f64, first: bool) {
    let c = if first { 0.0 } else { 1.0 };
    sum.par_for_each_mut(crate::parallel::STREAM_CHUNK, |i, mut f| {
        f.accumulate_from(c, rates, i, w)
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

#[cfg(test)]
mod tests {
    use super::*;

    /// Every table ends with the state advanced once over the whole step, and evaluates the
    /// rates as often as its order needs.
    #[test]
    fn stage_tables_have_the_documented_shape() {
        let evaluations = |k: IntegratorKind| {
            k.stages()
                .iter()
                .filter(|s| matches!(s, Stage::Rates(_)))
                .count()
        };
        assert_eq!(evaluations(IntegratorKind::SymplecticEuler), 2);
        assert_eq!(evaluations(IntegratorKind::LeapFrog), 2);
        assert_eq!(evaluations(IntegratorKind::Rk4), 4);
        assert_eq!(evaluations(IntegratorKind::Verlet), 1);
        // RK4's weights sum to one, and its last advance is from the sum over the whole step.
        let w: f64 = IntegratorKind::Rk4
            .stages()
            .iter()
            .filter_map(|s| match s {
                Stage::Accumulate { w, .. } => Some(*w),
                _ => None,
            })
            .sum();
        assert!((w - 1.0).abs() < 1e-15);
        assert_eq!(
            IntegratorKind::Rk4.stages().last(),
            Some(&Stage::Advance {
                c: 1.0,
                from: RateSlot::Sum
            })
        );
    }
}
