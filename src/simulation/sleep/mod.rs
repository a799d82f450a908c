//! Soil that sleeps: a material particle that has been at rest for a while, far from anything
//! that moves, stops being integrated. It keeps its fields (position, velocity, density, stress,
//! strains), and its neighbours that are awake see it with those values; its rates are not
//! evaluated and the integrator leaves it as it is. Activity follows the motion, with no box to
//! size: a particle wakes as soon as something that moves comes within the wake margin of it.
//!
//! At the start of each step ([`Pass::Sleep`](super::Pass::Sleep)):
//! 1. a particle is *moving* if it is an awake material particle at `|v| >= speed`, or a
//!    particle of a body whose particles may move at `speed` or faster in the coming step (its
//!    current or its commanded velocities, [`RigidBody::speed_bound`]); walls do not move;
//! 2. the set of moving particles is grown `margin` times by one kernel support (the neighbours
//!    closer than the support radius; the list's skin does not count, so that the device, which
//!    searches its cells at the support, grows the same set): what lies within the margin of a
//!    moving particle;
//! 3. a material particle inside that set is awake and its settling time restarts from zero;
//!    outside it the settling time grows by the last step, and the particle sleeps once it
//!    reaches `settle_time`.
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

use crate::neighbour::NeighbourList;
use crate::particles::{Kind, Particles};
use crate::rigid::RigidBody;
use rayon::prelude::*;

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
}

impl SleepSettings {
    /// The defaults: at rest below 0.3 mm/s for 20 ms, a margin of two kernel supports.
    pub const DEFAULT: SleepSettings = SleepSettings {
        speed: 3e-4,
        settle_time: 0.02,
        margin: 2,
    };
}

/// Work arrays of the sleep pass, kept between steps.
#[derive(Debug, Default)]
pub struct SleepBuffers {
    body_moves: Vec<bool>,
    near: Vec<bool>,
    grown: Vec<bool>,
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
    let speed2 = settings.speed * settings.speed;
    buffers.body_moves.clear();
    buffers
        .body_moves
        .extend(bodies.iter().map(|b| b.speed_bound(t) >= settings.speed));
    let body_moves = &buffers.body_moves;
    let p = &*particles;
    buffers.near.resize(n, false);
    buffers.grown.resize(n, false);
    buffers
        .near
        .par_iter_mut()
        .enumerate()
        .with_min_len(crate::parallel::STREAM_CHUNK)
        .for_each(|(i, near)| {
            *near = match p.kind[i] {
                Kind::Soil | Kind::Water => !p.asleep[i] && p.state.v[i].norm_squared() >= speed2,
                Kind::Rigid => body_moves[p.body[i] as usize],
                Kind::Wall => false,
            }
        });
    let support2 = support * support;
    let x = &particles.state.x;
    for _ in 0..settings.margin {
        let near = &buffers.near;
        buffers
            .grown
            .par_iter_mut()
            .enumerate()
            .with_min_len(crate::parallel::NEIGHBOUR_CHUNK)
            .for_each(|(i, grown)| {
                *grown = near[i]
                    || neighbours.row(i).iter().any(|&j| {
                        let j = j as usize;
                        near[j] && (x[i] - x[j]).norm_squared() < support2
                    });
            });
        std::mem::swap(&mut buffers.near, &mut buffers.grown);
    }
    let near = &buffers.near;
    let kinds = &particles.kind;
    (
        particles.asleep.par_iter_mut(),
        particles.quiet_for.par_iter_mut(),
    )
        .into_par_iter()
        .enumerate()
        .with_min_len(crate::parallel::STREAM_CHUNK)
        .for_each(|(i, (asleep, quiet_for))| {
            if !kinds[i].is_material() || near[i] {
                *quiet_for = 0.0;
                *asleep = false;
            } else {
                *quiet_for += dt;
                *asleep = *quiet_for >= settings.settle_time;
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
