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
//!
//! Where the neighbour list keeps the union of the rows of a cluster of [`CLUSTER`] consecutive
//! particles (2D with AVX-512, [`crate::dynamics::lanes::CLUSTERS_2D`]), the cluster's particles
//! take the lanes and each neighbour of the union is read once for all of them, as in the rates'
//! pair loops; each particle adds its neighbours in ascending order, so the fits agree with the
//! row-by-row ones to rounding.

use crate::kernel::linear_fit::{LinearFit, smallest_determinant};
use crate::kernel::{Kernel, KernelKind};
use crate::math::{Matrix, Tensor, Vector};
use crate::neighbour::{CLUSTER, NeighbourList};
use crate::particles::{Kind, Particles};
use rayon::prelude::*;

/// The components of a stress (column-major, as a [`Tensor`] indexes it) that the cluster's
/// fit takes in 2D: the in-plane block and `sigma_zz`. The out-of-plane shears are zero in
/// plane strain (no velocity gradient, spin or stress couples into them), and a particle keeps
/// its own.
const PLANE_STRAIN_COMPONENTS: [usize; 5] = [0, 1, 3, 4, 8];

/// The linear fit of the stresses `values` (one per particle) at every soil particle that is
/// awake, written to `out`; the other particles (sleeping soil included) keep their value.
pub fn linear_filter<const D: usize>(
    p: &Particles<D>,
    neighbours: &NeighbourList<D>,
    kernel: &Kernel,
    values: &[Tensor],
    out: &mut Vec<Tensor>,
) {
    let volume: Vec<f64> = p
        .mass
        .par_iter()
        .zip(&p.state.rho)
        .with_min_len(crate::parallel::STREAM_CHUNK)
        .map(|(m, rho)| m / rho)
        .collect();
    let min_det = smallest_determinant::<D>(kernel.smoothing_length());
    out.resize(p.len(), Tensor::default());
    out.par_chunks_mut(CLUSTER)
        .enumerate()
        .with_min_len(crate::parallel::NEIGHBOUR_CHUNK / CLUSTER)
        .for_each(|(c, out)| {
            let first = c * CLUSTER;
            let together = cluster_material(c, p, neighbours).map(|(union, m)| {
                let fits = match kernel.kind() {
                    KernelKind::WendlandC2 => {
                        cluster_fits(first, union, m, p, &volume, values, |r| {
                            kernel.wendland_value(r)
                        })
                    }
                    KernelKind::CubicSpline => {
                        cluster_fits(first, union, m, p, &volume, values, |r| kernel.value(r))
                    }
                };
                (m, fits)
            });
            for (l, out) in out.iter_mut().enumerate() {
                let i = first + l;
                *out = if !filtered(p, i) {
                    values[i]
                } else {
                    match &together {
                        Some((m, fits)) if *m == p.material[i] => {
                            fitted_value(&fits[l], min_det, &values[i])
                        }
                        _ => {
                            let fit = row_fit(i, p, &volume, neighbours, kernel, values);
                            fitted_value(&fit, min_det, &values[i])
                        }
                    }
                };
            }
        });
}

/// Whether the filter takes particle `i`: awake soil.
#[inline(always)]
fn filtered<const D: usize>(p: &Particles<D>, i: usize) -> bool {
    p.kind[i] == Kind::Soil && !p.asleep[i]
}

/// The union of the rows of cluster `c` and the material whose particles in it take their fits
/// from it ([`cluster_fits`]): in 2D, where the list keeps the union and at least half the
/// cluster is awake soil of the material of its first such particle; the others take their
/// own rows.
fn cluster_material<'a, const D: usize>(
    c: usize,
    p: &Particles<D>,
    neighbours: &'a NeighbourList<D>,
) -> Option<(&'a [u32], u16)> {
    if D != 2 {
        return None;
    }
    let union = neighbours.cluster_row(c)?;
    let cluster = c * CLUSTER..(c + 1) * CLUSTER;
    let lead = cluster.clone().find(|&i| filtered(p, i))?;
    let material = p.material[lead];
    let taken = cluster
        .filter(|&i| filtered(p, i) && p.material[i] == material)
        .count();
    (taken * 2 >= CLUSTER).then_some((union, material))
}

