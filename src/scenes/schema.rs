//! The TOML scene format. Every table rejects unknown keys; optional keys have the defaults
//! documented in README.md ("Scene reference").

use crate::boundaries::{FaceConditions, Side, WallCondition, WallExtrapolation};
use crate::integrators::IntegratorKind;
use crate::integrators::time_step::TimeStepKind;
use crate::kernel::KernelKind;
use crate::materials::soil::DruckerPragerParameters;
use crate::materials::soil::SoilDensity;
use crate::materials::water::WaterParameters;
use crate::neighbour::ReorderPolicy;
use crate::stabilisation::StressFilter;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// A whole scene file.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scene {
    /// Global numerical settings.
    pub simulation: SimulationSection,
    /// The box particles may occupy; walls lie outside it.
    pub domain: DomainSection,
    /// Which faces of the domain are walls.
    #[serde(default)]
    pub walls: WallsSection,
    /// Materials by name.
    pub materials: BTreeMap<String, MaterialSection>,
    /// Boxes filled with particles.
    pub blocks: Vec<BlockSection>,
    /// Regions cut out of the blocks, left empty.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub cuts: Vec<RegionSection>,
    /// Rigid bodies.
    #[serde(default)]
    pub bodies: Vec<BodySection>,
    /// Artificial viscosity, damping, regularisation, XSPH.
    #[serde(default)]
    pub stabilisation: StabilisationSection,
    /// Material at rest that sleeps.
    #[serde(default)]
    pub sleep: SleepSection,
    /// A settling stage before the run.
    #[serde(default)]
    pub settling: SettlingSection,
    /// What is written and how often.
    #[serde(default)]
    pub output: OutputSection,
    /// Time series to record.
    #[serde(default)]
    pub probes: Vec<ProbeSection>,
}

/// `[simulation]`.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SimulationSection {
    /// Name of the run (default: the file name without extension).
    #[serde(default)]
    pub name: Option<String>,
    /// 2 (plane strain) or 3.
    pub dimension: usize,
    /// Initial particle spacing `dx`, m.
    pub spacing: f64,
    /// Simulated time to reach, s.
    pub end_time: f64,
    /// `symplectic_euler`, `leap_frog` (default, the paper's choice), `rk4` or `verlet`.
    #[serde(default = "default_integrator")]
    pub integrator: IntegratorKind,
    /// `wendland_c2` (default) or `cubic_spline`.
    #[serde(default = "default_kernel")]
    pub kernel: KernelKind,
    /// Smoothing length over spacing, `h / dx`.
    #[serde(default = "default_smoothing_ratio")]
    pub smoothing_ratio: f64,
    /// CFL safety factor `C` in `dt = C h / (c + |v|max)`.
    #[serde(default = "default_cfl")]
    pub cfl: f64,
    /// `adaptive` (default: CFL, force and viscous conditions every step) or `fixed`
    /// (`C h / (1.1 c_0)` throughout).
    #[serde(default)]
    pub time_step: TimeStepKind,
    /// Body force per unit mass, m/s^2 (default `[0, -9.81(, 0)]`).
    #[serde(default)]
    pub gravity: Option<Vec<f64>>,
    /// Stop after this many steps even if `end_time` is not reached.
    #[serde(default)]
    pub max_steps: Option<u64>,
    /// Sort particles by cell every this many steps (with `reorder = "every"`).
    #[serde(default = "default_reorder_every")]
    pub reorder_every: u64,
    /// When particles are sorted by cell: `every` `reorder_every` steps (default), or
    /// `with_list`, when the neighbour list is out of date at a step's start.
    #[serde(default)]
    pub reorder: ReorderPolicy,
    /// Skin of the neighbour list as a fraction of `h`: the list is built with the support plus
    /// the skin and kept until a particle has moved half the skin (0 rebuilds every evaluation).
    #[serde(default = "default_neighbour_skin")]
    pub neighbour_skin: f64,
    /// A settled state (a `settled.bin` an earlier run with `[settling]` wrote) to start from
    /// instead of the built one: the material's positions, density and stress, relative to the
    /// scene's folder.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub start_from: Option<String>,
    /// Floating-point precision of the GPU backend: `f64` (default; adapters with SHADER_F64)
    /// or `f32` (every adapter). The CPU computes in f64 whatever this says.
    #[serde(default = "default_precision")]
    pub precision: crate::gpu::Precision,
}

