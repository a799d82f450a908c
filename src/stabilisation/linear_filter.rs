//! The first-order consistent filter of the soil stress: a moving-least-squares fit with a
//! linear basis (Dilts 1999; as for the density, Colagrossi & Landrini 2003), which reproduces
//! every linear field exactly, at a free surface and beside a wall as inside, where the Shepard
//! average ([`super::shepard_filter`]) is biased towards the centroid of a cut kernel.
//!
//! The filtered value is the value at the particle of the weighted least-squares plane
//! through its stress and its neighbours' ([`crate::kernel::linear_fit`]), over its soil
//! neighbours of the same material; on a regular lattice inside the soil it equals the Shepard
//! average. Where the neighbours do not span the space (a filament one particle thick, a
//! particle on its own) the fit has no plane and the particle keeps the Shepard average.

use super::shepard_filter::for_each_awake_soil;
use crate::kernel::Kernel;
use crate::kernel::linear_fit::{LinearFit, smallest_determinant};
use crate::math::Tensor;
use crate::neighbour::NeighbourList;
use crate::particles::{Kind, Particles};

/// The linear fit of the stresses `values` (one per particle) at every soil particle that is
/// awake, written to `out`; the other particles (sleeping soil included) keep their value.
pub fn linear_filter<const D: usize>(
    p: &Particles<D>,
    neighbours: &NeighbourList<D>,
    kernel: &Kernel,
    values: &[Tensor],
    out: &mut Vec<Tensor>,
) {
    let min_det = smallest_determinant::<D>(kernel.smoothing_length());
    for_each_awake_soil(p, values, out, |i| {
        let fit = row_fit(i, p, neighbours, kernel, values);
        fit.plane(min_det)
            .map_or_else(|| fit.mean(), |plane| plane.value())
    });
}

/// The sums of the fit of particle `i`: itself, then its soil neighbours of its material. A
/// function of its own, not a closure inside the filter's: written in the closure, the same
/// arithmetic took 1.2-1.5 times as long (the 2D column collapse at dx = 0.002 m in motion, one
/// thread, 2026-12-25).
fn row_fit<const D: usize>(
    i: usize,
    p: &Particles<D>,
    neighbours: &NeighbourList<D>,
    kernel: &Kernel,
    values: &[Tensor],
) -> LinearFit<D> {
    let s = &p.state;
    let mut fit = LinearFit::<D>::new(p.mass[i] / s.rho[i] * kernel.value(0.0), &values[i]);
    neighbours.for_each_neighbour(i, &s.x, |j, r_ij, r2| {
        if p.kind[j] == Kind::Soil && p.material[j] == p.material[i] {
            fit.add(
                p.mass[j] / s.rho[j] * kernel.value(r2.sqrt()),
                -r_ij,
                &values[j],
            );
        }
    });
    fit
}
