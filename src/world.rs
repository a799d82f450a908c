//! The library facade: a simulation that a caller (the command line, a script, a robot
//! simulator) builds from a scene and drives, as a co-simulation partner.
//!
//! - [`World::advance`] advances by exactly `dt`, in sub-steps of the stable time step, the last
//!   one shortened to land on `t + dt`;
//! - between calls the caller commands each body: its velocity and angular velocity on the
//!   prescribed degrees of freedom (held over the interval), a pose (moved there at once), or an
//!   external force and moment on the free degrees of freedom;
//! - it reads back each body's state and the force and moment of the ground on it, both at the
//!   last sub-step and averaged over the interval (the impulse divided by `dt`: what a coupled
//!   simulator must apply over the same interval), and the particle arrays, borrowed;
//! - every failure is a [`WorldError`] naming the problem; after a numerical failure the state
//!   can still be read.
//!
//! [`WorldOf`] is the facade in `D` dimensions; [`World`] erases the dimension (vectors of three
//! components, the z one unused in 2D) for callers such as the Python package. The command line's
//! time loop ([`crate::runner`]) runs on [`WorldOf::advance_to`], so there is one time loop.

use crate::gpu::step::GpuSimulation;
use crate::integrators::time_step::{LANDING_TOLERANCE, landing_step};
use crate::math::{Tensor, Vector, to_3d};
use crate::particles::Kind;
use crate::rigid::{Motion, RigidBody, Schedule};
use crate::scenes::load::validate;
use crate::scenes::{Scene, build, load_scene, parse_scene};
use crate::simulation::{Simulation, StepError};
use nalgebra::{UnitQuaternion, Vector3};
use std::path::Path;

/// Why a call on a [`World`] failed.
#[derive(Debug, thiserror::Error)]
pub enum WorldError {
    /// The scene is invalid (its message points to the key).
    #[error("invalid scene: {0}")]
    Scene(String),
    /// An argument is out of range or not finite.
    #[error("invalid argument: {0}")]
    InvalidArgument(String),
    /// No body has this name or index.
    #[error("unknown body {0}")]
    UnknownBody(String),
    /// A command on a degree of freedom that tisphi integrates, or one that the caller
    /// prescribes.
    #[error("{0}")]
    NotTheCallers(String),
    /// The simulation failed numerically; the state of the failed step can still be read.
    #[error("simulation failed at t = {time:.6} s (step {step}): {error}")]
    Simulation {
        /// Simulated time of the failure.
        time: f64,
        /// Step of the failure.
        step: u64,
        /// What happened.
        error: StepError,
    },
    /// The GPU backend cannot do what was asked.
    #[error("GPU backend: {0}")]
    Gpu(String),
}

/// A body's state and the ground's load on it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BodyReading {
    /// Centre of mass, m (z zero in 2D).
    pub position: [f64; 3],
    /// Orientation as a unit quaternion `[w, x, y, z]`.
    pub orientation: [f64; 4],
    /// Velocity of the centre of mass, m/s.
    pub velocity: [f64; 3],
    /// Angular velocity, rad/s.
    pub angular_velocity: [f64; 3],
    /// Force of the ground on the body at the last sub-step, N (per metre in 2D).
    pub force: [f64; 3],
    /// Its moment about the centre of mass, N m (per metre in 2D).
    pub moment: [f64; 3],
    /// The force averaged over the last [`World::advance`] interval (impulse / dt).
    pub mean_force: [f64; 3],
    /// The moment averaged over the last interval.
    pub mean_moment: [f64; 3],
    /// Mass, kg (per metre in 2D), as the scene built it from the body's particles.
    pub mass: f64,
    /// Inertia tensor about the centre of mass in the rest orientation, kg m^2 (per metre in
    /// 2D), row by row.
    pub inertia: [[f64; 3]; 3],
}

/// The names of the six degrees of freedom, as in scene files.
const DOF_NAMES: [&str; 6] = ["x", "y", "z", "rx", "ry", "rz"];

/// Where a world's steps run: both backends walk the passes of [`crate::simulation::STEP`]
/// ([`crate::simulation::run_step`]).
pub enum Backend<const D: usize> {
    /// On the host, on the world's simulation itself.
    Cpu,
    /// On a device, its state read back into the world's simulation when asked.
    Device(GpuSimulation<D>),
}

