//! A rigid body made of particles: its mass properties from its particles, and its motion over
//! one time step.
//!
//! One step of a body (after the material has been advanced with the forces of the step):
//! 1. force and moment of the soil and water on it: the sum over its particles of `m_b a_b`,
//!    with `a_b` the SPH acceleration of particle `b` from its material neighbours (exactly the
//!    reaction of the forces the body's particles exert on the material);
//! 2. Newton-Euler for the free degrees of freedom, `M dV/dt = F + M g` and
//!    `dL/dt = T` with `L = I_world omega`; prescribed degrees of freedom take their values;
//! 3. every particle moved along its rigid velocity, `x_b + dt (V + omega x r_b)`;
//! 4. shape matching ([`super::shape_matching`]) projects those positions onto the best rigid
//!    transform of the rest shape, so the body stays exactly rigid;
//! 5. a free body that would cross a container wall is put back against it (its velocity into
//!    the wall removed), the body's counterpart of [`crate::boundaries::collision`].

use super::motion::Motion;
use super::shape_matching::best_rigid_transform;
use crate::boundaries::collision::WallBox;
use crate::math::{Vector, from_3d, rotate, to_3d};
use nalgebra::{Matrix3, UnitQuaternion, Vector3};

/// The state of a body that changes in time (what a checkpoint keeps).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BodyState<const D: usize> {
    /// Centre of mass, m.
    pub position: Vector<D>,
    /// Orientation relative to the rest shape.
    pub orientation: UnitQuaternion<f64>,
    /// Velocity of the centre of mass, m/s.
    pub velocity: Vector<D>,
    /// Angular velocity, rad/s.
    pub angular_velocity: Vector3<f64>,
    /// Acceleration of the centre of mass over the last step, m/s^2.
    pub acceleration: Vector<D>,
    /// Force of the soil and water on the body at the last step, N (per metre in 2D).
    pub force: Vector<D>,
    /// Moment of that force about the centre of mass, N m (per metre in 2D).
    pub moment: Vector3<f64>,
}

/// The impulse of the soil and water on a body over a stretch of time: their force and its
/// moment integrated over it. Divided by its length it is the mean load a load cell on the body
/// would read over that time, which, unlike the force of any one step, balances the body's
/// change of momentum (the force of a step swings with the stress filter's cycle, a few per
/// cent about that mean).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Impulse<const D: usize> {
    /// Integral of the force, N s (per metre in 2D).
    pub force: Vector<D>,
    /// Integral of its moment about the centre of mass, N m s (per metre in 2D).
    pub moment: Vector3<f64>,
    /// The time integrated over, s.
    pub time: f64,
}

impl<const D: usize> Impulse<D> {
    /// No impulse over no time.
    pub fn zero() -> Self {
        Impulse {
            force: Vector::<D>::zeros(),
            moment: Vector3::zeros(),
            time: 0.0,
        }
    }

    /// This impulse followed by `later`.
    pub fn add(&mut self, later: &Impulse<D>) {
        self.force += later.force;
        self.moment += later.moment;
        self.time += later.time;
    }

    /// The mean force and moment over its time (`None` over no time).
    pub fn mean(&self) -> Option<(Vector<D>, Vector3<f64>)> {
        (self.time > 0.0).then(|| (self.force / self.time, self.moment / self.time))
    }
}

