//! The rates of one particle of a stress-carrying solid (soil, or any model whose stress
//! follows a rate law), from one pass over its neighbours: velocity gradient (paper eq. 4),
//! continuity (eq. 5), momentum with artificial viscosity (eq. 6), XSPH among soil particles,
//! viscous damping, and the stress rate of the model's constitutive law ([`StressRateLaw`]).

use super::equations::{
    MomentumSums, approach_rate, continuity, regularised_inverse_square, velocity_gradient,
    viscous_damping, xsph,
};
use super::{PairInputs, ParticleRates, RatesContext};
use crate::math::{Matrix, Tensor, Vector, embed};
use crate::neighbour::NeighbourList;
use crate::particles::{Kind, Particles};

/// What a constitutive law gives for one particle.
#[derive(Clone, Copy, Debug)]
pub struct StressRate {
    /// Jaumann-objective stress rate `d sigma / dt`.
    pub rate: Tensor,
    /// Plastic multiplier rate `lambda_dot >= 0` (0 for an elastic law).
    pub plastic_multiplier: f64,
    /// Equivalent total strain rate `sqrt(2/3 e_dot:e_dot)`.
    pub equivalent_strain_rate: f64,
    /// Equivalent plastic strain rate.
    pub equivalent_plastic_strain_rate: f64,
}

/// A constitutive law in rate form: the stress rate of a particle of stress `sigma`, strain
/// rate `d` and spin `w` (`D` the dimension of the flow: `w` vanishes outside its leading
/// `D x D` block).
pub trait StressRateLaw {
    /// The stress rate.
    fn stress_rate<const D: usize>(&self, sigma: &Tensor, d: &Tensor, w: &Tensor) -> StressRate;
    /// The fastest signal speed (P waves), m/s, of the artificial viscosity.
    fn signal_speed(&self) -> f64;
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

/// Rates of solid particle `i` of constitutive law `material`; only the momentum or kinematic
/// parts when the other flag is off.
#[inline(always)]
pub fn solid_rates<const D: usize, const MOMENTUM: bool, const KINEMATICS: bool>(
    i: usize,
    material: &impl StressRateLaw,
    particles: &Particles<D>,
    inputs: &PairInputs<D>,
    neighbours: &NeighbourList<D>,
    ctx: &RatesContext<'_, D>,
) -> ParticleRates<D> {
    let s = &particles.state;
    let h = ctx.kernel.smoothing_length();
    let c = material.signal_speed();
    let (vi, rho_i) = (s.v[i], s.rho[i]);
    let mut grad_v = Matrix::<D>::zeros();
    let mut momentum = MomentumSums::<D>::zero();
    let mut xsph_correction = Vector::<D>::zeros();
    let mut max_approach = 0.0f64;
    neighbours.for_each_neighbour(i, &s.x, |j, r_ij, r2| {
        let r = r2.sqrt();
        let (w, factor) = ctx.kernel.value_and_gradient_factor(r);
        let grad_w = r_ij * factor;
        let (m_j, vol_j) = (particles.mass[j], inputs.packed[j].volume);
        let v_ij = vi - s.v[j];
        let inv_rho_ij = 2.0 / (rho_i + s.rho[j]);
        if KINEMATICS {
            grad_v += velocity_gradient(vol_j, &v_ij, &grad_w);
            if let Some(eps) = ctx.xsph_epsilon
                && particles.kind[j] == Kind::Soil
            {
                xsph_correction += xsph(eps, m_j, inv_rho_ij, &v_ij, w);
            }
        }
        if MOMENTUM {
            let approach = approach_rate(&v_ij, &r_ij, h, regularised_inverse_square(r2, h));
            max_approach = max_approach.max(approach.abs());
            let pi_ij = match &ctx.artificial_viscosity {
                Some(av) => av.pi(approach, c, inv_rho_ij),
                None => 0.0,
            };
            momentum.add(m_j, &inputs.stress_over_rho2[j], pi_ij, &grad_w);
        }
    });
    let mut out = ParticleRates::zero();
    if MOMENTUM {
        out.approach = max_approach;
        let mut acc = momentum.acceleration(&inputs.stress_over_rho2[i]);
        acc += ctx.gravity;
        if let Some(mu) = ctx.damping {
            acc += viscous_damping(mu[particles.material[i] as usize], &vi);
        }
        out.v = acc;
    }
    if KINEMATICS {
        let l = embed(&grad_v);
        let strain_rate = (l + l.transpose()) * 0.5;
        let spin = (l - l.transpose()) * 0.5;
        let constitutive = material.stress_rate::<D>(&s.sigma[i], &strain_rate, &spin);
        out.x = vi + xsph_correction;
        out.rho = continuity(rho_i, &grad_v);
        out.sigma = constitutive.rate;
        out.eps_eq = constitutive.equivalent_strain_rate;
        out.eps_p = constitutive.equivalent_plastic_strain_rate;
    }
    out
}
