//! The discrete SPH operators the material models are written in: the small named pair terms
//! of [`equations`] (continuity, velocity gradient, momentum, artificial viscosity, XSPH,
//! density diffusion, laminar viscosity), the per-particle inputs of the pair loops
//! ([`PairInputs`]), the neighbours in SIMD lanes ([`lanes`]), the rates of a stress-carrying
//! solid for any constitutive law in rate form ([`solid`]), and what one evaluation yields for
//! one particle ([`ParticleRates`]). Each model (`crate::materials`) assembles its particles'
//! rates from them; all models share the momentum equation, so soil, water and walls interact
//! through the same stresses. Each rate writes only the outputs of its own particle, so a pass
//! runs in parallel without locks and maps one-to-one onto a GPU compute kernel.

pub mod equations;
pub mod lanes;
pub mod solid;

use crate::kernel::Kernel;
use crate::math::{Tensor, Vector};
use crate::neighbour::NeighbourList;
use crate::particles::Particles;
use equations::{ArtificialViscosity, MomentumSums};
use rayon::prelude::*;

/// delta-SPH density diffusion (Molteni & Colagrossi 2009) for water.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DensityDiffusion {
    /// Non-dimensional coefficient `delta` (0.1 is the usual value).
    pub delta: f64,
    /// Subtract the hydrostatic density difference (Fourtakas et al. 2019).
    pub hydrostatic_correction: bool,
}

/// What the rates of a particle need besides the particles and its model.
#[derive(Clone, Debug)]
pub struct RatesContext<'a, const D: usize> {
    /// Smoothing kernel.
    pub kernel: &'a Kernel,
    /// Body force per unit mass.
    pub gravity: Vector<D>,
    /// Monaghan viscosity, if enabled.
    pub artificial_viscosity: Option<ArtificialViscosity>,
    /// Damping rate `mu` (1/s) of each material, if enabled.
    pub damping: Option<&'a [f64]>,
    /// XSPH coefficient, if enabled.
    pub xsph_epsilon: Option<f64>,
    /// Density diffusion of water, if enabled.
    pub density_diffusion: Option<DensityDiffusion>,
}

/// What the pair loops read of a neighbour, packed into one record (64 bytes in 2D), so
/// one neighbour costs one bounds check and one cache line instead of six of each.
#[derive(Clone, Copy, Debug)]
pub struct PairState<const D: usize> {
    /// Position, m.
    pub x: Vector<D>,
    /// Velocity, m/s.
    pub v: Vector<D>,
    /// Density, kg/m^3.
    pub rho: f64,
    /// Mass, kg.
    pub mass: f64,
    /// Volume `m / rho`, m^3.
    pub volume: f64,
    /// `p / rho^2` with `p = -tr(sigma)/3`.
    pub pressure_over_rho2: f64,
}

/// Per-particle quantities computed once per evaluation so the pair loops do no divisions by
/// neighbour densities: `sigma/rho^2`, and the packed [`PairState`] with the volume `m/rho` and
/// `p/rho^2` (`p` the mean pressure).
#[derive(Debug, Default)]
pub struct PairInputs<const D: usize> {
    /// `sigma_j / rho_j^2`.
    pub stress_over_rho2: Vec<Tensor>,
    /// The state, volume and `p/rho^2` of each particle in one record.
    pub packed: Vec<PairState<D>>,
    /// Per particle: whether its inputs are kept by [`PairInputs::refresh`] (see there).
    kept: Vec<bool>,
}

impl<const D: usize> PairInputs<D> {
    /// Recomputes the inputs of every particle from the current state.
    pub fn update(&mut self, particles: &Particles<D>) {
        self.kept.clear();
        self.refresh_where(particles, |_, _| true);
    }

    /// Recomputes the inputs from the current state where they may have changed or are read.
    /// Kept are those of a sleeping material particle computed while it slept (its state does
    /// not change while it sleeps, [`crate::simulation::sleep`]) and those of a boundary
    /// particle with no listed neighbour (no pair loop reads them: the list is symmetric); each
    /// is computed at least once. The same values as [`PairInputs::update`] wherever a pair loop
    /// reads them; [`PairInputs::invalidate`] after the particles are renumbered.
    pub fn refresh(&mut self, particles: &Particles<D>, neighbours: &NeighbourList<D>) {
        let (kinds, asleep) = (&particles.kind, &particles.asleep);
        self.refresh_where(particles, |i, kept| {
            let unchanged = if kinds[i].is_material() {
                asleep[i]
            } else {
                !neighbours.has_neighbours(i)
            };
            !(kept && unchanged)
        });
    }

    /// Forgets which inputs may be kept (the particles were renumbered or replaced).
    pub fn invalidate(&mut self) {
        self.kept.clear();
    }

