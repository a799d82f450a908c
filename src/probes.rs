//! Probes: time series a scene asks for, sampled during a run and written to `probes.csv`.
//!
//! Global measures of the soil mass (energies, run-out, height) live here too, since the
//! validation compares them with published numbers.

use crate::kernel::Kernel;
use crate::materials::invariants::mean_pressure;
use crate::math::{Vector, from_3d, to_3d};
use crate::neighbour::CellGrid;
use crate::parallel::ordered_sum;
use crate::particles::{Kind, Particles};
use crate::scenes::schema::{Field, GlobalQuantity, ProbeSection};
use nalgebra::Vector3;

/// The value of `field` at particle `i`.
pub fn field_value<const D: usize>(p: &Particles<D>, i: usize, field: Field) -> f64 {
    let s = &p.state;
    let comp = |v: &Vector<D>, a: usize| if a < D { v[a] } else { 0.0 };
    let sig = &s.sigma[i];
    match field {
        Field::Sxx => sig[(0, 0)],
        Field::Syy => sig[(1, 1)],
        Field::Szz => sig[(2, 2)],
        Field::Sxy => sig[(0, 1)],
        Field::Sxz => sig[(0, 2)],
        Field::Syz => sig[(1, 2)],
        Field::P => mean_pressure(sig),
        Field::Rho => s.rho[i],
        Field::Vx => comp(&s.v[i], 0),
        Field::Vy => comp(&s.v[i], 1),
        Field::Vz => comp(&s.v[i], 2),
        Field::EpsEq => s.eps_eq[i],
        Field::EpsP => s.eps_p[i],
        Field::X => comp(&s.x[i], 0),
        Field::Y => comp(&s.x[i], 1),
        Field::Z => comp(&s.x[i], 2),
    }
}

/// Shepard kernel interpolation of `field` over the material particles (soil and water) at
/// point `at` (NaN if no material is near). Near a wall the Shepard normalisation makes up for
/// the missing part of the support, so a wall pressure is the pressure of the adjacent fluid.
pub fn interpolate<const D: usize>(
    p: &Particles<D>,
    grid: &CellGrid<D>,
    kernel: &Kernel,
    at: &Vector<D>,
    field: Field,
) -> f64 {
    shepard(p, grid, kernel, at, |j| field_value(p, j, field))
}

/// Shepard kernel interpolation at `at` of the value `value(j)` of the material particles `j`
/// (NaN if no material is near).
fn shepard<const D: usize>(
    p: &Particles<D>,
    grid: &CellGrid<D>,
    kernel: &Kernel,
    at: &Vector<D>,
    value: impl Fn(usize) -> f64,
) -> f64 {
    let mut sum = 0.0;
    let mut weight = 0.0;
    grid.for_each_neighbour(at, &p.state.x, kernel.support_radius(), |j, _, r2| {
        if p.kind[j].is_material() {
            let w = p.mass[j] / p.state.rho[j] * kernel.value(r2.sqrt());
            sum += w * value(j);
            weight += w;
        }
    });
    if weight > 0.0 { sum / weight } else { f64::NAN }
}

/// Sample points across a sensor's face, per direction (midpoints of equal cells; in 3D those
/// of a square lattice that lie in the disc): finer than any kernel, whose smoothing then
/// decides what the face sees.
const SENSOR_POINTS: usize = 16;

/// A pressure sensor's face: its sample points and unit normal (see `ProbeSection::Sensor`).
#[derive(Clone, Debug)]
pub struct SensorFace<const D: usize> {
    /// Points of the face, m.
    pub points: Vec<Vector<D>>,
    /// Unit normal into the material.
    pub normal: Vector<D>,
}

impl<const D: usize> SensorFace<D> {
    /// The face of diameter `diameter` centred at `at` facing along `normal` (not zero): a
    /// segment across the normal in 2D, a disc in 3D.
    pub fn new(at: &Vector<D>, normal: &Vector<D>, diameter: f64) -> Self {
        let n = to_3d(&normal.normalize());
        // Two unit tangents: the first in the plane of the normal and x or y (so in the plane
        // of a 2D scene), the second across both.
        let helper = if n.x.abs() < 0.9 {
            Vector3::x()
        } else {
            Vector3::y()
        };
        let across = (helper - n * helper.dot(&n)).normalize();
        let second = n.cross(&across);
        let offset = |k: usize| ((k as f64 + 0.5) / SENSOR_POINTS as f64 - 0.5) * diameter;
        let centre = to_3d(at);
        let mut points = Vec::new();
        for a in 0..SENSOR_POINTS {
            if D == 2 {
                points.push(from_3d(&(centre + across * offset(a))));
                continue;
            }
            for b in 0..SENSOR_POINTS {
                let (u, v) = (offset(a), offset(b));
                if u * u + v * v <= 0.25 * diameter * diameter {
                    points.push(from_3d(&(centre + across * u + second * v)));
                }
            }
        }
        Self {
            points,
            normal: from_3d(&n),
        }
    }

