//! The rates of one particle of a stress-carrying solid (soil, or any model whose stress
//! follows a rate law), from one pass over its neighbours: velocity gradient (paper eq. 4),
//! continuity (eq. 5), momentum with artificial viscosity (eq. 6), XSPH among soil particles,
//! viscous damping, and the stress rate of the model's constitutive law ([`StressRateLaw`]).

use super::equations::{
    ArtificialViscosity, MomentumSums, approach_rate, continuity, regularised_inverse_square,
    velocity_gradient, viscous_damping, xsph,
};
use super::lanes::{
    ClusterLanes, ClusterPair, LANES, LaneMatrices, LanePair, LaneVectors, SOLID_LANES_3D,
    cluster_pair, dot, kind_mask, lane_pair, lane_vector, lanes_of, per_lane,
};
use super::{PairInputs, ParticleRates, RatesContext};
use crate::math::{Lanes, Matrix, Real, Tensor, Vector, embed};
use crate::neighbour::{CLUSTER, NeighbourList};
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
/// parts when the other flag is off. The neighbours are taken [`LANES`] at a time in 2D and
/// [`SOLID_LANES_3D`] at a time in 3D (see [`lanes`](super::lanes); any width gives the same
/// rates to rounding, one lane the sums of one neighbour at a time in the order of the list).
#[inline(always)]
pub fn solid_rates<const D: usize, const MOMENTUM: bool, const KINEMATICS: bool>(
    i: usize,
    material: &impl StressRateLaw,
    particles: &Particles<D>,
    inputs: &PairInputs<D>,
    neighbours: &NeighbourList<D>,
    ctx: &RatesContext<'_, D>,
) -> ParticleRates<D> {
    let c = material.signal_speed();
    let sums = crate::with_kernel_function!(ctx.kernel, |kernel| {
        if D == 3 {
            pair_sums::<D, MOMENTUM, KINEMATICS, SOLID_LANES_3D>(
                i, c, particles, inputs, neighbours, ctx, kernel,
            )
        } else {
            pair_sums::<D, MOMENTUM, KINEMATICS, LANES>(
                i, c, particles, inputs, neighbours, ctx, kernel,
            )
        }
    });
    close_rates::<D, MOMENTUM, KINEMATICS>(i, material, particles, inputs, ctx, &sums)
}

/// Rates of the [`CLUSTER`] solid particles `first..first + CLUSTER`, all awake particles of
/// constitutive law `material`, from one pass over the union of their rows
/// ([`NeighbourList::cluster_row`]): each neighbour is read once for the whole cluster, and the
/// cluster's particles take the lanes (one per particle, its sums in its own lane), so the
/// neighbour's values reach the lanes by broadcast rather than by gathers. A neighbour in the
/// union beyond a particle's support (in another particle's row, or in the skin) has a zero
/// kernel for it and adds nothing; the cluster's own particles are in the union, and a particle
/// paired with itself adds nothing (`r_ij = 0`, `v_ij = 0`). Each particle sums its neighbours
/// in ascending order, so the rates equal [`solid_rates`]' to rounding.
#[inline(always)]
pub fn cluster_solid_rates<const D: usize, const MOMENTUM: bool, const KINEMATICS: bool>(
    first: usize,
    union: &[u32],
    material: &impl StressRateLaw,
    particles: &Particles<D>,
    inputs: &PairInputs<D>,
    ctx: &RatesContext<'_, D>,
) -> [ParticleRates<D>; CLUSTER] {
    let c = material.signal_speed();
    let sums = crate::with_kernel_function!(ctx.kernel, |kernel: Lanes| {
        cluster_pair_sums::<D, MOMENTUM, KINEMATICS>(
            first, union, c, particles, inputs, ctx, kernel,
        )
    });
    std::array::from_fn(|l| {
        close_rates::<D, MOMENTUM, KINEMATICS>(
            first + l,
            material,
            particles,
            inputs,
            ctx,
            &sums[l],
        )
    })
}