/// `[domain]`.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DomainSection {
    /// Lower corner, m.
    pub min: Vec<f64>,
    /// Upper corner, m.
    pub max: Vec<f64>,
}

/// `[walls]`.
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WallsSection {
    /// Faces of the domain that are walls: `left`, `right`, `bottom`, `top`, `back`, `front`.
    #[serde(default)]
    pub sides: Vec<Side>,
    /// `no_slip` or `free_slip`: the condition of every wall face not in `faces`.
    #[serde(default)]
    pub condition: WallCondition,
    /// The faces whose condition differs from `condition`, `[walls.faces] front = "free_slip"`
    /// (a 3D slab whose free-slip front and back make it the plane-strain problem).
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub faces: BTreeMap<Side, WallCondition>,
    /// Number of dummy layers (default: enough to fill the kernel support).
    #[serde(default)]
    pub layers: Option<usize>,
    /// How the wall and body particles' stress follows from the material: `body_force`
    /// (Adami's equilibrium gradient, the default) or `linear` (each material neighbour's fitted
    /// gradient, exact for every linear field).
    #[serde(default, skip_serializing_if = "is_body_force")]
    pub extrapolation: WallExtrapolation,
}

fn is_body_force(e: &WallExtrapolation) -> bool {
    *e == WallExtrapolation::BodyForce
}

impl WallsSection {
    /// The condition of each face.
    pub fn conditions(&self) -> FaceConditions {
        self.faces
            .iter()
            .fold(FaceConditions::uniform(self.condition), |c, (&side, &f)| {
                c.with(side, f)
            })
    }
}

/// `[materials.NAME]`, tagged by `model`.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(tag = "model", rename_all = "snake_case")]
pub enum MaterialSection {
    /// Elastic-perfectly-plastic Drucker-Prager soil.
    DruckerPrager(DruckerPragerParameters),
    /// Weakly compressible water (Tait equation of state).
    Water(WaterParameters),
}

/// Initial stress of a block.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum InitialStress {
    /// Stress-free; gravity is applied suddenly at t = 0.
    #[default]
    Zero,
    /// Geostatic: `sigma_v = -rho g (top - y)`, horizontal `K0 sigma_v`.
    Geostatic,
    /// Hydrostatic: `sigma = -rho g (top - y) I`; for water the density follows from the
    /// equation of state.
    Hydrostatic,
}

/// `[[blocks]]`: a box filled with particles on the lattice.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BlockSection {
    /// Name of a material in `[materials]`.
    pub material: String,
    /// Lower corner, m.
    pub min: Vec<f64>,
    /// Upper corner, m.
    pub max: Vec<f64>,
    /// Initial velocity, m/s.
    #[serde(default)]
    pub velocity: Option<Vec<f64>>,
    /// `zero`, `geostatic` or `hydrostatic`.
    #[serde(default)]
    pub initial_stress: InitialStress,
    /// Lateral earth-pressure coefficient for `geostatic` (default Jaky's `1 - sin phi`).
    #[serde(default)]
    pub k0: Option<f64>,
    /// The top of the block's material, which fills the box below it (default: the box's top).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub surface: Option<SurfaceSection>,
    /// The part of the box the block fills, of a body's shapes (default: all of it).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub region: Option<RegionSection>,
}

/// `[settling]`: bring the ground to rest before the run (`simulation/settling.rs`).
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SettlingSection {
    /// Whether the scene settles first (default false).
    #[serde(default)]
    pub enabled: bool,
    /// Time over which gravity rises from zero, s (default 0.1), for a ground that starts
    /// stress-free; one whose blocks start under their weight takes gravity whole.
    #[serde(default = "default_settling_ramp")]
    pub ramp: f64,
    /// Viscous damping while settling, as a fraction of the critical damping of the ground's
    /// fundamental compression mode (default 1).
    #[serde(default = "default_settling_damping")]
    pub damping: f64,
    /// The settling ends once the kinetic energy is below this fraction of the material's
    /// potential energy above its lowest point (default 2e-8).
    #[serde(default = "default_settling_fraction")]
    pub kinetic_fraction: f64,
    /// The longest the settling may take, s (default 1).
    #[serde(default = "default_settling_max_time")]
    pub max_time: f64,
}