/// A simulation in `D` dimensions with the facade's commands and readings.
pub struct WorldOf<const D: usize> {
    sim: Simulation<D>,
    backend: Backend<D>,
    /// Per body, the mean force and moment over the last interval.
    mean: Vec<(Vector<D>, Vector3<f64>)>,
}

impl<const D: usize> WorldOf<D> {
    /// The facade over a built simulation.
    pub fn new(sim: Simulation<D>) -> WorldOf<D> {
        let zero = (Vector::<D>::zeros(), Vector3::zeros());
        let bodies = sim.bodies.len();
        WorldOf {
            sim,
            backend: Backend::Cpu,
            mean: vec![zero; bodies],
        }
    }

    /// Validates and builds the scene (of dimension `D`).
    pub fn from_scene(scene: &Scene) -> Result<WorldOf<D>, WorldError> {
        validate(scene).map_err(|e| WorldError::Scene(e.to_string()))?;
        WorldOf::from_valid(scene)
    }

    /// Builds a scene that has passed [`validate`].
    fn from_valid(scene: &Scene) -> Result<WorldOf<D>, WorldError> {
        if scene.simulation.dimension != D {
            return Err(WorldError::Scene(format!(
                "the scene is {}D, this world {D}D",
                scene.simulation.dimension
            )));
        }
        let mut sim = build::<D>(scene).simulation;
        crate::scenes::initial_state::prepare(scene, &mut sim).map_err(|e| match e {
            crate::scenes::initial_state::StartError::Settling(error) => WorldError::Simulation {
                time: sim.time,
                step: sim.steps,
                error,
            },
            other => WorldError::Scene(other.to_string()),
        })?;
        Ok(WorldOf::new(sim))
    }

    /// Moves the steps onto the device (a GPU through wgpu, in `precision`).
    pub fn use_gpu(&mut self, precision: crate::gpu::Precision) -> Result<(), WorldError> {
        let gpu = crate::gpu::Gpu::new(precision).map_err(|e| WorldError::Gpu(e.to_string()))?;
        let device =
            GpuSimulation::new(gpu, &self.sim).map_err(|e| WorldError::Gpu(e.to_string()))?;
        self.backend = Backend::Device(device);
        Ok(())
    }

    /// The backend the steps run on.
    pub fn backend(&self) -> &Backend<D> {
        &self.backend
    }

    /// The device, if the steps run on one.
    pub fn device(&self) -> Option<&GpuSimulation<D>> {
        match &self.backend {
            Backend::Cpu => None,
            Backend::Device(device) => Some(device),
        }
    }

    /// The simulation (on the device backend, as of the last read-back).
    pub fn simulation(&self) -> &Simulation<D> {
        &self.sim
    }

    /// The simulation, to change (on the device backend, changes do not reach the device).
    pub fn simulation_mut(&mut self) -> &mut Simulation<D> {
        &mut self.sim
    }

    /// Simulated time, s.
    pub fn time(&self) -> f64 {
        self.sim.time
    }

    /// The simulation, the facade given up (on the device backend, as of the last read-back).
    pub fn into_simulation(self) -> Simulation<D> {
        self.sim
    }

    /// An error for a command the device backend does not take (it would not reach the device).
    fn cpu_only(&self, what: &str) -> Result<(), WorldError> {
        match self.backend {
            Backend::Device(_) => Err(WorldError::Gpu(format!(
                "body {what} are taken on the CPU backend only"
            ))),
            Backend::Cpu => Ok(()),
        }
    }

    fn failed(&self, error: StepError) -> WorldError {
        WorldError::Simulation {
            time: self.sim.time,
            step: self.sim.steps,
            error,
        }
    }

    /// Steps towards `until`, landing on it (the step that would pass it shortened, as in
    /// [`landing_step`]), at most `max_steps` steps; on the device in batches, the state read
    /// back once at the end. Returns whether `until` is reached (`false`: `max_steps` ran out
    /// first). The interval averages are not kept (see [`WorldOf::advance`]).
    pub fn advance_to(&mut self, until: f64, max_steps: u64) -> Result<bool, WorldError> {
        match &mut self.backend {
            Backend::Cpu => {
                for _ in 0..max_steps {
                    match self.step_towards(until)? {
                        Landing::There => return Ok(true),
                        Landing::Stepped { last: true } => return Ok(true),
                        Landing::Stepped { last: false } => {}
                    }
                }
                let stable = self.sim.stable_time_step();
                Ok(landing_step(until - self.sim.time, stable, LANDING_TOLERANCE).is_none())
            }
            Backend::Device(device) => {
                let stepped = device
                    .advance_until(until, max_steps, DEVICE_BATCH)
                    .map_err(|e| StepError::Device(e.to_string()))
                    .and_then(|reached| device.download(&mut self.sim).map(|()| reached));
                stepped.map_err(|e| self.failed(e))
            }
        }
    }

