//! Ground of any shape: a block's material fills its box below a top surface (an inclined plane,
//! a polyline profile or a height map), and the initial stress of every particle follows from the
//! weight of the ground in the column above it, whatever the blocks it crosses.
//!
//! The surface is a height `y = s(x, z)` over the horizontal plane (`s(x)` in 2D); y is up. A
//! height map is interpolated bilinearly between its samples, a profile linearly between its
//! points, both written `a + t (b - a)` so that a flat surface gives its height exactly.

use super::SceneError;
use super::bodies::shape_of;
use super::height_map::{HeightGrid, HeightMapFormat};
use super::schema::{BlockSection, RegionSection, Scene, SurfaceSection};
use crate::math::{Vector, vector_from_slice};
use crate::rigid::Shape;
use std::path::Path;

/// The horizontal axes of a `D`-dimensional scene: x, and z in 3D.
fn horizontal_axes(dimension: usize) -> &'static [usize] {
    if dimension == 3 { &[0, 2] } else { &[0] }
}

/// A block's top surface, ready to evaluate.
#[derive(Clone, Debug, PartialEq)]
pub enum Surface {
    /// `s = y0 + gx (x - x0) + gz (z - z0)` through `point` with the gradients `gradient`.
    Plane {
        /// A point of the plane, `[x0, y0, z0]` (`z0 = 0` in 2D).
        point: [f64; 3],
        /// `[ds/dx, ds/dz]`.
        gradient: [f64; 2],
    },
    /// Linear between `points` (x increasing), the same at every z.
    Profile {
        /// `[x, y]` pairs.
        points: Vec<[f64; 2]>,
    },
    /// Bilinear between samples on a regular grid.
    Grid {
        /// `[x, z]` of the first sample (row 0, column 0).
        origin: [f64; 2],
        /// Distance between samples along x and z (z unused for one row).
        step: [f64; 2],
        /// The heights, m.
        heights: HeightGrid,
    },
}

impl Surface {
    /// The height of the surface above `(x, z)`.
    pub fn height(&self, x: f64, z: f64) -> f64 {
        match self {
            Surface::Plane { point, gradient } => {
                point[1] + gradient[0] * (x - point[0]) + gradient[1] * (z - point[2])
            }
            Surface::Profile { points } => {
                let k = points
                    .partition_point(|p| p[0] <= x)
                    .clamp(1, points.len() - 1);
                let (a, b) = (points[k - 1], points[k]);
                lerp(a[1], b[1], (x - a[0]) / (b[0] - a[0]))
            }
            Surface::Grid {
                origin,
                step,
                heights,
            } => {
                let cell = |u: f64, n: usize| {
                    let k = (u.floor().max(0.0) as usize).min(n.saturating_sub(2));
                    (k, u - k as f64)
                };
                let (c, tx) = cell((x - origin[0]) / step[0], heights.columns);
                let at = |r: usize| {
                    let row = &heights.values[r * heights.columns..];
                    lerp(row[c], row[c + 1], tx)
                };
                if heights.rows == 1 {
                    at(0)
                } else {
                    let (r, tz) = cell((z - origin[1]) / step[1], heights.rows);
                    lerp(at(r), at(r + 1), tz)
                }
            }
        }
    }

    /// The horizontal range the surface is defined on, `[[x_min, x_max], [z_min, z_max]]`.
    fn range(&self) -> [[f64; 2]; 2] {
        let all = [f64::NEG_INFINITY, f64::INFINITY];
        match self {
            Surface::Plane { .. } => [all, all],
            Surface::Profile { points } => [[points[0][0], points[points.len() - 1][0]], all],
            Surface::Grid {
                origin,
                step,
                heights,
            } => {
                let end = |a: usize, n: usize| origin[a] + step[a] * (n - 1) as f64;
                let z = if heights.rows == 1 {
                    all
                } else {
                    [origin[1], end(1, heights.rows)]
                };
                [[origin[0], end(0, heights.columns)], z]
            }
        }
    }
}

/// `a + t (b - a)`: exactly `a` where `b == a`.
fn lerp(a: f64, b: f64, t: f64) -> f64 {
    a + t * (b - a)
}

