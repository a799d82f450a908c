//! A scene assembled in Rust instead of read from TOML: [`Scene::builder`] starts from the
//! defaults a scene file would get, each method sets one section or adds one entry, and
//! [`SceneBuilder::build`] validates the result exactly as a file is validated.
//!
//! ```
//! use tisphi::boundaries::{Side, WallCondition};
//! use tisphi::materials::soil::DruckerPragerParameters;
//! use tisphi::scenes::schema::{BlockSection, BodySection, Scene};
//!
//! let sand = DruckerPragerParameters {
//!     density: 1800.0,
//!     youngs_modulus: 5e6,
//!     poisson_ratio: 0.3,
//!     friction_angle: 30.0,
//!     cohesion: 0.0,
//!     dilatancy_angle: 0.0,
//! };
//! let scene = Scene::builder(2, 0.005, 0.1)
//!     .domain(&[0.0, 0.0], &[0.3, 0.2])
//!     .walls(&[Side::Left, Side::Right, Side::Bottom], WallCondition::NoSlip)
//!     .soil("sand", sand)
//!     .block(BlockSection::new("sand", &[0.0, 0.0], &[0.3, 0.08]).geostatic())
//!     .body(BodySection::ball("wheel", &[0.1, 0.13], 0.05, 1500.0).velocity(&[0.0, 0.0]))
//!     .build()
//!     .unwrap();
//! let world = tisphi::World::from_scene(&scene).unwrap();
//! assert_eq!(world.body_names(), vec!["wheel".to_string()]);
//! ```

use super::load::{SceneError, validate};
use super::schema::{
    BlockSection, BodySection, DomainSection, InitialStress, MaterialSection, MotionKind,
    OutputSection, ProbeSection, Scene, ShapeKind, SimulationSection, StabilisationSection,
    SurfaceSection, WallsSection, default_cfl, default_integrator, default_kernel,
    default_neighbour_skin, default_precision, default_reorder_every, default_smoothing_ratio,
};
use crate::boundaries::{Side, WallCondition};
use crate::gpu::Precision;
use crate::integrators::IntegratorKind;
use crate::integrators::time_step::TimeStepKind;
use crate::kernel::KernelKind;
use crate::materials::soil::DruckerPragerParameters;
use crate::materials::water::WaterParameters;
use std::collections::BTreeMap;

/// A [`Scene`] under construction (see the module's example).
#[derive(Clone, Debug)]
pub struct SceneBuilder {
    scene: Scene,
}

impl Scene {
    /// A scene of `dimension` (2 or 3) at particle spacing `spacing` (m) run to `end_time` (s),
    /// everything else at the defaults of a scene file: no domain yet (set it), no walls, no
    /// materials, blocks or bodies.
    pub fn builder(dimension: usize, spacing: f64, end_time: f64) -> SceneBuilder {
        let simulation = SimulationSection {
            name: None,
            dimension,
            spacing,
            end_time,
            integrator: default_integrator(),
            kernel: default_kernel(),
            smoothing_ratio: default_smoothing_ratio(),
            cfl: default_cfl(),
            time_step: TimeStepKind::default(),
            gravity: None,
            max_steps: None,
            reorder_every: default_reorder_every(),
            reorder: Default::default(),
            neighbour_skin: default_neighbour_skin(),
            start_from: None,
            precision: default_precision(),
        };
        SceneBuilder {
            scene: Scene {
                simulation,
                domain: DomainSection {
                    min: Vec::new(),
                    max: Vec::new(),
                },
                walls: WallsSection::default(),
                materials: BTreeMap::new(),
                blocks: Vec::new(),
                cuts: Vec::new(),
                bodies: Vec::new(),
                stabilisation: StabilisationSection::default(),
                sleep: Default::default(),
                settling: Default::default(),
                output: OutputSection::default(),
                probes: Vec::new(),
            },
        }
    }
}

impl SceneBuilder {
    /// The run's name (output files and messages).
    pub fn name(mut self, name: &str) -> Self {
        self.scene.simulation.name = Some(name.to_string());
        self
    }

    /// The time integrator (default leap-frog).
    pub fn integrator(mut self, kind: IntegratorKind) -> Self {
        self.scene.simulation.integrator = kind;
        self
    }

    /// The smoothing kernel (default Wendland C2).
    pub fn kernel(mut self, kind: KernelKind) -> Self {
        self.scene.simulation.kernel = kind;
        self
    }