/// The plane's value at the particle, or the Shepard average where the fit has no plane; the
/// components a cluster's fit does not take (see [`PLANE_STRAIN_COMPONENTS`]) from `own`.
fn fitted_value<const D: usize>(fit: &LinearFit<D>, min_det: f64, own: &Tensor) -> Tensor {
    let fitted = fit
        .plane(min_det)
        .map_or_else(|| fit.mean(), |plane| plane.value());
    if D == 2 {
        let mut value = *own;
        for k in PLANE_STRAIN_COMPONENTS {
            value[k] = fitted[k];
        }
        value
    } else {
        fitted
    }
}

/// The fit of particle `i` over its own row: itself, then its soil neighbours of its material.
fn row_fit<const D: usize>(
    i: usize,
    p: &Particles<D>,
    volume: &[f64],
    neighbours: &NeighbourList<D>,
    kernel: &Kernel,
    values: &[Tensor],
) -> LinearFit<D> {
    let mut fit = LinearFit::<D>::new(volume[i] * kernel.value(0.0), &values[i]);
    neighbours.for_each_neighbour(i, &p.state.x, |j, r_ij, r2| {
        if p.kind[j] == Kind::Soil && p.material[j] == p.material[i] {
            fit.add(volume[j] * kernel.value(r2.sqrt()), -r_ij, &values[j]);
        }
    });
    fit
}

