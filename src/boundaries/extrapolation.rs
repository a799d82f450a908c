//! Wall values extrapolated from the material (Adami et al. 2012, eqs. 22-28, extended to the
//! full stress tensor for soil as in Bui & Nguyen 2021 and Feng et al. 2021).
//!
//! For a wall particle `w` with material neighbours `f` (a particle of a rigid body likewise,
//! no-slip or Coulomb-frictional, with the body's velocity at the particle as `v_wall` and its
//! acceleration as `a_w`):
//! - Shepard average of the velocity, `v~_w = sum_f v_f W_wf / sum_f W_wf`; no-slip mirrors it,
//!   `v_w = 2 v_wall - v~_w`; free-slip mirrors only its components along the wall normal(s)
//!   (one axis on a face, two or three at an edge or corner of the box). Each face has its own
//!   condition ([`FaceConditions`]); where a no-slip face meets a free-slip one the velocity is
//!   the no-slip face's and the stress is mirrored across the free-slip face.
//! - Stress: each neighbour's stress carried to the wall particle along a gradient,
//!   `sigma_w = sum_f (sigma_f + dsigma_f) W_wf / sum_f W_wf`. With
//!   [`WallExtrapolation::BodyForce`] (Adami's) the gradient is that of equilibrium at rest,
//!   `div sigma + rho (g - a_w) = 0` taken isotropic, `dsigma_f = -rho_f (g - a_w) . (x_w - x_f) I`,
//!   so the hydrostatic gradient carries on into the wall without a kink, and a field of another
//!   gradient (the lateral stress of a geostatic field, a shear band) does not. With
//!   [`WallExtrapolation::Linear`] it is the neighbour's own fitted gradient,
//!   `dsigma_f = grad sigma_f . (x_w - x_f)` ([`super::stress_gradient`]), and every linear field
//!   is reproduced at a plane wall, in a corner and on a curved body; a neighbour with no fitted
//!   gradient (a filament) takes Adami's. At a free-slip wall the
//!   stress is also mirrored across the wall plane (shear components `sigma_nt` change sign), so the
//!   wall transmits no shear traction.
//! - A body surface with a Coulomb friction coefficient `mu = tan(delta)` (a smooth rim, say)
//!   holds no more than `mu` times its normal pressure: with `n` the surface normal into the
//!   material (the direction to the particle's kernel-weighted material centroid), the traction
//!   `t = sigma_w n` splits into a normal part `t_n n` and a shear `tau`; where
//!   `|tau| > mu max(-t_n, 0)`, with `dtau` the excess along `tau`, the wall stress becomes
//!   `sigma_w - 2 (n dtau^T + dtau n^T)`: the pair terms of the momentum equation carry the mean
//!   of the material's stress and the wall's, and that mean then holds the limit. The surface
//!   slips: the velocity is mirrored as at a free-slip wall, only its normal part relative to the
//!   body. Where the limit holds, the surface sticks (no-slip). A particle whose material lies
//!   all around it (a body thinner than the kernel) has no normal to speak of and stays no-slip;
//!   water's stress, isotropic, never reaches the limit, so water always sees a no-slip body.
//! - Density: for a wall among water, the density the equation of state gives for the
//!   extrapolated pressure (Adami et al. 2012, eq. 28), so that the wall pushes back with exactly
//!   that pressure; the wall pressure is not allowed below zero, since a wall cannot pull on
//!   water; otherwise the Shepard average of the material density (rest density without
//!   neighbours).

use super::stress_gradient::{StressGradients, change_along};
use super::{FaceConditions, WallExtrapolation, WallRule};
use crate::kernel::Kernel;
use crate::materials::Water;
use crate::materials::invariants::mean_pressure;
use crate::math::{Tensor, Vector, from_3d, to_3d};
use crate::neighbour::NeighbourList;
use crate::particles::{Kind, Particles};
use nalgebra::Vector3;
use rayon::prelude::*;

/// The values a wall particle takes for one force evaluation.
#[derive(Clone, Copy, Debug)]
pub struct WallValues<const D: usize> {
    /// Velocity.
    pub v: Vector<D>,
    /// Stress.
    pub sigma: Tensor,
    /// Density.
    pub rho: f64,
}

