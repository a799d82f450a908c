//! Weakly compressible water (Monaghan 1994; Batchelor's form of the Tait equation), as one
//! system: the equation of state and its constraint (this file), the rates of a water particle
//! ([`rates`]: continuity with delta-SPH diffusion, momentum with laminar viscosity, XSPH), its
//! reaction on a rigid body, and its device table and shaders (`shaders/`).
//!
//!
//! `p = B ((rho / rho_0)^gamma - 1)` with `B = rho_0 c_0^2 / gamma`,
//!
//! so that the speed of sound at rest is `c_0` and the local one `c = c_0 (rho/rho_0)^((gamma-1)/2)`
//! (the time step uses `c_0`, see `integrators::time_step`).
//! `c_0` is a numerical choice: at least ten times the largest flow speed keeps density
//! variations near 1% (Monaghan 1994). Pressure enters the shared momentum equation as the
//! isotropic stress `sigma = -p I`.

mod rates;

use super::{BoundaryPair, MATERIAL_STRIDE, MaterialModel, row_words};
use crate::dynamics::equations::{laminar_viscosity, pressure_momentum};
use crate::dynamics::{BoundarySums, PairInputs, ParticleRates, RatesContext};
use crate::math::Tensor;
use crate::neighbour::{CLUSTER, NeighbourList};
use crate::particles::{Kind, Particles};
use crate::shader_struct;
use serde::{Deserialize, Serialize};

shader_struct! {
    /// Water's row of the device material table (`water_row(m)` in the shaders, see
    /// [`super::device_rows_wgsl`]): eight reals like every row, the sound speed in the slot of
    /// the soil's wave speed.
    pub struct WaterRow: f64 {
        /// Rest density `rho_0`, kg/m^3.
        density: f64,
        /// Tait stiffness `B`, Pa.
        stiffness: f64,
        /// Tait exponent `gamma`.
        exponent: f64,
        /// 1 if tension is allowed, else 0.
        tension: f64,
        /// Kinematic viscosity `nu`, m^2/s.
        viscosity: f64,
        /// Unused (0).
        unused_5: f64,
        /// Speed of sound at rest `c_0`, m/s.
        sound_speed: f64,
        /// Unused (0).
        unused_7: f64,
    }
}

/// The device shaders of water: the equation of state (applied by the update kernel and the
/// wall pass) and the rates pass.
pub mod shaders {
    /// `tait_pressure` and the constraint.
    pub const EQUATION_OF_STATE: &str = include_str!("shaders/water.wgsl");
    /// The `water_rates` pass.
    pub const RATES: &str = include_str!("shaders/water_rates.wgsl");
}

/// Water constants as given in a scene (SI units).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WaterParameters {
    /// Rest density `rho_0`, kg/m^3.
    pub density: f64,
    /// Speed of sound at rest `c_0`, m/s.
    pub sound_speed: f64,
    /// Tait exponent `gamma` (default 7).
    #[serde(default = "default_exponent")]
    pub exponent: f64,
    /// Kinematic viscosity `nu`, m^2/s (default 1e-6, water at 20 C; 0 for inviscid).
    #[serde(default = "default_viscosity")]
    pub viscosity: f64,
    /// Let the pressure go negative (tension) where the density falls below `rho_0`
    /// (default false: the pressure is clipped at zero).
    #[serde(default)]
    pub tension: bool,
}

fn default_exponent() -> f64 {
    7.0
}

fn default_viscosity() -> f64 {
    1e-6
}

/// The model with its derived constants.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Water {
    /// Rest density `rho_0`.
    pub density: f64,
    /// Speed of sound at rest `c_0`.
    pub sound_speed: f64,
    /// Tait exponent `gamma`.
    pub exponent: f64,
    /// Stiffness `B = rho_0 c_0^2 / gamma`, Pa.
    pub stiffness: f64,
    /// Kinematic viscosity `nu`.
    pub viscosity: f64,
    /// Whether the stress may be tensile.
    pub tension: bool,
}

impl Water {
    /// Derives the model constants from scene parameters.
    pub fn new(p: &WaterParameters) -> Self {
        Water {
            density: p.density,
            sound_speed: p.sound_speed,
            exponent: p.exponent,
            stiffness: p.density * p.sound_speed * p.sound_speed / p.exponent,
            viscosity: p.viscosity,
            tension: p.tension,
        }
    }

