//! The weakly compressible (WCSPH) rates of one water particle, from one pass over its
//! neighbours (Monaghan 1994; Adami et al. 2012 for the walls):
//!
//! - continuity `d rho_i/dt = rho_i sum_j V_j v_ij . grad_i W_ij` (paper eq. 5), plus the
//!   delta-SPH density diffusion among water particles ([`equations::density_diffusion`]);
//! - momentum `dv_i/dt = -sum_j m_j (p_i/rho_i^2 + p_j/rho_j^2 + Pi_ij) grad_i W_ij + g`
//!   (paper eq. 6 with `sigma = -p I`), plus the laminar viscosity of Morris et al. (1997);
//! - position `dx_i/dt = v_i`, with XSPH among water particles if enabled.
//!
//! The stress is not integrated: after each update it is set from the density by the equation
//! of state (without tension by default, see [`Water::stress`]). Wall particles enter with their
//! extrapolated pressure and velocity.
//!
//! The neighbours are taken in lanes, every term computed for all of them without a branch, so
//! that on a processor with AVX-512 the pair loop runs on SIMD registers (see
//! [`lanes`](crate::dynamics::lanes)).
//!
//! [`Water::stress`]: super::Water::stress
//!
//! [`equations::density_diffusion`]: crate::dynamics::equations::density_diffusion

use super::Water;
use crate::dynamics::equations::{
    ArtificialViscosity, approach_rate, density_diffusion, laminar_viscosity, pressure_momentum,
    regularised_inverse_square, xsph,
};
use crate::dynamics::lanes::{
    LanePair, LaneVectors, kind_mask, lane_pair, lanes_of, per_lane, sum_lanes,
};
use crate::dynamics::{PairInputs, ParticleRates, RatesContext};
use crate::math::Vector;
use crate::neighbour::NeighbourList;
use crate::particles::{Kind, Particles};

/// Rates of water particle `i` of material `water`, with the neighbours taken `L` at a time
/// (any `L` gives the same rates to rounding; the passes use [`LANES`](crate::dynamics::lanes::LANES)); only the momentum or
/// kinematic parts when the other flag is off.
#[inline(always)]
pub fn water_rates<const D: usize, const MOMENTUM: bool, const KINEMATICS: bool, const L: usize>(
    i: usize,
    water: &Water,
    particles: &Particles<D>,
    inputs: &PairInputs<D>,
    neighbours: &NeighbourList<D>,
    ctx: &RatesContext<'_, D>,
) -> ParticleRates<D> {
    crate::with_kernel_function!(ctx.kernel, |kernel| {
        water_rates_with::<D, MOMENTUM, KINEMATICS, L>(
            i, water, particles, inputs, neighbours, ctx, kernel,
        )
    })
}

/// [`water_rates`] with the kernel's `(W, (dW/dr)/r)` given as `kernel`, zero beyond the support.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn water_rates_with<
    const D: usize,
    const MOMENTUM: bool,
    const KINEMATICS: bool,
    const L: usize,
