//! What sets the density, and so the volume `V = m/rho`, of a soil particle.
//!
//! The soil's stress follows its own rate equation (Drucker-Prager), so the density of a soil
//! particle enters the equations only through its volume (velocity gradient, momentum, the
//! Shepard weights). Integrated by the continuity equation (paper eq. 1) it drifts without
//! anything to restore it: a particle pinned against a fast body is compressed to several times
//! the rest density at a pressure of a few kPa, and the sparse particles on the floor of an open
//! cavity bloat to many times their rest volume, until the run blows up (docs/VALIDATION.md,
//! "Soil density"). Three treatments:
//!
//! - [`SoilDensity::Continuity`]: the continuity equation alone (the paper's scheme);
//! - [`SoilDensity::Shepard`]: the continuity equation, with the density re-initialised every
//!   few steps by the Shepard-corrected summation over the soil neighbours,
//!   `rho_i = sum_j m_j W_ij / sum_j (m_j/rho_j) W_ij` (Colagrossi & Landrini 2003; the zeroth-
//!   order re-initialisation of DualSPHysics and of Chrono's CRM);
//! - [`SoilDensity::ElasticStrain`] (the default): the density follows from the stress the
//!   constitutive model carries, `rho = rho_0 exp(-(I1/(3K) + eps_v^p))`
//!   ([`super::DruckerPrager::density_at`]), set wherever the stress is projected
//!   onto the yield surface. The particle's volume is then that of its grain skeleton under its
//!   own stress: exact where the continuity equation and the elastic law integrate the same
//!   velocity divergence, and bounded where they part, since the stress of cohesionless sand is
//!   bounded by the yield surface and its tension cut-off (a separated grain has zero stress and
//!   so its rest density).

use crate::kernel::Kernel;
use crate::materials::Material;
use crate::neighbour::NeighbourList;
use crate::particles::{Kind, Particles};
use crate::stabilisation::shepard_filter::shepard_filter;
use rayon::prelude::*;

/// The treatment of the soil density (scene: `[stabilisation.soil_density]`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum SoilDensity {
    /// The continuity equation alone.
    Continuity,
    /// The continuity equation with a Shepard re-initialisation every `every` steps.
    Shepard {
        /// Period in steps.
        every: u64,
    },
    /// The density of the particle's stress and plastic volumetric strain.
    #[default]
    ElasticStrain,
}

impl SoilDensity {
    /// Whether the density is set from the stress ([`SoilDensity::ElasticStrain`]).
    pub fn from_stress(&self) -> bool {
        matches!(self, SoilDensity::ElasticStrain)
    }
}

/// Sets the density of every soil particle that is awake from its stress and plastic strain
/// where its model says how ([`crate::materials::MaterialModel::density_of_stress`]); used
/// after a pass that changes the stress outside the integrator (the stress regularisation).
pub fn densities_from_stress<const D: usize>(particles: &mut Particles<D>, materials: &[Material]) {
    let (kinds, material, asleep) = (&particles.kind, &particles.material, &particles.asleep);
    let s = &mut particles.state;
    (s.rho.par_iter_mut(), s.sigma.par_iter(), s.eps_p.par_iter())
        .into_par_iter()
        .enumerate()
        .with_min_len(crate::parallel::STREAM_CHUNK)
        .for_each(|(i, (rho, sigma, eps_p))| {
            if kinds[i] == Kind::Soil
                && !asleep[i]
                && let Some(density) =
                    materials[material[i] as usize].density_of_stress(sigma, *eps_p)
            {
                *rho = density;
            }
        });
}

/// Replaces the density of every soil particle by its Shepard-corrected summation over the
/// particle itself and its soil neighbours of the same material; `buffer` is reused.
pub fn shepard_density<const D: usize>(
    particles: &mut Particles<D>,
    neighbours: &NeighbourList<D>,
    kernel: &Kernel,
    buffer: &mut Vec<f64>,
) {
    shepard_filter(particles, neighbours, kernel, &particles.state.rho, buffer);
    std::mem::swap(&mut particles.state.rho, buffer);
}
