//! A linear elastic solid (Hooke's law in Jaumann rate form), the smallest model a scene can
//! hold: added to show what a new model takes (this folder and one line of the model list in
//! `materials/mod.rs`), and checked against the analytic state of an elastic box under
//! gravity. Test builds only; the device backend does not run it (no `device_row`).

use super::MaterialModel;
use crate::dynamics::solid::{
    StressRate, StressRateLaw, cluster_solid_rates, jaumann_term, solid_rates,
};
use crate::dynamics::{PairInputs, ParticleRates, RatesContext};
use crate::materials::invariants::equivalent_strain;
use crate::math::Tensor;
use crate::neighbour::{CLUSTER, NeighbourList};
use crate::particles::{Kind, Particles};

/// Density and elastic moduli.
#[derive(Clone, Debug)]
pub struct LinearElastic {
    /// Rest density, kg/m^3.
    pub density: f64,
    /// Shear modulus `G`, Pa.
    pub shear_modulus: f64,
    /// Bulk modulus `K`, Pa.
    pub bulk_modulus: f64,
}

impl LinearElastic {
    /// The solid of Young's modulus `e` and Poisson's ratio `nu`.
    pub fn new(density: f64, e: f64, nu: f64) -> Self {
        LinearElastic {
            density,
            shear_modulus: e / (2.0 * (1.0 + nu)),
            bulk_modulus: e / (3.0 * (1.0 - 2.0 * nu)),
        }
    }
}

impl StressRateLaw for LinearElastic {
    /// `sigma_dot = w sigma - sigma w + 2G e_dot + K tr(d) I`.
    fn stress_rate<const D: usize>(&self, sigma: &Tensor, d: &Tensor, w: &Tensor) -> StressRate {
        let eps_v = d.trace();
        let e_dev = d - Tensor::identity() * (eps_v / 3.0);
        StressRate {
            rate: jaumann_term::<D>(sigma, w)
                + e_dev * (2.0 * self.shear_modulus)
                + Tensor::identity() * (self.bulk_modulus * eps_v),
            plastic_multiplier: 0.0,
            equivalent_strain_rate: equivalent_strain(d),
            equivalent_plastic_strain_rate: 0.0,
        }
    }

    fn signal_speed(&self) -> f64 {
        MaterialModel::wave_speed(self)
    }
}

impl MaterialModel for LinearElastic {
    fn name(&self) -> &'static str {
        "linear_elastic"
    }

    fn kind(&self) -> Kind {
        Kind::Soil
    }

    fn density(&self) -> f64 {
        self.density
    }

    fn wave_speed(&self) -> f64 {
        ((self.bulk_modulus + 4.0 / 3.0 * self.shear_modulus) / self.density).sqrt()
    }

    fn damping_rate(&self, xi: f64, h: f64) -> f64 {
        let e = 9.0 * self.bulk_modulus * self.shear_modulus
            / (3.0 * self.bulk_modulus + self.shear_modulus);
        xi * (e / (self.density * h * h)).sqrt()
    }

    fn rates<const D: usize, const MOMENTUM: bool, const KINEMATICS: bool>(
        &self,
        i: usize,
        particles: &Particles<D>,
        inputs: &PairInputs<D>,
        neighbours: &NeighbourList<D>,
        ctx: &RatesContext<'_, D>,
    ) -> ParticleRates<D> {
        solid_rates::<D, MOMENTUM, KINEMATICS>(i, self, particles, inputs, neighbours, ctx)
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
        Some(cluster_solid_rates::<D, MOMENTUM, KINEMATICS>(
            first, union, self, particles, inputs, ctx,
        ))
    }

    /// Every stress is admissible.
    fn constrain(&self, _rho: &mut f64, _sigma: &mut Tensor, _eps_p: &mut f64, _from: bool) {}
}

#[cfg(test)]
mod tests;
