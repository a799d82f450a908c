//! Neighbours in lanes: a pair loop takes its neighbours `L` at a time and computes each term
//! for all of them side by side, with one partial sum per lane, so the compiler keeps the lanes
//! in SIMD registers. Every term is written without a branch: a neighbour beyond the kernel
//! support gets a zero kernel, and the lanes past the end of a row take the particle itself,
//! whose terms all vanish. The partial sums are added up at the end in a fixed order, so a run
//! is deterministic on a given machine.
//!
//! Both pair loops, the water's (`materials/water/rates.rs`) and the solid's
//! ([`solid_rates`](super::solid::solid_rates)), are written this way. Which width pays depends
//! on the processor: with AVX-512, four lanes (four doubles, one register) run the water pass of
//! the dam break about 15% faster than one neighbour at a time, and the 2D soil column's step
//! about 25% faster (eight lanes are slower than four; in 3D the solid's loop keeps one lane,
//! [`SOLID_LANES_3D`]); with only SSE2 or AVX2 the gathers of the neighbour data cost more than
//! the arithmetic saves, and one lane (the plain loop) is fastest.
//! [`LANES`] is chosen when compiling, from the processor the build targets
//! (`.cargo/config.toml` builds for the machine's own).
//!
//! With AVX-512 the loops take, where they can, the other way round: the lanes are eight
//! consecutive particles (a cluster, [`CLUSTERS`]), held in the eight lanes of one [`Lanes`]
//! register, and each neighbour of any of them is read once and broadcast to all eight, its
//! terms computed for each (zero where it lies beyond a particle's support). Each lane is
//! rounded as the scalar terms round, but a cluster's particle sums its neighbours in the
//! ascending order of the cluster's union instead of in the order of its row (and in 2D
//! instead of in four partial sums), so the widths agree to rounding, not bit for bit; one
//! lane sums in the order of the neighbour list.

use super::PairState;
use crate::math::{Lanes, Matrix, Vector};
use crate::neighbour::CLUSTER;
use crate::particles::Kind;

/// Lanes of the pair loops: four where the build targets AVX-512, else one.
pub const LANES: usize = if cfg!(target_feature = "avx512f") {
    4
} else {
    1
};

/// Lanes of the solid's pair loop in 3D: one. Its partial sums (a 3 x 3 velocity gradient and
/// three vectors) and the gathered 3 x 3 stresses do not fit the registers in lanes: four lanes
/// cost the 3D column 24% more per step than one, two lanes 30% more (`tisphi bench`, column 3D
/// dx = 0.005 m, this repository's 2-core AVX-512 VM, 2026-12-16).
pub const SOLID_LANES_3D: usize = 1;

/// Whether the pair loops take clusters of particles side by side, one particle per lane over
/// the union of their rows (the solid's
/// [`cluster_solid_rates`](super::solid::cluster_solid_rates) and the water's
/// `cluster_water_rates`): where the build targets AVX-512. The union costs about 2.2-2.3 times
/// the pairs of the rows in 2D and in 3D, but each neighbour reaches the eight lanes by
/// broadcast instead of by gathers: the rates of the 2D column take 0.68-0.75 of the time of
/// four neighbours side by side, those of the dam break 0.70-0.77 (in motion, one thread, this
/// repository's 2-core AVX-512 VM, 2026-12-24). In 3D the terms are written on [`Lanes`]
/// (the compiler did not put the 3D loop of eight `f64` in registers by itself, and it took
/// twice the time of one neighbour at a time; see BENCHMARKS.md, 2026-12-25). The walls'
/// extrapolation takes the static walls of a cluster the same way
/// ([`extrapolate_walls`](crate::boundaries::extrapolation::extrapolate_walls)).
pub const CLUSTERS: bool = cfg!(target_feature = "avx512f");

/// A cluster's particles fill the lanes of one [`Lanes`].
const _: () = assert!(CLUSTER == 8);

/// The neighbour indices of one chunk of a row (at most `L` long), the missing lanes filled with
/// `own`, the particle itself.
#[inline(always)]
pub fn lanes_of<const L: usize>(chunk: &[u32], own: usize) -> [usize; L] {
    let mut j = [own; L];
    for (l, &n) in chunk.iter().enumerate() {
        j[l] = n as usize;
    }
    j
}

/// `f(j[l])` for each lane `l`, as a loop the compiler keeps inline (`[T; L]::map` it may
/// call out of line, which costs the pair loops a third of their time).
#[inline(always)]
pub fn per_lane<T: Copy, const L: usize>(j: &[usize; L], f: impl Fn(usize) -> T) -> [T; L] {
    let mut out = [f(j[0]); L];
    for l in 1..L {
        out[l] = f(j[l]);
    }
    out
}

/// 1 in the lanes whose neighbour is of `kind`, 0 in the others: a mask that multiplies a term
/// taken among particles of one kind only.
#[inline(always)]
pub fn kind_mask<const L: usize>(j: &[usize; L], kinds: &[Kind], kind: Kind) -> [f64; L] {
    per_lane(j, |j| f64::from(u8::from(kinds[j] == kind)))
}

