//! Constitutive models. Each model turns the kinematics of a particle (strain rate, spin) into
//! a stress rate and keeps its stress admissible: Drucker-Prager soil, and weakly compressible
//! water whose stress is the isotropic pressure of its equation of state.

pub mod drucker_prager;
pub mod invariants;
pub mod water;

pub use drucker_prager::DruckerPrager;
pub use water::Water;

use crate::particles::Kind;

/// A material of the scene: which model, with its constants.
#[derive(Clone, Debug)]
pub enum Material {
    /// Elastic-perfectly-plastic Drucker-Prager soil.
    Soil(DruckerPrager),
    /// Weakly compressible water (Tait equation of state).
    Water(Water),
}

impl Material {
    /// Rest density, kg/m^3.
    pub fn density(&self) -> f64 {
        match self {
            Material::Soil(m) => m.density,
            Material::Water(m) => m.density,
        }
    }

    /// Speed of sound at rest (P-wave speed for soil), m/s.
    pub fn wave_speed(&self) -> f64 {
        match self {
            Material::Soil(m) => m.wave_speed(),
            Material::Water(m) => m.sound_speed,
        }
    }

    /// The particle kind of this material.
    pub fn kind(&self) -> Kind {
        match self {
            Material::Soil(_) => Kind::Soil,
            Material::Water(_) => Kind::Water,
        }
    }
}
