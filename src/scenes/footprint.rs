//! What a scene will cost before it is built: its particle count from the geometry alone and
//! the memory they take, so that a spacing too fine for the machine is refused with a message
//! instead of ending in the out-of-memory killer.

use super::bodies::body_shape;
use super::load::SceneError;
use super::schema::Scene;
use super::terrain::highest_top;
use crate::boundaries::dummy_walls::layers_for_support;
use crate::kernel::Kernel;
use crate::math::Vector;

/// Resident bytes per particle of a running simulation (state, rates, integrator copies,
/// neighbour list, cell grid), measured with `/usr/bin/time` on the column collapse between two
/// spacings: 1.15 kB in 2D, 1.8 kB in 3D; rounded up.
pub const BYTES_PER_PARTICLE: [u64; 2] = [1200, 2000];

/// A scene's estimated size.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Footprint {
    /// Material, wall and body particles (an upper bound: blocks are counted whole, up to the
    /// highest point of their surface).
    pub particles: u64,
    /// Resident memory of the simulation, bytes.
    pub bytes: u64,
}

/// The particles of a validated scene counted from its geometry (blocks on the lattice, the
/// wall layers over the faces and their edges, the bodies' bounding boxes), and their memory.
pub fn estimate(scene: &Scene) -> Footprint {
    // The bodies' boxes (a body that does not parse is left to its own check).
    let boxes: Vec<(Vec<f64>, Vec<f64>)> = (scene.bodies.iter().enumerate())
        .filter_map(|(i, b)| match scene.simulation.dimension {
            2 => body_shape::<2>(i, b).ok().map(|s| bounds_of(s.bounds())),
            _ => body_shape::<3>(i, b).ok().map(|s| bounds_of(s.bounds())),
        })
        .collect();
    estimate_with(scene, &boxes)
}

/// [`estimate`] with the bodies' bounding boxes already known (validation has their shapes).
pub fn estimate_with(scene: &Scene, body_boxes: &[(Vec<f64>, Vec<f64>)]) -> Footprint {
    let dim = scene.simulation.dimension;
    let dx = scene.simulation.spacing;
    let cells = |lo: &[f64], hi: &[f64]| -> f64 {
        lo.iter()
            .zip(hi)
            .map(|(a, b)| ((b - a) / dx).max(0.0).round())
            .product()
    };
    // A block with a surface up to the surface's highest point.
    let mut n: f64 = (scene.blocks.iter().enumerate())
        .map(|(i, b)| {
            let mut max = b.max.clone();
            if b.surface.is_some() {
                max[1] = highest_top(i, b, dim).max(b.min[1]);
            }
            cells(&b.min, &max)
        })
        .sum();
    let h = scene.simulation.smoothing_ratio * dx;
    let kernel = Kernel::new(scene.simulation.kernel, h, dim);
    let layers = scene
        .walls
        .layers
        .unwrap_or_else(|| layers_for_support(kernel.support_radius(), dx)) as f64;
    let (lo, hi) = (&scene.domain.min, &scene.domain.max);
    for side in &scene.walls.sides {
        let axis = side.axis_and_upper().0;
        let face: f64 = (0..dim)
            .filter(|&a| a != axis)
            .map(|a| ((hi[a] - lo[a]) / dx).round() + 2.0 * layers)
            .product();
        n += layers * face;
    }
    n += body_boxes.iter().map(|(lo, hi)| cells(lo, hi)).sum::<f64>();
    let particles = n.min(u64::MAX as f64) as u64;
    Footprint {
        particles,
        bytes: particles.saturating_mul(BYTES_PER_PARTICLE[usize::from(dim == 3)]),
    }
}

pub(crate) fn bounds_of<const D: usize>((lo, hi): (Vector<D>, Vector<D>)) -> (Vec<f64>, Vec<f64>) {
    (lo.iter().copied().collect(), hi.iter().copied().collect())
}

/// Memory available to a new process, bytes (`MemAvailable` of `/proc/meminfo`; `None` where
/// the system does not say).
pub fn available_memory() -> Option<u64> {
    let text = std::fs::read_to_string("/proc/meminfo").ok()?;
    let line = text.lines().find(|l| l.starts_with("MemAvailable:"))?;
    let kb: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb * 1024)
}

/// Refuses a scene whose estimated memory exceeds what the machine has available (part of
/// [`super::load::validate`]: [`super::bodies::check_bodies`] calls it with the bodies' boxes,
/// after their shapes are read and before they are voxelised).
pub fn check_memory(
    scene: &Scene,
    body_boxes: &[(Vec<f64>, Vec<f64>)],
) -> Result<Footprint, SceneError> {
    let f = estimate_with(scene, body_boxes);
    if let Some(available) = available_memory()
        && f.bytes > available
    {
        let gib = |b: u64| b as f64 / (1u64 << 30) as f64;
        return Err(SceneError::new(
            "simulation.spacing",
            format!(
                "at {} m the scene needs about {} particles and {:.1} GiB of memory, more than the \
                 {:.1} GiB this machine has available: choose a coarser spacing",
                scene.simulation.spacing,
                f.particles,
                gib(f.bytes),
                gib(available)
            ),
        ));
    }
    Ok(f)
}