/// What one pass over the neighbours of a solid particle sums.
struct PairSums<const D: usize> {
    grad_v: Matrix<D>,
    momentum: MomentumSums<D>,
    xsph_correction: Vector<D>,
    max_approach: f64,
}

/// Adds into lane `$l` of the partial sums `($grad_v, $mass_gradient, $neighbour_terms,
/// $xsph_correction, $max_approach)` the pair of particle `($xi, $vi, $rho_i)` with neighbour
/// `$p`, whose in-plane `sigma/rho^2` is `$scaled_stress` and which is soil where `$is_soil` is
/// 1: the velocity gradient (eq. 4), XSPH among soil particles, the largest approach rate
/// inside the support, and the momentum sums with Monaghan's `Pi_ij` (eq. 6). The constants
/// `(h, r2max, av, xsph_epsilon, c)` are those of [`pair_constants`] and the signal speed.
///
/// A macro, not a function: with the sums and constants as local variables the compiler keeps
/// the lanes in SIMD registers, which it did not with them in structs (the 2D column's rates
/// took twice as long, lane by lane). The clusters' loop ([`cluster_pair_sums`]) writes the
/// same terms on [`Lanes`], operation for operation.
macro_rules! add_pair {
    ($l:expr, ($xi:expr, $vi:expr, $rho_i:expr), $p:expr, $scaled_stress:expr, $is_soil:expr,
     ($grad_v:ident, $mass_gradient:ident, $neighbour_terms:ident, $xsph_correction:ident,
      $max_approach:ident),
     ($h:ident, $r2max:ident, $av:ident, $xsph_epsilon:ident, $signal_speed:ident),
     $kernel:expr) => {{
        let l = $l;
        let p = $p;
        let LanePair {
            r_ij,
            r2,
            inside,
            w,
            grad_w,
            v_ij,
            ..
        } = lane_pair(($xi, $vi), p, $r2max, $kernel);
        let inv_rho_ij = 2.0 / ($rho_i + p.rho);
        if KINEMATICS {
            $grad_v.add(l, &velocity_gradient(p.volume, &v_ij, &grad_w));
            if $xsph_epsilon > 0.0 {
                let correction = xsph($xsph_epsilon, p.mass, inv_rho_ij, &v_ij, w);
                $xsph_correction.add(l, &(correction * $is_soil));
            }
        }
        if MOMENTUM {
            let approach = approach_rate(&v_ij, &r_ij, $h, regularised_inverse_square(r2, $h));
            let counted = if inside { approach.abs() } else { 0.0 };
            $max_approach[l] = $max_approach[l].max(counted);
            let pi_ij = $av.pi(approach, $signal_speed, inv_rho_ij);
            let mg = grad_w * p.mass;
            $mass_gradient.add(l, &mg);
            $neighbour_terms.add(l, &(times($scaled_stress, &mg) - mg * pi_ij));
        }
    }};
}

/// The constants of the pair terms of one evaluation ([`add_pair`]): the smoothing length, the
/// square of the support, the artificial viscosity (zero when off, so that `Pi_ij` is computed
/// as zero rather than branched around) and the XSPH coefficient (zero when off).
#[inline(always)]
fn pair_constants<const D: usize>(
    ctx: &RatesContext<'_, D>,
) -> (f64, f64, ArtificialViscosity, f64) {
    (
        ctx.kernel.smoothing_length(),
        ctx.kernel.support_radius().powi(2),
        ctx.artificial_viscosity.unwrap_or(ArtificialViscosity {
            alpha: 0.0,
            beta: 0.0,
        }),
        ctx.xsph_epsilon.unwrap_or(0.0),
    )
}