/// The surface of `blocks[i]` in a scene of `dimension`, checked: its numbers finite, a profile's
/// x increasing, a height map readable, matching its stated extent and spacing, covering the
/// block's horizontal extent, and reaching above the block's bottom somewhere.
pub fn block_surface(
    i: usize,
    block: &BlockSection,
    dimension: usize,
) -> Result<Option<Surface>, SceneError> {
    let Some(section) = &block.surface else {
        return Ok(None);
    };
    let key = |k: &str| format!("blocks[{i}].surface.{k}");
    let horizontal = horizontal_axes(dimension);
    let surface = match section {
        SurfaceSection::Plane { point, slope } => {
            if point.len() != dimension || point.iter().any(|c| !c.is_finite()) {
                return Err(SceneError::new(
                    key("point"),
                    format!("expected {dimension} finite coordinates of a point on the plane"),
                ));
            }
            if slope.len() != horizontal.len() || slope.iter().any(|a| !(a.abs() < 90.0)) {
                return Err(SceneError::new(
                    key("slope"),
                    format!(
                        "expected {} angle(s) in degrees, each between -90 and 90: the rise along x{}",
                        horizontal.len(),
                        if dimension == 3 { " and along z" } else { "" }
                    ),
                ));
            }
            let tan = |k: usize| slope.get(k).map_or(0.0, |a| a.to_radians().tan());
            Surface::Plane {
                point: [point[0], point[1], point.get(2).copied().unwrap_or(0.0)],
                gradient: [tan(0), tan(1)],
            }
        }
        SurfaceSection::Profile { points } => {
            if points.len() < 2 || points.iter().flatten().any(|c| !c.is_finite()) {
                return Err(SceneError::new(
                    key("points"),
                    "needs at least two [x, y] pairs of finite numbers",
                ));
            }
            if let Some(k) = (1..points.len()).find(|&k| points[k][0] <= points[k - 1][0]) {
                return Err(SceneError::new(
                    key("points"),
                    format!(
                        "x must increase from point to point (point {} at x = {} follows x = {})",
                        k + 1,
                        points[k][0],
                        points[k - 1][0]
                    ),
                ));
            }
            Surface::Profile {
                points: points.clone(),
            }
        }
        SurfaceSection::HeightMap {
            file,
            extent,
            spacing,
            heights,
            offset,
        } => height_map_surface(
            &key,
            file,
            extent,
            spacing.as_deref(),
            *heights,
            *offset,
            horizontal,
        )?,
    };
    check_covers(&surface, block, horizontal, &key)?;
    Ok(Some(surface))
}