fn default_settling_ramp() -> f64 {
    0.1
}
fn default_settling_damping() -> f64 {
    1.0
}
fn default_settling_fraction() -> f64 {
    2e-8
}
fn default_settling_max_time() -> f64 {
    1.0
}

impl Default for SettlingSection {
    fn default() -> Self {
        SettlingSection {
            enabled: false,
            ramp: default_settling_ramp(),
            damping: default_settling_damping(),
            kinetic_fraction: default_settling_fraction(),
            max_time: default_settling_max_time(),
        }
    }
}

impl SettlingSection {
    /// The settings of an enabled stage for the blocks `blocks`: the ramp only if every block
    /// starts stress-free (a block under its weight would be out of balance under less gravity).
    pub fn settings(
        &self,
        blocks: &[BlockSection],
    ) -> Option<crate::simulation::settling::SettlingSettings> {
        let stress_free = blocks
            .iter()
            .all(|b| b.initial_stress == InitialStress::Zero);
        self.enabled
            .then_some(crate::simulation::settling::SettlingSettings {
                ramp: if stress_free { self.ramp } else { 0.0 },
                damping: self.damping,
                kinetic_fraction: self.kinetic_fraction,
                max_time: self.max_time,
            })
    }
}

/// `[blocks.surface]`: the ground's height `y = s(x, z)` over the horizontal plane (`s(x)` in
/// 2D), tagged by `kind`.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum SurfaceSection {
    /// A plane through `point` rising at `slope` degrees along x (and, in 3D, a second angle
    /// along z).
    Plane {
        /// A point of the plane, m.
        point: Vec<f64>,
        /// Rise along x (and z), degrees.
        slope: Vec<f64>,
    },
    /// A polyline `points = [[x, y], ...]`, x increasing, linear between the points (in 3D the
    /// same at every z).
    Profile {
        /// The profile's vertices, m.
        points: Vec<[f64; 2]>,
    },
    /// Heights sampled on a regular grid that spans `extent`, read from `file` (`.csv`, `.npy` or
    /// a greyscale `.png`); row 0 at the smallest z, column 0 at the smallest x.
    HeightMap {
        /// The file, relative to the scene's folder.
        file: String,
        /// `[[x_min, x_max]]` in 2D, `[[x_min, x_max], [z_min, z_max]]` in 3D: where the first
        /// and last samples lie, m.
        extent: Vec<[f64; 2]>,
        /// Distance between samples along x (and z), m: when given, checked against the extent.
        #[serde(default)]
        spacing: Option<Vec<f64>>,
        /// For an image: the heights of black and of white, m.
        #[serde(default)]
        heights: Option<[f64; 2]>,
        /// Added to every height, m (layers that share one map).
        #[serde(default)]
        offset: f64,
    },
}

/// The geometry of a `[[bodies]]` entry.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ShapeKind {
    /// Axis-aligned box: `min`, `max`.
    Box,
    /// Circle (2D) or sphere (3D): `centre`, `radius`.
    Ball,
    /// Cylinder along `axis`: `centre`, `radius`, `length`.
    Cylinder,
    /// Polygon (2D): `vertices`.
    Polygon,
    /// Closed triangle mesh (3D): `file` (OBJ or STL), `scale`, `offset`.
    Mesh,
}

/// How a `[[bodies]]` entry moves.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum MotionKind {
    /// `velocity` (or `velocity_schedule`) and `angular_velocity` imposed, except the degrees of
    /// freedom listed in `free`.
    #[default]
    Prescribed,
    /// Every degree of freedom under the forces (initial velocities as given).
    Free,
    /// Poses from the CSV file `table`.
    Table,
}