    /// `h / dx` (default 1.5).
    pub fn smoothing_ratio(mut self, ratio: f64) -> Self {
        self.scene.simulation.smoothing_ratio = ratio;
        self
    }

    /// The CFL factor (default 0.2).
    pub fn cfl(mut self, cfl: f64) -> Self {
        self.scene.simulation.cfl = cfl;
        self
    }

    /// Adaptive (default) or fixed time step.
    pub fn time_step(mut self, kind: TimeStepKind) -> Self {
        self.scene.simulation.time_step = kind;
        self
    }

    /// Body force per unit mass, m/s^2 (default `[0, -9.81(, 0)]`).
    pub fn gravity(mut self, g: &[f64]) -> Self {
        self.scene.simulation.gravity = Some(g.to_vec());
        self
    }

    /// Precision of the GPU backend (default f64).
    pub fn precision(mut self, precision: Precision) -> Self {
        self.scene.simulation.precision = precision;
        self
    }

    /// The box the particles may occupy, m.
    pub fn domain(mut self, min: &[f64], max: &[f64]) -> Self {
        self.scene.domain = DomainSection {
            min: min.to_vec(),
            max: max.to_vec(),
        };
        self
    }

    /// Faces of the domain that are walls, and their condition.
    pub fn walls(mut self, sides: &[Side], condition: WallCondition) -> Self {
        self.scene.walls.sides = sides.to_vec();
        self.scene.walls.condition = condition;
        self
    }

    /// `condition` on the wall face `side` instead of the condition of [`walls`](Self::walls).
    pub fn wall_face(mut self, side: Side, condition: WallCondition) -> Self {
        self.scene.walls.faces.insert(side, condition);
        self
    }

    /// A Drucker-Prager soil named `name`.
    pub fn soil(self, name: &str, parameters: DruckerPragerParameters) -> Self {
        self.material(name, MaterialSection::DruckerPrager(parameters))
    }

    /// A Tait water named `name`.
    pub fn water(self, name: &str, parameters: WaterParameters) -> Self {
        self.material(name, MaterialSection::Water(parameters))
    }

    /// A material named `name` (replacing one of the same name).
    pub fn material(mut self, name: &str, material: MaterialSection) -> Self {
        self.scene.materials.insert(name.to_string(), material);
        self
    }

    /// A box filled with particles.
    pub fn block(mut self, block: BlockSection) -> Self {
        self.scene.blocks.push(block);
        self
    }

    /// A rigid body.
    pub fn body(mut self, body: BodySection) -> Self {
        self.scene.bodies.push(body);
        self
    }

    /// A time series to record.
    pub fn probe(mut self, probe: ProbeSection) -> Self {
        self.scene.probes.push(probe);
        self
    }

    /// Artificial viscosity, damping, regularisation, XSPH, density diffusion, soil density.
    pub fn stabilisation(mut self, stabilisation: StabilisationSection) -> Self {
        self.scene.stabilisation = stabilisation;
        self
    }

    /// What a run writes and how often.
    pub fn output(mut self, output: OutputSection) -> Self {
        self.scene.output = output;
        self
    }

    /// The scene, validated as a scene file is (the error names the key, e.g. `bodies[0].radius`).
    pub fn build(self) -> Result<Scene, SceneError> {
        validate(&self.scene)?;
        Ok(self.scene)
    }
}

impl BlockSection {
    /// A box of `material` from `min` to `max` (m), at rest and stress-free.
    pub fn new(material: &str, min: &[f64], max: &[f64]) -> BlockSection {
        BlockSection {
            material: material.to_string(),
            min: min.to_vec(),
            max: max.to_vec(),
            velocity: None,
            initial_stress: InitialStress::Zero,
            k0: None,
            surface: None,
            region: None,
        }
    }

    /// Geostatic initial stress (horizontal `K0` times vertical; `K0` from Jaky unless
    /// [`BlockSection::k0`] sets it).
    pub fn geostatic(mut self) -> Self {
        self.initial_stress = InitialStress::Geostatic;
        self
    }

    /// Hydrostatic initial stress.
    pub fn hydrostatic(mut self) -> Self {
        self.initial_stress = InitialStress::Hydrostatic;
        self
    }

    /// The lateral earth-pressure coefficient of the geostatic stress.
    pub fn k0(mut self, k0: f64) -> Self {
        self.k0 = Some(k0);
        self
    }

    /// Initial velocity, m/s.
    pub fn velocity(mut self, v: &[f64]) -> Self {
        self.velocity = Some(v.to_vec());
        self
    }