/// A height map read from `file`, its samples spread evenly over `extent` (checked against
/// `spacing` where one is given), scaled from grey levels to `heights` for an image, and shifted
/// up by `offset`.
fn height_map_surface(
    key: &dyn Fn(&str) -> String,
    file: &str,
    extent: &[[f64; 2]],
    spacing: Option<&[f64]>,
    heights: Option<[f64; 2]>,
    offset: f64,
    horizontal: &[usize],
) -> Result<Surface, SceneError> {
    let path = Path::new(file);
    let format = HeightMapFormat::of(path).map_err(|e| SceneError::new(key("file"), e))?;
    let mut grid = HeightGrid::read(path).map_err(|e| SceneError::new(key("file"), e))?;
    if extent.len() != horizontal.len()
        || extent
            .iter()
            .any(|r| !(r[0].is_finite() && r[1].is_finite() && r[1] > r[0]))
    {
        return Err(SceneError::new(
            key("extent"),
            format!(
                "expected {} range(s) [min, max] with max above min: the map's extent along x{}",
                horizontal.len(),
                if horizontal.len() == 2 { " and z" } else { "" }
            ),
        ));
    }
    if horizontal.len() == 1 && grid.rows != 1 {
        return Err(SceneError::new(
            key("file"),
            format!(
                "{file}: a 2D scene takes a height map of one row (this one has {} rows)",
                grid.rows
            ),
        ));
    }
    if horizontal.len() == 2 && grid.rows < 2 {
        return Err(SceneError::new(
            key("file"),
            format!("{file}: a 3D scene takes a height map of at least two rows (along z)"),
        ));
    }
    let counts = [grid.columns, grid.rows];
    let step: Vec<f64> = (0..horizontal.len())
        .map(|a| (extent[a][1] - extent[a][0]) / (counts[a] - 1) as f64)
        .collect();
    if let Some(spacing) = spacing {
        if spacing.len() != horizontal.len() {
            return Err(SceneError::new(
                key("spacing"),
                format!("expected {} distance(s) between samples", horizontal.len()),
            ));
        }
        for (a, (&given, &implied)) in spacing.iter().zip(&step).enumerate() {
            if !((given - implied).abs() <= 1e-9 * implied) {
                let axis = ["x", "z"][a];
                return Err(SceneError::new(
                    key("spacing"),
                    format!(
                        "{file} has {} samples along {axis}: at a spacing of {given} m they span {} m, \
                         but the extent along {axis} is {} m",
                        counts[a],
                        given * (counts[a] - 1) as f64,
                        extent[a][1] - extent[a][0]
                    ),
                ));
            }
        }
    }
    match (format, heights) {
        (HeightMapFormat::Png, Some([low, high])) if low.is_finite() && high.is_finite() => {
            for v in &mut grid.values {
                *v = low + *v * (high - low);
            }
        }
        (HeightMapFormat::Png, _) => {
            return Err(SceneError::new(
                key("heights"),
                "an image needs `heights = [low, high]`: the heights of black and of white, m",
            ));
        }
        (_, Some(_)) => {
            return Err(SceneError::new(
                key("heights"),
                "only for an image: a CSV or .npy map holds heights in metres",
            ));
        }
        (_, None) => {}
    }
    if !offset.is_finite() {
        return Err(SceneError::new(key("offset"), "must be a finite number"));
    }
    if offset != 0.0 {
        for v in &mut grid.values {
            *v += offset;
        }
    }
    Ok(Surface::Grid {
        origin: [extent[0][0], extent.get(1).map_or(0.0, |r| r[0])],
        step: [step[0], step.get(1).copied().unwrap_or(1.0)],
        heights: grid,
    })
}

/// The surface is defined over the whole horizontal extent of the block, and rises above the
/// block's bottom somewhere on it (a layer wholly below its box would be empty).
fn check_covers(
    surface: &Surface,
    block: &BlockSection,
    horizontal: &[usize],
    key: &dyn Fn(&str) -> String,
) -> Result<(), SceneError> {
    let range = surface.range();
    for (k, &a) in horizontal.iter().enumerate() {
        let tol = 1e-9 * (block.max[a] - block.min[a]).abs().max(1.0);
        if block.min[a] < range[k][0] - tol || block.max[a] > range[k][1] + tol {
            let axis = ["x", "z"][k];
            return Err(SceneError::new(
                key("").trim_end_matches('.'),
                format!(
                    "the surface is defined for {axis} in {}..{}, but the block spans {}..{}",
                    range[k][0], range[k][1], block.min[a], block.max[a]
                ),
            ));
        }
    }
    let span = |k: usize| [block.min[horizontal[k]], block.max[horizontal[k]]];
    let zs = if horizontal.len() == 2 {
        span(1)
    } else {
        [0.0, 0.0]
    };
    let highest = highest_over(surface, span(0), zs);
    if highest <= block.min[1] {
        return Err(SceneError::new(
            key(""),
            format!(
                "the surface lies below the block: its highest point over the block is y = {highest}, \
                 the block's bottom is y = {}",
                block.min[1]
            ),
        ));
    }
    Ok(())
}

/// The highest top of the material of `blocks[i]`: its surface's highest point over the block,
/// cut by the box's top (the box's top where it has no surface, or one that does not load).
pub fn highest_top(i: usize, block: &BlockSection, dimension: usize) -> f64 {
    let horizontal = horizontal_axes(dimension);
    let span = |k: usize| [block.min[horizontal[k]], block.max[horizontal[k]]];
    match block_surface(i, block, dimension) {
        Ok(Some(surface)) => {
            let zs = if horizontal.len() == 2 {
                span(1)
            } else {
                [0.0, 0.0]
            };
            highest_over(&surface, span(0), zs).min(block.max[1])
        }
        _ => block.max[1],
    }
}

