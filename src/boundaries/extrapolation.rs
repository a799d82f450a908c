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
use crate::dynamics::lanes::{CLUSTERS, dot, lane_vector};
use crate::kernel::Kernel;
use crate::materials::Water;
use crate::materials::invariants::mean_pressure;
use crate::math::{Lanes, Tensor, Vector, from_3d, to_3d};
use crate::neighbour::{CLUSTER, NeighbourList};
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
/// Which walls lie among sleeping material, and which clusters of walls take the lanes, is read
/// from the neighbour list once per build of it. Between builds only the walls beside a particle
/// whose sleep flag changed read their rows again: the buffer keeps the flags it read, compares
/// them with the particles' at each extrapolation and marks the rows of the particles that
/// changed (the list is symmetric, so those rows hold every wall that lists them). Whatever sets
/// the flags (the sleep pass, a restored state, a user), the walls follow.
#[derive(Clone, Debug, Default)]
pub struct WallBuffer<const D: usize> {
    entries: Vec<WallEntry<D>>,
    /// The build of the neighbour list the entries' rows were read from.
    read_on: Option<u64>,
    /// The sleep flags `among_sleepers` was read with, one per particle.
    flags_read: Vec<bool>,
    /// Per particle: a boundary particle whose row holds a particle whose sleep flag changed
    /// since its row was read.
    stale: Vec<bool>,
    /// The particles whose sleep flag changed since the last extrapolation.
    changed: Vec<u32>,
}

/// One boundary particle's entry in the [`WallBuffer`].
#[derive(Clone, Copy, Debug)]
struct WallEntry<const D: usize> {
    /// The boundary particle.
    w: u32,
    /// Its values of the last extrapolation.
    values: WallValues<D>,
    /// Whether these values came from material that all slept.
    settled: bool,
    /// Whether every listed material neighbour of the wall sleeps.
    among_sleepers: bool,
    /// Whether the wall's cluster takes the lanes ([`LANE_PAIR_COST`]); read once per build
    /// of the list.
    in_lanes: bool,
}

impl<const D: usize> WallBuffer<D> {
    /// Forgets which values may be kept (the boundary particles were renumbered).
    pub fn invalidate(&mut self) {
        self.entries.iter_mut().for_each(|e| e.settled = false);
        self.read_on = None;
    }

    /// Fits the entries to the boundary particles `walls` and returns whether every entry
    /// reads its row again (a new build of the list, new particles); else marks the walls
    /// beside changed sleep flags ([`WallBuffer::mark_changed`]). `rest` the values of a new
    /// entry.
    fn prepare(
        &mut self,
        walls: &[u32],
        p: &Particles<D>,
        neighbours: &NeighbourList<D>,
        rest: WallValues<D>,
    ) -> bool {
        if self.entries.len() != walls.len() {
            let empty = WallEntry {
                w: 0,
                values: rest,
                settled: false,
                among_sleepers: false,
                in_lanes: false,
            };
            self.entries.clear();
            self.entries.resize(walls.len(), empty);
            self.read_on = None;
        }
        self.entries
            .par_iter_mut()
            .zip(walls.par_iter())
            .with_min_len(crate::parallel::STREAM_CHUNK)
            .for_each(|(e, &w)| e.w = w);
        let read_all = self.read_on != Some(neighbours.builds()) || self.stale.len() != p.len();
        if read_all {
            self.read_on = Some(neighbours.builds());
            self.flags_read.clone_from(&p.asleep);
            self.stale.clear();
            self.stale.resize(p.len(), false);
            self.changed.clear();
        } else {
            self.mark_changed(&p.asleep, neighbours);
        }
        read_all
    }

    /// Marks the boundary particles beside a particle whose sleep flag differs from the one
    /// their rows were read with, to be read again; `asleep` the particles' flags.
    fn mark_changed(&mut self, asleep: &[bool], neighbours: &NeighbourList<D>) {
        self.changed.clear();
        if asleep == self.flags_read.as_slice() {
            return;
        }
        const BLOCK: usize = 256;
        for (b, (now, then)) in asleep
            .chunks(BLOCK)
            .zip(self.flags_read.chunks_mut(BLOCK))
            .enumerate()
        {
            if now == then {
                continue;
            }
            for (k, (a, read)) in now.iter().zip(then.iter_mut()).enumerate() {
                if a != read {
                    *read = *a;
                    self.changed.push((b * BLOCK + k) as u32);
                }
            }
        }
        for &j in &self.changed {
            for &w in neighbours.row(j as usize) {
                self.stale[w as usize] = true;
            }
        }
    }