/// Declares a scene table that has a shape: its own fields first, then the geometry keys of the
/// shapes (`shape` and the keys each shape takes, every one optional but `shape`), declared here
/// once for the bodies and the cuts, with the [`Geometry`] view that reads them.
macro_rules! with_geometry {
    ($(#[$meta:meta])* pub struct $name:ident {
        $($(#[$field_meta:meta])* pub $field:ident : $ty:ty,)*
    }) => {
        $(#[$meta])*
        pub struct $name {
            $($(#[$field_meta])* pub $field: $ty,)*
            /// `box`, `ball`, `cylinder`, `polygon` (2D) or `mesh` (3D).
            pub shape: ShapeKind,
            /// Box lower corner, m.
            #[serde(default)]
            pub min: Option<Vec<f64>>,
            /// Box upper corner, m.
            #[serde(default)]
            pub max: Option<Vec<f64>>,
            /// Ball or cylinder centre, m.
            #[serde(default)]
            pub centre: Option<Vec<f64>>,
            /// Ball or cylinder radius, m.
            #[serde(default)]
            pub radius: Option<f64>,
            /// Cylinder length, m.
            #[serde(default)]
            pub length: Option<f64>,
            /// Cylinder axis: `x`, `y` or `z` (default `z`).
            #[serde(default)]
            pub axis: Option<String>,
            /// Polygon vertices `[[x, y], ...]`, m.
            #[serde(default)]
            pub vertices: Option<Vec<Vec<f64>>>,
            /// Mesh file (relative to the scene file).
            #[serde(default)]
            pub file: Option<String>,
            /// Mesh scale factor (default 1).
            #[serde(default)]
            pub scale: Option<f64>,
            /// Mesh offset after scaling, m.
            #[serde(default)]
            pub offset: Option<Vec<f64>>,
        }

        impl $name {
            /// The geometry keys.
            pub fn geometry(&self) -> Geometry<'_> {
                Geometry {
                    shape: self.shape,
                    min: &self.min,
                    max: &self.max,
                    centre: &self.centre,
                    radius: self.radius,
                    length: self.length,
                    axis: &self.axis,
                    vertices: &self.vertices,
                    file: &self.file,
                    scale: self.scale,
                    offset: &self.offset,
                }
            }
        }
    };
}

/// The geometry keys of a body or a cut (see [`BodySection`]).
#[derive(Clone, Copy, Debug)]
pub struct Geometry<'a> {
    pub shape: ShapeKind,
    pub min: &'a Option<Vec<f64>>,
    pub max: &'a Option<Vec<f64>>,
    pub centre: &'a Option<Vec<f64>>,
    pub radius: Option<f64>,
    pub length: Option<f64>,
    pub axis: &'a Option<String>,
    pub vertices: &'a Option<Vec<Vec<f64>>>,
    pub file: &'a Option<String>,
    pub scale: Option<f64>,
    pub offset: &'a Option<Vec<f64>>,
}

with_geometry! {
/// `[[bodies]]`: a rigid body of the shape its geometry keys give.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BodySection {
    /// Name, used in `bodies.csv`.
    pub name: String,
    /// Density, kg/m^3.
    pub density: f64,
    /// Friction angle `delta` of the body's surface against the material, degrees: a Coulomb
    /// surface that holds at most `tan(delta)` times its normal pressure in shear and slips
    /// beyond (a smooth rim, say). Absent: the surface is rough (no-slip), the shear limited
    /// only by the material's own strength.
    #[serde(default)]
    pub friction_angle: Option<f64>,
    /// `prescribed` (default), `free` or `table`.
    #[serde(default)]
    pub motion: MotionKind,
    /// Velocity of the centre of mass, m/s (default zero).
    #[serde(default)]
    pub velocity: Option<Vec<f64>>,
    /// Piecewise-linear velocity, rows `[t, vx, vy(, vz)]` sorted by time.
    #[serde(default)]
    pub velocity_schedule: Option<Vec<Vec<f64>>>,
    /// Angular velocity, rad/s: `[wz]` in 2D, `[wx, wy, wz]` in 3D (default zero).
    #[serde(default)]
    pub angular_velocity: Option<Vec<f64>>,
    /// For `prescribed`: degrees of freedom that move under the forces instead
    /// (`x`, `y`, `z`, `rx`, `ry`, `rz`).
    #[serde(default)]
    pub free: Vec<String>,
    /// For `table`: CSV file (relative to the scene file) with columns
    /// `time,x,y,angle` (2D, angle about z in rad) or `time,x,y,z,rx,ry,rz` (3D rotation vector).
    #[serde(default)]
    pub table: Option<String>,
}
}

with_geometry! {
/// A region of a body's shapes and geometry keys: a `[[cuts]]` entry, taken out of every block
/// and left empty (a trench, a crater, a cave), or a block's `region`, the part of its box it
/// fills (a mound, a closed mesh filled like a body).
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RegionSection {}
}

/// `[sleep]`: material at rest, far from anything moving, stops being integrated until motion
/// comes near (`simulation/sleep/`).
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SleepSection {
    /// Whether material sleeps (default false).
    #[serde(default)]
    pub enabled: bool,
    /// Speed below which a particle is at rest, m/s (default 0.0003).
    #[serde(default = "default_sleep_speed")]
    pub speed: f64,
    /// How long a particle and its surroundings must have been at rest before it sleeps, s
    /// (default 0.02).
    #[serde(default = "default_sleep_settle_time")]
    pub settle_time: f64,
    /// The wake margin, in kernel supports (default 2).
    #[serde(default = "default_sleep_margin")]
    pub margin: u32,
    /// Speed at which an awake particle wakes sleeping material within the margin, m/s, at
    /// least `speed` (default: `speed`). Above `speed` the set has hysteresis: a particle still
    /// falls asleep below `speed`, but what moves slower than this keeps awake only what is
    /// awake, and weak waves do not wake the sleeping bed.
    #[serde(default)]
    pub wake_speed: Option<f64>,
    /// Time over which a particle's velocity is averaged before it is compared with `speed`,
    /// s (default 0: the velocity itself). An average over a few periods of the bed's elastic
    /// ringing lets soil that only rings sleep, while soil that creeps stays awake.
    #[serde(default)]
    pub average: f64,
    /// A zone about each moving body, in body radii beyond it (the radius of the ball about its
    /// centre of mass that holds it), in which material stays awake whatever its speed
    /// (default 0: none): the slowly creeping ground a body loads.
    #[serde(default)]
    pub body_zone: f64,
    /// `[start, end]`, s: run this window twice from the state at `start`, with and without
    /// sleeping, print how far the bodies' forces and positions differ, and go on with sleeping.
    #[serde(default)]
    pub check: Option<[f64; 2]>,
}

impl Default for SleepSection {
    fn default() -> Self {
        SleepSection {
            enabled: false,
            speed: default_sleep_speed(),
            settle_time: default_sleep_settle_time(),
            margin: default_sleep_margin(),
            wake_speed: None,
            average: 0.0,
            body_zone: 0.0,
            check: None,
        }
    }
}

fn default_sleep_speed() -> f64 {
    crate::simulation::sleep::SleepSettings::DEFAULT.speed
}

fn default_sleep_settle_time() -> f64 {
    crate::simulation::sleep::SleepSettings::DEFAULT.settle_time
}

fn default_sleep_margin() -> u32 {
    crate::simulation::sleep::SleepSettings::DEFAULT.margin
}

/// `[stabilisation]`.
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StabilisationSection {
    /// Monaghan artificial viscosity.
    #[serde(default)]
    pub artificial_viscosity: ArtificialViscositySection,
    /// Linear viscous damping.
    #[serde(default)]
    pub damping: DampingSection,
    /// Stress regularisation (the linear fit or the Shepard average).
    #[serde(default)]
    pub regularisation: RegularisationSection,
    /// XSPH position update.
    #[serde(default)]
    pub xsph: XsphSection,
    /// delta-SPH density diffusion of water.
    #[serde(default)]
    pub density_diffusion: DensityDiffusionSection,
    /// What sets the soil density.
    #[serde(default)]
    pub soil_density: SoilDensitySection,
}

/// `[stabilisation.soil_density]`: `method = "elastic_strain"` (default), `"continuity"`, or
/// `"shepard"` with `every = N` (see [`crate::materials::soil::density`]).
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SoilDensitySection {
    /// The treatment.
    #[serde(default)]
    pub method: SoilDensityMethod,
    /// Period in steps of the Shepard re-initialisation (`shepard` only).
    #[serde(default)]
    pub every: Option<u64>,
}

/// The `method` of `[stabilisation.soil_density]`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SoilDensityMethod {
    /// The density of the particle's stress.
    #[default]
    ElasticStrain,
    /// The continuity equation alone.
    Continuity,
    /// The continuity equation with a periodic Shepard re-initialisation.
    Shepard,
}

impl SoilDensitySection {
    /// The treatment the section describes (validated: `every` is given for `shepard` only).
    pub fn treatment(&self) -> SoilDensity {
        match self.method {
            SoilDensityMethod::ElasticStrain => SoilDensity::ElasticStrain,
            SoilDensityMethod::Continuity => SoilDensity::Continuity,
            SoilDensityMethod::Shepard => SoilDensity::Shepard {
                every: self.every.unwrap_or(1),
            },
        }
    }
}

/// `[stabilisation.density_diffusion]`.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct DensityDiffusionSection {
    /// Switch.
    pub enabled: bool,
    /// Coefficient `delta` (Molteni & Colagrossi 2009 use 0.1).
    pub delta: f64,
    /// Subtract the hydrostatic density difference (Fourtakas et al. 2019).
    pub hydrostatic_correction: bool,
}