/// What every pair loop computes first of one neighbour `p` of a particle at `xi` moving at
/// `vi`: the separation, whether it lies inside the support (a listed neighbour in the skin
/// has a zero kernel and adds nothing, but must not count for the time step either), the
/// kernel `(W, (dW/dr)/r)`, its gradient and the relative velocity.
#[derive(Clone, Copy, Debug)]
pub struct LanePair<const D: usize> {
    /// `x_i - x_j`.
    pub r_ij: Vector<D>,
    /// `|r_ij|^2`.
    pub r2: f64,
    /// `r_ij` shorter than the support.
    pub inside: bool,
    /// `W_ij`.
    pub w: f64,
    /// `(dW/dr)/r`, which turns `r_ij` into `grad_i W_ij`.
    pub factor: f64,
    /// `grad_i W_ij`.
    pub grad_w: Vector<D>,
    /// `v_i - v_j`.
    pub v_ij: Vector<D>,
}

/// The [`LanePair`] of neighbour `p`, with the kernel's `(W, (dW/dr)/r)` given as `kernel`
/// (zero beyond the support) and `r2max` the square of the support.
#[inline(always)]
pub fn lane_pair<const D: usize>(
    (xi, vi): (&Vector<D>, &Vector<D>),
    p: &PairState<D>,
    r2max: f64,
    kernel: &impl Fn(f64) -> (f64, f64),
) -> LanePair<D> {
    let r_ij = xi - p.x;
    let r2 = r_ij.norm_squared();
    let (w, factor) = kernel(r2.sqrt());
    LanePair {
        r_ij,
        r2,
        inside: r2 < r2max,
        w,
        factor,
        grad_w: r_ij * factor,
        v_ij: vi - p.v,
    }
}

/// The particles of a cluster in the lanes of [`Lanes`], one particle per lane: the values of
/// their [`PairState`] that the cluster pair loops pair with each neighbour.
#[derive(Clone, Copy, Debug)]
pub struct ClusterLanes<const D: usize> {
    /// Position, component by component.
    pub x: [Lanes; D],
    /// Velocity, component by component.
    pub v: [Lanes; D],
    /// Density.
    pub rho: Lanes,
}

impl<const D: usize> ClusterLanes<D> {
    /// The [`CLUSTER`] particles of `me` in lanes.
    #[inline(always)]
    pub fn of(me: &[PairState<D>]) -> Self {
        let me = &me[..CLUSTER];
        ClusterLanes {
            x: std::array::from_fn(|a| Lanes::new(std::array::from_fn(|l| me[l].x[a]))),
            v: std::array::from_fn(|a| Lanes::new(std::array::from_fn(|l| me[l].v[a]))),
            rho: Lanes::new(std::array::from_fn(|l| me[l].rho)),
        }
    }
}

/// [`LanePair`] of one neighbour with each particle of a cluster, one particle per lane.
#[derive(Clone, Copy, Debug)]
pub struct ClusterPair<const D: usize> {
    /// `x_i - x_j`.
    pub r_ij: [Lanes; D],
    /// `|r_ij|^2`.
    pub r2: Lanes,
    /// `W_ij`.
    pub w: Lanes,
    /// `(dW/dr)/r`.
    pub factor: Lanes,
    /// `grad_i W_ij`.
    pub grad_w: [Lanes; D],
    /// `v_i - v_j`.
    pub v_ij: [Lanes; D],
}

/// The [`ClusterPair`] of neighbour `p` with the particles of `me`, with the kernel's
/// `(W, (dW/dr)/r)` given as `kernel`; each lane is rounded as [`lane_pair`] rounds it.
#[inline(always)]
pub fn cluster_pair<const D: usize>(
    me: &ClusterLanes<D>,
    p: &PairState<D>,
    kernel: &impl Fn(Lanes) -> (Lanes, Lanes),
) -> ClusterPair<D> {
    let r_ij: [Lanes; D] = std::array::from_fn(|a| me.x[a] - Lanes::splat(p.x[a]));
    let r2 = dot(&r_ij, &r_ij);
    let (w, factor) = kernel(r2.sqrt());
    ClusterPair {
        r_ij,
        r2,
        w,
        factor,
        grad_w: std::array::from_fn(|a| r_ij[a] * factor),
        v_ij: std::array::from_fn(|a| me.v[a] - Lanes::splat(p.v[a])),
    }
}

/// `a . b` lane by lane, summed in the order of `nalgebra`'s dot product of `D`-vectors.
#[inline(always)]
pub fn dot<const D: usize>(a: &[Lanes; D], b: &[Lanes; D]) -> Lanes {
    let mut s = a[0] * b[0];
    for c in 1..D {
        s += a[c] * b[c];
    }
    s
}