/// A rigid body.
#[derive(Clone, Debug)]
pub struct RigidBody<const D: usize> {
    /// Name from the scene.
    pub name: String,
    /// How it moves.
    pub motion: Motion<D>,
    /// Mass, kg (per metre in 2D).
    pub mass: f64,
    /// Inertia tensor about the centre of mass in the rest orientation, kg m^2.
    pub inertia: Matrix3<f64>,
    /// Current state.
    pub state: BodyState<D>,
    /// Identity of the body's first particle; its particles have consecutive identities.
    pub first_id: u32,
    /// Rest offsets of the particles from the rest centre of mass, by `id - first_id`.
    rest: Vec<Vector<D>>,
    /// Distance of the farthest particle from the centre of mass, m.
    reach: f64,
    /// Current index of each particle in the particle arrays, by `id - first_id`.
    members: Vec<u32>,
    /// Positions moved along the rigid velocity before shape matching.
    predicted: Vec<Vector<D>>,
    /// Smallest distance of a particle centre from a wall face, m.
    clearance: f64,
    /// Force applied from outside (a co-simulating caller) on the free translations, N (per
    /// metre in 2D), held until changed.
    pub external_force: Vector<D>,
    /// Moment applied from outside on the free rotations, N m, held until changed.
    pub external_moment: Vector3<f64>,
    /// Coulomb friction coefficient `tan(delta)` of the surface against the material; `None`:
    /// no-slip (see `boundaries::extrapolation`).
    pub surface_friction: Option<f64>,
    /// The material's impulse on the body since it was last taken ([`RigidBody::take_impulse`]).
    pub impulse: Impulse<D>,
}

/// Mass, centre of mass and inertia tensor about it of equal point masses `m` at `x`
/// (`I = sum m (|r|^2 1 - r r^T)`, in 2D with `r` in the plane).
pub fn mass_properties<const D: usize>(x: &[Vector<D>], m: f64) -> (f64, Vector<D>, Matrix3<f64>) {
    let mass = m * x.len() as f64;
    let centre = x.iter().fold(Vector::<D>::zeros(), |s, p| s + p) / x.len().max(1) as f64;
    let mut inertia = Matrix3::zeros();
    for p in x {
        let r = to_3d(&(p - centre));
        inertia += (Matrix3::identity() * r.norm_squared() - r * r.transpose()) * m;
    }
    (mass, centre, inertia)
}

impl<const D: usize> RigidBody<D> {
    /// A body of the particles at `x` (identities `first_id..`), each of mass `particle_mass`,
    /// starting with the motion's initial velocities. `clearance` is how close to a wall face a
    /// particle centre may come (half a spacing: as close as the material's own particles).
    pub fn new(
        name: String,
        motion: Motion<D>,
        x: &[Vector<D>],
        particle_mass: f64,
        first_id: u32,
        clearance: f64,
    ) -> Self {
        let (mass, centre, inertia) = mass_properties(x, particle_mass);
        let (velocity, angular_velocity) = match &motion {
            Motion::Driven {
                velocity,
                angular_velocity,
                ..
            } => (velocity.at(0.0), *angular_velocity),
            Motion::Table(table) => {
                let (_, _, v, w) = table.at(0.0);
                (v, w)
            }
        };
        RigidBody {
            name,
            motion,
            mass,
            inertia,
            state: BodyState {
                position: centre,
                orientation: UnitQuaternion::identity(),
                velocity,
                angular_velocity,
                acceleration: Vector::<D>::zeros(),
                force: Vector::<D>::zeros(),
                moment: Vector3::zeros(),
            },
            first_id,
            rest: x.iter().map(|p| p - centre).collect(),
            reach: x.iter().fold(0.0f64, |r, p| r.max((p - centre).norm())),
            members: (0..x.len() as u32).collect(),
            predicted: vec![Vector::<D>::zeros(); x.len()],
            clearance,
            external_force: Vector::<D>::zeros(),
            external_moment: Vector3::zeros(),
            surface_friction: None,
            impulse: Impulse::zero(),
        }
    }

    /// The material's impulse on the body since the last call, which starts the next one.
    pub fn take_impulse(&mut self) -> Impulse<D> {
        std::mem::replace(&mut self.impulse, Impulse::zero())
    }

    /// The mean force and moment of the material on the body since the last call (see
    /// [`Impulse`]); over no time, those of the last step.
    pub fn take_mean_load(&mut self) -> (Vector<D>, Vector3<f64>) {
        self.take_impulse()
            .mean()
            .unwrap_or((self.state.force, self.state.moment))
    }