/// The boundary particles' values of the last extrapolation, kept between evaluations. A wall
/// particle (one that does not move) whose material neighbours all slept at that extrapolation
/// and still sleep has the same inputs as then ([`crate::simulation::sleep`]: a sleeping
/// particle's fields do not change), so it keeps its values instead of computing them again:
/// the same bits, at a cost that follows the material that is awake.
///
/// Which walls lie among sleeping material is found by reading each wall's row of the
/// neighbour list, and kept for the evaluations that follow on the same list until
/// [`WallBuffer::forget_sleepers`] (the sleep flags changed): the evaluations of one step read
/// the rows once.
#[derive(Clone, Debug, Default)]
pub struct WallBuffer<const D: usize> {
    values: Vec<WallValues<D>>,
    /// Whether the entry's values came from material that all slept.
    settled: Vec<bool>,
    /// Whether every listed material neighbour of the wall sleeps.
    among_sleepers: Vec<bool>,
    /// The build of the neighbour list `among_sleepers` was read from, while the sleep flags
    /// are those it was read with.
    sleepers_read_on: Option<u64>,
}

impl<const D: usize> WallBuffer<D> {
    /// Forgets which values may be kept (the boundary particles were renumbered).
    pub fn invalidate(&mut self) {
        self.settled.fill(false);
        self.forget_sleepers();
    }

    /// Forgets which walls lie among sleeping material: to be called whenever a sleep flag
    /// may have changed (the sleep pass, a restored state).
    pub fn forget_sleepers(&mut self) {
        self.sleepers_read_on = None;
    }
}

/// What the extrapolation needs to know about the walls and the body force.
#[derive(Clone, Copy, Debug)]
pub struct WallSetting<const D: usize> {
    /// Tangential condition of each face.
    pub conditions: FaceConditions,
    /// Body force per unit mass.
    pub gravity: Vector<D>,
    /// Density of a wall particle with no material neighbour.
    pub rest_density: f64,
    /// The water whose equation of state gives the density of walls that mostly see water.
    pub water: Option<Water>,
    /// How the stress is carried from the material to the wall.
    pub extrapolation: WallExtrapolation,
}

/// How a boundary particle moves: a particle of a rigid body has the body's velocity and
/// acceleration at its position and is no-slip, or Coulomb-frictional where the body's surface
/// has a friction coefficient; a wall particle is static.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BoundaryMotion<const D: usize> {
    /// Velocity of the boundary at the particle, m/s.
    pub velocity: Vector<D>,
    /// Acceleration of the boundary, m/s^2.
    pub acceleration: Vector<D>,
    /// Coulomb friction coefficient `tan(delta)` of the surface; `None`: no-slip.
    pub friction: Option<f64>,
}

/// The Coulomb limit on a body's surface (see the module's notes): `sigma` cut to at most `mu`
/// times its normal pressure in shear on the plane of unit normal `n`; whether it was cut.
fn coulomb_limit(sigma: &mut Tensor, n: &Vector3<f64>, mu: f64) -> bool {
    let t = *sigma * n;
    let t_n = n.dot(&t);
    let tau = t - n * t_n;
    let (magnitude, limit) = (tau.norm(), mu * (-t_n).max(0.0));
    if magnitude <= limit {
        return false;
    }
    // The pair terms of the momentum equation carry the mean of the material's and this
    // stress: the excess is taken off twice here, so that the mean holds the limit.
    let excess = tau * (2.0 * (1.0 - limit / magnitude));
    *sigma -= n * excess.transpose() + excess * n.transpose();
    true
}

