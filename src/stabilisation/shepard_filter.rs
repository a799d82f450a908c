//! The Shepard filter over the soil: a field of each soil particle replaced by its kernel
//! average over the particle itself and its soil neighbours of the same material,
//! `q_i <- sum_j q_j V_j W_ij / sum_j V_j W_ij` with `V_j = m_j / rho_j`. The stress
//! regularisation filters the stress with it, the Shepard density re-initialisation the density
//! (for which `sum_j rho_j V_j W_ij = sum_j m_j W_ij`).

use crate::kernel::Kernel;
use crate::neighbour::NeighbourList;
use crate::particles::{Kind, Particles};
use rayon::prelude::*;
use std::ops::{AddAssign, Div, Mul};

/// The Shepard average of `values` (one per particle) at every soil particle that is awake,
/// written to `out`; the other particles (sleeping soil included) keep their value.
pub fn shepard_filter<const D: usize, T>(
    p: &Particles<D>,
    neighbours: &NeighbourList<D>,
    kernel: &Kernel,
    values: &[T],
    out: &mut Vec<T>,
) where
    T: Copy + Send + Sync + Default + AddAssign + Mul<f64, Output = T> + Div<f64, Output = T>,
{
    let s = &p.state;
    let w0 = kernel.value(0.0);
    for_each_awake_soil(p, values, out, |i| {
        // The particle itself, then its neighbours.
        let self_weight = p.mass[i] / s.rho[i] * w0;
        let mut sum = values[i] * self_weight;
        let mut weight = self_weight;
        neighbours.for_each_neighbour(i, &s.x, |j, _, r2| {
            if p.kind[j] == Kind::Soil && p.material[j] == p.material[i] {
                let vw = p.mass[j] / s.rho[j] * kernel.value(r2.sqrt());
                sum += values[j] * vw;
                weight += vw;
            }
        });
        sum / weight
    });
}

/// Writes `filter(i)` into `out[i]` for every soil particle `i` that is awake, in parallel, and
/// `values[i]` for every other particle (sleeping soil included).
pub(super) fn for_each_awake_soil<const D: usize, T: Copy + Send + Sync + Default>(
    p: &Particles<D>,
    values: &[T],
    out: &mut Vec<T>,
    filter: impl Fn(usize) -> T + Sync,
) {
    out.resize(p.len(), T::default());
    out.par_iter_mut()
        .enumerate()
        .with_min_len(crate::parallel::NEIGHBOUR_CHUNK)
        .for_each(|(i, out)| {
            *out = if p.kind[i] != Kind::Soil || p.asleep[i] {
                values[i]
            } else {
                filter(i)
            };
        });
}