    /// Computes the inputs of the particles `i` for which `due(i, kept)` holds.
    fn refresh_where(
        &mut self,
        particles: &Particles<D>,
        due: impl Fn(usize, bool) -> bool + Sync,
    ) {
        let n = particles.len();
        if self.kept.len() != n {
            self.kept.clear();
            self.kept.resize(n, false);
        }
        self.stress_over_rho2.resize(n, Tensor::zeros());
        self.packed.resize(
            n,
            PairState {
                x: Vector::<D>::zeros(),
                v: Vector::<D>::zeros(),
                rho: 0.0,
                mass: 0.0,
                volume: 0.0,
                pressure_over_rho2: 0.0,
            },
        );
        let s = &particles.state;
        let (kinds, asleep) = (&particles.kind, &particles.asleep);
        (
            self.stress_over_rho2.par_iter_mut(),
            self.packed.par_iter_mut(),
            self.kept.par_iter_mut(),
        )
            .into_par_iter()
            .enumerate()
            .with_min_len(crate::parallel::STREAM_CHUNK)
            .for_each(|(i, (sr, packed, kept))| {
                if !due(i, *kept) {
                    return;
                }
                let inv_rho = 1.0 / s.rho[i];
                let inv_rho2 = inv_rho * inv_rho;
                *sr = s.sigma[i] * inv_rho2;
                *packed = PairState {
                    x: s.x[i],
                    v: s.v[i],
                    rho: s.rho[i],
                    mass: particles.mass[i],
                    volume: particles.mass[i] * inv_rho,
                    pressure_over_rho2: -s.sigma[i].trace() / 3.0 * inv_rho2,
                };
                *kept = !kinds[i].is_material() || asleep[i];
            });
    }
}

/// Which terms of the right-hand side to evaluate.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Terms {
    /// Everything, in one fused neighbour pass.
    All,
    /// Only the acceleration `rates.v` (momentum, artificial viscosity, body force, damping).
    Momentum,
    /// Only the kinematic rates: position (XSPH), density, stress and strains.
    Kinematics,
}

/// The rates of one particle.
#[derive(Clone, Copy, Debug)]
pub struct ParticleRates<const D: usize> {
    /// Position rate.
    pub x: Vector<D>,
    /// Acceleration.
    pub v: Vector<D>,
    /// Density rate.
    pub rho: f64,
    /// Stress rate.
    pub sigma: Tensor,
    /// Equivalent strain rate.
    pub eps_eq: f64,
    /// Equivalent plastic strain rate.
    pub eps_p: f64,
    /// The density-diffusion part of `rho`.
    pub rho_diffusion: f64,
    /// Largest `|mu_ij|` over the neighbours (momentum terms only), for the time step.
    pub approach: f64,
}

impl<const D: usize> ParticleRates<D> {
    /// All rates zero (a wall or rigid particle).
    #[inline(always)]
    pub fn zero() -> Self {
        ParticleRates {
            x: Vector::<D>::zeros(),
            v: Vector::<D>::zeros(),
            rho: 0.0,
            sigma: Tensor::zeros(),
            eps_eq: 0.0,
            eps_p: 0.0,
            rho_diffusion: 0.0,
            approach: 0.0,
        }
    }
}

/// The sums of the momentum equation at a boundary particle over its material neighbours, kept
/// in the two forms the materials' own equations use: the stress form
/// `sum m_f (sigma_b/rho_b^2 + sigma_f/rho_f^2 + Pi I) grad W` and the pressure form
/// `sum m_f (p_f/rho_f^2 + Pi) grad W` (with its laminar viscosity), whose own-pressure part is
/// `p_b/rho_b^2 sum m_f grad W`.
#[derive(Clone, Copy, Debug)]
pub struct BoundarySums<const D: usize> {
    /// The stress form's sums.
    pub stress: MomentumSums<D>,
    /// `sum m_f grad W` of the pressure form.
    pub mass_gradient: Vector<D>,
    /// The pressure form's neighbour terms and viscosity.
    pub pressure_terms: Vector<D>,
}

impl<const D: usize> BoundarySums<D> {
    /// Nothing summed.
    #[inline(always)]
    pub fn zero() -> Self {
        BoundarySums {
            stress: MomentumSums::zero(),
            mass_gradient: Vector::<D>::zeros(),
            pressure_terms: Vector::<D>::zeros(),
        }
    }

    /// The acceleration of the boundary particle whose inputs are `stress_over_rho2` and
    /// `pressure_over_rho2`.
    #[inline(always)]
    pub fn acceleration(&self, stress_over_rho2: &Tensor, pressure_over_rho2: f64) -> Vector<D> {
        self.stress.acceleration(stress_over_rho2) + self.pressure_terms
            - self.mass_gradient * pressure_over_rho2
    }
}