/// The largest height of `surface` over the horizontal box `xs` x `zs` (at its vertices, breaks
/// and samples there, where a piecewise linear surface has its maximum).
fn highest_over(surface: &Surface, xs: [f64; 2], zs: [f64; 2]) -> f64 {
    let mut x_at = xs.to_vec();
    let mut z_at = zs.to_vec();
    match surface {
        Surface::Plane { .. } => {}
        Surface::Profile { points } => {
            x_at.extend(
                points
                    .iter()
                    .map(|p| p[0])
                    .filter(|x| *x > xs[0] && *x < xs[1]),
            );
        }
        Surface::Grid {
            origin,
            step,
            heights,
        } => {
            let inside = |o: f64, s: f64, n: usize, r: [f64; 2]| {
                (0..n)
                    .map(move |k| o + s * k as f64)
                    .filter(move |u| *u > r[0] && *u < r[1])
            };
            x_at.extend(inside(origin[0], step[0], heights.columns, xs));
            if heights.rows > 1 {
                z_at.extend(inside(origin[1], step[1], heights.rows, zs));
            }
        }
    }
    x_at.iter()
        .flat_map(|&x| z_at.iter().map(move |&z| surface.height(x, z)))
        .fold(f64::NEG_INFINITY, f64::max)
}

/// Where a block's material lies: its box, below its surface.
pub struct BlockRegion<const D: usize> {
    /// Lower corner of the box, m.
    pub min: Vector<D>,
    /// Upper corner of the box, m.
    pub max: Vector<D>,
    /// The top surface (the box's top where there is none).
    pub surface: Option<Surface>,
    /// The part of the box filled (all of it where there is none).
    pub shape: Option<Shape<D>>,
    /// The material's rest density, kg/m^3.
    pub density: f64,
}

impl<const D: usize> BlockRegion<D> {
    /// The region of `blocks[i]` of a validated scene, its material of rest density `density`.
    pub fn of(scene: &Scene, i: usize, density: f64) -> Self {
        let block = &scene.blocks[i];
        BlockRegion {
            min: vector_from_slice(&block.min).expect("validated"),
            max: vector_from_slice(&block.max).expect("validated"),
            surface: block_surface(i, block, D).expect("validated"),
            shape: block_region_shape(i, block).expect("validated"),
            density,
        }
    }

    /// The top of the material in the column through `x`: the surface, cut by the box's top.
    pub fn top(&self, x: &Vector<D>) -> f64 {
        match &self.surface {
            None => self.max[1],
            Some(s) => s
                .height(x[0], if D == 3 { x[2] } else { 0.0 })
                .min(self.max[1]),
        }
    }

    /// Whether a lattice cell centred at `x`, inside the box, is the block's: below the surface
    /// and inside the region.
    pub fn holds(&self, x: &Vector<D>) -> bool {
        (self.surface.is_none() || x[1] < self.top(x))
            && self.shape.as_ref().is_none_or(|s| s.contains(x))
    }

    /// Whether the column through `x` crosses the box.
    fn spans_column(&self, x: &Vector<D>) -> bool {
        horizontal_axes(D)
            .iter()
            .all(|&a| x[a] > self.min[a] && x[a] < self.max[a])
    }
}

