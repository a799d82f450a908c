//! The Shepard filter ([`shepard_filter`]): a field of each soil particle replaced by its kernel
//! average over its soil neighbours, which the soil's stress regularisation and its Shepard
//! density re-initialisation use (`crate::materials::soil`). The other stabilisation terms
//! (artificial viscosity, viscous damping, XSPH, density diffusion) are terms of the right-hand
//! side ([`crate::dynamics::equations`]).

pub mod shepard_filter;
