//! Particle storage as struct-of-arrays: one `Vec` per field, indexed by particle.
//!
//! The integrated fields live in [`State`] (so integrators can copy and combine whole states);
//! their time derivatives in [`Rates`]. Both, with the copying, reordering and checkpointing of
//! the fields, are derived from one declaration below ([`fields`]). Particles are periodically reordered by cell so that
//! neighbours are close in memory; `id` keeps each particle's identity across reorderings.

use crate::math::{Tensor, Vector};
use serde::Serialize;

/// What a particle represents.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
#[repr(u8)]
pub enum Kind {
    /// Granular soil (Drucker-Prager continuum).
    Soil = 0,
    /// Weakly compressible water.
    Water = 1,
    /// Dummy wall particle (fixed boundary).
    Wall = 2,
    /// Particle of a rigid body.
    Rigid = 3,
}

impl Kind {
    /// Lower-case name as used in output files.
    pub fn name(self) -> &'static str {
        match self {
            Kind::Soil => "soil",
            Kind::Water => "water",
            Kind::Wall => "wall",
            Kind::Rigid => "rigid",
        }
    }

    /// Whether the particle's motion is integrated from the SPH equations.
    pub fn is_material(self) -> bool {
        matches!(self, Kind::Soil | Kind::Water)
    }
}

mod fields;

pub use fields::{FieldInfo, FieldValue, FieldVisitor, FieldVisitorMut, Shape};
use fields::{gather, integrated_fields, join_all, optional, retain};

integrated_fields! {
    x: Vector<D> ["m"] "Position" columns("x", "y", "z") array("Points"),
    v: Vector<D> ["m/s"] "Velocity" columns("vx", "vy", "vz") array("velocity"),
    rho: f64 ["kg/m^3"] "Density" columns("rho"),
    sigma: Tensor ["Pa"] "Cauchy stress, negative in compression"
        columns("p", "sxx", "syy", "szz", "sxy", "sxz", "syz"),
    eps_eq: f64 ["1"] "Accumulated equivalent total (deviatoric) strain" columns("eps_eq"),
    eps_p: f64 ["1"] "Accumulated equivalent plastic strain" columns("eps_p"),
}

/// All particles of a simulation.
#[derive(Clone, Debug, Default)]
pub struct Particles<const D: usize> {
    /// What each particle is.
    pub kind: Vec<Kind>,
    /// Identity, stable across reordering.
    pub id: Vec<u32>,
    /// Index of the particle's material (0 for walls and body particles).
    pub material: Vec<u16>,
    /// Index of the rigid body a body particle belongs to (0 for other kinds).
    pub body: Vec<u16>,
    /// Reference volume `dx^D`.
    pub volume: Vec<f64>,
    /// Mass, kg (per metre of depth in 2D).
    pub mass: Vec<f64>,
    /// For a wall particle, +-1 along each axis whose domain face it lies beyond, pointing into
    /// the domain (zero for other kinds).
    pub wall_normal: Vec<Vector<D>>,
    /// Whether the particle sleeps: a material particle at rest far from anything that moves,
    /// whose fields are kept instead of integrated (see `simulation/sleep/`).
    pub asleep: Vec<bool>,
    /// How long, s, a material particle and everything within the wake margin of it have been
    /// at rest; it falls asleep once this reaches the settling time.
    pub quiet_for: Vec<f64>,
    /// A material particle's velocity averaged over the sleep pass's averaging time (an
    /// exponential moving average, m/s): what says whether it is at rest when that time is set
    /// (zero otherwise).
    pub average_v: Vec<Vector<D>>,
    /// Integrated fields.
    pub state: State<D>,
}

impl<const D: usize> Particles<D> {
    /// Number of particles.
    pub fn len(&self) -> usize {
        self.kind.len()
    }

    /// Whether there are no particles.
    pub fn is_empty(&self) -> bool {
        self.kind.is_empty()
    }

    /// Appends one particle at rest.
    #[allow(clippy::too_many_arguments)]
    pub fn push(
        &mut self,
        kind: Kind,
        material: u16,
        x: Vector<D>,
        v: Vector<D>,
        rho: f64,
        volume: f64,
        sigma: Tensor,
        wall_normal: Vector<D>,
    ) {
        self.id.push(self.kind.len() as u32);
        self.kind.push(kind);
        self.material.push(material);
        self.body.push(0);
        self.volume.push(volume);
        self.mass.push(rho * volume);
        self.wall_normal.push(wall_normal);
        self.asleep.push(false);
        self.quiet_for.push(0.0);
        self.average_v.push(Vector::<D>::zeros());
        let s = &mut self.state;
        s.push_zero();
        let last = s.len() - 1;
        (s.x[last], s.v[last], s.rho[last], s.sigma[last]) = (x, v, rho, sigma);
    }