/// The velocity of a boundary particle of `rule` whose smoothed velocity is `v_smooth`, with
/// its stress mirrored across its free-slip faces: the shear stresses that couple a mirrored
/// axis with another change sign, and so does a mirrored velocity component where no face is
/// no-slip; on a no-slip face `v_w = 2 v_wall - v~_w`.
#[inline(always)]
fn mirror<const D: usize>(
    rule: &WallRule,
    sigma: &mut Tensor,
    v_smooth: &Vector<D>,
    v_wall: &Vector<D>,
) -> Vector<D> {
    let sign = rule.mirrored.map(|m| if m { -1.0 } else { 1.0 });
    if rule.mirrored.contains(&true) {
        for a in 0..3 {
            for b in 0..3 {
                sigma[(a, b)] *= sign[a] * sign[b];
            }
        }
    }
    if rule.no_slip {
        v_wall * 2.0 - v_smooth
    } else {
        Vector::<D>::from_fn(|a, _| v_smooth[a] * sign[a])
    }
}

/// Extrapolated values at one boundary particle `w`: a static wall (`motion` `None`,
/// `v_wall = a_wall = 0`, the conditions of its faces in `setting`) or a moving body's surface,
/// no-slip or Coulomb-frictional.
#[inline(always)]
pub fn wall_values<const D: usize>(
    w: usize,
    particles: &Particles<D>,
    neighbours: &NeighbourList<D>,
    kernel: &Kernel,
    setting: &WallSetting<D>,
    gradients: &StressGradients<D>,
    motion: Option<BoundaryMotion<D>>,
) -> WallValues<D> {
    let WallSetting {
        conditions,
        gravity,
        rest_density,
        water,
        extrapolation,
    } = *setting;
    let fitted = extrapolation == WallExtrapolation::Linear;
    let body_surface = WallRule {
        no_slip: true,
        mirrored: [false; 3],
    };
    let (rule, v_wall, a_wall, friction) = match motion {
        Some(m) => (body_surface, m.velocity, m.acceleration, m.friction),
        None => (
            conditions.at(&particles.wall_normal[w]),
            Vector::<D>::zeros(),
            Vector::<D>::zeros(),
            None,
        ),
    };
    let s = &particles.state;
    let mut sum_w = 0.0;
    let mut sum_v = Vector::<D>::zeros();
    let mut sum_sigma = Tensor::zeros();
    // Water's stress is isotropic: its pressure is summed as a scalar (one term, not nine).
    let mut sum_water_pressure = 0.0;
    let mut sum_rho = 0.0;
    let mut sum_rho_r = Vector::<D>::zeros();
    // The material's offsets, for a frictional surface's normal only.
    let frictional = friction.is_some();
    let mut sum_r = Vector::<D>::zeros();
    let mut sum_w_water = 0.0;
    // A wall's list holds only material particles.
    neighbours.for_each_neighbour(w, &s.x, |f, r_wf, r2| {
        let wk = kernel.value(r2.sqrt());
        sum_w += wk;
        sum_v += s.v[f] * wk;
        // The neighbour's stress carried to the wall along its fitted gradient, or (below, in
        // one term for all such neighbours) along the equilibrium gradient.
        let fitted_change = fitted
            .then(|| gradients.at(f))
            .flatten()
            .map(|g| change_along(g, &r_wf));
        if particles.kind[f] == Kind::Water {
            let change = fitted_change.map_or(0.0, |c| c[(0, 0)]);
            sum_water_pressure -= (s.sigma[f][(0, 0)] + change) * wk;
            sum_w_water += wk;
        } else {
            sum_sigma += (s.sigma[f] + fitted_change.unwrap_or_else(Tensor::zeros)) * wk;
        }
        sum_rho += s.rho[f] * wk;
        if fitted_change.is_none() {
            sum_rho_r += r_wf * (s.rho[f] * wk);
        }
        if frictional {
            sum_r += r_wf * wk;
        }
    });
    if sum_w <= 0.0 {
        return WallValues {
            v: v_wall,
            sigma: Tensor::zeros(),
            rho: rest_density,
        };
    }
    let inv = 1.0 / sum_w;
    let v_smooth = sum_v * inv;
    let body = (gravity - a_wall).dot(&sum_rho_r);
    let mut sigma = (sum_sigma - Tensor::identity() * (body + sum_water_pressure)) * inv;
    // A frictional surface that slips: the normal into the material, opposite to the material's
    // offsets `x_w - x_f`.
    let slipping = friction.and_then(|mu| {
        let offset = to_3d(&(-sum_r));
        let n = offset.try_normalize(0.1 * kernel.smoothing_length() * sum_w)?;
        coulomb_limit(&mut sigma, &n, mu).then(|| from_3d(&n))
    });
    let v = match slipping {
        Some(n) => {
            let u = v_smooth - v_wall;
            v_wall + u - n * (2.0 * u.dot(&n))
        }
        None => mirror(&rule, &mut sigma, &v_smooth, &v_wall),
    };
    let rho = match water {
        Some(water) if sum_w_water > 0.5 * sum_w => {
            // A wall cannot pull on water: tension extrapolated from the fluid (near a free
            // surface or in a splash) would hold particles against the wall or let them through.
            let p = mean_pressure(&sigma);
            if p < 0.0 {
                sigma += Tensor::identity() * p;
            }
            water.density_at(p.max(0.0))
        }
        _ => sum_rho * inv,
    };
    WallValues { v, sigma, rho }
}