    /// The normal stress on the face, `-n . sigma . n` (compression positive), averaged over its
    /// points; a point with no material near reads zero. Each material particle's value is
    /// carried to the point along the normal with the equilibrium gradient of the normal stress
    /// at a wall without shear, `d sigma_nn / dn = -rho g . n` (the body-force term of the wall
    /// extrapolation, Adami et al. 2012): the kernel's neighbours of a point on a wall all lie on
    /// one side of it, so that a sensor in a floor would otherwise read the stress at their
    /// centroid, about a spacing above it.
    pub fn reading(
        &self,
        p: &Particles<D>,
        grid: &CellGrid<D>,
        kernel: &Kernel,
        gravity: &Vector<D>,
    ) -> f64 {
        let n = to_3d(&self.normal);
        let g_n = gravity.dot(&self.normal);
        let total: f64 = self
            .points
            .iter()
            .map(|at| {
                let pressure = |j: usize| {
                    let along = self.normal.dot(&(at - p.state.x[j]));
                    -n.dot(&(p.state.sigma[j] * n)) + p.state.rho[j] * g_n * along
                };
                shepard(p, grid, kernel, at, pressure)
            })
            .map(|v| if v.is_nan() { 0.0 } else { v })
            .sum();
        total / self.points.len() as f64
    }
}

/// The surge front of the water: the largest abscissa of a water particle that has another water
/// particle behind it (smaller x) within the kernel support, plus half a spacing for the edge of
/// its lattice cell; detached droplets ahead of the front do not count. NaN without water.
pub fn surge_front<const D: usize>(
    p: &Particles<D>,
    grid: &CellGrid<D>,
    kernel: &Kernel,
    spacing: f64,
) -> f64 {
    let x = &p.state.x;
    let mut water: Vec<usize> = (0..p.len()).filter(|&i| p.kind[i] == Kind::Water).collect();
    water.sort_unstable_by(|&a, &b| x[b][0].total_cmp(&x[a][0]));
    water
        .into_iter()
        .find(|&i| {
            let mut behind = false;
            grid.for_each_neighbour(&x[i], x, kernel.support_radius(), |j, _, _| {
                behind |= j != i && p.kind[j] == Kind::Water && x[j][0] < x[i][0];
            });
            behind
        })
        .map_or(f64::NAN, |i| x[i][0] + 0.5 * spacing)
}

/// `sum m (-g . x)` over the material particles (zero at the origin).
pub fn potential_energy<const D: usize>(p: &Particles<D>, gravity: &Vector<D>) -> f64 {
    ordered_sum(p.len(), |i| {
        if p.kind[i].is_material() {
            -p.mass[i] * gravity.dot(&p.state.x[i])
        } else {
            0.0
        }
    })
}

/// Soil surface geometry on columns of width `dx` along x, measured from the floor `floor_y`.
#[derive(Clone, Debug)]
pub struct Profile {
    /// Left edge of column 0.
    pub x0: f64,
    /// Column width.
    pub dx: f64,
    /// Particle layers in each column (particles per lattice row across z in 3D).
    pub layers: Vec<f64>,
    /// Height of the soil surface above the floor in each column (0 if empty).
    pub height: Vec<f64>,
}

/// Columns of the soil: count and top of the particles in each `dx`-wide column from `x0`.
/// In 3D the count is divided by the number of lattice rows across `depth`.
pub fn surface_profile<const D: usize>(
    p: &Particles<D>,
    x0: f64,
    x1: f64,
    dx: f64,
    floor_y: f64,
    depth: f64,
) -> Profile {
    let n = ((x1 - x0) / dx).ceil().max(1.0) as usize;
    let rows = if D == 3 {
        (depth / dx).round().max(1.0)
    } else {
        1.0
    };
    let mut layers = vec![0.0; n];
    let mut height = vec![0.0f64; n];
    for i in 0..p.len() {
        if p.kind[i] != Kind::Soil {
            continue;
        }
        let x = p.state.x[i];
        let c = ((x[0] - x0) / dx).floor();
        if c < 0.0 || c >= n as f64 {
            continue;
        }
        let c = c as usize;
        layers[c] += 1.0 / rows;
        height[c] = height[c].max(x[1] - floor_y + 0.5 * dx);
    }
    Profile {
        x0,
        dx,
        layers,
        height,
    }
}

