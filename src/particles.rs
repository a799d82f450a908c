//! Particle storage as struct-of-arrays: one `Vec` per field, indexed by particle.
//!
//! The integrated fields live in [`State`] (so integrators can copy and combine whole states);
//! their time derivatives in [`Rates`]. Particles are periodically reordered by cell so that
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

/// The fields a time integrator advances.
#[derive(Clone, Debug, Default)]
pub struct State<const D: usize> {
    /// Position, m.
    pub x: Vec<Vector<D>>,
    /// Velocity, m/s.
    pub v: Vec<Vector<D>>,
    /// Density, kg/m^3.
    pub rho: Vec<f64>,
    /// Cauchy stress, Pa, negative in compression.
    pub sigma: Vec<Tensor>,
    /// Accumulated equivalent total (deviatoric) strain.
    pub eps_eq: Vec<f64>,
    /// Accumulated equivalent plastic strain.
    pub eps_p: Vec<f64>,
}

/// Time derivatives of the [`State`] fields.
#[derive(Clone, Debug, Default)]
pub struct Rates<const D: usize> {
    /// Position rate: velocity plus the XSPH correction.
    pub x: Vec<Vector<D>>,
    /// Acceleration.
    pub v: Vec<Vector<D>>,
    /// Density rate.
    pub rho: Vec<f64>,
    /// Stress rate.
    pub sigma: Vec<Tensor>,
    /// Equivalent strain rate.
    pub eps_eq: Vec<f64>,
    /// Equivalent plastic strain rate.
    pub eps_p: Vec<f64>,
    /// The part of `rho` that is density diffusion (already included in `rho`), which the
    /// Verlet scheme treats apart.
    pub rho_diffusion: Vec<f64>,
    /// Largest pair approach rate `|mu_ij|` of each particle, m/s, for the time step.
    pub approach: Vec<f64>,
}

impl<const D: usize> State<D> {
    /// Number of particles.
    pub fn len(&self) -> usize {
        self.x.len()
    }

    /// Whether there are no particles.
    pub fn is_empty(&self) -> bool {
        self.x.is_empty()
    }

    /// Copies `other` into `self` without reallocating (same length), the fields in parallel.
    pub fn copy_from(&mut self, other: &State<D>) {
        rayon::join(
            || {
                rayon::join(
                    || self.x.copy_from_slice(&other.x),
                    || self.v.copy_from_slice(&other.v),
                )
            },
            || {
                rayon::join(
                    || self.sigma.copy_from_slice(&other.sigma),
                    || {
                        self.rho.copy_from_slice(&other.rho);
                        self.eps_eq.copy_from_slice(&other.eps_eq);
                        self.eps_p.copy_from_slice(&other.eps_p);
                    },
                )
            },
        );
    }
}

impl<const D: usize> Rates<D> {
    /// Zeroed rates for `n` particles.
    pub fn zeros(n: usize) -> Self {
        Rates {
            x: vec![Vector::<D>::zeros(); n],
            v: vec![Vector::<D>::zeros(); n],
            rho: vec![0.0; n],
            sigma: vec![Tensor::zeros(); n],
            eps_eq: vec![0.0; n],
            eps_p: vec![0.0; n],
            rho_diffusion: vec![0.0; n],
            approach: vec![0.0; n],
        }
    }
}

/// All particles of a simulation.
#[derive(Clone, Debug, Default)]
pub struct Particles<const D: usize> {
    /// What each particle is.
    pub kind: Vec<Kind>,
    /// Identity, stable across reordering.
    pub id: Vec<u32>,
    /// Index of the particle's material (meaningless for walls).
    pub material: Vec<u16>,
    /// Reference volume `dx^D`.
    pub volume: Vec<f64>,
    /// Mass, kg (per metre of depth in 2D).
    pub mass: Vec<f64>,
    /// For a wall particle, +-1 along each axis whose domain face it lies beyond, pointing into
    /// the domain (zero for other kinds).
    pub wall_normal: Vec<Vector<D>>,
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
        self.volume.push(volume);
        self.mass.push(rho * volume);
        self.wall_normal.push(wall_normal);
        self.state.x.push(x);
        self.state.v.push(v);
        self.state.rho.push(rho);
        self.state.sigma.push(sigma);
        self.state.eps_eq.push(0.0);
        self.state.eps_p.push(0.0);
    }

    /// Reorders a state kept beside the particles (an integrator's previous state) by the same
    /// `order` as [`Particles::permute`]. A state of another length (none kept) is left alone.
    pub fn permute_state(state: &mut State<D>, order: &[u32], scratch: &mut PermuteScratch<D>) {
        if state.len() != order.len() {
            return;
        }
        let PermuteScratch {
            tensor,
            f64_b,
            f64_c,
            vector_b,
            ..
        } = scratch;
        gather_state(state, order, vector_b, tensor, f64_b, f64_c);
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
            f64,
            vector,
            tensor,
            f64_b,
            f64_c,
            vector_b,
        } = scratch;
        let s = &mut self.state;
        // Independent gathers run as parallel tasks (`join` keeps its jobs on the stack, so the
        // reordering allocates nothing).
        rayon::join(
            || {
                rayon::join(
                    || {
                        gather(&mut self.kind, order, kind);
                        gather(&mut self.id, order, u32);
                        gather(&mut self.material, order, u16);
                    },
                    || {
                        gather(&mut self.volume, order, f64);
                        gather(&mut self.mass, order, f64);
                        gather(&mut self.wall_normal, order, vector);
                    },
                )
            },
            || gather_state(s, order, vector_b, tensor, f64_b, f64_c),
        );
    }
}

/// Reusable buffers for [`Particles::permute`].
#[derive(Debug, Default)]
pub struct PermuteScratch<const D: usize> {
    kind: Vec<Kind>,
    u32: Vec<u32>,
    u16: Vec<u16>,
    f64: Vec<f64>,
    vector: Vec<Vector<D>>,
    tensor: Vec<Tensor>,
    f64_b: Vec<f64>,
    f64_c: Vec<f64>,
    vector_b: Vec<Vector<D>>,
}

/// `v[k] <- v[order[k]]`, through the reusable buffer `buf`.
fn gather<T: Copy + Send + Sync>(v: &mut Vec<T>, order: &[u32], buf: &mut Vec<T>) {
    buf.clear();
    buf.extend(order.iter().map(|&k| v[k as usize]));
    std::mem::swap(v, buf);
}

/// Gathers the fields of a state by `order`, in two parallel tasks with their own buffers.
fn gather_state<const D: usize>(
    s: &mut State<D>,
    order: &[u32],
    vectors: &mut Vec<Vector<D>>,
    tensors: &mut Vec<Tensor>,
    scalars: &mut Vec<f64>,
    scalars_b: &mut Vec<f64>,
) {
    rayon::join(
        || {
            gather(&mut s.x, order, vectors);
            gather(&mut s.v, order, vectors);
            gather(&mut s.eps_p, order, scalars_b);
        },
        || {
            gather(&mut s.sigma, order, tensors);
            gather(&mut s.rho, order, scalars);
            gather(&mut s.eps_eq, order, scalars);
        },
    );
}
