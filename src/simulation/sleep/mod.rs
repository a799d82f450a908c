//! Soil that sleeps: a material particle that has been at rest for a while, far from anything
//! that moves, stops being integrated. It keeps its fields (position, velocity, density, stress,
//! strains), and its neighbours that are awake see it with those values; its rates are not
//! evaluated and the integrator leaves it as it is. Activity follows the motion, with no box to
//! size: a particle wakes as soon as something that moves comes within the wake margin of it.
//!
//! At the start of each step ([`Pass::Sleep`](super::Pass::Sleep)):
//! 1. each particle gets a level of motion: 2 (*waking*) for an awake material particle at
//!    `|v| >= wake_speed` and for a particle of a body whose particles may move at `speed` or
//!    faster in the coming step (its current or its commanded velocities,
//!    [`RigidBody::speed_bound`]); 1 (*moving*) for another awake material particle whose
//!    velocity is at least `speed`, that velocity averaged over the time `average` where one is
//!    set (an exponential moving average, [`Particles::average_v`], updated here with the last
//!    step); 0 for the rest (walls do not move);
//! 2. the levels are spread `margin` times by one kernel support (each particle takes the
//!    highest level of its neighbours closer than the support radius; the list's skin does not
//!    count, so that the device, which searches its cells at the support, spreads the same way):
//!    the level of what lies within the margin;
//! 3. an awake material particle at level 1 or more, a sleeping one at level 2, and any material
//!    inside the zone of a moving body where the scene keeps one ([`SleepSettings::body_zone`],
//!    [`Zone`]) is awake and its settling time restarts from zero; any other adds the last step
//!    to its settling time and sleeps once that reaches `settle_time`. The zone is kept awake,
//!    but it wakes nothing around it: only what moves spreads its level by the margin, so the
//!    zone costs its own volume and not a margin of two supports around it as well.
//!
//! With `wake_speed = speed` (the default) level 1 does not occur and a particle is awake
//! exactly when something that moves lies within the margin. A higher `wake_speed` is
//! hysteresis: material still falls asleep below `speed`, but the bed's weak waves, between the
//! two speeds, keep awake what is awake without waking what sleeps. An `average` lets soil that
//! only rings (elastic waves of zero mean) fall asleep, while soil that creeps stays awake.
//!
//! Information in SPH crosses one kernel support per evaluation of the rates, and a step makes
//! at most a few evaluations, each moving the particles a fraction of the CFL distance; with a
//! margin of two supports a disturbance reaches sleeping material only through particles that are
//! awake, which wake what lies within the margin at the next step. A steady imbalance of force
//! `a` lifts a particle above `speed` within `speed / a`, so a particle that stays below `speed`
//! for `settle_time` is in equilibrium to within `speed / settle_time`. What the threshold does
//! not see is slower: the creep of soil loaded far below `speed` (the consolidation under a
//! footing) and elastic waves weaker than `rho c speed`; both are what `check` measures.
//!
//! Sleeping changes a run by what the sleeping particles would have done below `speed`; the
//! scene's `[sleep] check` runs a window both ways and prints the difference (`runner`).

/// The sleep pass on the device (`gpu::sleep`), its three sweeps.
pub mod shaders {
    /// The `moving` sweep: the particles that move.
    pub const MOVING: &str = include_str!("shaders/moving.wgsl");
    /// The `grow` sweep: the set grown by a kernel support.
    pub const GROW: &str = include_str!("shaders/grow.wgsl");
    /// The `settle` sweep: asleep or awake, and the settling time.
    pub const SETTLE: &str = include_str!("shaders/settle.wgsl");
}

use crate::math::Vector;
use crate::neighbour::NeighbourList;
use crate::particles::{Kind, Particles};
use crate::rigid::RigidBody;
use rayon::prelude::*;
use std::sync::atomic::{AtomicU8, Ordering};