impl Default for DensityDiffusionSection {
    fn default() -> Self {
        DensityDiffusionSection {
            enabled: true,
            delta: 0.1,
            hydrostatic_correction: true,
        }
    }
}

/// `[stabilisation.artificial_viscosity]`.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ArtificialViscositySection {
    /// Switch.
    pub enabled: bool,
    /// Linear coefficient.
    pub alpha: f64,
    /// Quadratic coefficient.
    pub beta: f64,
}

impl Default for ArtificialViscositySection {
    fn default() -> Self {
        ArtificialViscositySection {
            enabled: true,
            alpha: 0.1,
            beta: 0.1,
        }
    }
}

/// `[stabilisation.damping]`.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct DampingSection {
    /// Switch.
    pub enabled: bool,
    /// Non-dimensional coefficient `xi` in `mu = xi sqrt(E/(rho h^2))`.
    pub coefficient: f64,
}

impl Default for DampingSection {
    fn default() -> Self {
        DampingSection {
            enabled: false,
            coefficient: 5e-5,
        }
    }
}

/// `[stabilisation.regularisation]`.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RegularisationSection {
    /// Switch.
    pub enabled: bool,
    /// Period in steps.
    pub every: u64,
    /// The filter: the linear fit (default) or the paper's Shepard average.
    pub filter: StressFilter,
}