/// The pair sums of particle `i`, with the kernel's `(W, (dW/dr)/r)` given as `kernel` (zero
/// beyond the support): every term computed for `L` neighbours side by side without a branch;
/// the lanes past the end of a row take the particle itself, whose terms all vanish
/// (`r_ij = 0`, `v_ij = 0`).
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn pair_sums<const D: usize, const MOMENTUM: bool, const KINEMATICS: bool, const L: usize>(
    i: usize,
    signal_speed: f64,
    particles: &Particles<D>,
    inputs: &PairInputs<D>,
    neighbours: &NeighbourList<D>,
    ctx: &RatesContext<'_, D>,
    kernel: impl Fn(f64) -> (f64, f64),
) -> PairSums<D> {
    let (h, r2max, av, xsph_epsilon) = pair_constants(ctx);
    let me = &inputs.packed[i];
    let (xi, vi, rho_i) = (me.x, me.v, me.rho);
    // Partial sums, one per lane.
    let mut grad_v = LaneMatrices::<D, L>::zero();
    let mut mass_gradient = LaneVectors::<D, L>::zero();
    let mut neighbour_terms = LaneVectors::<D, L>::zero();
    let mut xsph_correction = LaneVectors::<D, L>::zero();
    let mut max_approach = [0.0f64; L];
    // The neighbour arrays cut to one length, so that one bounds check per neighbour covers
    // the three reads.
    let packed = &inputs.packed[..];
    let stress = &inputs.stress_over_rho2[..packed.len()];
    let kinds = &particles.kind[..packed.len()];
    for chunk in neighbours.row(i).chunks(L) {
        let j = lanes_of::<L>(chunk, i);
        let pj = per_lane(&j, |j| packed[j]);
        let scaled_stress = per_lane(&j, |j| in_plane(&stress[j]));
        let is_soil = kind_mask(&j, kinds, Kind::Soil);
        for l in 0..L {
            add_pair!(
                l,
                (&xi, &vi, rho_i),
                &pj[l],
                &scaled_stress[l],
                is_soil[l],
                (
                    grad_v,
                    mass_gradient,
                    neighbour_terms,
                    xsph_correction,
                    max_approach
                ),
                (h, r2max, av, xsph_epsilon, signal_speed),
                &kernel
            );
        }
    }
    PairSums {
        grad_v: grad_v.sum(),
        momentum: MomentumSums {
            mass_gradient: mass_gradient.sum(),
            neighbour_terms: neighbour_terms.sum(),
        },
        xsph_correction: xsph_correction.sum(),
        max_approach: max_approach.into_iter().fold(0.0, f64::max),
    }
}

/// The pair sums of the cluster `first..first + CLUSTER` over `union`, the union of its rows,
/// each particle in a lane of [`Lanes`] (see [`cluster_solid_rates`]): the terms of
/// [`add_pair`], each lane rounded as the scalar terms round.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn cluster_pair_sums<const D: usize, const MOMENTUM: bool, const KINEMATICS: bool>(
    first: usize,
    union: &[u32],
    signal_speed: f64,
    particles: &Particles<D>,
    inputs: &PairInputs<D>,
    ctx: &RatesContext<'_, D>,
    kernel: impl Fn(Lanes) -> (Lanes, Lanes),
) -> [PairSums<D>; CLUSTER] {
    let (h, r2max, av, xsph_epsilon) = pair_constants(ctx);
    let me = ClusterLanes::of(&inputs.packed[first..]);
    let zero = Lanes::ZERO;
    // The sums, one particle per lane.
    let mut grad_v = [[zero; D]; D];
    let mut mass_gradient = [zero; D];
    let mut neighbour_terms = [zero; D];
    let mut xsph_correction = [zero; D];
    let mut max_approach = zero;
    let packed = &inputs.packed[..];
    let stress = &inputs.stress_over_rho2[..packed.len()];
    let kinds = &particles.kind[..packed.len()];
    for &j in union {
        let j = j as usize;
        let p = &packed[j];
        let ClusterPair {
            r_ij,
            r2,
            w,
            grad_w,
            v_ij,
            ..
        } = cluster_pair(&me, p, &kernel);
        let inv_rho_ij = Lanes::splat(2.0) / (me.rho + Lanes::splat(p.rho));
        if KINEMATICS {
            // Eq. (4), as `velocity_gradient`.
            let volume = Lanes::splat(p.volume);
            for a in 0..D {
                for b in 0..D {
                    grad_v[a][b] += -(v_ij[a] * grad_w[b]) * volume;
                }
            }
            if xsph_epsilon > 0.0 {
                // As `xsph`, among soil particles.
                let weight = Lanes::splat(xsph_epsilon * p.mass) * inv_rho_ij * w;
                let is_soil = Lanes::splat(f64::from(u8::from(kinds[j] == Kind::Soil)));
                for a in 0..D {
                    xsph_correction[a] += -v_ij[a] * weight * is_soil;
                }
            }
        }
        if MOMENTUM {
            let approach = Lanes::splat(h) * dot(&v_ij, &r_ij) * regularised_inverse_square(r2, h);
            let counted = Lanes::if_less(r2, Lanes::splat(r2max), approach.abs(), zero);
            max_approach = max_approach.max(counted);
            let pi_ij = av.pi(approach, signal_speed, inv_rho_ij);
            // Eq. (6), as `MomentumSums::add`.
            let mg: [Lanes; D] = std::array::from_fn(|a| grad_w[a] * Lanes::splat(p.mass));
            let scaled_stress = &stress[j];
            for a in 0..D {
                mass_gradient[a] += mg[a];
                let mut stress_term = Lanes::splat(scaled_stress[(a, 0)]) * mg[0];
                for b in 1..D {
                    stress_term += Lanes::splat(scaled_stress[(a, b)]) * mg[b];
                }
                neighbour_terms[a] += stress_term - mg[a] * pi_ij;
            }
        }
    }
    std::array::from_fn(|l| PairSums {
        grad_v: Matrix::<D>::from_fn(|a, b| grad_v[a][b].as_array()[l]),
        momentum: MomentumSums {
            mass_gradient: lane_vector(&mass_gradient, l),
            neighbour_terms: lane_vector(&neighbour_terms, l),
        },
        xsph_correction: lane_vector(&xsph_correction, l),
        max_approach: max_approach.as_array()[l],
    })
}