    /// Appends one particle of rigid body `body`, at density `rho` (a boundary particle: its
    /// stress is extrapolated from the material around it at every evaluation).
    pub fn push_body_particle(
        &mut self,
        body: u16,
        x: Vector<D>,
        v: Vector<D>,
        rho: f64,
        volume: f64,
    ) {
        self.push(
            Kind::Rigid,
            0,
            x,
            v,
            rho,
            volume,
            Tensor::zeros(),
            Vector::<D>::zeros(),
        );
        *self.body.last_mut().expect("just pushed") = body;
    }

    /// What owns particle `i`: its material for a material particle, its body for a body
    /// particle (the one index the checkpoint and the device keep per particle).
    pub fn owner(&self, i: usize) -> u16 {
        match self.kind[i] {
            Kind::Rigid => self.body[i],
            _ => self.material[i],
        }
    }

    /// Sets the material and body indices from the owners of [`Particles::owner`] (the kinds
    /// set already).
    pub fn set_owners(&mut self, owners: &[u16]) {
        self.material = owners
            .iter()
            .zip(&self.kind)
            .map(|(&o, k)| if *k == Kind::Rigid { 0 } else { o })
            .collect();
        self.body = owners
            .iter()
            .zip(&self.kind)
            .map(|(&o, k)| if *k == Kind::Rigid { o } else { 0 })
            .collect();
    }

    /// Reorders a state kept beside the particles (an integrator's previous state) by the same
    /// `order` as [`Particles::permute`]. A state of another length (none kept) is left alone.
    pub fn permute_state(state: &mut State<D>, order: &[u32], scratch: &mut PermuteScratch<D>) {
        if state.len() == order.len() {
            state.gather(order, &mut scratch.state);
        }
    }

    /// Keeps the particles `i` with `keep[i]`, in order (the others are removed).
    pub fn retain(&mut self, keep: &[bool]) {
        retain(&mut self.kind, keep);
        retain(&mut self.id, keep);
        retain(&mut self.material, keep);
        retain(&mut self.body, keep);
        retain(&mut self.volume, keep);
        retain(&mut self.mass, keep);
        retain(&mut self.wall_normal, keep);
        retain(&mut self.asleep, keep);
        retain(&mut self.quiet_for, keep);
        retain(&mut self.average_v, keep);
        self.state.retain(keep);
    }

    /// Whether particle `i`'s fields are integrated: a material particle that is awake.
    #[inline(always)]
    pub fn integrated(&self, i: usize) -> bool {
        self.kind[i].is_material() && !self.asleep[i]
    }

    /// `sum m |v|^2 / 2` over the material particles, summed in a fixed order.
    pub fn kinetic_energy(&self) -> f64 {
        crate::parallel::ordered_sum(self.len(), |i| {
            if self.kind[i].is_material() {
                0.5 * self.mass[i] * self.state.v[i].norm_squared()
            } else {
                0.0
            }
        })
    }

    /// Number of particles of a kind.
    pub fn count(&self, kind: Kind) -> usize {
        self.kind.iter().filter(|&&k| k == kind).count()
    }

    /// Current index of the particle with identity `id`.
    pub fn index_of(&self, id: u32) -> Option<usize> {
        self.id.iter().position(|&i| i == id)
    }

    /// Reorders every field so that particle `order[k]` moves to slot `k`, using `scratch`
    /// buffers that keep their capacity between calls (no allocation once warmed up).
    pub fn permute(&mut self, order: &[u32], scratch: &mut PermuteScratch<D>) {
        let PermuteScratch {
            kind,
            u32,
            u16,
            u16_b,
            f64,
            f64_b,
            vector,
            vector_b,
            bool,
            f64_c,
            state,
        } = scratch;
        let s = &mut self.state;
        rayon::join(
            || {
                rayon::join(
                    || {
                        gather(&mut self.kind, order, kind);
                        gather(&mut self.id, order, u32);
                        gather(&mut self.material, order, u16);
                        gather(&mut self.body, order, u16_b);
                    },
                    || {
                        gather(&mut self.volume, order, f64);
                        gather(&mut self.mass, order, f64_b);
                        gather(&mut self.wall_normal, order, vector);
                        gather(&mut self.asleep, order, bool);
                        gather(&mut self.quiet_for, order, f64_c);
                        gather(&mut self.average_v, order, vector_b);
                    },
                )
            },
            || s.gather(order, state),
        );
    }
}

/// Reusable buffers for [`Particles::permute`].
#[derive(Debug, Default)]
pub struct PermuteScratch<const D: usize> {
    kind: Vec<Kind>,
    u32: Vec<u32>,
    u16: Vec<u16>,
    u16_b: Vec<u16>,
    f64: Vec<f64>,
    f64_b: Vec<f64>,
    vector: Vec<Vector<D>>,
    vector_b: Vec<Vector<D>>,
    bool: Vec<bool>,
    f64_c: Vec<f64>,
    state: StateScratch<D>,
}