impl Default for RegularisationSection {
    fn default() -> Self {
        RegularisationSection {
            enabled: true,
            every: 10,
            filter: StressFilter::default(),
        }
    }
}

/// `[stabilisation.xsph]`.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct XsphSection {
    /// Switch.
    pub enabled: bool,
    /// Coefficient `epsilon`.
    pub epsilon: f64,
}

impl Default for XsphSection {
    fn default() -> Self {
        XsphSection {
            enabled: true,
            epsilon: 0.5,
        }
    }
}

/// `[output]`.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct OutputSection {
    /// Simulated time between ParaView frames, s (0: first and last only).
    pub interval: f64,
    /// Simulated time between probe samples, s (default: `interval / 10`).
    pub probe_interval: Option<f64>,
    /// Write VTK frames.
    pub vtk: bool,
    /// Write `final.png` coloured by equivalent strain.
    pub png: bool,
}

impl Default for OutputSection {
    fn default() -> Self {
        OutputSection {
            interval: 0.05,
            probe_interval: None,
            vtk: true,
            png: true,
        }
    }
}

/// A field that can be sampled.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Field {
    /// Stress components, Pa.
    Sxx,
    /// .
    Syy,
    /// .
    Szz,
    /// .
    Sxy,
    /// .
    Sxz,
    /// .
    Syz,
    /// Mean pressure `-(sxx + syy + szz)/3`, Pa.
    P,
    /// Density.
    Rho,
    /// Velocity components.
    Vx,
    /// .
    Vy,
    /// .
    Vz,
    /// Equivalent total strain.
    EpsEq,
    /// Equivalent plastic strain.
    EpsP,
    /// Position components.
    X,
    /// .
    Y,
    /// .
    Z,
}

