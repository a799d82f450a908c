//! The settling stage: a scene whose initial stress is not in equilibrium (a slope, a mound, a
//! crater rim, where the stress from the local depth is only an estimate) is brought to rest
//! before its run begins. Gravity rises smoothly from zero over a ramp, the soil's motion is
//! damped viscously (`a += -mu v`, the damping term of Nguyen et al. 2017) and the rigid bodies are
//! held where they are, until the kinetic energy of the material falls below a stated fraction of
//! its potential energy above its lowest point. The damping rate is a fraction `zeta` of the
//! critical rate of the ground's fundamental compression mode, `mu = zeta pi c / H` (a layer of
//! depth `H` on a rigid base rings at `omega = pi c / (2 H)`, critical damping is `2 omega`; `c` the
//! compression wave speed), so that it means the same at every spacing; the shear mode, at about
//! half that frequency, is then about twice over-damped. The energy is first compared after ten
//! round trips of a compression wave through the ground, `20 H / c`, past the ramp. A ground that
//! starts under its weight (geostatic) takes gravity whole from the start: no ramp. The run then starts from that state
//! at t = 0: positions, density and stress as settled, velocities zero, accumulated strains zero,
//! bodies, gravity and damping as the scene gives them.

use super::{Simulation, Snapshot, StepError};
use crate::integrators::IntegratorBuffers;
use crate::math::Vector;
use crate::particles::{Kind, Particles};
use crate::rigid::{Motion, Schedule};
use nalgebra::Vector3;
use std::collections::HashMap;

/// How a scene settles.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SettlingSettings {
    /// Time over which gravity rises from zero to its full value, s (0: whole from the start,
    /// for a ground whose initial stress carries its weight already).
    pub ramp: f64,
    /// Damping while settling, as a fraction of the critical damping of the ground's
    /// fundamental compression mode.
    pub damping: f64,
    /// The settling ends once the kinetic energy is below this fraction of the reference energy.
    pub kinetic_fraction: f64,
    /// The longest the settling may take, s.
    pub max_time: f64,
}

/// How the settling went.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SettlingReport {
    /// Simulated time it took, s.
    pub duration: f64,
    /// Steps it took.
    pub steps: u64,
    /// Kinetic over reference energy at its end.
    pub residual: f64,
    /// Whether the residual fell below the fraction asked before the longest time.
    pub settled: bool,
    /// Largest displacement of a material particle from its built position, m.
    pub largest_displacement: f64,
    /// The reference energy `sum m |g| (y - y_lowest)` of the material, J (J/m in 2D).
    pub reference_energy: f64,
}

/// The smooth rise of gravity, `(1 - cos(pi t / ramp)) / 2` up to the ramp's end, then 1: no
/// jump in the load nor in its rate.
fn ramp_factor(t: f64, ramp: f64) -> f64 {
    if t >= ramp || ramp == 0.0 {
        1.0
    } else {
        0.5 * (1.0 - (std::f64::consts::PI * t / ramp).cos())
    }
}

/// `sum m |g| (y - y_lowest)` over the material: the potential energy the settling measures its
/// kinetic energy against.
fn reference_energy<const D: usize>(p: &Particles<D>, g: f64) -> f64 {
    let material = (0..p.len()).filter(|&i| p.kind[i].is_material());
    let lowest = material
        .clone()
        .map(|i| p.state.x[i][1])
        .fold(f64::INFINITY, f64::min);
    material
        .map(|i| p.mass[i] * g * (p.state.x[i][1] - lowest))
        .sum()
}

/// The height of the material, from its lowest to its highest particle, m.
fn material_height<const D: usize>(p: &Particles<D>) -> f64 {
    let (low, high) = (0..p.len())
        .filter(|&i| p.kind[i].is_material())
        .map(|i| p.state.x[i][1])
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), y| {
            (l.min(y), h.max(y))
        });
    (high - low).max(0.0)
}