/// The leading `D x D` block of `t`, the part of a stress that acts in the flow.
#[inline(always)]
fn in_plane<const D: usize>(t: &Tensor) -> Matrix<D> {
    Matrix::<D>::from_fn(|a, b| t[(a, b)])
}

/// `m v`, summed in the order of [`block_mul`].
#[inline(always)]
fn times<const D: usize>(m: &Matrix<D>, v: &Vector<D>) -> Vector<D> {
    Vector::<D>::from_fn(|a, _| {
        let mut s = 0.0;
        for b in 0..D {
            s += m[(a, b)] * v[b];
        }
        s
    })
}

/// The rates of particle `i` from its pair sums: the acceleration with gravity and damping, and
/// the kinematics with the constitutive law's stress rate.
#[inline(always)]
fn close_rates<const D: usize, const MOMENTUM: bool, const KINEMATICS: bool>(
    i: usize,
    material: &impl StressRateLaw,
    particles: &Particles<D>,
    inputs: &PairInputs<D>,
    ctx: &RatesContext<'_, D>,
    sums: &PairSums<D>,
) -> ParticleRates<D> {
    let s = &particles.state;
    let (vi, rho_i) = (s.v[i], s.rho[i]);
    let mut out = ParticleRates::zero();
    if MOMENTUM {
        out.approach = sums.max_approach;
        let mut acc = sums.momentum.acceleration(&inputs.stress_over_rho2[i]);
        acc += ctx.gravity;
        if let Some(mu) = ctx.damping {
            acc += viscous_damping(mu[particles.material[i] as usize], &vi);
        }
        out.v = acc;
    }
    if KINEMATICS {
        let l = embed(&sums.grad_v);
        let strain_rate = (l + l.transpose()) * 0.5;
        let spin = (l - l.transpose()) * 0.5;
        let constitutive = material.stress_rate::<D>(&s.sigma[i], &strain_rate, &spin);
        out.x = vi + sums.xsph_correction;
        out.rho = continuity(rho_i, &sums.grad_v);
        out.sigma = constitutive.rate;
        out.eps_eq = constitutive.equivalent_strain_rate;
        out.eps_p = constitutive.equivalent_plastic_strain_rate;
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dynamics::lanes::disordered_block;
    use crate::kernel::{Kernel, KernelKind};

    /// Gravity, Monaghan viscosity (alpha = beta = 0.1) and XSPH 0.5, as the soil scenes have.
    fn context(kernel: &Kernel) -> RatesContext<'_, 2> {
        RatesContext {
            kernel,
            gravity: Vector::<2>::new(0.0, -9.81),
            artificial_viscosity: Some(ArtificialViscosity {
                alpha: 0.1,
                beta: 0.1,
            }),
            damping: None,
            xsph_epsilon: Some(0.5),
            density_diffusion: None,
        }
    }

    /// The pair sums of every lane width, and of the clusters' loop over the union of their
    /// rows, against a brute-force sum over all pairs closer than the support (no neighbour
    /// list), on a disordered, moving soil block beside a wall, with a stress that varies in
    /// space.
    #[test]
    fn lane_widths_and_clusters_agree_with_a_sum_over_all_pairs() {
        let dx = 0.01;
        let kernel = Kernel::new(KernelKind::WendlandC2, 1.5 * dx, 2);
        let (particles, list) = disordered_block(Kind::Soil, 2040.0, dx, dx, &kernel, |x, _| {
            let mut t = Tensor::identity() * (-2000.0 - 3e4 * x.y);
            t[(0, 1)] = 400.0 * x.x;
            t[(1, 0)] = 400.0 * x.x;
            t
        });
        let mut inputs = PairInputs::default();
        inputs.update(&particles);
        let ctx = context(&kernel);
        let c = 61.5;
        let c_speed = c;
        let sums = |i: usize, lanes: usize| {
            let (p, n, x) = (&particles, &inputs, &ctx);
            let k = |r| kernel.wendland_value_and_gradient_factor(r);
            match lanes {
                1 => pair_sums::<2, true, true, 1>(i, c, p, n, &list, x, k),
                3 => pair_sums::<2, true, true, 3>(i, c, p, n, &list, x, k),
                4 => pair_sums::<2, true, true, 4>(i, c, p, n, &list, x, k),
                _ => pair_sums::<2, true, true, 8>(i, c, p, n, &list, x, k),
            }
        };
        let cluster_sums = |i: usize| {
            let c = i / CLUSTER;
            let first = c * CLUSTER;
            let union = list.cluster_row(c)?;
            let soil = (first..first + CLUSTER).all(|j| particles.kind[j] == Kind::Soil);
            let k = |r| kernel.wendland_value_and_gradient_factor(r);
            soil.then(|| {
                let (p, n, x) = (&particles, &inputs, &ctx);
                let mut all = cluster_pair_sums::<2, true, true>(first, union, c_speed, p, n, x, k);
                std::mem::replace(&mut all[i - first], sums(i, 1))
            })
        };
        let s = &particles.state;
        let av = ctx.artificial_viscosity.unwrap();
        let h = kernel.smoothing_length();
        let mut lengths = std::collections::BTreeSet::new();
        let mut in_clusters = 0;
        for i in (0..particles.len()).filter(|&i| particles.kind[i] == Kind::Soil) {
            lengths.insert(list.row(i).len() % 8);
            let mut grad_v = Matrix::<2>::zeros();
            let mut momentum = MomentumSums::<2>::zero();
            let mut xsph_sum = Vector::<2>::zeros();
            let mut max_approach = 0.0f64;
            for j in (0..particles.len()).filter(|&j| j != i) {
                let r_ij = s.x[i] - s.x[j];
                let r2 = r_ij.norm_squared();
                if r2 >= kernel.support_radius().powi(2) {
                    continue;
                }
                let grad_w = kernel.gradient(&r_ij, r2.sqrt());
                let v_ij = s.v[i] - s.v[j];
                let inv_rho_ij = 2.0 / (s.rho[i] + s.rho[j]);
                grad_v += velocity_gradient(particles.mass[j] / s.rho[j], &v_ij, &grad_w);
                if particles.kind[j] == Kind::Soil {
                    let w = kernel.value(r2.sqrt());
                    xsph_sum += xsph(0.5, particles.mass[j], inv_rho_ij, &v_ij, w);
                }
                let approach = approach_rate(&v_ij, &r_ij, h, regularised_inverse_square(r2, h));
                max_approach = max_approach.max(approach.abs());
                let pi_ij = av.pi(approach, c, inv_rho_ij);
                momentum.add(
                    particles.mass[j],
                    &(s.sigma[j] / s.rho[j].powi(2)),
                    pi_ij,
                    &grad_w,
                );
            }
            let cluster = cluster_sums(i);
            in_clusters += usize::from(cluster.is_some());
            let widths = [1, 3, 4, 8].map(|lanes| sums(i, lanes));
            for (lanes, got) in [1, 3, 4, 8, CLUSTER]
                .into_iter()
                .zip(widths.into_iter().chain(cluster))
            {
                let near = |a: f64, b: f64, scale: f64| (a - b).abs() <= 1e-12 * scale;
                let scale = grad_v.norm().max(1.0);
                assert!(
                    (got.grad_v - grad_v).iter().all(|&e| near(e, 0.0, scale)),
                    "{i} {lanes}: {} against {}",
                    got.grad_v,
                    grad_v
                );
                let a = momentum.acceleration(&Tensor::zeros());
                let got_a = got.momentum.acceleration(&Tensor::zeros());
                assert!(
                    (got_a - a).norm() <= 1e-11 * a.norm().max(1.0),
                    "{i} {lanes}"
                );
                let m = momentum.mass_gradient;
                assert!((got.momentum.mass_gradient - m).norm() <= 1e-12 * m.norm().max(1.0));
                assert!((got.xsph_correction - xsph_sum).norm() <= 1e-12 * xsph_sum.norm());
                assert!(
                    near(got.max_approach, max_approach, max_approach),
                    "{i} {lanes}"
                );
            }
            assert!(max_approach > 0.0 && xsph_sum.norm() > 0.0 && grad_v.norm() > 0.0);
        }
        assert!(lengths.len() >= 4, "rows of too few lengths: {lengths:?}");
        assert!(
            in_clusters >= 100,
            "{in_clusters} particles summed in clusters"
        );
    }

    /// A neighbour in the list's skin, beyond the support, adds nothing, not even to the time
    /// step, however fast it approaches.
    #[test]
    fn a_neighbour_in_the_skin_adds_nothing() {
        use crate::neighbour::{CellGrid, NeighbourList};
        let dx = 0.01;
        let kernel = Kernel::new(KernelKind::WendlandC2, 1.5 * dx, 2);
        let mut particles = Particles::<2>::default();
        for (x, v) in [(0.0, 5.0), (kernel.support_radius() + 0.5 * dx, -5.0)] {
            let sigma = Tensor::identity() * -1000.0;
            let (x, v) = (Vector::<2>::new(x, 0.0), Vector::<2>::new(v, 0.0));
            particles.push(Kind::Soil, 0, x, v, 2040.0, dx * dx, sigma, Vector::zeros());
        }
        let mut grid = CellGrid::<2>::new(
            Vector::<2>::new(-0.1, -0.1),
            Vector::<2>::new(0.1, 0.1),
            0.5 * (kernel.support_radius() + dx),
        );
        let mut list = NeighbourList::<2>::new(kernel.support_radius(), dx);
        list.update(&mut grid, &particles.state.x, &particles.kind)
            .unwrap();
        assert_eq!(list.row(0), &[1]);
        let mut inputs = PairInputs::default();
        inputs.update(&particles);
        let ctx = context(&kernel);
        let k = |r| kernel.wendland_value_and_gradient_factor(r);
        let sums = pair_sums::<2, true, true, 4>(0, 61.5, &particles, &inputs, &list, &ctx, k);
        assert_eq!(sums.max_approach, 0.0);
        assert_eq!(sums.grad_v.norm(), 0.0);
        assert_eq!(sums.momentum.mass_gradient.norm(), 0.0);
        assert_eq!(sums.momentum.neighbour_terms.norm(), 0.0);
        assert_eq!(sums.xsph_correction.norm(), 0.0);
    }
}