/// Computes the values of the boundary particles `walls` (indices of wall and rigid-body
/// particles, `motion(i)` the motion of a moving one) into `buffer` and writes them into the
/// particle state; their masses follow the extrapolated density. `gradients` are the
/// material's stress gradients beside the boundaries for [`WallExtrapolation::Linear`]
/// (empty for the body-force extrapolation). A wall particle among sleeping material keeps the
/// values of the last call ([`WallBuffer`]); with the linear extrapolation, whose gradients
/// reach the neighbours' neighbours, every particle is computed.
#[allow(clippy::too_many_arguments)]
pub fn extrapolate_walls<const D: usize>(
    particles: &mut Particles<D>,
    walls: &[u32],
    neighbours: &NeighbourList<D>,
    kernel: &Kernel,
    setting: &WallSetting<D>,
    gradients: &StressGradients<D>,
    buffer: &mut WallBuffer<D>,
    motion: impl Fn(&Particles<D>, usize) -> Option<BoundaryMotion<D>> + Sync,
) {
    let rest = WallValues {
        v: Vector::<D>::zeros(),
        sigma: Tensor::zeros(),
        rho: setting.rest_density,
    };
    if buffer.values.len() != walls.len() {
        buffer.values.resize(walls.len(), rest);
        buffer.settled.clear();
        buffer.settled.resize(walls.len(), false);
        buffer.among_sleepers.clear();
        buffer.among_sleepers.resize(walls.len(), false);
        buffer.sleepers_read_on = None;
    }
    let may_keep = setting.extrapolation != WallExtrapolation::Linear;
    let read_rows = buffer.sleepers_read_on != Some(neighbours.builds());
    buffer.sleepers_read_on = Some(neighbours.builds());
    // Walls with no material neighbour take the rest values: in a 3D tank most wall particles
    // are such.
    {
        let p = &*particles;
        buffer
            .values
            .par_iter_mut()
            .zip(buffer.settled.par_iter_mut())
            .zip(buffer.among_sleepers.par_iter_mut())
            .zip(walls.par_iter())
            .with_min_len(crate::parallel::NEIGHBOUR_CHUNK)
            .for_each(|(((out, settled), sleepers), &w)| {
                let w = w as usize;
                let m = motion(p, w);
                if read_rows {
                    *sleepers = may_keep
                        && m.is_none()
                        && neighbours.row(w).iter().all(|&j| p.asleep[j as usize]);
                }
                let among_sleepers = *sleepers;
                if *settled && among_sleepers {
                    return;
                }
                *settled = among_sleepers;
                *out = if neighbours.has_neighbours(w) {
                    wall_values(w, p, neighbours, kernel, setting, gradients, m)
                } else {
                    WallValues {
                        v: m.map_or(Vector::<D>::zeros(), |m| m.velocity),
                        ..rest
                    }
                };
            });
    }
    let s = &mut particles.state;
    for (b, &w) in buffer.values.iter().zip(walls) {
        let w = w as usize;
        s.v[w] = b.v;
        s.sigma[w] = b.sigma;
        s.rho[w] = b.rho;
        particles.mass[w] = b.rho * particles.volume[w];
    }
}