/// The mass per unit area of the ground above `x` (kg/m^2), and the same divided among the
/// regions as `-density * g_down * thickness` summed (the vertical stress, Pa, under the
/// downward gravity `g_down`): every region whose box the column crosses contributes its
/// material between `x` and its top (inside its shape, where `inside[k]` gives the column's
/// intervals within region `k`'s), less what the cuts (`cut`: the column's intervals inside them)
/// and earlier regions took (a lattice cell belongs to the first block that covers it).
pub fn overburden<const D: usize>(
    regions: &[BlockRegion<D>],
    x: &Vector<D>,
    g_down: f64,
    cut: &[[f64; 2]],
    inside: &[Vec<[f64; 2]>],
) -> (f64, f64) {
    let mut mass = 0.0;
    let mut vertical = 0.0;
    let mut taken: Vec<[f64; 2]> = cut.to_vec();
    for (k, region) in regions
        .iter()
        .enumerate()
        .filter(|(_, r)| r.spans_column(x))
    {
        let (bottom, top) = (region.min[1], region.top(x));
        if top <= bottom {
            continue;
        }
        // The column's part of the region: its box between bottom and top, within its shape.
        let held: Vec<[f64; 2]> = match region.shape {
            None => vec![[bottom, top]],
            Some(_) => inside[k]
                .iter()
                .map(|i| [i[0].max(bottom), i[1].min(top)])
                .filter(|p| p[1] > p[0])
                .collect(),
        };
        let mut pieces: Vec<[f64; 2]> = held.iter().map(|p| [p[0].max(x[1]), p[1]]).collect();
        for t in &taken {
            pieces = pieces.into_iter().flat_map(|p| subtract(p, *t)).collect();
        }
        for p in pieces.iter().filter(|p| p[1] > p[0]) {
            let thickness = p[1] - p[0];
            mass += region.density * thickness;
            vertical += -region.density * g_down * thickness;
        }
        taken.extend(held);
    }
    (mass, vertical)
}

/// The intervals of y, bottom up, where the vertical line through the horizontal position of `x`
/// lies inside `shape`: sampled at a tenth of `dx` over the shape's bounds, each crossing refined
/// by bisection to 1e-12 m (a shape thinner than the sampling along the line may be missed).
pub fn column_inside<const D: usize>(shape: &Shape<D>, x: &Vector<D>, dx: f64) -> Vec<[f64; 2]> {
    let (lo, hi) = shape.bounds();
    if (0..D).any(|a| a != 1 && (x[a] < lo[a] || x[a] > hi[a])) {
        return Vec::new();
    }
    let at = |y: f64| {
        let mut p = *x;
        p[1] = y;
        shape.contains(&p)
    };
    let crossing = |mut a: f64, mut b: f64, inside_at_a: bool| {
        while b - a > 1e-12 {
            let m = 0.5 * (a + b);
            if at(m) == inside_at_a { a = m } else { b = m }
        }
        0.5 * (a + b)
    };
    let steps = ((hi[1] - lo[1]) / (0.1 * dx)).ceil().max(1.0) as usize;
    let y_at = |k: usize| lo[1] + (hi[1] - lo[1]) * k as f64 / steps as f64;
    let mut intervals = Vec::new();
    let mut inside = at(lo[1]);
    let mut start = lo[1];
    for k in 1..=steps {
        let now = at(y_at(k));
        if now != inside {
            let y = crossing(y_at(k - 1), y_at(k), inside);
            if inside {
                intervals.push([start, y]);
            } else {
                start = y;
            }
            inside = now;
        }
    }
    if inside {
        intervals.push([start, hi[1]]);
    }
    intervals
}

/// The interval `p` less the interval `t`: none, one or two pieces.
fn subtract(p: [f64; 2], t: [f64; 2]) -> Vec<[f64; 2]> {
    if t[1] <= p[0] || t[0] >= p[1] {
        return vec![p];
    }
    [[p[0], t[0]], [t[1], p[1]]]
        .into_iter()
        .filter(|q| q[1] > q[0])
        .collect()
}

/// The region of `cuts[i]`, of a body's shapes and keys (errors named `cuts[i].KEY`).
pub fn cut_shape<const D: usize>(i: usize, cut: &RegionSection) -> Result<Shape<D>, SceneError> {
    shape_of(&format!("cuts[{i}]"), cut.geometry())
}

/// The region of `blocks[i]`, if it has one (errors named `blocks[i].region.KEY`).
pub fn block_region_shape<const D: usize>(
    i: usize,
    block: &BlockSection,
) -> Result<Option<Shape<D>>, SceneError> {
    block
        .region
        .as_ref()
        .map(|r| shape_of(&format!("blocks[{i}].region"), r.geometry()))
        .transpose()
}