/// A scalar of the whole system.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum GlobalQuantity {
    /// `sum m v^2 / 2`, J (J/m in 2D).
    KineticEnergy,
    /// `sum m (-g . x)`, J (J/m in 2D).
    PotentialEnergy,
    /// Kinetic plus potential.
    MechanicalEnergy,
    /// Highest point of the soil, m.
    MaxHeight,
    /// Largest particle speed, m/s.
    MaxSpeed,
    /// Surge front of the water: largest x of a water particle with another water particle
    /// behind it (smaller x) within the kernel support, m.
    SurgeFront,
    /// Share of the material particles that are awake (1 where nothing sleeps, see `[sleep]`).
    AwakeShare,
}

/// `[[probes]]`, tagged by `type`.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(tag = "type", rename_all = "snake_case", deny_unknown_fields)]
pub enum ProbeSection {
    /// Kernel (Shepard) interpolation of a field of the material (soil and water) at a fixed
    /// point.
    Point {
        /// Column name in probes.csv.
        name: String,
        /// Where, m.
        at: Vec<f64>,
        /// What.
        field: Field,
    },
    /// A field of the particle nearest to `at` at t = 0, followed as it moves.
    Particle {
        /// Column name.
        name: String,
        /// Where the particle starts, m.
        at: Vec<f64>,
        /// What.
        field: Field,
    },
    /// A pressure sensor (or earth pressure cell) of diameter `diameter` set in a wall: the normal
    /// stress on its face, `-n . sigma . n` (positive in compression, as a pressure cell reads),
    /// averaged over the face, Pa. The face is centred at `at` and faces the material along
    /// `normal`: a segment of that length across `normal` in 2D, a disc in 3D. At each point of
    /// the face the stress is the material's Shepard interpolation, each particle's value
    /// carried to the face with the equilibrium gradient along the normal; a point with no
    /// material within the kernel's reach is dry and reads the ambient zero.
    Sensor {
        /// Column name.
        name: String,
        /// Centre of the sensor's face, m.
        at: Vec<f64>,
        /// Direction from the wall into the material (normalised when read).
        normal: Vec<f64>,
        /// Diameter of the sensing face, m.
        diameter: f64,
    },
    /// A global quantity.
    Global {
        /// Column name.
        name: String,
        /// What.
        quantity: GlobalQuantity,
    },
    /// Height of the soil surface above the floor at abscissa `x`.
    SurfaceHeight {
        /// Column name.
        name: String,
        /// Abscissa, m.
        x: f64,
    },
    /// Run-out of a soil deposit: the largest x where the deposit is at least `thickness` thick
    /// (the soil volume over a strip one spacing wide, divided by its width), m. A thickness in
    /// metres, not in particle layers, so that the measure does not change with the spacing.
    Runout {
        /// Column name.
        name: String,
        /// Least deposit thickness, m.
        thickness: f64,
    },
}

impl ProbeSection {
    /// Column name.
    pub fn name(&self) -> &str {
        match self {
            ProbeSection::Point { name, .. }
            | ProbeSection::Particle { name, .. }
            | ProbeSection::Sensor { name, .. }
            | ProbeSection::Global { name, .. }
            | ProbeSection::SurfaceHeight { name, .. }
            | ProbeSection::Runout { name, .. } => name,
        }
    }
}

pub(crate) fn default_integrator() -> IntegratorKind {
    IntegratorKind::LeapFrog
}

pub(crate) fn default_kernel() -> KernelKind {
    KernelKind::WendlandC2
}

pub(crate) fn default_smoothing_ratio() -> f64 {
    1.5
}

pub(crate) fn default_cfl() -> f64 {
    0.2
}

pub(crate) fn default_precision() -> crate::gpu::Precision {
    crate::gpu::Precision::F64
}

pub(crate) fn default_neighbour_skin() -> f64 {
    0.1
}

pub(crate) fn default_reorder_every() -> u64 {
    20
}