    /// One step towards `target`, the last one shortened to land on it.
    fn step_towards(&mut self, target: f64) -> Result<Landing, WorldError> {
        let stable = self.sim.stable_time_step();
        let left = target - self.sim.time;
        let Some((dt, last)) = landing_step(left, stable, LANDING_TOLERANCE) else {
            return Ok(Landing::There);
        };
        if let Err(e) = self.sim.step_at_most(dt) {
            return Err(self.failed(e));
        }
        if last && self.sim.dt == left {
            self.sim.time = target;
        }
        Ok(Landing::Stepped { last })
    }

    /// Advances by exactly `dt`: steps of the stable length, the last shortened to land on
    /// `t + dt` ([`landing_step`]). The force and moment of the ground on each body are averaged
    /// over the interval. On the CPU backend only.
    pub fn advance(&mut self, dt: f64) -> Result<(), WorldError> {
        if !(dt > 0.0 && dt.is_finite()) {
            return Err(WorldError::InvalidArgument(format!(
                "advance(dt) needs a positive, finite dt, not {dt}"
            )));
        }
        if let Backend::Device(_) = self.backend {
            return Err(WorldError::Gpu(
                "advance(dt) with its interval averages runs on the CPU backend only (the GPU \
                 backend runs whole scenes: `tisphi run --backend gpu`)"
                    .into(),
            ));
        }
        let stable = self.sim.stable_time_step();
        if dt <= LANDING_TOLERANCE * stable {
            return Err(WorldError::InvalidArgument(format!(
                "advance(dt) with dt = {dt} s, below the landing tolerance of the stable step \
                 ({stable:e} s): no step would be taken"
            )));
        }
        let target = self.sim.time + dt;
        for body in &mut self.sim.bodies {
            body.take_impulse();
        }
        loop {
            let landing = self.step_towards(target)?;
            if landing != (Landing::Stepped { last: false }) {
                break;
            }
        }
        for (mean, body) in self.mean.iter_mut().zip(&mut self.sim.bodies) {
            *mean = body.take_mean_load();
        }
        Ok(())
    }

    /// The index of the body named `name`.
    pub fn body_index(&self, name: &str) -> Result<usize, WorldError> {
        self.sim
            .bodies
            .iter()
            .position(|b| b.name == name)
            .ok_or_else(|| {
                let names: Vec<&str> = self.sim.bodies.iter().map(|b| b.name.as_str()).collect();
                WorldError::UnknownBody(format!("`{name}` (the scene's bodies: {names:?})"))
            })
    }

    fn body_checked(&self, body: usize) -> Result<&RigidBody<D>, WorldError> {
        self.sim.bodies.get(body).ok_or_else(|| {
            WorldError::UnknownBody(format!(
                "index {body} (the scene has {} bodies)",
                self.sim.bodies.len()
            ))
        })
    }

    /// The state of body `body` and the ground's force and moment on it.
    pub fn body(&self, body: usize) -> Result<BodyReading, WorldError> {
        let b = self.body_checked(body)?;
        let s = &b.state;
        let xyz = |v: &Vector<D>| {
            let v = to_3d(v);
            [v[0], v[1], v[2]]
        };
        let arr = |v: &Vector3<f64>| [v[0], v[1], v[2]];
        let q = s.orientation.quaternion();
        Ok(BodyReading {
            position: xyz(&s.position),
            orientation: [q.w, q.i, q.j, q.k],
            velocity: xyz(&s.velocity),
            angular_velocity: arr(&s.angular_velocity),
            force: xyz(&s.force),
            moment: arr(&s.moment),
            mean_force: xyz(&self.mean[body].0),
            mean_moment: arr(&self.mean[body].1),
            mass: b.mass,
            inertia: std::array::from_fn(|i| std::array::from_fn(|j| b.inertia[(i, j)])),
        })
    }