/// The fits of the cluster `first..first + CLUSTER` over `union`, the union of its rows, for
/// soil of material `material`, one particle per lane: each soil neighbour `j` of that
/// material in the union is read once and adds to every lane the terms of [`LinearFit::add`],
/// with `kernel` the kernel's `W(r)`, zero beyond the support, so that a neighbour outside a
/// particle's support adds nothing to it. Each particle meets itself in the union (offset
/// zero, weight `V_i W(0)`), as [`LinearFit::new`] starts it. The components of
/// [`PLANE_STRAIN_COMPONENTS`] only, so for `D = 2`; lanes of other particles are computed
/// and not used.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn cluster_fits<const D: usize>(
    first: usize,
    union: &[u32],
    material: u16,
    p: &Particles<D>,
    volume: &[f64],
    values: &[Tensor],
    kernel: impl Fn(f64) -> f64,
) -> [LinearFit<D>; CLUSTER] {
    const L: usize = CLUSTER;
    const N: usize = PLANE_STRAIN_COMPONENTS.len();
    let comps = PLANE_STRAIN_COMPONENTS;
    let x = &p.state.x;
    let mut xi = [[0.0; L]; D];
    for l in 0..L {
        for a in 0..D {
            xi[a][l] = x[first + l][a];
        }
    }
    let mut weight = [0.0; L];
    let mut sum_q = [[0.0; L]; N];
    let mut sum_d = [[0.0; L]; D];
    let mut sum_dd = [[[0.0; L]; D]; D];
    let mut sum_qd = [[[0.0; L]; D]; N];
    for &j in union {
        let j = j as usize;
        if p.kind[j] != Kind::Soil || p.material[j] != material {
            continue;
        }
        let (xj, vj) = (x[j], volume[j]);
        let qj: [f64; N] = std::array::from_fn(|n| values[j][comps[n]]);
        // Each term over the eight lanes in a loop of its own, which the compiler turns into
        // one SIMD operation.
        let mut d = [[0.0; L]; D];
        let mut r2 = [0.0; L];
        for a in 0..D {
            for l in 0..L {
                d[a][l] = xj[a] - xi[a][l];
                r2[l] += d[a][l] * d[a][l];
            }
        }
        let mut w = [0.0; L];
        for l in 0..L {
            w[l] = vj * kernel(r2[l].sqrt());
            weight[l] += w[l];
        }
        for n in 0..N {
            let mut qw = [0.0; L];
            for l in 0..L {
                qw[l] = qj[n] * w[l];
                sum_q[n][l] += qw[l];
            }
            for a in 0..D {
                for l in 0..L {
                    sum_qd[n][a][l] += d[a][l] * qw[l];
                }
            }
        }
        for a in 0..D {
            for l in 0..L {
                sum_d[a][l] += d[a][l] * w[l];
            }
            for b in a..D {
                for l in 0..L {
                    sum_dd[a][b][l] += d[a][l] * d[b][l] * w[l];
                }
            }
        }
    }
    std::array::from_fn(|l| {
        let mut q = Tensor::zeros();
        let mut qd = [Vector::<D>::zeros(); 9];
        for (n, &k) in comps.iter().enumerate() {
            q[k] = sum_q[n][l];
            qd[k] = Vector::<D>::from_fn(|a, _| sum_qd[n][a][l]);
        }
        LinearFit::from_sums(
            weight[l],
            q,
            Vector::<D>::from_fn(|a, _| sum_d[a][l]),
            Matrix::<D>::from_fn(|a, b| sum_dd[a.min(b)][a.max(b)][l]),
            qd,
        )
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dynamics::lanes::disordered_block;
    use crate::kernel::KernelKind;

    /// On a disordered soil block with walls below, a third of the soil asleep and a second
    /// material in one corner, the filter with cluster rows gives every particle the fit of its
    /// own row to rounding, and takes most of the soil in clusters.
    #[test]
    fn clusters_give_the_fits_of_the_rows() {
        let dx = 0.01;
        let kernel = Kernel::new(KernelKind::WendlandC2, 1.5 * dx, 2);
        let stress = |x: &Vector<2>, _rho: f64| {
            let mut t = Tensor::zeros();
            t[(0, 0)] = -1000.0 + 3.0e4 * x[1] + 2.0e5 * x[0] * x[1];
            t[(1, 1)] = -2000.0 + 5.0e4 * x[1] - 1.0e6 * x[0] * x[0];
            t[(0, 1)] = 300.0 * (40.0 * x[0]).sin();
            t[(1, 0)] = t[(0, 1)];
            t[(2, 2)] = -1500.0 + 1.0e4 * x[0];
            t
        };
        let (mut p, list) = disordered_block(Kind::Soil, 2000.0, dx, 0.1 * dx, &kernel, stress);
        for i in 0..p.len() {
            if p.kind[i] == Kind::Soil && i % 3 == 1 {
                p.asleep[i] = true;
            }
            if p.kind[i] == Kind::Soil && p.state.x[i][0] > 0.12 && p.state.x[i][1] > 0.08 {
                p.material[i] = 1;
            }
        }
        let values = p.state.sigma.clone();
        let mut out = Vec::new();
        linear_filter(&p, &list, &kernel, &values, &mut out);
        let min_det = smallest_determinant::<2>(kernel.smoothing_length());
        let mut in_clusters = 0;
        for i in 0..p.len() {
            let expected = if p.kind[i] == Kind::Soil && !p.asleep[i] {
                let fit = row_fit(i, &p, &volumes(&p), &list, &kernel, &values);
                fit.plane(min_det)
                    .map_or_else(|| fit.mean(), |plane| plane.value())
            } else {
                values[i]
            };
            let c = i / CLUSTER;
            in_clusters += usize::from(list.cluster_row(c).is_some() && p.kind[i] == Kind::Soil);
            for k in 0..9 {
                let tolerance = 1e-9 * expected.abs().max();
                assert!(
                    (out[i][k] - expected[k]).abs() <= tolerance,
                    "particle {i} component {k}: {} against {}",
                    out[i][k],
                    expected[k]
                );
            }
        }
        assert!(
            in_clusters >= 100,
            "{in_clusters} soil particles in clusters"
        );
    }

    fn volumes(p: &Particles<2>) -> Vec<f64> {
        p.mass
            .iter()
            .zip(&p.state.rho)
            .map(|(m, r)| m / r)
            .collect()
    }
}