/// When material sleeps and wakes (`[sleep]` of a scene).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SleepSettings {
    /// Speed below which a particle counts as at rest, m/s.
    pub speed: f64,
    /// How long a particle and everything within the margin of it must have been at rest
    /// before it sleeps, s.
    pub settle_time: f64,
    /// The wake margin, in kernel supports.
    pub margin: u32,
    /// Speed of an awake particle at which it wakes the sleeping material within the margin,
    /// m/s (at least `speed`).
    pub wake_speed: f64,
    /// Time over which a particle's velocity is averaged before it is compared with `speed`,
    /// s; 0 compares the velocity itself.
    pub average: f64,
    /// The zone around each moving body in which material is kept awake whatever its speed, in
    /// body radii beyond the body (the radius of the sphere about its centre of mass that holds
    /// its particles); 0 keeps no zone.
    pub body_zone: f64,
}

impl SleepSettings {
    /// The defaults: at rest below 0.3 mm/s for 20 ms, a margin of two kernel supports, woken
    /// by anything at 0.3 mm/s or faster.
    pub const DEFAULT: SleepSettings = SleepSettings {
        speed: 3e-4,
        settle_time: 0.02,
        margin: 2,
        wake_speed: 3e-4,
        average: 0.0,
        body_zone: 0.0,
    };
}

/// Nothing within the margin moves (level 0).
const STILL: u8 = 0;
/// Something within the margin moves at `speed` or faster (level 1).
const MOVING: u8 = 1;
/// Something within the margin wakes sleeping material (level 2).
const WAKING: u8 = 2;

/// Work arrays of the sleep pass, kept between steps.
#[derive(Debug, Default)]
pub struct SleepBuffers {
    body_moves: Vec<bool>,
    zones: Vec<Zone>,
    level: Vec<u8>,
    spread: Vec<AtomicU8>,
}

/// The sleep pass: which material particles sleep in the step that starts at time `t`, from the
/// current velocities and those of the `bodies` (a valid neighbour list for the current
/// positions is needed, `support` its kernel's support radius), after a last step of `dt`.
pub fn update_sleep<const D: usize>(
    particles: &mut Particles<D>,
    neighbours: &NeighbourList<D>,
    support: f64,
    bodies: &[RigidBody<D>],
    settings: &SleepSettings,
    (t, dt): (f64, f64),
    buffers: &mut SleepBuffers,
) {
    let n = particles.len();
    buffers.body_moves.clear();
    buffers
        .body_moves
        .extend(bodies.iter().map(|b| b.speed_bound(t) >= settings.speed));
    buffers.level.resize(n, STILL);
    buffers.zones.clear();
    if settings.body_zone > 0.0 {
        buffers.zones.reserve(bodies.len());
        buffers.zones.extend(
            bodies
                .iter()
                .zip(&buffers.body_moves)
                .filter(|(_, moves)| **moves)
                .map(|(body, _)| Zone::around(body, settings.body_zone)),
        );
    }
    motion_levels(
        particles,
        &buffers.body_moves,
        settings,
        dt,
        &mut buffers.level,
    );
    for _ in 0..settings.margin {
        spread_levels(
            &mut buffers.level,
            &mut buffers.spread,
            &particles.state.x,
            neighbours,
            support,
        );
    }
    let (level, zones) = (&buffers.level, &buffers.zones);
    let (kinds, x) = (&particles.kind, &particles.state.x);
    (
        particles.asleep.par_iter_mut(),
        particles.quiet_for.par_iter_mut(),
    )
        .into_par_iter()
        .enumerate()
        .with_min_len(crate::parallel::STREAM_CHUNK)
        .for_each(|(i, (asleep, quiet_for))| {
            let wakes = if *asleep { WAKING } else { MOVING };
            if !kinds[i].is_material()
                || level[i] >= wakes
                || zones.iter().any(|z| z.contains(&x[i]))
            {
                *quiet_for = 0.0;
                *asleep = false;
            } else {
                *quiet_for += dt;
                *asleep = *quiet_for >= settings.settle_time;
            }
        });
}