    /// Tait equation of state: pressure at density `rho` (an integer exponent, 7 as a rule, is
    /// raised by multiplication rather than by `powf`, which cost 3% of a dam-break step).
    #[inline(always)]
    pub fn pressure(&self, rho: f64) -> f64 {
        let ratio = rho / self.density;
        let power = if self.exponent == 7.0 {
            let r2 = ratio * ratio;
            r2 * r2 * r2 * ratio
        } else {
            ratio.powf(self.exponent)
        };
        self.stiffness * (power - 1.0)
    }

    /// Inverse of [`Water::pressure`]: the density at pressure `p`. Pressures below `-B` (which
    /// no density reaches) are clamped to a density of `1e-3 rho_0`.
    #[inline(always)]
    pub fn density_at(&self, p: f64) -> f64 {
        let ratio = (p / self.stiffness + 1.0).max(1e-3f64.powf(self.exponent));
        self.density * ratio.powf(1.0 / self.exponent)
    }

    /// Keeps an updated density admissible and returns the stress that goes with it: without
    /// `tension` the density does not fall below `rho_0` (a splash particle flying off the bulk
    /// would otherwise keep expanding, its volume `m/rho` growing without bound: measured, a
    /// particle at 45 kg/m^3 in the dam break whose accelerations cut the time step a
    /// hundredfold), with `tension` it is left alone. The stress is [`Water::stress`].
    #[inline(always)]
    pub fn constrain(&self, rho: &mut f64) -> Tensor {
        if !self.tension {
            *rho = rho.max(self.density);
        }
        self.stress(*rho)
    }

    /// The stress `-p(rho) I` of a particle of density `rho`. Without `tension` the pressure is
    /// clipped at zero (as PySPH's clamped Tait equation): water under a free surface, in a thin
    /// jet or leaving a wall would otherwise pull its neighbours and the wall particles towards
    /// it, which made dam-break surges cling to and run into the walls (tensile instability);
    /// the density itself still evolves freely.
    #[inline(always)]
    pub fn stress(&self, rho: f64) -> Tensor {
        let p = self.pressure(rho);
        Tensor::identity() * -(if self.tension { p } else { p.max(0.0) })
    }
}

