//! Stress regularisation by the Shepard filter (Nguyen et al. 2017, eq. 14):
//! `sigma_i <- sum_j sigma_j V_j W_ij / sum_j V_j W_ij` over the soil particles `j` of the same
//! material, applied every few steps to remove short-wavelength stress noise under large shear.

use crate::kernel::Kernel;
use crate::math::Tensor;
use crate::neighbour::NeighbourList;
use crate::particles::{Kind, Particles};
use rayon::prelude::*;

/// Replaces the stress of every soil particle by its Shepard-filtered value; `buffer` is reused.
pub fn stress_regularisation<const D: usize>(
    particles: &mut Particles<D>,
    neighbours: &NeighbourList<D>,
    kernel: &Kernel,
    buffer: &mut Vec<Tensor>,
) {
    buffer.resize(particles.len(), Tensor::zeros());
    {
        let p = &*particles;
        let s = &p.state;
        buffer
            .par_iter_mut()
            .enumerate()
            .with_min_len(crate::parallel::NEIGHBOUR_CHUNK)
            .for_each(|(i, out)| {
                if p.kind[i] != Kind::Soil {
                    *out = s.sigma[i];
                    return;
                }
                // The particle itself, then its neighbours.
                let self_weight = p.mass[i] / s.rho[i] * kernel.value(0.0);
                let mut sum = s.sigma[i] * self_weight;
                let mut weight = self_weight;
                neighbours.for_each_neighbour(i, &s.x, |j, _, r2| {
                    if p.kind[j] == Kind::Soil && p.material[j] == p.material[i] {
                        let vw = p.mass[j] / s.rho[j] * kernel.value(r2.sqrt());
                        sum += s.sigma[j] * vw;
                        weight += vw;
                    }
                });
                *out = sum / weight;
            });
    }
    std::mem::swap(&mut particles.state.sigma, buffer);
}