    /// Commands the velocity (`D` components, m/s) and angular velocity (three components,
    /// rad/s; in 2D only z) of body `body`, held until the next command: the command replaces
    /// the body's velocity schedule by a constant velocity. `NaN` keeps a component at its
    /// current value (prescribed), or leaves it free for tisphi to integrate; a number on a free
    /// degree of freedom is an error, as is a body that follows a table of poses. On the CPU
    /// backend only.
    pub fn set_body_velocity(
        &mut self,
        body: usize,
        velocity: &[f64],
        angular_velocity: &[f64],
    ) -> Result<(), WorldError> {
        self.cpu_only("velocity commands")?;
        let b = self.body_checked(body)?;
        check_len("velocity", velocity, D)?;
        check_len("angular velocity", angular_velocity, 3)?;
        let Motion::Driven {
            free,
            angular_velocity: omega,
            ..
        } = &b.motion
        else {
            return Err(WorldError::NotTheCallers(format!(
                "body `{}` follows a table of poses; it takes no velocity command",
                b.name
            )));
        };
        let commanded = |k: usize| {
            if k < 3 {
                velocity.get(k).copied().unwrap_or(f64::NAN)
            } else {
                angular_velocity[k - 3]
            }
        };
        for k in 0..6 {
            let value = commanded(k);
            let exists = if k < 3 { k < D } else { D == 3 || k == 5 };
            if value.is_infinite() {
                return Err(WorldError::InvalidArgument(format!(
                    "the {} velocity of body `{}` is {value}",
                    DOF_NAMES[k], b.name
                )));
            }
            if value.is_nan() {
                continue;
            }
            if !exists && value != 0.0 {
                return Err(WorldError::InvalidArgument(format!(
                    "a {D}D body has no {} degree of freedom (body `{}`, {value})",
                    DOF_NAMES[k], b.name
                )));
            }
            if exists && free[k] {
                return Err(WorldError::NotTheCallers(format!(
                    "the {} degree of freedom of body `{}` is free (tisphi integrates it): \
                     command it with a force, or give NaN",
                    DOF_NAMES[k], b.name
                )));
            }
        }
        let mut v = b.state.velocity;
        for (a, value) in v.iter_mut().enumerate() {
            if !velocity[a].is_nan() {
                *value = velocity[a];
            }
        }
        let mut w = *omega;
        for (k, value) in w.iter_mut().enumerate() {
            let exists = D == 3 || k == 2;
            if exists && !angular_velocity[k].is_nan() {
                *value = angular_velocity[k];
            }
        }
        let free = *free;
        let b = &mut self.sim.bodies[body];
        b.motion = Motion::Driven {
            velocity: Schedule::constant(v),
            angular_velocity: w,
            free,
        };
        Ok(())
    }

    /// Moves body `body` to `position` (`D` components, m) and `orientation` (a unit quaternion
    /// `[w, x, y, z]`; in 2D a rotation about z), its particles with it, at once. Only a body
    /// whose degrees of freedom are all prescribed can be placed.
    pub fn set_body_pose(
        &mut self,
        body: usize,
        position: &[f64],
        orientation: &[f64],
    ) -> Result<(), WorldError> {
        self.cpu_only("poses")?;
        let b = self.body_checked(body)?;
        check_len("position", position, D)?;
        check_len("orientation", orientation, 4)?;
        check_finite("position", position)?;
        check_finite("orientation", orientation)?;
        if (0..6).any(|k| b.motion.is_free(k)) {
            return Err(WorldError::NotTheCallers(format!(
                "body `{}` has free degrees of freedom: only a fully prescribed body can be placed",
                b.name
            )));
        }
        if matches!(b.motion, Motion::Table(_)) {
            return Err(WorldError::NotTheCallers(format!(
                "body `{}` follows a table of poses; it cannot be placed",
                b.name
            )));
        }
        let q = nalgebra::Quaternion::new(
            orientation[0],
            orientation[1],
            orientation[2],
            orientation[3],
        );
        if q.norm() <= 1e-12 {
            return Err(WorldError::InvalidArgument(
                "the orientation quaternion is zero".into(),
            ));
        }
        let q = UnitQuaternion::from_quaternion(q);
        if D == 2 && (q.i.abs() > 1e-12 || q.j.abs() > 1e-12) {
            return Err(WorldError::InvalidArgument(format!(
                "a 2D body turns about z only; the orientation [{}, {}, {}, {}] tilts it",
                q.w, q.i, q.j, q.k
            )));
        }
        let sim = &mut self.sim;
        let body = &mut sim.bodies[body];
        body.state.position = Vector::<D>::from_fn(|a, _| position[a]);
        body.state.orientation = q;
        let s = &mut sim.particles.state;
        body.place(&mut s.x, &mut s.v);
        Ok(())
    }

