//! Stabilisation applied outside the right-hand side: the Shepard-filter stress regularisation
//! of Nguyen et al. (2017), and the treatment of the soil density. (Artificial viscosity,
//! viscous damping and XSPH are terms of the right-hand side, see
//! [`crate::dynamics::equations`].)

pub mod shepard_filter;
pub mod soil_density;
pub mod stress_regularisation;

pub use soil_density::{SoilDensity, densities_from_stress, shepard_density};
pub use stress_regularisation::stress_regularisation;
