//! Elastic-perfectly-plastic Drucker-Prager soil (Bui et al. 2008; Bui & Nguyen 2021), as one
//! system: the model and its return mapping (this file), the rates of a soil particle
//! ([`rates`]: velocity gradient, continuity, momentum, the stress rate), what sets its density
//! ([`density`]), the stress regularisation ([`regularisation`]), its reaction on a rigid body
//! and its device table and shaders (`shaders/`: the return mapping, the rates, the filter).
//!
//! Yield function `f = alpha_phi I1 + sqrt(J2) - k_c` with, for plane strain matched to
//! Mohr-Coulomb, `alpha_phi = tan(phi)/sqrt(9 + 12 tan^2 phi)` and
//! `k_c = 3c/sqrt(9 + 12 tan^2 phi)`. Plastic flow is non-associated with the potential
//! `g = alpha_psi I1 + sqrt(J2)`, `alpha_psi` defined as `alpha_phi` with the dilatancy angle.
//! Stresses are negative in compression.

pub mod density;
pub mod regularisation;

pub use density::{SoilDensity, densities_from_stress, shepard_density};
pub use regularisation::stress_regularisation;

use super::invariants::{deviatoric, equivalent_strain, first_invariant};
use super::{MATERIAL_STRIDE, MaterialModel, row_words};
use crate::dynamics::solid::{
    StressRate, StressRateLaw, cluster_solid_rates, jaumann_term, solid_rates,
};
use crate::dynamics::{PairInputs, ParticleRates, RatesContext};
use crate::math::Tensor;
use crate::neighbour::{CLUSTER, NeighbourList};
use crate::particles::{Kind, Particles};
use crate::shader_struct;
use serde::{Deserialize, Serialize};

shader_struct! {
    /// The soil's row of the device material table (`soil_row(m)` in the shaders, see
    /// [`super::device_rows_wgsl`]).
    pub struct SoilRow: f64 {
        /// Friction coefficient `alpha_phi`.
        alpha_phi: f64,
        /// Dilatancy coefficient `alpha_psi`.
        alpha_psi: f64,
        /// Cohesion coefficient `k_c`, Pa.
        k_c: f64,
        /// Shear modulus `G`, Pa.
        shear_modulus: f64,
        /// Bulk modulus `K`, Pa.
        bulk_modulus: f64,
        /// Rest density `rho_0`, kg/m^3.
        density: f64,
        /// Wave speed of the artificial viscosity, m/s (the slot every row keeps it in).
        wave_speed: f64,
        /// Viscous damping rate `mu`, 1/s (0 without damping).
        damping_rate: f64,
    }
}

/// The device shaders of the soil: the return mapping and the density of the stress (applied
/// by the update kernel and the stress filter), the rates pass, and the stress filter.
pub mod shaders {
    /// `return_mapping` and `soil_density`.
    pub const CONSTITUTIVE: &str = include_str!("shaders/drucker_prager.wgsl");
    /// The `soil_rates` pass.
    pub const RATES: &str = include_str!("shaders/soil_rates.wgsl");
    /// The `filter_stress` pass.
    pub const REGULARISE: &str = include_str!("shaders/regularise.wgsl");
}

/// Material constants as given in a scene (SI units, angles in degrees).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DruckerPragerParameters {
    /// Initial (rest) density, kg/m^3.
    pub density: f64,
    /// Young's modulus E, Pa.
    pub youngs_modulus: f64,
    /// Poisson's ratio nu.
    pub poisson_ratio: f64,
    /// Internal friction angle phi, degrees.
    pub friction_angle: f64,
    /// Cohesion c, Pa.
    #[serde(default)]
    pub cohesion: f64,
    /// Dilatancy angle psi, degrees (0: no plastic volume change).
    #[serde(default)]
    pub dilatancy_angle: f64,
}

/// The model with its derived constants.
#[derive(Clone, Debug)]
pub struct DruckerPrager {
    /// Rest density.
    pub density: f64,
    /// Young's modulus.
    pub youngs_modulus: f64,
    /// Shear modulus `G = E / (2 (1 + nu))`.
    pub shear_modulus: f64,
    /// Bulk modulus `K = E / (3 (1 - 2 nu))`.
    pub bulk_modulus: f64,
    /// Friction coefficient of the yield function.
    pub alpha_phi: f64,
    /// Dilatancy coefficient of the plastic potential.
    pub alpha_psi: f64,
    /// Cohesion term of the yield function.
    pub k_c: f64,
}

/// Friction-type coefficient `tan(a)/sqrt(9 + 12 tan^2 a)` of an angle given in degrees.
pub fn plane_strain_coefficient(angle_degrees: f64) -> f64 {
    let t = angle_degrees.to_radians().tan();
    t / (9.0 + 12.0 * t * t).sqrt()
}

