//! Stress regularisation by the Shepard filter (Nguyen et al. 2017, eq. 14):
//! `sigma_i <- sum_j sigma_j V_j W_ij / sum_j V_j W_ij` over the soil particles `j` of the same
//! material, applied every few steps to remove short-wavelength stress noise under large shear.

use crate::kernel::Kernel;
use crate::math::Tensor;
use crate::neighbour::NeighbourList;
use crate::particles::Particles;
use crate::stabilisation::shepard_filter::shepard_filter;

/// Replaces the stress of every soil particle by its Shepard-filtered value; `buffer` is reused.
pub fn stress_regularisation<const D: usize>(
    particles: &mut Particles<D>,
    neighbours: &NeighbourList<D>,
    kernel: &Kernel,
    buffer: &mut Vec<Tensor>,
) {
    shepard_filter(
        particles,
        neighbours,
        kernel,
        &particles.state.sigma,
        buffer,
    );
    std::mem::swap(&mut particles.state.sigma, buffer);
}
