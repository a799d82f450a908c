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
//! [`lanes`](crate::dynamics::lanes)), where it can eight particles at a time over the union of
//! their rows ([`cluster_water_rates`]).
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
    ClusterLanes, ClusterPair, LanePair, LaneVectors, cluster_pair, dot, kind_mask, lane_pair,
    lane_vector, lanes_of, per_lane, sum_lanes,
};
use crate::dynamics::{PairInputs, ParticleRates, RatesContext};
use crate::math::{Lanes, Real, Vector};
use crate::neighbour::{CLUSTER, NeighbourList};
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
    let sums = crate::with_kernel_function!(ctx.kernel, |kernel| {
        pair_sums::<D, MOMENTUM, KINEMATICS, L>(
            i, water, particles, inputs, neighbours, ctx, kernel,
        )
    });
    close_rates::<D, MOMENTUM, KINEMATICS>(i, water, inputs, ctx, &sums)
}

/// Rates of the [`CLUSTER`] water particles `first..first + CLUSTER` of material `water` from
/// one pass over `union`, the union of their rows, each particle in a lane of its own and each
/// neighbour read once for all of them (as the solid's
/// [`cluster_solid_rates`](crate::dynamics::solid::cluster_solid_rates)); equal to
/// [`water_rates`] to rounding.
#[inline(always)]
pub fn cluster_water_rates<const D: usize, const MOMENTUM: bool, const KINEMATICS: bool>(
    first: usize,
    union: &[u32],
    water: &Water,
    particles: &Particles<D>,
    inputs: &PairInputs<D>,
    ctx: &RatesContext<'_, D>,
) -> [ParticleRates<D>; CLUSTER] {
    let sums = crate::with_kernel_function!(ctx.kernel, |kernel: Lanes| {
        cluster_pair_sums::<D, MOMENTUM, KINEMATICS>(
            first, union, water, particles, inputs, ctx, kernel,
        )
    });
    std::array::from_fn(|l| {
        close_rates::<D, MOMENTUM, KINEMATICS>(first + l, water, inputs, ctx, &sums[l])
    })
}

/// What one pass over the neighbours of a water particle sums.
struct PairSums<const D: usize> {
    divergence: f64,
    diffusion: f64,
    max_approach: f64,
    mass_gradient: Vector<D>,
    neighbour_terms: Vector<D>,
    viscous: Vector<D>,
    xsph_correction: Vector<D>,
}

/// The constants of the pair terms of one evaluation ([`add_pair`]): the smoothing length, the
/// square of the support, the speed of sound, the viscosity, the hydrostatic density difference
/// per unit of `r_ij` (`rho^H_ij = (rho_0 g / c0^2) . r_ij`, zero without the correction), the
/// artificial viscosity (zero when off, so that `Pi_ij` is computed as zero rather than
/// branched around) and the XSPH coefficient (zero when off).
#[inline(always)]
fn pair_constants<const D: usize>(
    water: &Water,
    ctx: &RatesContext<'_, D>,
) -> (f64, f64, f64, f64, Vector<D>, ArtificialViscosity, f64) {
    let c0 = water.sound_speed;
    let hydrostatic = match ctx.density_diffusion {
        Some(d) if d.hydrostatic_correction => ctx.gravity * (water.density / (c0 * c0)),
        _ => Vector::<D>::zeros(),
    };
    (
        ctx.kernel.smoothing_length(),
        ctx.kernel.support_radius().powi(2),
        c0,
        water.viscosity,
        hydrostatic,
        ctx.artificial_viscosity.unwrap_or(ArtificialViscosity {
            alpha: 0.0,
            beta: 0.0,
        }),
        ctx.xsph_epsilon.unwrap_or(0.0),
    )
}