    /// Applies an external force (`D` components, N; per metre in 2D) and moment (three
    /// components, N m; in 2D only z) to body `body`'s free degrees of freedom, held until
    /// changed (zero to remove). A non-zero component on a prescribed degree of freedom is an
    /// error.
    pub fn set_body_load(
        &mut self,
        body: usize,
        force: &[f64],
        moment: &[f64],
    ) -> Result<(), WorldError> {
        self.cpu_only("loads")?;
        let b = self.body_checked(body)?;
        check_len("force", force, D)?;
        check_len("moment", moment, 3)?;
        check_finite("force", force)?;
        check_finite("moment", moment)?;
        for k in 0..6 {
            let value = if k < 3 {
                force.get(k).copied().unwrap_or(0.0)
            } else {
                moment[k - 3]
            };
            let exists = if k < 3 { k < D } else { D == 3 || k == 5 };
            if value != 0.0 && !(exists && b.motion.is_free(k)) {
                return Err(WorldError::NotTheCallers(format!(
                    "the {} degree of freedom of body `{}` is {}: a load on it has no effect \
                     (give 0)",
                    DOF_NAMES[k],
                    b.name,
                    if exists {
                        "prescribed"
                    } else {
                        "not in the model"
                    }
                )));
            }
        }
        let b = &mut self.sim.bodies[body];
        b.external_force = Vector::<D>::from_fn(|a, _| force[a]);
        b.external_moment = Vector3::new(moment[0], moment[1], moment[2]);
        Ok(())
    }

    /// Positions, `D` per particle, m (borrowed; in the simulation's current order).
    pub fn positions(&self) -> &[f64] {
        flat(&self.sim.particles.state.x)
    }

    /// Velocities, `D` per particle, m/s.
    pub fn velocities(&self) -> &[f64] {
        flat(&self.sim.particles.state.v)
    }

    /// Stresses, nine per particle (column-major 3x3), Pa, negative in compression.
    pub fn stresses(&self) -> &[f64] {
        let sigma: &[Tensor] = &self.sim.particles.state.sigma;
        // SAFETY: `Tensor` is nalgebra's 3x3 f64 matrix, nine contiguous f64s (column-major)
        // without padding.
        unsafe { std::slice::from_raw_parts(sigma.as_ptr().cast::<f64>(), 9 * sigma.len()) }
    }

    /// Densities, kg/m^3.
    pub fn densities(&self) -> &[f64] {
        &self.sim.particles.state.rho
    }

    /// What each particle is.
    pub fn kinds(&self) -> &[Kind] {
        &self.sim.particles.kind
    }

    /// A stable identity per particle, kept through the reordering by cell.
    pub fn ids(&self) -> &[u32] {
        &self.sim.particles.id
    }
}

/// Most steps the device takes between two reads of its clock.
pub const DEVICE_BATCH: u64 = 2000;

/// What a step towards a target did.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Landing {
    /// The target was reached before: no step.
    There,
    /// A step, the last one if it landed.
    Stepped { last: bool },
}

/// The `D`-vectors of `v` as one slice of `D` numbers each.
fn flat<const D: usize>(v: &[Vector<D>]) -> &[f64] {
    // SAFETY: `Vector<D>` is nalgebra's column of `D` f64s, stored contiguously without
    // padding, so a slice of them is `D * len` contiguous f64s.
    unsafe { std::slice::from_raw_parts(v.as_ptr().cast::<f64>(), D * v.len()) }
}

fn check_len(what: &str, values: &[f64], len: usize) -> Result<(), WorldError> {
    if values.len() == len {
        Ok(())
    } else {
        Err(WorldError::InvalidArgument(format!(
            "the {what} needs {len} components, not {}",
            values.len()
        )))
    }
}

fn check_finite(what: &str, values: &[f64]) -> Result<(), WorldError> {
    match values.iter().find(|v| !v.is_finite()) {
        Some(v) => Err(WorldError::InvalidArgument(format!(
            "the {what} has a component {v}"
        ))),
        None => Ok(()),
    }
}

/// A [`WorldOf`] of either dimension.
pub enum World {
    /// Plane strain.
    Two(WorldOf<2>),
    /// Three dimensions.
    Three(WorldOf<3>),
}

/// Calls `$body` with `$w` bound to the world of either dimension.
macro_rules! either {
    ($self:expr, $w:ident => $body:expr) => {
        match $self {
            World::Two($w) => $body,
            World::Three($w) => $body,
        }
    };
}

