//! From a `[[bodies]]` entry to a body's geometry and motion, with the scene errors a user sees
//! for a malformed one (missing or extra keys for its shape, an unreadable or open mesh, a bad
//! table).

use super::SceneError;
use super::footprint::{bounds_of, check_memory};
use super::schema::{BodySection, Geometry, MotionKind, Scene, ShapeKind};
use crate::math::{Vector, vector_from_slice};
use crate::rigid::mesh::TriangleMesh;
use crate::rigid::motion::dof_index;
use crate::rigid::{Motion, Schedule, Shape, Trajectory};
use nalgebra::Vector3;
use std::path::Path;

fn vector<const D: usize>(key: String, v: &Option<Vec<f64>>) -> Result<Vector<D>, SceneError> {
    let v = v
        .as_ref()
        .ok_or_else(|| SceneError::new(&key, "required for this shape"))?;
    if v.iter().any(|c| !c.is_finite()) {
        return Err(SceneError::new(key, "components must be finite numbers"));
    }
    vector_from_slice(v).ok_or_else(|| {
        SceneError::new(
            &key,
            format!("expected {D} components for a {D}D scene, got {}", v.len()),
        )
    })
}

fn length(key: String, v: Option<f64>) -> Result<f64, SceneError> {
    match v {
        Some(x) if x > 0.0 && x.is_finite() => Ok(x),
        Some(x) => Err(SceneError::new(key, format!("must be positive (got {x})"))),
        None => Err(SceneError::new(key, "required for this shape")),
    }
}

/// The geometry of body `i`.
pub fn body_shape<const D: usize>(i: usize, b: &BodySection) -> Result<Shape<D>, SceneError> {
    shape_of(&format!("bodies[{i}]"), b.geometry())
}

/// The shape the geometry keys `b` give (a body's or a cut's), errors named under `prefix`.
pub fn shape_of<const D: usize>(prefix: &str, b: Geometry<'_>) -> Result<Shape<D>, SceneError> {
    let key = |k: &str| format!("{prefix}.{k}");
    Ok(match b.shape {
        ShapeKind::Box => {
            let (min, max) = (vector(key("min"), b.min)?, vector(key("max"), b.max)?);
            if (0..D).any(|a| max[a] <= min[a]) {
                return Err(SceneError::new(
                    key("max"),
                    "must exceed the body's min in every component",
                ));
            }
            Shape::Box { min, max }
        }
        ShapeKind::Ball => Shape::Ball {
            centre: vector(key("centre"), b.centre)?,
            radius: length(key("radius"), b.radius)?,
        },
        ShapeKind::Cylinder => {
            let axis = match b.axis.as_deref().unwrap_or("z") {
                "x" => 0,
                "y" => 1,
                "z" => 2,
                other => {
                    return Err(SceneError::new(
                        key("axis"),
                        format!("must be x, y or z (got `{other}`)"),
                    ));
                }
            };
            Shape::Cylinder {
                centre: vector(key("centre"), b.centre)?,
                radius: length(key("radius"), b.radius)?,
                length: if D == 2 && axis == 2 {
                    b.length.unwrap_or(1.0)
                } else {
                    length(key("length"), b.length)?
                },
                axis,
            }
        }
        ShapeKind::Polygon => {
            if D != 2 {
                return Err(SceneError::new(
                    key("shape"),
                    "a polygon is a 2D shape (use a mesh in 3D)",
                ));
            }
            let v = b
                .vertices
                .as_ref()
                .ok_or_else(|| SceneError::new(key("vertices"), "required for a polygon"))?;
            if v.len() < 3
                || v.iter()
                    .any(|p| p.len() != 2 || p.iter().any(|c| !c.is_finite()))
            {
                return Err(SceneError::new(
                    key("vertices"),
                    "needs at least three [x, y] pairs of finite numbers",
                ));
            }
            Shape::Polygon {
                vertices: v.iter().map(|p| [p[0], p[1]]).collect(),
            }
        }
        ShapeKind::Mesh => {
            if D != 3 {
                return Err(SceneError::new(
                    key("shape"),
                    "a mesh is a 3D shape (use a polygon in 2D)",
                ));
            }
            let file = b
                .file
                .as_ref()
                .ok_or_else(|| SceneError::new(key("file"), "required for a mesh"))?;
            let offset = match b.offset {
                Some(_) => vector::<3>(key("offset"), b.offset)?.into(),
                None => [0.0; 3],
            };
            let scale = match b.scale {
                Some(_) => length(key("scale"), b.scale)?,
                None => 1.0,
            };
            let mesh = TriangleMesh::load(Path::new(file), scale, offset)
                .map_err(|e| SceneError::new(key("file"), e.0))?;
            Shape::Mesh(mesh)
        }
    })
}