impl Profile {
    /// The abscissa at which the deposit thins below `thickness`, or NaN if it is nowhere that
    /// thick. The thickness of a column is its particle layers times the spacing (the soil's
    /// volume over the column's width, whatever gaps it has), taken at the column's centre; past
    /// the last column at least `thickness` thick it is interpolated linearly to the next one, so
    /// that the measure moves continuously rather than in steps of one spacing.
    pub fn runout(&self, thickness: f64) -> f64 {
        let t = |c: usize| self.layers[c] * self.dx;
        let Some(c) = (0..self.layers.len()).rev().find(|&c| t(c) >= thickness) else {
            return f64::NAN;
        };
        let centre = self.x0 + (c as f64 + 0.5) * self.dx;
        let next = if c + 1 < self.layers.len() {
            t(c + 1)
        } else {
            0.0
        };
        centre + self.dx * (t(c) - thickness) / (t(c) - next)
    }

    /// Surface height of the column containing `x`.
    pub fn height_at(&self, x: f64) -> f64 {
        let c = ((x - self.x0) / self.dx).floor();
        if c < 0.0 || c as usize >= self.height.len() {
            return 0.0;
        }
        self.height[c as usize]
    }
}

/// A probe ready to sample.
#[derive(Clone, Debug)]
pub enum Probe<const D: usize> {
    /// Interpolated field at a point.
    Point(Vector<D>, Field),
    /// Field of a followed particle (by identity).
    Particle(u32, Field),
    /// Mean normal stress on a sensor's face.
    Sensor(SensorFace<D>),
    /// Global quantity.
    Global(GlobalQuantity),
    /// Surface height at an abscissa.
    SurfaceHeight(f64),
    /// Run-out at a least deposit thickness.
    Runout(f64),
}

/// What the probes need to know about the scene geometry.
#[derive(Clone, Debug)]
pub struct ProbeGeometry<const D: usize> {
    /// Domain lower corner (the floor is at `lower[1]`).
    pub lower: Vector<D>,
    /// Domain upper corner.
    pub upper: Vector<D>,
    /// Lattice spacing.
    pub spacing: f64,
    /// Gravity.
    pub gravity: Vector<D>,
}

impl<const D: usize> Probe<D> {
    /// Resolves a scene probe against the initial particles.
    pub fn from_section(section: &ProbeSection, p: &Particles<D>) -> Self {
        let vec = |at: &[f64]| crate::math::vector_from_slice::<D>(at).expect("validated");
        match section {
            ProbeSection::Point { at, field, .. } => Probe::Point(vec(at), *field),
            ProbeSection::Particle { at, field, .. } => {
                let target = vec(at);
                let nearest = (0..p.len())
                    .filter(|&i| p.kind[i].is_material())
                    .min_by(|&a, &b| {
                        let da = (p.state.x[a] - target).norm_squared();
                        let db = (p.state.x[b] - target).norm_squared();
                        da.total_cmp(&db)
                    })
                    .map_or(0, |i| p.id[i]);
                Probe::Particle(nearest, *field)
            }
            ProbeSection::Sensor {
                at,
                normal,
                diameter,
                ..
            } => Probe::Sensor(SensorFace::new(&vec(at), &vec(normal), *diameter)),
            ProbeSection::Global { quantity, .. } => Probe::Global(*quantity),
            ProbeSection::SurfaceHeight { x, .. } => Probe::SurfaceHeight(*x),
            ProbeSection::Runout { thickness, .. } => Probe::Runout(*thickness),
        }
    }

    /// The probe's current value (the grid must be built on the current positions).
    pub fn sample(
        &self,
        p: &Particles<D>,
        grid: &CellGrid<D>,
        kernel: &Kernel,
        geo: &ProbeGeometry<D>,
    ) -> f64 {
        let profile = || {
            let depth = if D == 3 {
                geo.upper[2] - geo.lower[2]
            } else {
                1.0
            };
            surface_profile(
                p,
                geo.lower[0],
                geo.upper[0],
                geo.spacing,
                geo.lower[1],
                depth,
            )
        };
        match self {
            Probe::Point(at, field) => interpolate(p, grid, kernel, at, *field),
            Probe::Particle(id, field) => p
                .index_of(*id)
                .map_or(f64::NAN, |i| field_value(p, i, *field)),
            Probe::Sensor(face) => face.reading(p, grid, kernel, &geo.gravity),
            Probe::Global(q) => match q {
                GlobalQuantity::KineticEnergy => p.kinetic_energy(),
                GlobalQuantity::PotentialEnergy => potential_energy(p, &geo.gravity),
                GlobalQuantity::MechanicalEnergy => {
                    p.kinetic_energy() + potential_energy(p, &geo.gravity)
                }
                GlobalQuantity::MaxHeight => profile().height.iter().copied().fold(0.0, f64::max),
                GlobalQuantity::MaxSpeed => crate::integrators::time_step::max_speed(p),
                GlobalQuantity::SurgeFront => surge_front(p, grid, kernel, geo.spacing),
                GlobalQuantity::AwakeShare => crate::simulation::sleep::awake_share(p),
            },
            Probe::SurfaceHeight(x) => profile().height_at(*x),
            Probe::Runout(thickness) => profile().runout(*thickness),
        }
    }
}
