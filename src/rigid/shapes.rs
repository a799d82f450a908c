//! Body geometries and their voxelisation onto the simulation's particle lattice (tiSPHi paper,
//! section 2.1: "the initial particle placement is accomplished through solid voxelisation").
//!
//! A body is filled with one particle at every lattice cell centre `lower + (k + 1/2) dx` that
//! lies inside its shape, so body particles sit on the same lattice as the soil around them and
//! the soil is carved out exactly where the body is.

use super::mesh::TriangleMesh;
use crate::math::{Vector, lattice_block};

/// The geometry of a rigid body, in the scene's coordinates.
#[derive(Clone, Debug)]
pub enum Shape<const D: usize> {
    /// Axis-aligned box between two corners.
    Box {
        /// Lower corner.
        min: Vector<D>,
        /// Upper corner.
        max: Vector<D>,
    },
    /// Circle (2D) or sphere (3D).
    Ball {
        /// Centre.
        centre: Vector<D>,
        /// Radius, m.
        radius: f64,
    },
    /// Circular cylinder along a coordinate axis (3D; in 2D its cross-section, a circle, or the
    /// rectangle seen side-on when the axis lies in the plane).
    Cylinder {
        /// Centre.
        centre: Vector<D>,
        /// Radius, m.
        radius: f64,
        /// Length along the axis, m.
        length: f64,
        /// Index of the axis (0 x, 1 y, 2 z).
        axis: usize,
    },
    /// Simple polygon in the plane (2D), convex or not, vertices in order.
    Polygon {
        /// Vertices `[x, y]`.
        vertices: Vec<[f64; 2]>,
    },
    /// Closed triangle mesh (3D).
    Mesh(TriangleMesh),
}

impl<const D: usize> Shape<D> {
    /// Whether point `x` lies inside the shape.
    pub fn contains(&self, x: &Vector<D>) -> bool {
        match self {
            Shape::Box { min, max } => (0..D).all(|a| x[a] >= min[a] && x[a] <= max[a]),
            Shape::Ball { centre, radius } => (x - centre).norm_squared() <= radius * radius,
            Shape::Cylinder {
                centre,
                radius,
                length,
                axis,
            } => {
                let d = x - centre;
                let along = if *axis < D { d[*axis] } else { 0.0 };
                let across: f64 = (0..D).filter(|a| a != axis).map(|a| d[a] * d[a]).sum();
                along.abs() <= 0.5 * length && across <= radius * radius
            }
            Shape::Polygon { vertices } => polygon_contains(vertices, x[0], x[1]),
            Shape::Mesh(mesh) => mesh.contains([x[0], x[1], if D > 2 { x[2] } else { 0.0 }]),
        }
    }

    /// Corners of an axis-aligned box enclosing the shape.
    pub fn bounds(&self) -> (Vector<D>, Vector<D>) {
        match self {
            Shape::Box { min, max } => (*min, *max),
            Shape::Ball { centre, radius } => (
                centre - Vector::<D>::repeat(*radius),
                centre + Vector::<D>::repeat(*radius),
            ),
            Shape::Cylinder {
                centre,
                radius,
                length,
                axis,
            } => {
                let half =
                    Vector::<D>::from_fn(|a, _| if a == *axis { 0.5 * length } else { *radius });
                (centre - half, centre + half)
            }
            Shape::Polygon { vertices } => {
                let mut lo = Vector::<D>::repeat(f64::INFINITY);
                let mut hi = Vector::<D>::repeat(f64::NEG_INFINITY);
                for v in vertices {
                    for a in 0..2 {
                        lo[a] = lo[a].min(v[a]);
                        hi[a] = hi[a].max(v[a]);
                    }
                }
                (lo, hi)
            }
            Shape::Mesh(mesh) => {
                let (lo, hi) = mesh.bounds();
                (
                    Vector::<D>::from_fn(|a, _| lo[a]),
                    Vector::<D>::from_fn(|a, _| hi[a]),
                )
            }
        }
    }

    /// The lattice cell centres `lower + (k + 1/2) dx` inside the shape, in lattice order.
    pub fn voxelise(&self, lower: &Vector<D>, dx: f64) -> Vec<Vector<D>> {
        let (lo, hi) = self.bounds();
        let mut first = [0i64; D];
        let mut count = [0i64; D];
        for a in 0..D {
            first[a] = ((lo[a] - lower[a]) / dx - 0.5).floor() as i64;
            let last = ((hi[a] - lower[a]) / dx - 0.5).ceil() as i64;
            count[a] = (last - first[a] + 1).max(0);
        }
        lattice_block(first, count)
            .map(|idx| Vector::<D>::from_fn(|a, _| lower[a] + (idx[a] as f64 + 0.5) * dx))
            .filter(|x| self.contains(x))
            .collect()
    }
}

/// Even-odd rule: a horizontal ray from `(x, y)` crosses the boundary an odd number of times iff
/// the point is inside (any simple polygon, convex or not).
fn polygon_contains(vertices: &[[f64; 2]], x: f64, y: f64) -> bool {
    let mut inside = false;
    let n = vertices.len();
    for k in 0..n {
        let [xa, ya] = vertices[k];
        let [xb, yb] = vertices[(k + 1) % n];
        if (ya > y) != (yb > y) {
            let x_cross = xa + (y - ya) / (yb - ya) * (xb - xa);
            if x < x_cross {
                inside = !inside;
            }
        }
    }
    inside
}