impl MaterialModel for Water {
    fn name(&self) -> &'static str {
        "water"
    }

    fn kind(&self) -> Kind {
        Kind::Water
    }

    fn density(&self) -> f64 {
        self.density
    }

    fn wave_speed(&self) -> f64 {
        self.sound_speed
    }

    fn viscosity(&self) -> f64 {
        self.viscosity
    }

    /// Compiled as a function of its own, so that the pair loop's code does not depend on what
    /// surrounds the call (inlined into the rates pass, it ran 15-20% slower in some builds).
    #[inline(never)]
    fn rates<const D: usize, const MOMENTUM: bool, const KINEMATICS: bool>(
        &self,
        i: usize,
        particles: &Particles<D>,
        inputs: &PairInputs<D>,
        neighbours: &NeighbourList<D>,
        ctx: &RatesContext<'_, D>,
    ) -> ParticleRates<D> {
        rates::water_rates::<D, MOMENTUM, KINEMATICS, { crate::dynamics::lanes::LANES }>(
            i, self, particles, inputs, neighbours, ctx,
        )
    }

    /// Compiled as a function of its own, like [`MaterialModel::rates`].
    #[inline(never)]
    fn cluster_rates<const D: usize, const MOMENTUM: bool, const KINEMATICS: bool>(
        &self,
        first: usize,
        union: &[u32],
        particles: &Particles<D>,
        inputs: &PairInputs<D>,
        ctx: &RatesContext<'_, D>,
    ) -> Option<[ParticleRates<D>; CLUSTER]> {
        Some(rates::cluster_water_rates::<D, MOMENTUM, KINEMATICS>(
            first, union, self, particles, inputs, ctx,
        ))
    }

    /// The equation of state ([`Water::constrain`]).
    #[inline(always)]
    fn constrain(&self, rho: &mut f64, sigma: &mut Tensor, _eps_p: &mut f64, _from_stress: bool) {
        *sigma = Water::constrain(self, rho);
    }

    /// The density of the hydrostatic pressure `-vertical` for a block at rest under gravity,
    /// else the rest density.
    fn initial_density(
        &self,
        _sigma: &Tensor,
        vertical: f64,
        hydrostatic: bool,
        _from_stress: bool,
    ) -> f64 {
        if hydrostatic {
            self.density_at(-vertical)
        } else {
            self.density
        }
    }

    /// The pressure form of the momentum equation with the Monaghan viscosity at the water's
    /// sound speed and the laminar viscosity, kept apart from the stress sums as the water
    /// particle's own equation keeps them.
    #[inline(always)]
    fn add_reaction<const D: usize>(
        &self,
        pair: &BoundaryPair<D>,
        inputs: &PairInputs<D>,
        ctx: &RatesContext<'_, D>,
        sums: &mut BoundarySums<D>,
    ) {
        let pi = ctx.artificial_viscosity.map_or(0.0, |av| {
            av.pi(pair.approach, self.sound_speed, pair.inv_rho_bf)
        });
        let mg = pair.grad_w * pair.m_f;
        let neighbour = &inputs.packed[pair.f];
        sums.mass_gradient += mg;
        sums.pressure_terms += pressure_momentum(neighbour.pressure_over_rho2, pi, &mg);
        if self.viscosity > 0.0 {
            sums.pressure_terms += laminar_viscosity(
                pair.m_f,
                pair.inv_rho_b,
                neighbour.volume,
                &pair.v_bf,
                pair.factor,
                pair.r2,
                pair.inv_r2,
            ) * self.viscosity;
        }
    }

    /// The [`WaterRow`].
    fn device_row(&self, _damping_rate: f64) -> Option<[f64; MATERIAL_STRIDE]> {
        Some(row_words(&WaterRow {
            density: self.density,
            stiffness: self.stiffness,
            exponent: self.exponent,
            tension: f64::from(u8::from(self.tension)),
            viscosity: self.viscosity,
            unused_5: 0.0,
            sound_speed: self.sound_speed,
            unused_7: 0.0,
        }))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn water() -> Water {
        Water::new(&WaterParameters {
            density: 1000.0,
            sound_speed: 60.0,
            exponent: 7.0,
            viscosity: 1e-6,
            tension: true,
        })
    }

    #[test]
    fn pressure_vanishes_at_rest_density_and_follows_the_sound_speed() {
        let w = water();
        assert_eq!(w.pressure(1000.0), 0.0);
        assert!((w.stiffness - 1000.0 * 3600.0 / 7.0).abs() < 1e-9);
        // dp/drho at rest is c0^2: central difference.
        let e = 1e-4;
        let slope = (w.pressure(1000.0 + e) - w.pressure(1000.0 - e)) / (2.0 * e);
        assert!((slope - 3600.0).abs() < 1e-6 * 3600.0, "{slope}");
        // And away from rest the local sound speed squared, c0^2 (rho/rho0)^(gamma-1).
        let rho = 1030.0;
        let slope = (w.pressure(rho + e) - w.pressure(rho - e)) / (2.0 * e);
        let c2 = 3600.0 * 1.03f64.powi(6);
        assert!((slope - c2).abs() < 1e-6 * c2, "{slope} vs {c2}");
        // Exact value: B ((1.03)^7 - 1).
        let exact = 1000.0 * 3600.0 / 7.0 * (1.03f64.powi(7) - 1.0);
        assert!((w.pressure(1030.0) - exact).abs() < 1e-9 * exact);
    }

    #[test]
    fn density_at_inverts_the_equation_of_state() {
        let w = water();
        for rho in [950.0, 990.0, 1000.0, 1001.0, 1050.0] {
            let back = w.density_at(w.pressure(rho));
            assert!((back - rho).abs() < 1e-9 * rho, "{rho} -> {back}");
        }
        // Hydrostatic pressure of 1 m of water: density rises by about p / c0^2.
        let p = 1000.0 * 9.81;
        let rho = w.density_at(p);
        assert!(
            (rho - 1000.0 - p / 3600.0).abs() < 0.01 * p / 3600.0,
            "{rho}"
        );
        // Beyond the tension limit the density stays positive and finite.
        let rho = w.density_at(-10.0 * w.stiffness);
        assert!(rho > 0.0 && rho.is_finite());
        assert_eq!(w.stress(1000.0), Tensor::zeros() * 1.0);
        assert!((w.stress(1030.0)[(1, 1)] + w.pressure(1030.0)).abs() < 1e-9);
    }

    #[test]
    fn without_tension_the_stress_never_pulls() {
        let mut w = water();
        w.tension = false;
        assert_eq!(w.stress(990.0), Tensor::zeros());
        assert!((w.stress(1010.0)[(0, 0)] + w.pressure(1010.0)).abs() < 1e-9);
        let mut rho = 990.0;
        assert_eq!(w.constrain(&mut rho), Tensor::zeros());
        assert_eq!(rho, 1000.0);
        w.tension = true;
        assert!(w.stress(990.0)[(0, 0)] > 0.0);
        let mut rho = 990.0;
        assert!(w.constrain(&mut rho)[(0, 0)] > 0.0);
        assert_eq!(rho, 990.0);
    }
}