/// Adds into lane `$l` of the partial sums the pair of water particle `($xi, $vi, $rho_i,
/// $inv_rho_i)` with neighbour `$p`, which is water where `$is_water` is 1: the continuity
/// term, the density diffusion among water particles, XSPH among water particles, the largest
/// approach rate inside the support, the pressure momentum with Monaghan's `Pi_ij`, and the
/// laminar viscosity. A macro, not a function, as the solid's (`dynamics/solid.rs`): with the
/// sums and constants as local variables the compiler keeps the lanes in SIMD registers. The
/// clusters' loop ([`cluster_pair_sums`]) writes the same terms on [`Lanes`], operation for
/// operation.
macro_rules! add_pair {
    ($l:expr, ($xi:expr, $vi:expr, $rho_i:expr, $inv_rho_i:expr), $p:expr, $is_water:expr,
     ($divergence:ident, $diffusion:ident, $max_approach:ident, $mass_gradient:ident,
      $neighbour_terms:ident, $viscous:ident, $xsph_correction:ident),
     ($h:ident, $r2max:ident, $c0:ident, $nu:ident, $hydrostatic:ident, $av:ident,
      $xsph_epsilon:ident),
     $kernel:expr) => {{
        let l = $l;
        let p = $p;
        let rho_i = $rho_i;
        let LanePair {
            r_ij,
            r2,
            inside,
            w,
            factor,
            grad_w,
            v_ij,
        } = lane_pair(($xi, $vi), p, $r2max, $kernel);
        let inv_rho_ij = 2.0 / (rho_i + p.rho);
        if KINEMATICS {
            $divergence[l] += p.volume * v_ij.dot(&grad_w);
            $diffusion[l] += $is_water
                * density_diffusion(p.volume, rho_i, p.rho, $hydrostatic.dot(&r_ij), factor);
            if $xsph_epsilon > 0.0 {
                let correction = xsph($xsph_epsilon, p.mass, inv_rho_ij, &v_ij, w);
                $xsph_correction.add(l, &(correction * $is_water));
            }
        }
        if MOMENTUM {
            let inv_r2 = regularised_inverse_square(r2, $h);
            let approach = approach_rate(&v_ij, &r_ij, $h, inv_r2);
            let counted = if inside { approach.abs() } else { 0.0 };
            $max_approach[l] = $max_approach[l].max(counted);
            let pi_ij = $av.pi(approach, $c0, inv_rho_ij);
            let mg = grad_w * p.mass;
            $mass_gradient.add(l, &mg);
            $neighbour_terms.add(l, &pressure_momentum(p.pressure_over_rho2, pi_ij, &mg));
            if $nu > 0.0 {
                let term =
                    laminar_viscosity(p.mass, $inv_rho_i, p.volume, &v_ij, factor, r2, inv_r2);
                $viscous.add(l, &term);
            }
        }
    }};
}

/// The pair sums of water particle `i`, with the kernel's `(W, (dW/dr)/r)` given as `kernel`
/// (zero beyond the support), its neighbours `L` at a time.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn pair_sums<const D: usize, const MOMENTUM: bool, const KINEMATICS: bool, const L: usize>(
    i: usize,
    water: &Water,
    particles: &Particles<D>,
    inputs: &PairInputs<D>,
    neighbours: &NeighbourList<D>,
    ctx: &RatesContext<'_, D>,
    kernel: impl Fn(f64) -> (f64, f64),
) -> PairSums<D> {
    let (h, r2max, c0, nu, hydrostatic, av, xsph_epsilon) = pair_constants(water, ctx);
    let me = &inputs.packed[i];
    let (xi, vi, rho_i) = (me.x, me.v, me.rho);
    let inv_rho_i = 1.0 / rho_i;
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
            add_pair!(
                l,
                (&xi, &vi, rho_i, inv_rho_i),
                &pj[l],
                is_water[l],
                (
                    divergence,
                    diffusion,
                    max_approach,
                    mass_gradient,
                    neighbour_terms,
                    viscous,
                    xsph_correction
                ),
                (h, r2max, c0, nu, hydrostatic, av, xsph_epsilon),
                &kernel
            );
        }
    }
    PairSums {
        divergence: sum_lanes(&divergence),
        diffusion: sum_lanes(&diffusion),
        max_approach: max_approach.into_iter().fold(0.0, f64::max),
        mass_gradient: mass_gradient.sum(),
        neighbour_terms: neighbour_terms.sum(),
        viscous: viscous.sum(),
        xsph_correction: xsph_correction.sum(),
    }
}