    /// Records that the particle with identity `id` is now at index `index`.
    pub fn set_member(&mut self, id: u32, index: usize) {
        self.members[(id - self.first_id) as usize] = index as u32;
    }

    /// Current indices of the body's particles in the particle arrays, by `id - first_id`.
    pub fn members(&self) -> &[u32] {
        &self.members
    }

    /// Rest offsets of the body's particles from its rest centre of mass, by `id - first_id`.
    pub fn rest_offsets(&self) -> &[Vector<D>] {
        &self.rest
    }

    /// Distance of the body's farthest particle from its centre of mass, m.
    pub fn reach(&self) -> f64 {
        self.reach
    }

    /// Rigid velocity of the body at point `x`.
    #[inline(always)]
    pub fn velocity_at(&self, x: &Vector<D>) -> Vector<D> {
        let s = &self.state;
        s.velocity + from_3d(&s.angular_velocity.cross(&to_3d(&(x - s.position))))
    }

    /// A bound on the speed of the body's particles in the step that starts at time `t`: the
    /// larger of its current velocities and those its motion prescribes at `t` (free degrees of
    /// freedom keep their current values), `|v| + |omega| r_max` with `r_max` the farthest
    /// particle from the centre of mass.
    pub fn speed_bound(&self, t: f64) -> f64 {
        let s = &self.state;
        let (prescribed, omega) = match &self.motion {
            Motion::Driven {
                velocity,
                angular_velocity,
                free,
            } => {
                let mut v = velocity.at(t);
                for a in 0..D {
                    if free[a] {
                        v[a] = s.velocity[a];
                    }
                }
                let mut w = *angular_velocity;
                for k in 0..3 {
                    if free[3 + k] {
                        w[k] = s.angular_velocity[k];
                    }
                }
                (v, w)
            }
            Motion::Table(table) => {
                let (_, _, v, w) = table.at(t);
                (v, w)
            }
        };
        let linear = s.velocity.norm().max(prescribed.norm());
        let angular = s.angular_velocity.norm().max(omega.norm());
        linear + angular * self.reach
    }

    /// Inertia tensor in the current orientation.
    pub fn world_inertia(&self) -> Matrix3<f64> {
        let r = self.state.orientation.to_rotation_matrix();
        r.matrix() * self.inertia * r.matrix().transpose()
    }

    /// Force and moment about the centre of mass of the particle forces `force_of(index)` over
    /// the body's particles at positions `x`.
    pub fn resultant(
        &self,
        x: &[Vector<D>],
        force_of: impl Fn(usize) -> Vector<D>,
    ) -> (Vector<D>, Vector3<f64>) {
        let mut f = Vector::<D>::zeros();
        let mut m = Vector3::zeros();
        for &i in &self.members {
            let i = i as usize;
            let fi = force_of(i);
            f += fi;
            m += to_3d(&(x[i] - self.state.position)).cross(&to_3d(&fi));
        }
        (f, m)
    }