    /// Clears the marks of [`WallBuffer::mark_changed`] once the marked rows are read.
    fn clear_marks(&mut self, neighbours: &NeighbourList<D>) {
        for &j in &self.changed {
            for &w in neighbours.row(j as usize) {
                self.stale[w as usize] = false;
            }
        }
        self.changed.clear();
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

/// The kernel-weighted sums over a boundary particle's material neighbours `f` that its values
/// are made of (see the module's notes).
#[derive(Clone, Copy, Debug)]
struct MaterialSums<const D: usize> {
    /// `sum_f W_wf`.
    w: f64,
    /// `sum_f v_f W_wf`.
    v: Vector<D>,
    /// `sum_f (sigma_f + dsigma_f) W_wf` over the soil, with the fitted changes only.
    sigma: Tensor,
    /// `sum_f (p_f - dsigma_f,xx) W_wf` over the water (its stress is isotropic: one term, not
    /// nine), with the fitted changes only.
    water_pressure: f64,
    /// `sum_f W_wf` over the water.
    w_water: f64,
    /// `sum_f rho_f W_wf`.
    rho: f64,
    /// `sum_f rho_f (x_w - x_f) W_wf` over the neighbours carried along the equilibrium
    /// gradient.
    rho_r: Vector<D>,
    /// `sum_f (x_w - x_f) W_wf`, for a frictional surface's normal only.
    r: Vector<D>,
}

/// The [`MaterialSums`] of boundary particle `w` over its own row, each neighbour's stress
/// carried along its fitted gradient where `fitted` (and it has one).
#[inline(always)]
fn row_sums<const D: usize>(
    w: usize,
    particles: &Particles<D>,
    neighbours: &NeighbourList<D>,
    kernel: &Kernel,
    gradients: Option<&StressGradients<D>>,
    frictional: bool,
) -> MaterialSums<D> {
    let s = &particles.state;
    let mut sums = MaterialSums {
        w: 0.0,
        v: Vector::<D>::zeros(),
        sigma: Tensor::zeros(),
        water_pressure: 0.0,
        w_water: 0.0,
        rho: 0.0,
        rho_r: Vector::<D>::zeros(),
        r: Vector::<D>::zeros(),
    };
    // A wall's list holds only material particles.
    neighbours.for_each_neighbour(w, &s.x, |f, r_wf, r2| {
        let wk = kernel.value(r2.sqrt());
        sums.w += wk;
        sums.v += s.v[f] * wk;
        // The neighbour's stress carried to the wall along its fitted gradient, or (in
        // `values_from`, in one term for all such neighbours) along the equilibrium gradient.
        let fitted_change = gradients
            .and_then(|g| g.at(f))
            .map(|g| change_along(g, &r_wf));
        if particles.kind[f] == Kind::Water {
            let change = fitted_change.map_or(0.0, |c| c[(0, 0)]);
            sums.water_pressure -= (s.sigma[f][(0, 0)] + change) * wk;
            sums.w_water += wk;
        } else {
            sums.sigma += (s.sigma[f] + fitted_change.unwrap_or_else(Tensor::zeros)) * wk;
        }
        sums.rho += s.rho[f] * wk;
        if fitted_change.is_none() {
            sums.rho_r += r_wf * (s.rho[f] * wk);
        }
        if frictional {
            sums.r += r_wf * wk;
        }
    });
    sums
}

/// The [`MaterialSums`] of the static walls among the [`CLUSTER`] particles
/// `first..first + CLUSTER`, one particle per lane of [`Lanes`], over the material of `union`,
/// the union of their rows (ascending), each stress carried along the equilibrium gradient
/// ([`WallExtrapolation::BodyForce`]); the lanes of the cluster's other particles mean nothing.
/// Each wall's lane is rounded as [`row_sums`] rounds it; a neighbour beyond its support has a
/// zero kernel and adds zeros.
#[inline(always)]
fn cluster_sums<const D: usize>(
    first: usize,
    union: &[u32],
    particles: &Particles<D>,
    kernel: &Kernel,
) -> [MaterialSums<D>; CLUSTER] {
    let s = &particles.state;
    let x_w: [Lanes; D] =
        std::array::from_fn(|a| Lanes::new(std::array::from_fn(|l| s.x[first + l][a])));
    let zero = Lanes::splat(0.0);
    let (mut w, mut water_pressure, mut w_water, mut rho) = (zero, zero, zero, zero);
    let (mut v, mut rho_r) = ([zero; D], [zero; D]);
    let mut sigma = [zero; 9];
    for &f in union {
        let f = f as usize;
        // The union of a cluster of walls and material holds walls too: not the walls'
        // neighbours.
        if !particles.kind[f].is_material() {
            continue;
        }
        let r_wf: [Lanes; D] = std::array::from_fn(|a| x_w[a] - Lanes::splat(s.x[f][a]));
        let wk = kernel.value_of(dot(&r_wf, &r_wf).sqrt());
        w += wk;
        for (sum, v_f) in v.iter_mut().zip(s.v[f].iter()) {
            *sum += Lanes::splat(*v_f) * wk;
        }
        // As in `row_sums`, with no fitted change: `sigma_f + 0`.
        if particles.kind[f] == Kind::Water {
            water_pressure -= Lanes::splat(s.sigma[f][(0, 0)] + 0.0) * wk;
            w_water += wk;
        } else {
            for (k, sum) in sigma.iter_mut().enumerate() {
                *sum += Lanes::splat(s.sigma[f][k] + 0.0) * wk;
            }
        }
        let rho_wk = Lanes::splat(s.rho[f]) * wk;
        rho += rho_wk;
        for (sum, r) in rho_r.iter_mut().zip(&r_wf) {
            *sum += *r * rho_wk;
        }
    }
    std::array::from_fn(|l| MaterialSums {
        w: w.as_array()[l],
        v: lane_vector(&v, l),
        sigma: Tensor::from_fn(|a, b| sigma[a + 3 * b].as_array()[l]),
        water_pressure: water_pressure.as_array()[l],
        w_water: w_water.as_array()[l],
        rho: rho.as_array()[l],
        rho_r: lane_vector(&rho_r, l),
        r: Vector::<D>::zeros(),
    })
}

/// The values of a boundary particle of `rule`, moving at `v_wall` with acceleration `a_wall`
/// (a frictional body surface of coefficient `friction`), from the [`MaterialSums`] of its
/// neighbours.
#[inline(always)]
fn values_from<const D: usize>(
    sums: &MaterialSums<D>,
    rule: &WallRule,
    (v_wall, a_wall): (Vector<D>, Vector<D>),
    friction: Option<f64>,
    setting: &WallSetting<D>,
    kernel: &Kernel,
) -> WallValues<D> {
    if sums.w <= 0.0 {
        return WallValues {
            v: v_wall,
            sigma: Tensor::zeros(),
            rho: setting.rest_density,
        };
    }
    let inv = 1.0 / sums.w;
    let v_smooth = sums.v * inv;
    let body = (setting.gravity - a_wall).dot(&sums.rho_r);
    let mut sigma = (sums.sigma - Tensor::identity() * (body + sums.water_pressure)) * inv;
    // A frictional surface that slips: the normal into the material, opposite to the material's
    // offsets `x_w - x_f`.
    let slipping = friction.and_then(|mu| {
        let offset = to_3d(&(-sums.r));
        let n = offset.try_normalize(0.1 * kernel.smoothing_length() * sums.w)?;
        coulomb_limit(&mut sigma, &n, mu).then(|| from_3d(&n))
    });
    let v = match slipping {
        Some(n) => {
            let u = v_smooth - v_wall;
            v_wall + u - n * (2.0 * u.dot(&n))
        }
        None => mirror(rule, &mut sigma, &v_smooth, &v_wall),
    };
    let rho = match setting.water {
        Some(water) if sums.w_water > 0.5 * sums.w => {
            // A wall cannot pull on water: tension extrapolated from the fluid (near a free
            // surface or in a splash) would hold particles against the wall or let them through.
            let p = mean_pressure(&sigma);
            if p < 0.0 {
                sigma += Tensor::identity() * p;
            }
            water.density_at(p.max(0.0))
        }
        _ => sums.rho * inv,
    };
    WallValues { v, sigma, rho }
}

/// The rule of the static wall particle `w`: the conditions of the faces it lies on.
#[inline(always)]
fn static_wall_rule<const D: usize>(
    w: usize,
    particles: &Particles<D>,
    setting: &WallSetting<D>,
) -> WallRule {
    setting.conditions.at(&particles.wall_normal[w])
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
    let body_surface = WallRule {
        no_slip: true,
        mirrored: [false; 3],
    };
    let (rule, v_wall, a_wall, friction) = match motion {
        Some(m) => (body_surface, m.velocity, m.acceleration, m.friction),
        None => (
            static_wall_rule(w, particles, setting),
            Vector::<D>::zeros(),
            Vector::<D>::zeros(),
            None,
        ),
    };
    let fitted = (setting.extrapolation == WallExtrapolation::Linear).then_some(gradients);
    let sums = row_sums(w, particles, neighbours, kernel, fitted, friction.is_some());
    values_from(&sums, &rule, (v_wall, a_wall), friction, setting, kernel)
}

/// Reads from the list what the entries of one cluster's boundary particles keep between its
/// builds: whether the cluster takes the lanes (with `lanes`, at a new build), and whether each
/// wall for which `read(w)` holds lies among sleeping material.
fn read_rows<const D: usize>(
    group: &mut [WallEntry<D>],
    lanes: bool,
    read: impl Fn(usize) -> bool,
    p: &Particles<D>,
    neighbours: &NeighbourList<D>,
    body_force: bool,
    motion: &impl Fn(&Particles<D>, usize) -> Option<BoundaryMotion<D>>,
) {
    let first = group[0].w as usize / CLUSTER * CLUSTER;
    if lanes {
        let in_lanes = CLUSTERS
            && body_force
            && group.iter().all(|e| motion(p, e.w as usize).is_none())
            && neighbours
                .cluster_row(first / CLUSTER)
                .is_some_and(|union| {
                    let pairs: usize = group
                        .iter()
                        .map(|e| neighbours.row(e.w as usize).len())
                        .sum();
                    let material = union
                        .iter()
                        .filter(|&&f| p.kind[f as usize].is_material())
                        .count();
                    material as f64 * LANE_PAIR_COST <= pairs as f64
                });
        group.iter_mut().for_each(|e| e.in_lanes = in_lanes);
    }
    for e in group.iter_mut() {
        let w = e.w as usize;
        if read(w) {
            e.among_sleepers = body_force
                && motion(p, w).is_none()
                && neighbours.row(w).iter().all(|&j| p.asleep[j as usize]);
        }
    }
}

/// The cost of a neighbour in lanes against a pair of one row, for the choice between the two:
/// the static walls of a cluster take the lanes where the material of the union of the
/// cluster's rows, times this, is at most the pairs of their own rows. Timed on the 3D column
/// (34k particles, 26k of them walls, in motion): 1.0, 1.5 and 2.5 give about the same time,
/// 4 more; at 1.5 the extrapolation takes about 0.75 of the time of the rows alone.
pub(crate) const LANE_PAIR_COST: f64 = 1.5;

/// Computes the values of the boundary particles `walls` (indices of wall and rigid-body
/// particles, ascending; `motion(i)` the motion of a moving one) into `buffer` and writes them
/// into the particle state; their masses follow the extrapolated density. `gradients` are the
/// material's stress gradients beside the boundaries for [`WallExtrapolation::Linear`] (empty
/// for the body-force extrapolation). A wall particle among sleeping material keeps the values
/// of the last call ([`WallBuffer`]); with the linear extrapolation, whose gradients reach the
/// neighbours' neighbours, every particle is computed. With the body-force extrapolation a
/// cluster of [`CLUSTER`] static walls whose union of rows the list keeps is computed in lanes
/// ([`CLUSTERS`]), to the same bits.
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
    let body_force = setting.extrapolation == WallExtrapolation::BodyForce;
    let read_all = buffer.prepare(walls, particles, neighbours, rest);
    let p = &*particles;
    // Walls with no material neighbour take the rest values: in a 3D tank most wall particles
    // are such.
    let from_own_row = |w: usize, m: Option<BoundaryMotion<D>>| {
        if neighbours.has_neighbours(w) {
            wall_values(w, p, neighbours, kernel, setting, gradients, m)
        } else {
            WallValues {
                v: m.map_or(Vector::<D>::zeros(), |m| m.velocity),
                ..rest
            }
        }
    };
    let stale = &buffer.stale;
    // The boundary particles of one cluster of the particle order at a time.
    buffer
        .entries
        .par_chunk_by_mut(|a, b| a.w as usize / CLUSTER == b.w as usize / CLUSTER)
        .for_each(|group| {
            let first = group[0].w as usize / CLUSTER * CLUSTER;
            let read = |w: usize| read_all || stale[w];
            read_rows(group, read_all, read, p, neighbours, body_force, &motion);
            let due = |e: &WallEntry<D>| !(e.settled && e.among_sleepers);
            if !group.iter().any(due) {
                return;
            }
            let together = group[0]
                .in_lanes
                .then(|| neighbours.cluster_row(first / CLUSTER))
                .flatten()
                .map(|union| cluster_sums(first, union, p, kernel));
            for e in group.iter_mut().filter(|e| due(e)) {
                e.settled = e.among_sleepers;
                let w = e.w as usize;
                e.values = match &together {
                    Some(sums) => {
                        let sums = &sums[w - first];
                        let rule = static_wall_rule(w, p, setting);
                        let still = (Vector::<D>::zeros(), Vector::<D>::zeros());
                        values_from(sums, &rule, still, None, setting, kernel)
                    }
                    None => from_own_row(w, motion(p, w)),
                };
            }
        });
    buffer.clear_marks(neighbours);
    let s = &mut particles.state;
    for e in &buffer.entries {
        let w = e.w as usize;
        s.v[w] = e.values.v;
        s.sigma[w] = e.values.sigma;
        s.rho[w] = e.values.rho;
        particles.mass[w] = e.values.rho * particles.volume[w];
    }
}