/// The ball about a moving body's centre of mass in which material is kept awake
/// ([`SleepSettings::body_zone`]).
#[derive(Clone, Copy, Debug, Default)]
pub struct Zone {
    /// The body's centre of mass, m (0 beyond the scene's dimensions).
    pub centre: [f64; 3],
    /// The square of the ball's radius, m^2.
    pub radius2: f64,
}

impl Zone {
    /// The ball of `1 + zone` times the radius of `body` (the farthest of its particles from
    /// its centre of mass).
    pub fn around<const D: usize>(body: &RigidBody<D>, zone: f64) -> Self {
        let mut centre = [0.0; 3];
        centre[..D].copy_from_slice(body.state.position.as_slice());
        Zone {
            centre,
            radius2: (body.reach() * (1.0 + zone)).powi(2),
        }
    }

    /// Whether `x` lies inside.
    pub fn contains<const D: usize>(&self, x: &Vector<D>) -> bool {
        let r2: f64 = (0..D).map(|a| (x[a] - self.centre[a]).powi(2)).sum();
        r2 < self.radius2
    }

    /// The centre and the squared radius, as the device reads them.
    pub fn words(&self) -> [f64; 4] {
        let [x, y, z] = self.centre;
        [x, y, z, self.radius2]
    }
}

/// Step 2 of the sleep pass, once: each particle's level becomes the highest of its own and
/// those of the particles closer than `support` to it. The neighbour relation is symmetric (a
/// boundary particle lists its material neighbours, which list it), so the levels are pushed
/// from the particles above [`STILL`] into their rows rather than pulled by every particle from
/// its own: the same levels, at a cost that follows the motion and not the size of the bed.
fn spread_levels<const D: usize>(
    level: &mut [u8],
    spread: &mut Vec<AtomicU8>,
    x: &[Vector<D>],
    neighbours: &NeighbourList<D>,
    support: f64,
) {
    let support2 = support * support;
    spread.resize_with(level.len(), || AtomicU8::new(STILL));
    spread
        .par_iter_mut()
        .zip(level.par_iter())
        .with_min_len(crate::parallel::STREAM_CHUNK)
        .for_each(|(s, &l)| *s.get_mut() = l);
    let pushed: &[AtomicU8] = spread;
    level
        .par_iter()
        .enumerate()
        .with_min_len(crate::parallel::NEIGHBOUR_CHUNK)
        .filter(|(_, l)| **l > STILL)
        .for_each(|(i, &l)| {
            for &j in neighbours.row(i) {
                let j = j as usize;
                if pushed[j].load(Ordering::Relaxed) < l && (x[i] - x[j]).norm_squared() < support2
                {
                    pushed[j].fetch_max(l, Ordering::Relaxed);
                }
            }
        });
    level
        .par_iter_mut()
        .zip(spread.par_iter_mut())
        .with_min_len(crate::parallel::STREAM_CHUNK)
        .for_each(|(l, s)| *l = *s.get_mut());
}