impl DruckerPrager {
    /// Derives the model constants from scene parameters.
    pub fn new(p: &DruckerPragerParameters) -> Self {
        let e = p.youngs_modulus;
        let nu = p.poisson_ratio;
        let t = p.friction_angle.to_radians().tan();
        DruckerPrager {
            density: p.density,
            youngs_modulus: e,
            shear_modulus: e / (2.0 * (1.0 + nu)),
            bulk_modulus: e / (3.0 * (1.0 - 2.0 * nu)),
            alpha_phi: plane_strain_coefficient(p.friction_angle),
            alpha_psi: plane_strain_coefficient(p.dilatancy_angle),
            k_c: 3.0 * p.cohesion / (9.0 + 12.0 * t * t).sqrt(),
        }
    }

    /// Speed of elastic dilatational (P) waves `sqrt((K + 4G/3)/rho)`, the fastest signal in
    /// the solid and so the speed of the CFL condition.
    pub fn wave_speed(&self) -> f64 {
        ((self.bulk_modulus + 4.0 / 3.0 * self.shear_modulus) / self.density).sqrt()
    }

    /// Density of a soil particle whose stress is `sigma` and whose accumulated equivalent
    /// plastic strain is `eps_p`: the rest density (at zero stress) over the volume ratio
    /// `V/V_0 = exp(eps_v)` of its volumetric strain, elastic plus dilatant,
    ///
    /// `rho = rho_0 exp(-(I1/(3K) + 3 sqrt(3) alpha_psi eps_p))`.
    ///
    /// The elastic part `I1/(3K)` is the bulk law the stress rate integrates; the dilatant part
    /// is the trace of the plastic flow `lambda_dot (alpha_psi I + s/(2 sqrt J2))`, i.e.
    /// `3 alpha_psi lambda_dot = 3 sqrt(3) alpha_psi eps_p_dot` (zero for psi = 0). The opening of
    /// a tension crack (the shift of the stress to the apex in [`Self::return_mapping`]) is not
    /// counted: a grain that separates keeps its own volume, the gap it opens is void between
    /// particles. So a cohesionless particle under a pressure `p` has `rho = rho_0 exp(p/K)`, and a
    /// stress-free, separated one has its rest density.
    #[inline(always)]
    pub fn density_at(&self, sigma: &Tensor, eps_p: f64) -> f64 {
        let elastic = first_invariant(sigma) / (3.0 * self.bulk_modulus);
        let dilatant = 3.0 * 3f64.sqrt() * self.alpha_psi * eps_p;
        self.density * (-(elastic + dilatant)).exp()
    }

    /// `f(sigma) = alpha_phi I1 + sqrt(J2) - k_c`; admissible stresses have `f <= 0`.
    #[inline(always)]
    pub fn yield_function(&self, sigma: &Tensor) -> f64 {
        let s = deviatoric(sigma);
        self.alpha_phi * first_invariant(sigma) + (0.5 * s.norm_squared()).sqrt() - self.k_c
    }

    /// Stress rate for a particle with stress `sigma`, strain rate `d` and spin `w`
    /// (Bui et al. 2008, eq. 16 with the plastic multiplier of eq. 21 generalised to dilatancy):
    ///
    /// `sigma_dot = w sigma - sigma w + 2G e_dot + K eps_v_dot I
    ///              - lambda_dot (3 K alpha_psi I + G s / sqrt(J2))`,
    ///
    /// `lambda_dot = (3 alpha_phi K eps_v_dot + (G / sqrt(J2)) s:d) / (9 K alpha_phi alpha_psi + G)`,
    ///
    /// where the plastic terms act only on the yield surface while loading (`lambda_dot > 0`).
    ///
    /// `D` is the dimension of the flow: the spin `w` vanishes outside its leading `D x D` block
    /// (plane strain in 2D), which the Jaumann term uses to skip zero products.
    #[inline(always)]
    pub fn stress_rate<const D: usize>(
        &self,
        sigma: &Tensor,
        d: &Tensor,
        w: &Tensor,
    ) -> StressRate {
        let (g, k) = (self.shear_modulus, self.bulk_modulus);
        let eps_v = d.trace();
        let e_dev = d - Tensor::identity() * (eps_v / 3.0);
        let jaumann = jaumann_term::<D>(sigma, w);
        let mut rate = jaumann + e_dev * (2.0 * g) + Tensor::identity() * (k * eps_v);

        let i1 = first_invariant(sigma);
        let s = sigma - Tensor::identity() * (i1 / 3.0);
        let sqrt_j2 = (0.5 * s.norm_squared()).sqrt();
        let strength = self.k_c - self.alpha_phi * i1;
        let mut lambda = 0.0;
        // On the yield surface (within round-off of the last return mapping)?
        if sqrt_j2 > 1e-12 * strength.abs().max(1.0) && sqrt_j2 - strength >= -1e-9 * strength.abs()
        {
            let numerator = 3.0 * self.alpha_phi * k * eps_v + (g / sqrt_j2) * s.dot(d);
            let denominator = 9.0 * k * self.alpha_phi * self.alpha_psi + g;
            lambda = (numerator / denominator).max(0.0);
            if lambda > 0.0 {
                rate -=
                    (Tensor::identity() * (3.0 * k * self.alpha_psi) + s * (g / sqrt_j2)) * lambda;
            }
        }
        StressRate {
            rate,
            plastic_multiplier: lambda,
            equivalent_strain_rate: equivalent_strain(d),
            equivalent_plastic_strain_rate: lambda / 3f64.sqrt(),
        }
    }