    /// Advances the body by `dt` to time `t` under `force` and `moment` (from the material), its
    /// external load and `gravity`, moves its particles `x` and sets their rigid velocities `v`.
    #[allow(clippy::too_many_arguments)]
    pub fn advance(
        &mut self,
        t: f64,
        dt: f64,
        force: Vector<D>,
        moment: Vector3<f64>,
        gravity: &Vector<D>,
        walls: &WallBox<D>,
        x: &mut [Vector<D>],
        v: &mut [Vector<D>],
    ) {
        let old_velocity = self.state.velocity;
        match &self.motion {
            Motion::Driven {
                velocity,
                angular_velocity,
                free,
            } => {
                let prescribed = velocity.at(t);
                let load = force + self.external_force;
                let free_velocity = old_velocity + (load / self.mass + gravity) * dt;
                let mut new_velocity = Vector::<D>::zeros();
                for a in 0..D {
                    new_velocity[a] = if free[a] {
                        free_velocity[a]
                    } else {
                        prescribed[a]
                    };
                }
                let inertia = self.world_inertia();
                let moment_load = moment + self.external_moment;
                let free_omega = if D == 2 {
                    let w = self.state.angular_velocity[2] + dt * moment_load[2] / inertia[(2, 2)];
                    Vector3::new(0.0, 0.0, if w.is_finite() { w } else { 0.0 })
                } else {
                    let momentum = inertia * self.state.angular_velocity + moment_load * dt;
                    inertia
                        .try_inverse()
                        .map_or(Vector3::zeros(), |inv| inv * momentum)
                };
                let mut omega = Vector3::zeros();
                for k in 0..3 {
                    let exists = D == 3 || k == 2;
                    omega[k] = match (exists, free[3 + k]) {
                        (false, _) => 0.0,
                        (true, true) => free_omega[k],
                        (true, false) => angular_velocity[k],
                    };
                }
                self.state.velocity = new_velocity;
                self.state.angular_velocity = omega;
                // Every particle along its rigid velocity, then projected back onto a rigid
                // placement of the rest shape.
                for (slot, &i) in self.members.iter().enumerate() {
                    let i = i as usize;
                    self.predicted[slot] = x[i] + self.velocity_at(&x[i]) * dt;
                }
                let (centre, orientation) =
                    best_rigid_transform(&self.rest, &self.predicted, &self.state.orientation);
                self.state.position = centre;
                self.state.orientation = orientation;
                self.keep_inside(walls);
            }
            Motion::Table(table) => {
                let (position, orientation, velocity, omega) = table.at(t);
                self.state.position = position;
                self.state.orientation = orientation;
                self.state.velocity = velocity;
                self.state.angular_velocity = omega;
            }
        }
        self.state.acceleration = (self.state.velocity - old_velocity) / dt;
        self.state.force = force;
        self.state.moment = moment;
        self.impulse.add(&Impulse {
            force: force * dt,
            moment: moment * dt,
            time: dt,
        });
        self.place(x, v);
    }

    /// Sets the particle positions and velocities from the body's pose and velocities.
    pub fn place(&self, x: &mut [Vector<D>], v: &mut [Vector<D>]) {
        let s = &self.state;
        for (slot, &i) in self.members.iter().enumerate() {
            let i = i as usize;
            x[i] = s.position + rotate(&s.orientation, &self.rest[slot]);
            v[i] = self.velocity_at(&x[i]);
        }
    }

