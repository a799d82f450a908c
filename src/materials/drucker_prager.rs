//! Elastic-perfectly-plastic Drucker-Prager soil (Bui et al. 2008; Bui & Nguyen 2021).
//!
//! Yield function `f = alpha_phi I1 + sqrt(J2) - k_c` with, for plane strain matched to
//! Mohr-Coulomb, `alpha_phi = tan(phi)/sqrt(9 + 12 tan^2 phi)` and
//! `k_c = 3c/sqrt(9 + 12 tan^2 phi)`. Plastic flow is non-associated with the potential
//! `g = alpha_psi I1 + sqrt(J2)`, `alpha_psi` defined as `alpha_phi` with the dilatancy angle.
//! Stresses are negative in compression.

use super::invariants::{deviatoric, equivalent_strain, first_invariant};
use crate::math::Tensor;
use serde::{Deserialize, Serialize};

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

/// What the constitutive update returns for one particle.
#[derive(Clone, Copy, Debug)]
pub struct StressRate {
    /// Jaumann-objective stress rate `d sigma / dt`.
    pub rate: Tensor,
    /// Plastic multiplier rate `lambda_dot >= 0`.
    pub plastic_multiplier: f64,
    /// Equivalent total strain rate `sqrt(2/3 e_dot:e_dot)`.
    pub equivalent_strain_rate: f64,
    /// Equivalent plastic strain rate (`lambda_dot / sqrt 3` for this potential).
    pub equivalent_plastic_strain_rate: f64,
}

/// The co-rotational part of the Jaumann stress rate, `w sigma - sigma w`, for a spin `w` that
/// vanishes outside its leading `D x D` block.
#[inline(always)]
pub fn jaumann_term<const D: usize>(sigma: &Tensor, w: &Tensor) -> Tensor {
    let mut out = Tensor::zeros();
    for i in 0..3 {
        for j in 0..3 {
            let mut v = 0.0;
            for k in 0..D {
                if i < D {
                    v += w[(i, k)] * sigma[(k, j)];
                }
                if j < D {
                    v -= sigma[(i, k)] * w[(k, j)];
                }
            }
            out[(i, j)] = v;
        }
    }
    out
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

#[cfg(test)]
mod tests;