/// The motion of body `i`.
pub fn body_motion<const D: usize>(i: usize, b: &BodySection) -> Result<Motion<D>, SceneError> {
    let key = |k: &str| format!("bodies[{i}].{k}");
    if b.motion == MotionKind::Table {
        let file = b
            .table
            .as_ref()
            .ok_or_else(|| SceneError::new(key("table"), "required for motion = \"table\""))?;
        return read_trajectory(Path::new(file)).map_err(|e| SceneError::new(key("table"), e));
    }
    let velocity = match (&b.velocity, &b.velocity_schedule) {
        (Some(_), Some(_)) => {
            return Err(SceneError::new(
                key("velocity_schedule"),
                "give either `velocity` or `velocity_schedule`, not both",
            ));
        }
        (Some(_), None) => Schedule::constant(vector(key("velocity"), &b.velocity)?),
        (None, Some(rows)) => {
            let mut parsed = Vec::new();
            for (r, row) in rows.iter().enumerate() {
                let k = format!("bodies[{i}].velocity_schedule[{r}]");
                if row.len() != D + 1 || row.iter().any(|c| !c.is_finite()) {
                    return Err(SceneError::new(
                        k,
                        format!(
                            "a row is [t, {}] of finite numbers",
                            ["vx", "vy", "vz"][..D].join(", ")
                        ),
                    ));
                }
                if parsed.last().is_some_and(|&(t, _)| row[0] < t) {
                    return Err(SceneError::new(k, "rows must be sorted by time"));
                }
                parsed.push((row[0], Vector::<D>::from_column_slice(&row[1..])));
            }
            if parsed.is_empty() {
                return Err(SceneError::new(key("velocity_schedule"), "needs a row"));
            }
            Schedule::new(parsed)
        }
        (None, None) => Schedule::constant(Vector::<D>::zeros()),
    };
    let angular_velocity = match &b.angular_velocity {
        None => Vector3::zeros(),
        Some(w) => {
            let expected = if D == 2 { 1 } else { 3 };
            if w.len() != expected || w.iter().any(|c| !c.is_finite()) {
                return Err(SceneError::new(
                    key("angular_velocity"),
                    if D == 2 {
                        "expected [wz] (rad/s) in 2D".to_string()
                    } else {
                        "expected [wx, wy, wz] (rad/s) in 3D".to_string()
                    },
                ));
            }
            if D == 2 {
                Vector3::new(0.0, 0.0, w[0])
            } else {
                Vector3::new(w[0], w[1], w[2])
            }
        }
    };
    let mut free = [b.motion == MotionKind::Free; 6];
    for name in &b.free {
        let dof = dof_index(name).filter(|&d| D == 3 || matches!(d, 0 | 1 | 5));
        match dof {
            Some(d) => free[d] = true,
            None => {
                return Err(SceneError::new(
                    key("free"),
                    format!(
                        "unknown degree of freedom `{name}` (in {D}D: {})",
                        if D == 2 {
                            "x, y, rz"
                        } else {
                            "x, y, z, rx, ry, rz"
                        }
                    ),
                ));
            }
        }
    }
    Ok(Motion::Driven {
        velocity,
        angular_velocity,
        free,
    })
}