    /// The top of the block's material: a plane, a profile or a height map.
    pub fn surface(mut self, surface: SurfaceSection) -> Self {
        self.surface = Some(surface);
        self
    }
}

impl BodySection {
    fn of_shape(name: &str, shape: ShapeKind, density: f64) -> BodySection {
        BodySection {
            name: name.to_string(),
            density,
            shape,
            min: None,
            max: None,
            centre: None,
            radius: None,
            length: None,
            axis: None,
            vertices: None,
            file: None,
            scale: None,
            offset: None,
            friction_angle: None,
            motion: MotionKind::Prescribed,
            velocity: None,
            velocity_schedule: None,
            angular_velocity: None,
            free: Vec::new(),
            table: None,
        }
    }

    /// An axis-aligned box from `min` to `max` (m) of `density` (kg/m^3), prescribed at rest.
    pub fn cuboid(name: &str, min: &[f64], max: &[f64], density: f64) -> BodySection {
        let mut b = BodySection::of_shape(name, ShapeKind::Box, density);
        b.min = Some(min.to_vec());
        b.max = Some(max.to_vec());
        b
    }

    /// A circle (2D) or sphere (3D), prescribed at rest.
    pub fn ball(name: &str, centre: &[f64], radius: f64, density: f64) -> BodySection {
        let mut b = BodySection::of_shape(name, ShapeKind::Ball, density);
        b.centre = Some(centre.to_vec());
        b.radius = Some(radius);
        b
    }

    /// A cylinder of `length` along `axis` (`"x"`, `"y"` or `"z"`), prescribed at rest.
    pub fn cylinder(
        name: &str,
        centre: &[f64],
        radius: f64,
        length: f64,
        axis: &str,
        density: f64,
    ) -> BodySection {
        let mut b = BodySection::of_shape(name, ShapeKind::Cylinder, density);
        b.centre = Some(centre.to_vec());
        b.radius = Some(radius);
        b.length = Some(length);
        b.axis = Some(axis.to_string());
        b
    }

    /// A polygon (2D) through `vertices` (m), prescribed at rest.
    pub fn polygon(name: &str, vertices: &[[f64; 2]], density: f64) -> BodySection {
        let mut b = BodySection::of_shape(name, ShapeKind::Polygon, density);
        b.vertices = Some(vertices.iter().map(|v| v.to_vec()).collect());
        b
    }

    /// A closed triangle mesh (3D) from an OBJ or STL `file`, prescribed at rest.
    pub fn mesh(name: &str, file: &str, density: f64) -> BodySection {
        let mut b = BodySection::of_shape(name, ShapeKind::Mesh, density);
        b.file = Some(file.to_string());
        b
    }

    /// The mesh's scale factor and offset after scaling (m).
    pub fn placed(mut self, scale: f64, offset: &[f64]) -> Self {
        self.scale = Some(scale);
        self.offset = Some(offset.to_vec());
        self
    }

    /// A prescribed velocity of the centre of mass, m/s.
    pub fn velocity(mut self, v: &[f64]) -> Self {
        self.velocity = Some(v.to_vec());
        self
    }

    /// A prescribed piecewise-linear velocity, rows `[t, vx, vy(, vz)]`.
    pub fn velocity_schedule(mut self, rows: &[Vec<f64>]) -> Self {
        self.velocity_schedule = Some(rows.to_vec());
        self
    }

    /// A prescribed angular velocity, rad/s (`[wz]` in 2D).
    pub fn angular_velocity(mut self, w: &[f64]) -> Self {
        self.angular_velocity = Some(w.to_vec());
        self
    }

    /// Degrees of freedom (`x`, `y`, `z`, `rx`, `ry`, `rz`) left to the forces.
    pub fn free_dofs(mut self, dofs: &[&str]) -> Self {
        self.free = dofs.iter().map(|d| d.to_string()).collect();
        self
    }

    /// Every degree of freedom under the forces (the velocities given are initial ones).
    pub fn free(mut self) -> Self {
        self.motion = MotionKind::Free;
        self
    }

    /// Poses from the CSV file `table`.
    pub fn table(mut self, table: &str) -> Self {
        self.motion = MotionKind::Table;
        self.table = Some(table.to_string());
        self
    }

    /// A Coulomb surface of friction angle `delta` (degrees) against the material instead of a
    /// rough (no-slip) one.
    pub fn friction_angle(mut self, delta: f64) -> Self {
        self.friction_angle = Some(delta);
        self
    }
}
