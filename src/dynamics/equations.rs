//! The pair terms of the discrete equations, each the contribution of neighbour `j` to
//! particle `i`. `grad_w` is `grad_i W_ij`, `r_ij = x_i - x_j`, `v_ij = v_i - v_j`.

use crate::math::{Matrix, Real, Tensor, Vector, block_mul};

/// Velocity gradient, paper eq. (4): `(grad v)_i += V_j (v_j - v_i) (x) grad_i W_ij`.
#[inline(always)]
pub fn velocity_gradient<const D: usize>(
    vol_j: f64,
    v_ij: &Vector<D>,
    grad_w: &Vector<D>,
) -> Matrix<D> {
    -(v_ij * grad_w.transpose()) * vol_j
}

/// Continuity, paper eq. (5): `d rho_i/dt = -rho_i sum_j V_j (v_j - v_i) . grad_i W_ij`, which is
/// `-rho_i tr(grad v)_i` with the velocity gradient of eq. (4); computed from it.
#[inline(always)]
pub fn continuity<const D: usize>(rho_i: f64, grad_v: &Matrix<D>) -> f64 {
    -rho_i * grad_v.trace()
}

/// Momentum, paper eq. (6) with Monaghan's viscosity `Pi_ij`:
/// `dv_i/dt = sum_j m_j (sigma_i/rho_i^2 + sigma_j/rho_j^2 - Pi_ij I) . grad_i W_ij`.
///
/// The `sigma_i` part is factored out of the sum, `(sigma_i/rho_i^2) . sum_j m_j grad_i W_ij`, so
/// the pair loop accumulates [`MomentumSums`] and [`MomentumSums::acceleration`] closes it.
#[derive(Clone, Copy, Debug)]
pub struct MomentumSums<const D: usize> {
    /// `sum_j m_j grad_i W_ij`.
    pub mass_gradient: Vector<D>,
    /// `sum_j m_j (sigma_j/rho_j^2 - Pi_ij I) . grad_i W_ij`.
    pub neighbour_terms: Vector<D>,
}

impl<const D: usize> MomentumSums<D> {
    /// Empty sums.
    #[inline(always)]
    pub fn zero() -> Self {
        MomentumSums {
            mass_gradient: Vector::<D>::zeros(),
            neighbour_terms: Vector::<D>::zeros(),
        }
    }

    /// Adds neighbour `j` with scaled stress `sigma_j/rho_j^2`.
    #[inline(always)]
    pub fn add(&mut self, m_j: f64, scaled_stress_j: &Tensor, pi_ij: f64, grad_w: &Vector<D>) {
        let mg = grad_w * m_j;
        self.mass_gradient += mg;
        self.neighbour_terms += block_mul(scaled_stress_j, &mg) - mg * pi_ij;
    }

    /// The acceleration `dv_i/dt` (without body forces) for scaled stress `sigma_i/rho_i^2`.
    #[inline(always)]
    pub fn acceleration(&self, scaled_stress_i: &Tensor) -> Vector<D> {
        block_mul(scaled_stress_i, &self.mass_gradient) + self.neighbour_terms
    }
}

/// `1 / (r_ij^2 + 0.01 h^2)`: the inverse square distance, kept finite for coincident
/// particles, that the approach rate and the laminar viscosity share.
#[inline(always)]
pub fn regularised_inverse_square<T: Real>(r2: T, h: f64) -> T {
    T::splat(1.0) / (r2 + T::splat(0.01 * h * h))
}

/// The pair's rate of approach `mu_ij = h v_ij . r_ij / (r_ij^2 + 0.01 h^2)` (m/s; negative
/// while the pair closes), shared by the artificial viscosity and the time-step condition;
/// `inv_r2` is [`regularised_inverse_square`].
#[inline(always)]
pub fn approach_rate<const D: usize>(
    v_ij: &Vector<D>,
    r_ij: &Vector<D>,
    h: f64,
    inv_r2: f64,
) -> f64 {
    h * v_ij.dot(r_ij) * inv_r2
}