    /// Moves a body that has come closer to a wall face than its clearance back, along the free
    /// translations, and removes its velocity into that wall.
    fn keep_inside(&mut self, walls: &WallBox<D>) {
        let s = &mut self.state;
        for a in 0..D {
            if !self.motion.is_free(a) {
                continue;
            }
            let (mut low, mut high) = (f64::INFINITY, f64::NEG_INFINITY);
            for r in &self.rest {
                let c = s.position[a] + rotate(&s.orientation, r)[a];
                low = low.min(c);
                high = high.max(c);
            }
            let floor = walls.lower[a] + self.clearance;
            let ceiling = walls.upper[a] - self.clearance;
            if walls.faces[a][0] && low < floor {
                s.position[a] += floor - low;
                s.velocity[a] = s.velocity[a].max(0.0);
            }
            if walls.faces[a][1] && high > ceiling {
                s.position[a] -= high - ceiling;
                s.velocity[a] = s.velocity[a].min(0.0);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rigid::shapes::Shape;

    #[test]
    fn voxelised_mass_and_inertia_match_the_geometry() {
        let rho = 7000.0;
        let dx = 0.001;
        // Disc of radius 0.02 m: M = rho pi R^2, I_zz = M R^2 / 2.
        let r = 0.02;
        let disc = Shape::<2>::Ball {
            centre: Vector::<2>::new(0.05, 0.05),
            radius: r,
        };
        let x = disc.voxelise(&Vector::<2>::zeros(), dx);
        let (m, c, i) = mass_properties(&x, rho * dx * dx);
        let m_exact = rho * std::f64::consts::PI * r * r;
        assert!(
            (m / m_exact - 1.0).abs() < 0.01,
            "disc mass {m} vs {m_exact}"
        );
        assert!((c - Vector::<2>::new(0.05, 0.05)).norm() < 1e-12);
        let i_exact = 0.5 * m_exact * r * r;
        assert!(
            (i[(2, 2)] / i_exact - 1.0).abs() < 0.015,
            "disc I {}",
            i[(2, 2)]
        );
        // Box 0.004 x 0.016 on the lattice: M exact, I_zz = M (a^2 + b^2) / 12 up to dx^2 / 12.
        let plate = Shape::<2>::Box {
            min: Vector::<2>::new(0.040, 0.050),
            max: Vector::<2>::new(0.044, 0.066),
        };
        let x = plate.voxelise(&Vector::<2>::zeros(), dx);
        assert_eq!(x.len(), 4 * 16);
        let (m, c, i) = mass_properties(&x, rho * dx * dx);
        assert!((m - rho * 0.004 * 0.016).abs() < 1e-9);
        assert!((c - Vector::<2>::new(0.042, 0.058)).norm() < 1e-12);
        let i_exact = m * (0.004f64.powi(2) + 0.016f64.powi(2)) / 12.0;
        assert!(
            (i[(2, 2)] / i_exact - 1.0).abs() < 0.02,
            "plate I {}",
            i[(2, 2)]
        );
        // Sphere of radius 0.01 m at dx = R / 20: I = 2/5 M R^2 about every axis.
        let dx = 0.0005;
        let sphere = Shape::<3>::Ball {
            centre: Vector::<3>::new(0.03, 0.03, 0.03),
            radius: 0.01,
        };
        let x = sphere.voxelise(&Vector::<3>::zeros(), dx);
        let (m, _, i) = mass_properties(&x, rho * dx.powi(3));
        let m_exact = rho * 4.0 / 3.0 * std::f64::consts::PI * 1e-6;
        assert!(
            (m / m_exact - 1.0).abs() < 0.01,
            "sphere mass {m} vs {m_exact}"
        );
        for a in 0..3 {
            let i_exact = 0.4 * m_exact * 1e-4;
            assert!((i[(a, a)] / i_exact - 1.0).abs() < 0.015, "sphere I{a}{a}");
        }
        assert!(i[(0, 1)].abs() < 1e-6 * i[(0, 0)]);
        // Cylinder along z: I_zz = M R^2 / 2, I_xx = M (3 R^2 + L^2) / 12.
        let cyl = Shape::<3>::Cylinder {
            centre: Vector::<3>::new(0.03, 0.03, 0.03),
            radius: 0.01,
            length: 0.02,
            axis: 2,
        };
        let x = cyl.voxelise(&Vector::<3>::zeros(), dx);
        let (m, _, i) = mass_properties(&x, rho * dx.powi(3));
        let m_exact = rho * std::f64::consts::PI * 1e-4 * 0.02;
        assert!((m / m_exact - 1.0).abs() < 0.01, "cylinder mass");
        assert!((i[(2, 2)] / (0.5 * m_exact * 1e-4) - 1.0).abs() < 0.015);
        let i_xx = m_exact * (3e-4 + 4e-4) / 12.0;
        assert!((i[(0, 0)] / i_xx - 1.0).abs() < 0.015);
        // A non-convex L-shaped polygon: area 3 of unit squares.
        let l = Shape::<2>::Polygon {
            vertices: vec![
                [0.0, 0.0],
                [0.2, 0.0],
                [0.2, 0.1],
                [0.1, 0.1],
                [0.1, 0.2],
                [0.0, 0.2],
            ],
        };
        let x = l.voxelise(&Vector::<2>::zeros(), 0.005);
        assert_eq!(x.len(), 3 * 20 * 20);
        assert!(!x.iter().any(|p| p[0] > 0.1 && p[1] > 0.1));
    }
}