/// The pair sums of the cluster `first..first + CLUSTER` over `union`, the union of its rows,
/// each particle in a lane of [`Lanes`] (see [`cluster_water_rates`]): the terms of
/// [`add_pair`], each lane rounded as the scalar terms round.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn cluster_pair_sums<const D: usize, const MOMENTUM: bool, const KINEMATICS: bool>(
    first: usize,
    union: &[u32],
    water: &Water,
    particles: &Particles<D>,
    inputs: &PairInputs<D>,
    ctx: &RatesContext<'_, D>,
    kernel: impl Fn(Lanes) -> (Lanes, Lanes),
) -> [PairSums<D>; CLUSTER] {
    let (h, r2max, c0, nu, hydrostatic, av, xsph_epsilon) = pair_constants(water, ctx);
    let me = ClusterLanes::of(&inputs.packed[first..]);
    let inv_rho = Lanes::ONE / me.rho;
    let zero = Lanes::ZERO;
    // The sums, one particle per lane.
    let mut divergence = zero;
    let mut diffusion = zero;
    let mut max_approach = zero;
    let mut mass_gradient = [zero; D];
    let mut neighbour_terms = [zero; D];
    let mut viscous = [zero; D];
    let mut xsph_correction = [zero; D];
    let hydrostatic: [Lanes; D] = std::array::from_fn(|a| Lanes::splat(hydrostatic[a]));
    let packed = &inputs.packed[..];
    let kinds = &particles.kind[..packed.len()];
    for &j in union {
        let j = j as usize;
        let p = &packed[j];
        let is_water = Lanes::splat(f64::from(u8::from(kinds[j] == Kind::Water)));
        let ClusterPair {
            r_ij,
            r2,
            w,
            factor,
            grad_w,
            v_ij,
        } = cluster_pair(&me, p, &kernel);
        let inv_rho_ij = Lanes::splat(2.0) / (me.rho + Lanes::splat(p.rho));
        if KINEMATICS {
            divergence += Lanes::splat(p.volume) * dot(&v_ij, &grad_w);
            diffusion += is_water
                * density_diffusion(p.volume, me.rho, p.rho, dot(&hydrostatic, &r_ij), factor);
            if xsph_epsilon > 0.0 {
                // As `xsph`, among water particles.
                let weight = Lanes::splat(xsph_epsilon * p.mass) * inv_rho_ij * w;
                for a in 0..D {
                    xsph_correction[a] += -v_ij[a] * weight * is_water;
                }
            }
        }
        if MOMENTUM {
            let inv_r2 = regularised_inverse_square(r2, h);
            let approach = Lanes::splat(h) * dot(&v_ij, &r_ij) * inv_r2;
            let counted = Lanes::if_less(r2, Lanes::splat(r2max), approach.abs(), zero);
            max_approach = max_approach.max(counted);
            let pi_ij = av.pi(approach, c0, inv_rho_ij);
            // As `pressure_momentum`.
            let mg: [Lanes; D] = std::array::from_fn(|a| grad_w[a] * Lanes::splat(p.mass));
            let pressure = Lanes::splat(p.pressure_over_rho2) + pi_ij;
            for a in 0..D {
                mass_gradient[a] += mg[a];
                neighbour_terms[a] += -mg[a] * pressure;
            }
            if nu > 0.0 {
                // As `laminar_viscosity`.
                let weight = (Lanes::splat(p.mass) * inv_rho + Lanes::splat(p.volume))
                    * factor
                    * r2
                    * inv_r2;
                for a in 0..D {
                    viscous[a] += v_ij[a] * weight;
                }
            }
        }
    }
    std::array::from_fn(|l| PairSums {
        divergence: divergence.as_array()[l],
        diffusion: diffusion.as_array()[l],
        max_approach: max_approach.as_array()[l],
        mass_gradient: lane_vector(&mass_gradient, l),
        neighbour_terms: lane_vector(&neighbour_terms, l),
        viscous: lane_vector(&viscous, l),
        xsph_correction: lane_vector(&xsph_correction, l),
    })
}

/// The rates of water particle `i` from its pair sums: the acceleration with the particle's own
/// pressure and gravity, the continuity with the density diffusion, the position rate.
#[inline(always)]
fn close_rates<const D: usize, const MOMENTUM: bool, const KINEMATICS: bool>(
    i: usize,
    water: &Water,
    inputs: &PairInputs<D>,
    ctx: &RatesContext<'_, D>,
    sums: &PairSums<D>,
) -> ParticleRates<D> {
    let me = &inputs.packed[i];
    let mut out = ParticleRates::zero();
    if MOMENTUM {
        out.approach = sums.max_approach;
        out.v = sums.neighbour_terms - sums.mass_gradient * me.pressure_over_rho2
            + sums.viscous * water.viscosity
            + ctx.gravity;
    }
    if KINEMATICS {
        out.x = me.v + sums.xsph_correction;
        out.rho = me.rho * sums.divergence;
        if let Some(d) = ctx.density_diffusion {
            let h = ctx.kernel.smoothing_length();
            out.rho_diffusion = 2.0 * d.delta * h * water.sound_speed * sums.diffusion;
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

    /// Every lane width, and the clusters' loop over the union of their rows, give the rates of
    /// the plain loop (one lane) to rounding, on a disordered, moving water block beside a
    /// wall, rows of all lengths included.
    #[test]
    fn lane_widths_and_clusters_agree_with_the_plain_loop() {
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
        let cluster = |i: usize| {
            let (c, first) = (i / CLUSTER, i / CLUSTER * CLUSTER);
            let union = list.cluster_row(c)?;
            (first..first + CLUSTER)
                .all(|j| particles.kind[j] == Kind::Water)
                .then(|| {
                    cluster_water_rates::<2, true, true>(
                        first, union, &water, &particles, &inputs, &ctx,
                    )[i - first]
                })
        };
        let mut lengths = std::collections::BTreeSet::new();
        let mut in_clusters = 0;
        for i in (0..particles.len()).filter(|&i| particles.kind[i] == Kind::Water) {
            lengths.insert(list.row(i).len() % 8);
            let plain = rates(i, 1);
            assert!(plain.approach > 0.0 && plain.rho_diffusion != 0.0);
            let together = cluster(i);
            in_clusters += usize::from(together.is_some());
            let widths = [3, 4, 8].map(|lanes| (lanes, rates(i, lanes)));
            for (lanes, r) in widths.into_iter().chain(together.map(|r| (CLUSTER, r))) {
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
        assert!(
            in_clusters >= 100,
            "{in_clusters} particles summed in clusters"
        );
    }
}
