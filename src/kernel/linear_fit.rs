//! The kernel-weighted least-squares plane through a particle's tensor values (a moving
//! least-squares fit with a linear basis, Dilts 1999), exact for every linear field whatever the
//! neighbours' arrangement, at a free surface, beside a wall or in a corner as inside.
//!
//! Over the particle `i` itself and its neighbours `j`, with weights `w_j = V_j W_ij` and offsets
//! `d_j = x_j - x_i`, the plane `q(x) = a + g . (x - x_i)` of one component `q` that minimises
//! `sum_j w_j (q_j - a - g . d_j)^2` is, in terms of the weighted means `d~ = sum w d / sum w`,
//! `q~ = sum w q / sum w` and the weighted covariances `C = sum w d d^T / sum w - d~ d~^T`,
//! `c_q = sum w q d / sum w - q~ d~`: `g = C^-1 c_q` and `a = q~ - g . d~`. For
//! `q_j = q_0 + G . d_j`, `q~ = q_0 + G . d~` and `c_q = C G`, so `g = G` and `a = q_0`.
//!
//! Where the neighbours do not span the space (a filament one particle thick, a particle on its
//! own) `C` is singular: a fit whose `det C` is below `(DEGENERATE_SPREAD h)^(2D)` (the geometric
//! mean of its variances below `(DEGENERATE_SPREAD h)^2`, against about `0.27 h^2` inside the
//! material and `0.12 h^2` in the corner of a box at `h = 1.5 dx`) has no plane.
//! `shaders/linear_fit.wgsl` is the device's.

use crate::math::{Matrix, Tensor, Vector, determinant};

/// Below this standard deviation of its neighbours' offsets, in smoothing lengths, a fit has no
/// plane.
pub const DEGENERATE_SPREAD: f64 = 0.1;

/// The smallest `det C` of a fit, `(DEGENERATE_SPREAD h)^(2D)`.
pub fn smallest_determinant<const D: usize>(smoothing_length: f64) -> f64 {
    (DEGENERATE_SPREAD * smoothing_length).powi(2 * D as i32)
}

/// The weighted sums of a fit, taken particle by particle.
#[derive(Clone, Copy, Debug)]
pub struct LinearFit<const D: usize> {
    weight: f64,
    sum_q: Tensor,
    sum_d: Vector<D>,
    sum_dd: Matrix<D>,
    sum_qd: [Vector<D>; 9],
}

/// A fit's plane: the weighted means and the inverse covariance of the offsets.
#[derive(Clone, Copy, Debug)]
pub struct Plane<const D: usize> {
    /// `q~`.
    pub mean_q: Tensor,
    /// `d~`.
    pub mean_d: Vector<D>,
    inverse: Matrix<D>,
    c_q: [Vector<D>; 9],
}

impl<const D: usize> LinearFit<D> {
    /// The sums over the particle itself (offset zero), of weight `self_weight` and value `q`.
    pub fn new(self_weight: f64, q: &Tensor) -> Self {
        LinearFit {
            weight: self_weight,
            sum_q: q * self_weight,
            sum_d: Vector::<D>::zeros(),
            sum_dd: Matrix::<D>::zeros(),
            sum_qd: [Vector::<D>::zeros(); 9],
        }
    }

    /// Adds a neighbour of weight `w`, offset `d = x_j - x_i` and value `q`.
    #[inline(always)]
    pub fn add(&mut self, w: f64, d: Vector<D>, q: &Tensor) {
        self.weight += w;
        self.sum_q += q * w;
        self.sum_d += d * w;
        self.sum_dd += d * d.transpose() * w;
        for (k, qd) in self.sum_qd.iter_mut().enumerate() {
            *qd += d * (q[k] * w);
        }
    }

    /// The Shepard average `q~`.
    pub fn mean(&self) -> Tensor {
        self.sum_q / self.weight
    }

    /// The plane, unless `det C` is below `min_det`.
    pub fn plane(&self, min_det: f64) -> Option<Plane<D>> {
        let mean_q = self.mean();
        let mean_d = self.sum_d / self.weight;
        let covariance = self.sum_dd / self.weight - mean_d * mean_d.transpose();
        if !(determinant(&covariance) >= min_det) {
            return None;
        }
        let inverse = covariance.try_inverse()?;
        let c_q = std::array::from_fn(|k| self.sum_qd[k] / self.weight - mean_d * mean_q[k]);
        Some(Plane {
            mean_q,
            mean_d,
            inverse,
            c_q,
        })
    }
}

impl<const D: usize> Plane<D> {
    /// The gradient `g` of component `k` (column-major, as a [`Tensor`] indexes it).
    #[inline(always)]
    pub fn gradient(&self, k: usize) -> Vector<D> {
        self.inverse * self.c_q[k]
    }

    /// The plane's value at the particle, `a = q~ - g . d~`.
    pub fn value(&self) -> Tensor {
        Tensor::from_fn(|a, b| {
            let k = a + 3 * b;
            self.mean_q[k] - self.gradient(k).dot(&self.mean_d)
        })
    }
}