>(
    i: usize,
    water: &Water,
    particles: &Particles<D>,
    inputs: &PairInputs<D>,
    neighbours: &NeighbourList<D>,
    ctx: &RatesContext<'_, D>,
    kernel: impl Fn(f64) -> (f64, f64),
) -> ParticleRates<D> {
    let h = ctx.kernel.smoothing_length();
    let r2max = ctx.kernel.support_radius().powi(2);
    let c0 = water.sound_speed;
    let nu = water.viscosity;
    let me = &inputs.packed[i];
    let (xi, vi, rho_i) = (me.x, me.v, me.rho);
    let inv_rho_i = 1.0 / rho_i;
    // Hydrostatic density difference per unit of r_ij: rho^H_ij = (rho_0 g / c0^2) . r_ij.
    let hydrostatic = match ctx.density_diffusion {
        Some(d) if d.hydrostatic_correction => ctx.gravity * (water.density / (c0 * c0)),
        _ => Vector::<D>::zeros(),
    };
    // Without artificial viscosity Pi_ij is computed as zero rather than branched around.
    let av = ctx.artificial_viscosity.unwrap_or(ArtificialViscosity {
        alpha: 0.0,
        beta: 0.0,
    });
    let xsph_epsilon = ctx.xsph_epsilon.unwrap_or(0.0);

    // Partial sums, one per lane.
    let mut divergence = [0.0; L];
    let mut diffusion = [0.0; L];
    let mut max_approach = [0.0f64; L];
    let mut mass_gradient = LaneVectors::<D, L>::zero();
    let mut neighbour_terms = LaneVectors::<D, L>::zero();
    let mut viscous = LaneVectors::<D, L>::zero();
    let mut xsph_correction = LaneVectors::<D, L>::zero();
    // The neighbour arrays cut to one length: one bounds check per neighbour covers both reads.
    let packed = &inputs.packed[..];
    let kinds = &particles.kind[..packed.len()];
    for chunk in neighbours.row(i).chunks(L) {
        // Lanes past the end of the row take the particle itself, all of whose terms are
        // exactly zero (r_ij = 0, v_ij = 0).
        let j = lanes_of::<L>(chunk, i);
        let pj = per_lane(&j, |j| packed[j]);
        let is_water = kind_mask(&j, kinds, Kind::Water);
        for l in 0..L {
            let p = &pj[l];
            let LanePair {
                r_ij,
                r2,
                inside,
                w,
                factor,
                grad_w,
                v_ij,
            } = lane_pair((&xi, &vi), p, r2max, &kernel);
            if KINEMATICS {
                divergence[l] += p.volume * v_ij.dot(&grad_w);
                diffusion[l] += is_water[l]
                    * density_diffusion(p.volume, rho_i, p.rho, hydrostatic.dot(&r_ij), factor);
                if xsph_epsilon > 0.0 {
                    let inv_rho_ij = 2.0 / (rho_i + p.rho);
                    let correction = xsph(xsph_epsilon, p.mass, inv_rho_ij, &v_ij, w);
                    xsph_correction.add(l, &(correction * is_water[l]));
                }
            }
            if MOMENTUM {
                let inv_r2 = regularised_inverse_square(r2, h);
                let approach = approach_rate(&v_ij, &r_ij, h, inv_r2);
                let counted = if inside { approach.abs() } else { 0.0 };
                max_approach[l] = max_approach[l].max(counted);
                let pi_ij = av.pi(approach, c0, 2.0 / (rho_i + p.rho));
                let mg = grad_w * p.mass;
                mass_gradient.add(l, &mg);
                neighbour_terms.add(l, &pressure_momentum(p.pressure_over_rho2, pi_ij, &mg));
                if nu > 0.0 {
                    let term =
                        laminar_viscosity(p.mass, inv_rho_i, p.volume, &v_ij, factor, r2, inv_r2);
                    viscous.add(l, &term);
                }
            }
        }
    }

    let mut out = ParticleRates::zero();
    if MOMENTUM {
        out.approach = max_approach.into_iter().fold(0.0, f64::max);
        out.v = neighbour_terms.sum() - mass_gradient.sum() * me.pressure_over_rho2
            + viscous.sum() * nu
            + ctx.gravity;
    }
    if KINEMATICS {
        out.x = vi + xsph_correction.sum();
        out.rho = rho_i * sum_lanes(&divergence);
        if let Some(d) = ctx.density_diffusion {
            out.rho_diffusion = 2.0 * d.delta * h * c0 * sum_lanes(&diffusion);
            out.rho += out.rho_diffusion;
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dynamics::DensityDiffusion;
    use crate::dynamics::equations::ArtificialViscosity;
    use crate::dynamics::lanes::disordered_block;
    use crate::kernel::{Kernel, KernelKind};
    use crate::materials::water::WaterParameters;

    /// Every lane width gives the rates of the plain loop (one lane) to rounding, on a
    /// disordered, moving water block beside a wall, rows of all lengths included.
    #[test]
    fn lane_widths_agree_with_the_plain_loop() {
        let dx = 0.01;
        let kernel = Kernel::new(KernelKind::WendlandC2, 1.5 * dx, 2);
        let water = Water::new(&WaterParameters {
            density: 1000.0,
            sound_speed: 20.0,
            exponent: 7.0,
            viscosity: 1e-3,
            tension: false,
        });
        let (particles, list) =
            disordered_block(Kind::Water, 1000.0, dx, 0.1 * dx, &kernel, |_, rho| {
                water.stress(rho)
            });
        let mut inputs = PairInputs::default();
        inputs.update(&particles);
        let ctx = RatesContext {
            kernel: &kernel,
            gravity: Vector::<2>::new(0.0, -9.81),
            artificial_viscosity: Some(ArtificialViscosity {
                alpha: 0.1,
                beta: 0.0,
            }),
            damping: None,
            xsph_epsilon: Some(0.5),
            density_diffusion: Some(DensityDiffusion {
                delta: 0.1,
                hydrostatic_correction: true,
            }),
        };
        let rates = |i: usize, lanes: usize| match lanes {
            1 => water_rates::<2, true, true, 1>(i, &water, &particles, &inputs, &list, &ctx),
            3 => water_rates::<2, true, true, 3>(i, &water, &particles, &inputs, &list, &ctx),
            4 => water_rates::<2, true, true, 4>(i, &water, &particles, &inputs, &list, &ctx),
            _ => water_rates::<2, true, true, 8>(i, &water, &particles, &inputs, &list, &ctx),
        };
        let mut lengths = std::collections::BTreeSet::new();
        for i in (0..particles.len()).filter(|&i| particles.kind[i] == Kind::Water) {
            lengths.insert(list.row(i).len() % 8);
            let plain = rates(i, 1);
            assert!(plain.approach > 0.0 && plain.rho_diffusion != 0.0);
            for lanes in [3, 4, 8] {
                let r = rates(i, lanes);
                let close = |a: f64, b: f64, scale: f64| (a - b).abs() <= 1e-12 * scale;
                assert!(
                    close(r.rho, plain.rho, plain.rho.abs().max(1.0)),
                    "{i} {lanes}"
                );
                assert!(close(
                    r.rho_diffusion,
                    plain.rho_diffusion,
                    plain.rho.abs().max(1.0)
                ));
                assert!((r.v - plain.v).norm() <= 1e-12 * plain.v.norm().max(1.0));
                assert!((r.x - plain.x).norm() <= 1e-12 * plain.x.norm());
                assert_eq!(r.approach, plain.approach);
            }
        }
        assert!(lengths.len() >= 4, "rows of too few lengths: {lengths:?}");
    }
}