/// Step 1 of the sleep pass: each particle's level of motion into `level`, the averaged
/// velocities updated with the last step `dt`; `body_moves` says which bodies move.
fn motion_levels<const D: usize>(
    particles: &mut Particles<D>,
    body_moves: &[bool],
    settings: &SleepSettings,
    dt: f64,
    level: &mut [u8],
) {
    let speed2 = settings.speed * settings.speed;
    let wake2 = settings.wake_speed * settings.wake_speed;
    // The weight of the last step in the moving average of the velocity.
    let weight = dt / (settings.average + dt);
    let (kinds, asleep, body, velocity) = (
        &particles.kind,
        &particles.asleep,
        &particles.body,
        &particles.state.v,
    );
    (level.par_iter_mut(), particles.average_v.par_iter_mut())
        .into_par_iter()
        .enumerate()
        .with_min_len(crate::parallel::STREAM_CHUNK)
        .for_each(|(i, (level, average_v))| {
            *level = match kinds[i] {
                Kind::Soil | Kind::Water if !asleep[i] => {
                    let v = velocity[i];
                    let v2 = v.norm_squared();
                    let rest2 = if settings.average > 0.0 {
                        *average_v += (v - *average_v) * weight;
                        average_v.norm_squared()
                    } else {
                        v2
                    };
                    if v2 >= wake2 {
                        WAKING
                    } else if rest2 >= speed2 {
                        MOVING
                    } else {
                        STILL
                    }
                }
                Kind::Rigid if body_moves[body[i] as usize] => WAKING,
                _ => STILL,
            }
        });
}