/// Reads a pose table: header, then rows `time,x,y,angle` (2D) or `time,x,y,z,rx,ry,rz` (3D).
fn read_trajectory<const D: usize>(path: &Path) -> Result<Motion<D>, String> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| format!("cannot read {}: {e}", path.display()))?;
    let columns = if D == 2 { 4 } else { 7 };
    let mut rows: Vec<(f64, Vector<D>, Vector3<f64>)> = Vec::new();
    for (n, line) in text.lines().enumerate().skip(1) {
        if line.trim().is_empty() {
            continue;
        }
        let values: Result<Vec<f64>, _> =
            line.split(',').map(|c| c.trim().parse::<f64>()).collect();
        let values = match values {
            Ok(v) if v.len() == columns && v.iter().all(|c| c.is_finite()) => v,
            _ => {
                return Err(format!(
                    "{} line {}: expected {columns} numbers ({})",
                    path.display(),
                    n + 1,
                    if D == 2 {
                        "time,x,y,angle"
                    } else {
                        "time,x,y,z,rx,ry,rz"
                    }
                ));
            }
        };
        if rows.last().is_some_and(|r| values[0] <= r.0) {
            return Err(format!(
                "{} line {}: times must increase",
                path.display(),
                n + 1
            ));
        }
        let x = Vector::<D>::from_column_slice(&values[1..1 + D]);
        let r = if D == 2 {
            Vector3::new(0.0, 0.0, values[3])
        } else {
            Vector3::new(values[4], values[5], values[6])
        };
        rows.push((values[0], x, r));
    }
    if rows.is_empty() {
        return Err(format!("{}: the table has no rows", path.display()));
    }
    Ok(Motion::Table(Trajectory::new(rows)))
}

/// Checks every body of a scene of dimension `D` (its name, density and shape; then, with the
/// bodies' boxes, that the scene fits in memory; then each body inside the domain, holding
/// particles at the spacing, not overlapping another, and its motion).
pub fn check_bodies<const D: usize>(scene: &Scene) -> Result<(), SceneError> {
    let bodies = &scene.bodies;
    let (lower, upper) = (&scene.domain.min, &scene.domain.max);
    let dx = scene.simulation.spacing;
    let mut names = std::collections::HashSet::new();
    let mut shapes = Vec::with_capacity(bodies.len());
    for (i, b) in bodies.iter().enumerate() {
        if !(b.density > 0.0 && b.density.is_finite()) {
            return Err(SceneError::new(
                format!("bodies[{i}].density"),
                format!("must be positive (got {})", b.density),
            ));
        }
        if !names.insert(b.name.as_str()) || b.name.contains(',') || b.name.is_empty() {
            return Err(SceneError::new(
                format!("bodies[{i}].name"),
                format!("`{}` must be non-empty, without commas, and unique", b.name),
            ));
        }
        if let Some(delta) = b.friction_angle
            && !(0.0..90.0).contains(&delta)
        {
            return Err(SceneError::new(
                format!("bodies[{i}].friction_angle"),
                format!("must be at least 0 and below 90 degrees (got {delta})"),
            ));
        }
        shapes.push(body_shape::<D>(i, b)?);
    }
    // A spacing too fine for the machine is refused before anything is voxelised.
    let boxes: Vec<_> = shapes.iter().map(|s| bounds_of(s.bounds())).collect();
    check_memory(scene, &boxes)?;
    // The lattice sites each body takes, to find two bodies in one place.
    let mut taken: std::collections::HashMap<[i64; D], usize> = Default::default();
    for (i, (b, shape)) in bodies.iter().zip(&shapes).enumerate() {
        let (lo, hi) = shape.bounds();
        let tol = 1e-9 * dx.max(1.0);
        if (0..D).any(|a| lo[a] < lower[a] - tol || hi[a] > upper[a] + tol) {
            return Err(SceneError::new(
                format!("bodies[{i}]"),
                format!(
                    "body `{}` ({:?}..{:?}) lies outside the domain {:?}..{:?}",
                    b.name,
                    lo.as_slice(),
                    hi.as_slice(),
                    lower,
                    upper
                ),
            ));
        }
        let origin = Vector::<D>::from_fn(|a, _| lower[a]);
        let sites = shape.voxelise(&origin, dx);
        if sites.is_empty() {
            return Err(SceneError::new(
                format!("bodies[{i}]"),
                format!(
                    "body `{}` holds no particle at spacing {dx} m: it is thinner than one spacing",
                    b.name
                ),
            ));
        }
        let mut common = (0, usize::MAX);
        for x in &sites {
            let site: [i64; D] = std::array::from_fn(|a| ((x[a] - lower[a]) / dx).floor() as i64);
            match taken.get(&site) {
                Some(&j) => common = (common.0 + 1, common.1.min(j)),
                None => {
                    taken.insert(site, i);
                }
            }
        }
        if common.0 > 0 {
            return Err(SceneError::new(
                format!("bodies[{i}]"),
                format!(
                    "body `{}` overlaps body `{}` ({} particle sites in common): bodies must not \
                     intersect",
                    b.name, bodies[common.1].name, common.0
                ),
            ));
        }
        body_motion::<D>(i, b)?;
    }
    Ok(())
}