/// Lane `l` of a vector held component by component.
#[inline(always)]
pub fn lane_vector<const D: usize>(v: &[Lanes; D], l: usize) -> Vector<D> {
    Vector::<D>::from_fn(|a, _| v[a].as_array()[l])
}

/// Sum of the lanes of a scalar partial sum.
#[inline(always)]
pub fn sum_lanes<const L: usize>(s: &[f64; L]) -> f64 {
    s.iter().sum()
}

/// A vector partial sum, one vector per lane, stored component by component (each component's
/// lanes adjacent, as a SIMD register holds them).
#[derive(Clone, Copy, Debug)]
pub struct LaneVectors<const D: usize, const L: usize> {
    component: [[f64; L]; D],
}

impl<const D: usize, const L: usize> LaneVectors<D, L> {
    /// All lanes zero.
    #[inline(always)]
    pub fn zero() -> Self {
        LaneVectors {
            component: [[0.0; L]; D],
        }
    }

    /// Adds `v` to lane `l`.
    #[inline(always)]
    pub fn add(&mut self, l: usize, v: &Vector<D>) {
        for a in 0..D {
            self.component[a][l] += v[a];
        }
    }

    /// The sum over the lanes.
    #[inline(always)]
    pub fn sum(&self) -> Vector<D> {
        Vector::<D>::from_fn(|a, _| sum_lanes(&self.component[a]))
    }
}

/// A `D x D` matrix partial sum, one matrix per lane, stored entry by entry (each entry's lanes
/// adjacent).
#[derive(Clone, Copy, Debug)]
pub struct LaneMatrices<const D: usize, const L: usize> {
    entry: [[[f64; L]; D]; D],
}

impl<const D: usize, const L: usize> LaneMatrices<D, L> {
    /// All lanes zero.
    #[inline(always)]
    pub fn zero() -> Self {
        LaneMatrices {
            entry: [[[0.0; L]; D]; D],
        }
    }

    /// Adds `m` to lane `l`.
    #[inline(always)]
    pub fn add(&mut self, l: usize, m: &Matrix<D>) {
        for a in 0..D {
            for b in 0..D {
                self.entry[a][b][l] += m[(a, b)];
            }
        }
    }

    /// The sum over the lanes.
    #[inline(always)]
    pub fn sum(&self) -> Matrix<D> {
        Matrix::<D>::from_fn(|a, b| sum_lanes(&self.entry[a][b]))
    }
}

/// A disordered, moving block of `16 x 12` particles of `kind` (spacing `dx`, densities within
/// 1% of `rest_density`, stresses `stress(x, rho)`) on three layers of wall, and its neighbour
/// list of skin `skin`: rows of every length, some neighbours in the skin, for the lane tests
/// of the pair loops.
#[cfg(test)]
pub fn disordered_block(
    kind: crate::particles::Kind,
    rest_density: f64,
    dx: f64,
    skin: f64,
    kernel: &crate::kernel::Kernel,
    stress: impl Fn(&Vector<2>, f64) -> crate::math::Tensor,
) -> (
    crate::particles::Particles<2>,
    crate::neighbour::NeighbourList<2>,
) {
    use crate::math::Tensor;
    use crate::neighbour::{CellGrid, NeighbourList};
    use crate::particles::{Kind, Particles};
    use rand::{RngExt, SeedableRng, rngs::StdRng};
    let mut rng = StdRng::seed_from_u64(7);
    let mut particles = Particles::<2>::default();
    for a in 0..16 {
        for b in 0..12 {
            let x = Vector::<2>::new((a as f64 + 0.5) * dx, (b as f64 + 0.5) * dx)
                + Vector::<2>::new(rng.random_range(-0.3..0.3), rng.random_range(-0.3..0.3)) * dx;
            let v = Vector::<2>::new(rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0));
            let rho = rest_density * (1.0 + rng.random_range(-0.01..0.01));
            particles.push(
                kind,
                0,
                x,
                v,
                rho,
                dx * dx,
                stress(&x, rho),
                Vector::<2>::zeros(),
            );
        }
    }
    for a in 0..16 {
        for layer in 1..=3 {
            let x = Vector::<2>::new((a as f64 + 0.5) * dx, -(layer as f64 - 0.5) * dx);
            particles.push(
                Kind::Wall,
                0,
                x,
                Vector::<2>::zeros(),
                rest_density,
                dx * dx,
                Tensor::identity() * -50.0,
                Vector::<2>::new(0.0, 1.0),
            );
        }
    }
    let mut grid = CellGrid::<2>::new(
        Vector::<2>::new(-0.05, -0.05),
        Vector::<2>::new(0.25, 0.2),
        0.5 * (kernel.support_radius() + skin),
    );
    let mut list = NeighbourList::<2>::new(kernel.support_radius(), skin).with_clusters(true);
    list.update(&mut grid, &particles.state.x, &particles.kind)
        .unwrap();
    (particles, list)
}