impl World {
    /// Validates and builds a scene (from a file, a TOML string or [`Scene::builder`]).
    pub fn from_scene(scene: &Scene) -> Result<World, WorldError> {
        validate(scene).map_err(|e| WorldError::Scene(e.to_string()))?;
        World::from_valid(scene)
    }

    /// Builds a scene that has passed [`validate`] (as parsing and loading do).
    fn from_valid(scene: &Scene) -> Result<World, WorldError> {
        match scene.simulation.dimension {
            2 => Ok(World::Two(WorldOf::from_valid(scene)?)),
            3 => Ok(World::Three(WorldOf::from_valid(scene)?)),
            d => Err(WorldError::Scene(format!("dimension {d}"))),
        }
    }

    /// Parses, validates and builds a scene given as TOML text, with `KEY=VALUE` overrides.
    pub fn from_toml(text: &str, overrides: &[String]) -> Result<World, WorldError> {
        let scene = parse_scene(text, overrides).map_err(|e| WorldError::Scene(e.to_string()))?;
        World::from_valid(&scene)
    }

    /// Reads, validates and builds a scene file (its mesh paths relative to the file).
    pub fn from_file(path: &Path, overrides: &[String]) -> Result<World, WorldError> {
        let scene = load_scene(path, overrides)
            .map_err(|e| WorldError::Scene(format!("{}: {e}", path.display())))?;
        World::from_valid(&scene)
    }

    /// 2 or 3.
    pub fn dimension(&self) -> usize {
        match self {
            World::Two(_) => 2,
            World::Three(_) => 3,
        }
    }

    /// Simulated time, s.
    pub fn time(&self) -> f64 {
        either!(self, w => w.time())
    }

    /// Steps taken.
    pub fn steps(&self) -> u64 {
        either!(self, w => w.simulation().steps)
    }

    /// See [`WorldOf::advance`].
    pub fn advance(&mut self, dt: f64) -> Result<(), WorldError> {
        either!(self, w => w.advance(dt))
    }

    /// The bodies' names, by index.
    pub fn body_names(&self) -> Vec<String> {
        either!(self, w => w.simulation().bodies.iter().map(|b| b.name.clone()).collect())
    }

    /// See [`WorldOf::body_index`].
    pub fn body_index(&self, name: &str) -> Result<usize, WorldError> {
        either!(self, w => w.body_index(name))
    }

    /// See [`WorldOf::body`].
    pub fn body(&self, body: usize) -> Result<BodyReading, WorldError> {
        either!(self, w => w.body(body))
    }

    /// See [`WorldOf::set_body_velocity`].
    pub fn set_body_velocity(
        &mut self,
        body: usize,
        velocity: &[f64],
        angular_velocity: &[f64],
    ) -> Result<(), WorldError> {
        either!(self, w => w.set_body_velocity(body, velocity, angular_velocity))
    }

    /// See [`WorldOf::set_body_pose`].
    pub fn set_body_pose(
        &mut self,
        body: usize,
        position: &[f64],
        orientation: &[f64],
    ) -> Result<(), WorldError> {
        either!(self, w => w.set_body_pose(body, position, orientation))
    }

    /// See [`WorldOf::set_body_load`].
    pub fn set_body_load(
        &mut self,
        body: usize,
        force: &[f64],
        moment: &[f64],
    ) -> Result<(), WorldError> {
        either!(self, w => w.set_body_load(body, force, moment))
    }

    /// Number of particles.
    pub fn len(&self) -> usize {
        either!(self, w => w.simulation().particles.len())
    }

    /// Whether there are no particles.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// See [`WorldOf::positions`].
    pub fn positions(&self) -> &[f64] {
        either!(self, w => w.positions())
    }

    /// See [`WorldOf::velocities`].
    pub fn velocities(&self) -> &[f64] {
        either!(self, w => w.velocities())
    }

    /// See [`WorldOf::stresses`].
    pub fn stresses(&self) -> &[f64] {
        either!(self, w => w.stresses())
    }

    /// See [`WorldOf::densities`].
    pub fn densities(&self) -> &[f64] {
        either!(self, w => w.densities())
    }

    /// See [`WorldOf::kinds`].
    pub fn kinds(&self) -> &[Kind] {
        either!(self, w => w.kinds())
    }

    /// See [`WorldOf::ids`].
    pub fn ids(&self) -> &[u32] {
        either!(self, w => w.ids())
    }
}