    /// Two-stage stress return of Bui et al. (2008), section 3.3.1:
    /// 1. tension cracking: if `-alpha_phi I1 + k_c < 0` the stress lies beyond the apex and the
    ///    normal stresses are shifted by `-(I1 - k_c/alpha_phi)/3`;
    /// 2. scaling: if `-alpha_phi I1 + k_c < sqrt(J2)` the deviator is scaled by
    ///    `r = (-alpha_phi I1 + k_c)/sqrt(J2)`.
    ///
    /// Returns the equivalent plastic strain the scaling implies, `(1 - r) sqrt(J2)/(sqrt(3) G)`.
    /// Stresses already admissible are returned untouched.
    #[inline(always)]
    pub fn return_mapping(&self, sigma: &mut Tensor) -> f64 {
        let mut i1 = first_invariant(sigma);
        if -self.alpha_phi * i1 + self.k_c < 0.0 {
            let apex = if self.alpha_phi > 0.0 {
                self.k_c / self.alpha_phi
            } else {
                0.0
            };
            let shift = (i1 - apex) / 3.0;
            for a in 0..3 {
                sigma[(a, a)] -= shift;
            }
            i1 = first_invariant(sigma);
        }
        let s = *sigma - Tensor::identity() * (i1 / 3.0);
        let sqrt_j2 = (0.5 * s.norm_squared()).sqrt();
        let strength = -self.alpha_phi * i1 + self.k_c;
        if strength < sqrt_j2 {
            let r = (strength / sqrt_j2).max(0.0);
            *sigma = s * r + Tensor::identity() * (i1 / 3.0);
            (1.0 - r) * sqrt_j2 / (3f64.sqrt() * self.shear_modulus)
        } else {
            0.0
        }
    }
}

impl StressRateLaw for DruckerPrager {
    #[inline(always)]
    fn stress_rate<const D: usize>(&self, sigma: &Tensor, d: &Tensor, w: &Tensor) -> StressRate {
        DruckerPrager::stress_rate::<D>(self, sigma, d, w)
    }

    #[inline(always)]
    fn signal_speed(&self) -> f64 {
        DruckerPrager::wave_speed(self)
    }
}

impl MaterialModel for DruckerPrager {
    fn name(&self) -> &'static str {
        "drucker_prager"
    }

    fn kind(&self) -> Kind {
        Kind::Soil
    }

    fn density(&self) -> f64 {
        self.density
    }

    fn wave_speed(&self) -> f64 {
        DruckerPrager::wave_speed(self)
    }

    /// `mu = xi sqrt(E / (rho_0 h^2))` (Nguyen et al. 2017).
    fn damping_rate(&self, xi: f64, h: f64) -> f64 {
        xi * (self.youngs_modulus / (self.density * h * h)).sqrt()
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

    /// The return mapping, then (by default) the density of the returned stress.
    #[inline(always)]
    fn constrain(
        &self,
        rho: &mut f64,
        sigma: &mut Tensor,
        eps_p: &mut f64,
        density_from_stress: bool,
    ) {
        *eps_p += self.return_mapping(sigma);
        if density_from_stress {
            *rho = self.density_at(sigma, *eps_p);
        }
    }

    #[inline(always)]
    fn density_of_stress(&self, sigma: &Tensor, eps_p: f64) -> Option<f64> {
        Some(self.density_at(sigma, eps_p))
    }

    /// The density of the initial stress where the density follows the stress, else the rest
    /// density.
    fn initial_density(
        &self,
        sigma: &Tensor,
        _vertical: f64,
        _hydrostatic: bool,
        from_stress: bool,
    ) -> f64 {
        if from_stress {
            self.density_at(sigma, 0.0)
        } else {
            self.density
        }
    }

    /// The [`SoilRow`].
    fn device_row(&self, damping_rate: f64) -> Option<[f64; MATERIAL_STRIDE]> {
        Some(row_words(&SoilRow {
            alpha_phi: self.alpha_phi,
            alpha_psi: self.alpha_psi,
            k_c: self.k_c,
            shear_modulus: self.shear_modulus,
            bulk_modulus: self.bulk_modulus,
            density: self.density,
            wave_speed: DruckerPrager::wave_speed(self),
            damping_rate,
        }))
    }
}

#[cfg(test)]
mod tests;