/// The share of the material particles that are awake (1 where there are none).
pub fn awake_share<const D: usize>(particles: &Particles<D>) -> f64 {
    let (mut material, mut awake) = (0usize, 0usize);
    for (kind, asleep) in particles.kind.iter().zip(&particles.asleep) {
        if kind.is_material() {
            material += 1;
            awake += usize::from(!asleep);
        }
    }
    if material == 0 {
        1.0
    } else {
        awake as f64 / material as f64
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::{Tensor, Vector};
    use crate::neighbour::CellGrid;

    const DX: f64 = 0.01;
    const SUPPORT: f64 = 0.025;

    /// A row of 20 soil particles `DX` apart, every one asleep (and settled for a second), and
    /// its neighbour list.
    fn sleeping_row() -> (Particles<2>, NeighbourList<2>) {
        let mut particles = Particles::<2>::default();
        for k in 0..20 {
            let x = Vector::<2>::new(k as f64 * DX, 0.0);
            let sigma = Tensor::identity() * -100.0;
            particles.push(
                Kind::Soil,
                0,
                x,
                Vector::zeros(),
                2000.0,
                DX * DX,
                sigma,
                Vector::zeros(),
            );
        }
        particles.asleep.fill(true);
        particles.quiet_for.fill(1.0);
        let mut grid = CellGrid::<2>::new(
            Vector::<2>::new(-0.05, -0.05),
            Vector::<2>::new(0.25, 0.05),
            SUPPORT,
        );
        let mut list = NeighbourList::<2>::new(SUPPORT, 0.0);
        list.update(&mut grid, &particles.state.x, &particles.kind)
            .unwrap();
        (particles, list)
    }

    fn settings(wake_speed: f64, average: f64) -> SleepSettings {
        SleepSettings {
            speed: 1e-3,
            settle_time: 0.01,
            margin: 1,
            wake_speed,
            average,
            body_zone: 0.0,
        }
    }

    /// The pushed spread equals the pull it replaces, each particle taking the highest level of
    /// itself and of every particle closer than the support that it may list (any pair with
    /// material in it: boundary particles list only material), found by testing every pair: a
    /// jittered block of soil above a floor of wall particles, levels set in a pattern. A radius
    /// 5% too long or short changes some levels.
    #[test]
    fn the_pushed_spread_equals_the_pull_over_every_pair() {
        let mut particles = Particles::<2>::default();
        for k in 0..24 {
            for l in 0..12 {
                let kind = if l < 2 { Kind::Wall } else { Kind::Soil };
                let jitter = |seed: usize| ((seed * 7919) % 1009) as f64 / 1009.0 - 0.5;
                let x = Vector::<2>::new(
                    (k as f64 + 0.4 * jitter(k * 12 + l)) * DX,
                    (l as f64 + 0.4 * jitter(k * 12 + l + 500)) * DX,
                );
                particles.push(
                    kind,
                    0,
                    x,
                    Vector::zeros(),
                    2000.0,
                    DX * DX,
                    Tensor::zeros(),
                    Vector::zeros(),
                );
            }
        }
        let n = particles.len();
        let mut grid = CellGrid::<2>::new(
            Vector::<2>::new(-0.05, -0.05),
            Vector::<2>::new(0.3, 0.17),
            SUPPORT,
        );
        let mut list = NeighbourList::<2>::new(SUPPORT, 0.1 * SUPPORT);
        list.update(&mut grid, &particles.state.x, &particles.kind)
            .unwrap();
        let start: Vec<u8> = (0..n)
            .map(|i| match i % 23 {
                0 => WAKING,
                5 | 17 => MOVING,
                _ => STILL,
            })
            .collect();
        let (x, kind) = (&particles.state.x, &particles.kind);
        let pulled: Vec<u8> = (0..n)
            .map(|i| {
                (0..n)
                    .filter(|&j| {
                        j == i
                            || ((kind[i].is_material() || kind[j].is_material())
                                && (x[i] - x[j]).norm() < SUPPORT)
                    })
                    .map(|j| start[j])
                    .max()
                    .unwrap()
            })
            .collect();
        let mut pushed = start.clone();
        spread_levels(&mut pushed, &mut Vec::new(), x, &list, SUPPORT);
        assert!(
            pulled.iter().filter(|&&l| l > STILL).count()
                > 3 * start.iter().filter(|&&l| l > STILL).count()
        );
        assert_eq!(pushed, pulled);
    }

    /// With a wake speed above the rest speed, an awake particle moving between the two keeps
    /// itself awake and leaves its sleeping neighbours asleep; at the wake speed it wakes those
    /// within the margin (one support: the two on its right), and nothing farther.
    #[test]
    fn a_slow_neighbour_keeps_itself_awake_and_a_fast_one_wakes_the_margin() {
        let (mut particles, list) = sleeping_row();
        let mut buffers = SleepBuffers::default();
        let settings = settings(1e-2, 0.0);
        particles.asleep[0] = false;
        particles.state.v[0] = Vector::<2>::new(5e-3, 0.0);
        let step = |p: &mut Particles<2>, b: &mut SleepBuffers| {
            update_sleep(p, &list, SUPPORT, &[], &settings, (0.0, 1e-4), b);
        };
        step(&mut particles, &mut buffers);
        assert!(
            !particles.asleep[0],
            "a particle moving above speed stays awake"
        );
        assert!(
            particles.asleep[1..].iter().all(|&a| a),
            "below the wake speed nothing wakes"
        );
        particles.state.v[0] = Vector::<2>::new(1e-2, 0.0);
        step(&mut particles, &mut buffers);
        let awake: Vec<usize> = (0..20).filter(|&i| !particles.asleep[i]).collect();
        assert_eq!(awake, vec![0, 1, 2]);
    }

    /// A particle whose velocity swings between +-3 `speed` every step (a ringing bed) never
    /// falls asleep on its velocity, and does once its velocity is averaged over ten steps.
    #[test]
    fn ringing_sleeps_once_the_velocity_is_averaged() {
        for (average, sleeps) in [(0.0, false), (1e-3, true)] {
            let (mut particles, list) = sleeping_row();
            particles.asleep.fill(false);
            particles.quiet_for.fill(0.0);
            let mut buffers = SleepBuffers::default();
            let settings = settings(1e-2, average);
            for k in 0..200 {
                let sign = if k % 2 == 0 { 1.0 } else { -1.0 };
                particles.state.v[10] = Vector::<2>::new(3e-3 * sign, 0.0);
                update_sleep(
                    &mut particles,
                    &list,
                    SUPPORT,
                    &[],
                    &settings,
                    (0.0, 1e-4),
                    &mut buffers,
                );
            }
            assert_eq!(particles.asleep[10], sleeps, "average {average}");
            assert!(particles.asleep[0], "the far end sleeps in both");
            assert!(particles.average_v[10].norm() < 1e-3 || average == 0.0);
        }
    }
}