/// Monaghan's artificial viscosity (Monaghan 1992), active for approaching pairs:
/// `Pi_ij = (-alpha c mu_ij + beta mu_ij^2) / rho_ij` with `mu_ij` the [`approach_rate`] when
/// negative, else 0.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ArtificialViscosity {
    /// Linear (bulk-viscosity) coefficient.
    pub alpha: f64,
    /// Quadratic (von Neumann-Richtmyer) coefficient.
    pub beta: f64,
}

impl ArtificialViscosity {
    /// `Pi_ij` for the pair's approach rate `mu_ij`, sound speed `c` and `inv_rho_ij = 1/rho_ij`,
    /// the inverse mean density of the pair.
    #[inline(always)]
    pub fn pi<T: Real>(&self, approach: T, c: f64, inv_rho_ij: T) -> T {
        // Written without a branch on the sign of `mu_ij`, which is unpredictable.
        let mu = approach.min(T::splat(0.0));
        (T::splat(-self.alpha * c) * mu + T::splat(self.beta) * mu * mu) * inv_rho_ij
    }
}

/// XSPH position correction (Monaghan 1989): `dx_i/dt = v_i + eps sum_j (m_j / rho_ij) (v_j - v_i) W_ij`;
/// this is the contribution of one neighbour, given `inv_rho_ij = 1/rho_ij`.
#[inline(always)]
pub fn xsph<const D: usize>(
    epsilon: f64,
    m_j: f64,
    inv_rho_ij: f64,
    v_ij: &Vector<D>,
    w: f64,
) -> Vector<D> {
    -v_ij * (epsilon * m_j * inv_rho_ij * w)
}

/// Linear viscous damping (Nguyen et al. 2017): `a_i += -mu v_i` with
/// `mu = xi sqrt(E / (rho h^2))`, `xi` a non-dimensional coefficient.
#[inline(always)]
pub fn viscous_damping<const D: usize>(mu: f64, v_i: &Vector<D>) -> Vector<D> {
    -v_i * mu
}

/// Pressure part of the momentum equation for water (paper eq. 6 with `sigma = -p I`):
/// the contribution `-m_j (p_j/rho_j^2 + Pi_ij) grad_i W_ij` of neighbour `j`, given
/// `mg = m_j grad_i W_ij`. The `p_i/rho_i^2` part is factored out as for [`MomentumSums`].
#[inline(always)]
pub fn pressure_momentum<const D: usize>(
    pressure_over_rho2_j: f64,
    pi_ij: f64,
    mg: &Vector<D>,
) -> Vector<D> {
    -mg * (pressure_over_rho2_j + pi_ij)
}

/// Density diffusion of delta-SPH (Molteni & Colagrossi 2009), the term `delta h c_0 lap(rho)`
/// in the form `2 delta h c_0 sum_j V_j (rho_i - rho_j - rho^H_ij) F_ij`, with
/// `grad_i W_ij = r_ij F_ij` (`F_ij = dW/dr / r`). The hydrostatic density difference
/// `rho^H_ij = rho_0 g . r_ij / c_0^2` (Fourtakas et al. 2019, linearised Tait) stops the
/// diffusion from flattening the density gradient of a fluid at rest; `hydrostatic` is that
/// difference (0 without the correction). This is the sum term, without `2 delta h c_0`.
#[inline(always)]
pub fn density_diffusion<T: Real>(vol_j: f64, rho_i: T, rho_j: f64, hydrostatic: T, f_ij: T) -> T {
    T::splat(vol_j) * (rho_i - T::splat(rho_j) - hydrostatic) * f_ij
}

/// Laminar viscosity of Morris et al. (1997), `nu lap(v)` as
/// `nu sum_j m_j (1/rho_i + 1/rho_j) v_ij F_ij r^2 / (r^2 + 0.01 h^2)`, written with
/// `m_j / rho_j = V_j` and `inv_r2` the [`regularised_inverse_square`]: this returns the summand
/// without `nu`.
#[inline(always)]
pub fn laminar_viscosity<const D: usize>(
    m_j: f64,
    inv_rho_i: f64,
    vol_j: f64,
    v_ij: &Vector<D>,
    f_ij: f64,
    r2: f64,
    inv_r2: f64,
) -> Vector<D> {
    v_ij * ((m_j * inv_rho_i + vol_j) * f_ij * r2 * inv_r2)
}