impl<const D: usize> Simulation<D> {
    /// Settles the simulation as [`SettlingSettings`] asks and restarts it from the settled state
    /// at t = 0 (see the module's text). A step that fails is an error; a settling that has not
    /// reached its fraction by `max_time` is not: the report says so.
    pub fn settle(&mut self, settings: &SettlingSettings) -> Result<SettlingReport, StepError> {
        let start = self.snapshot();
        let gravity = self.physics.gravity;
        let damping = self.physics.damping;
        let sleep = self.physics.sleep.take();
        let motions: Vec<Motion<D>> = self.bodies.iter().map(|b| b.motion.clone()).collect();
        for body in &mut self.bodies {
            body.motion = Motion::Driven {
                velocity: Schedule::constant(Vector::<D>::zeros()),
                angular_velocity: Vector3::zeros(),
                free: [false; 6],
            };
        }
        let rates = std::mem::take(&mut self.damping_rates);
        let height = material_height(&self.particles) + self.physics.spacing;
        let mu = settings.damping * std::f64::consts::PI * self.wave_speed / height;
        self.damping_rates = vec![mu; self.physics.materials.len()];
        self.physics.damping = Some(settings.damping);
        let reference = reference_energy(&self.particles, gravity.norm());
        // Not before ten round trips of a compression wave through the ground after the ramp:
        // a ground that starts under its weight is at rest at t = 0 without being in balance.
        let earliest = settings.ramp + 10.0 * 2.0 * height / self.wave_speed;
        let mut residual = f64::INFINITY;
        let outcome = loop {
            self.physics.gravity = gravity * ramp_factor(self.time, settings.ramp);
            if let Err(e) = self.step() {
                break Err(e);
            }
            if self.time >= earliest {
                residual = self.particles.kinetic_energy() / reference;
                if residual < settings.kinetic_fraction || self.time >= settings.max_time {
                    break Ok(());
                }
            }
        };
        self.physics.gravity = gravity;
        self.physics.damping = damping;
        self.damping_rates = rates;
        self.physics.sleep = sleep;
        for (body, motion) in self.bodies.iter_mut().zip(motions) {
            body.motion = motion;
        }
        outcome?;
        let report = SettlingReport {
            duration: self.time,
            steps: self.steps,
            residual,
            settled: residual < settings.kinetic_fraction,
            largest_displacement: largest_displacement(&start.particles, &self.particles),
            reference_energy: reference,
        };
        let particles = settled_particles(&start.particles, self.particles.clone());
        self.restore(Snapshot {
            particles,
            neighbour_list_positions: None,
            verlet: None,
            ..start
        });
        Ok(report)
    }

    /// Starts from the material of `settled` (particles of an earlier run of the same scene, e.g.
    /// a saved settled state): each material particle takes the state of the particle of the same
    /// identity there. The material particles must be the same, one for one, in kind and material.
    pub fn start_from(&mut self, settled: &Particles<D>) -> Result<(), String> {
        let at: HashMap<u32, usize> = (0..settled.len())
            .filter(|&j| settled.kind[j].is_material())
            .map(|j| (settled.id[j], j))
            .collect();
        let p = &mut self.particles;
        let mut matched = 0;
        for i in (0..p.len()).filter(|&i| p.kind[i].is_material()) {
            let j = *at.get(&p.id[i]).ok_or_else(|| {
                format!(
                    "it lacks material particle {} of the scene (it holds {} material particles)",
                    p.id[i],
                    at.len()
                )
            })?;
            if settled.kind[j] != p.kind[i] || settled.material[j] != p.material[i] {
                return Err(format!(
                    "its particle {} is {:?} of material {}, the scene's is {:?} of material {}",
                    p.id[i], settled.kind[j], settled.material[j], p.kind[i], p.material[i]
                ));
            }
            p.state.copy_row(i, &settled.state, j);
            matched += 1;
        }
        if matched != at.len() {
            return Err(format!(
                "it holds {} material particles, the scene builds {matched}",
                at.len()
            ));
        }
        self.neighbours.invalidate();
        self.buffers = IntegratorBuffers::new(p.len(), &p.state, self.physics.integrator);
        Ok(())
    }
}

/// The largest distance a material particle of `now` has moved from where it is in `start`.
fn largest_displacement<const D: usize>(start: &Particles<D>, now: &Particles<D>) -> f64 {
    let at: HashMap<u32, usize> = (0..start.len()).map(|i| (start.id[i], i)).collect();
    (0..now.len())
        .filter(|&i| now.kind[i].is_material())
        .filter_map(|i| {
            at.get(&now.id[i])
                .map(|&j| (now.state.x[i] - start.state.x[j]).norm())
        })
        .fold(0.0, f64::max)
}

/// The settled particles ready to start a run: the material at rest, awake, its accumulated
/// strains zero; the bodies' particles where and as fast as they were built.
fn settled_particles<const D: usize>(start: &Particles<D>, mut p: Particles<D>) -> Particles<D> {
    let at: HashMap<u32, usize> = (0..start.len()).map(|i| (start.id[i], i)).collect();
    for i in 0..p.len() {
        if p.kind[i].is_material() {
            p.state.v[i] = Vector::<D>::zeros();
            p.state.eps_eq[i] = 0.0;
            p.state.eps_p[i] = 0.0;
            p.asleep[i] = false;
            p.quiet_for[i] = 0.0;
            p.average_v[i] = Vector::<D>::zeros();
        } else if p.kind[i] == Kind::Rigid {
            let j = at[&p.id[i]];
            p.state.x[i] = start.state.x[j];
            p.state.v[i] = start.state.v[j];
        }
    }
    p
}
