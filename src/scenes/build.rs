//! From a validated scene to a ready [`Simulation`]: materials, lattice blocks, dummy walls,
//! initial stress and the physics parameters.

use super::bodies::{body_motion, body_shape};
use super::schema::{BlockSection, InitialStress, MaterialSection, Scene};
use super::terrain::{BlockRegion, column_inside, cut_shape, overburden};
use crate::boundaries::collision::WallBox;
use crate::boundaries::dummy_walls::{dummy_walls, layers_for_support};
use crate::dynamics::DensityDiffusion;
use crate::dynamics::equations::ArtificialViscosity;
use crate::kernel::Kernel;
use crate::materials::{DruckerPrager, Material, Water};
use crate::math::{Tensor, Vector, lattice_block, vector_from_slice};
use crate::particles::{Kind, Particles};
use crate::rigid::{RigidBody, Shape};
use crate::simulation::sleep::SleepSettings;
use crate::simulation::{Physics, Simulation};
use crate::stabilisation::Regularisation;
use std::collections::{HashMap, HashSet};

/// A simulation built from a scene, with what the runner needs to know about it.
pub struct SceneSetup<const D: usize> {
    /// The simulation at t = 0.
    pub simulation: Simulation<D>,
    /// Domain box.
    pub domain: (Vector<D>, Vector<D>),
    /// Number of dummy layers.
    pub wall_layers: usize,
    /// What each block filled, in the scene's order.
    pub blocks: Vec<BlockFill>,
}

/// What a block filled: its particles and the height of the top of its material over them.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BlockFill {
    /// Particles of the block.
    pub particles: usize,
    /// Lowest and highest top of its material over its particles' columns, m (NaN for none).
    pub top: (f64, f64),
}

/// Gravity of the scene, or `-9.81` along y.
pub fn gravity_of<const D: usize>(scene: &Scene) -> Vector<D> {
    match &scene.simulation.gravity {
        Some(g) => vector_from_slice(g).expect("validated"),
        None => {
            let mut g = Vector::<D>::zeros();
            g[1] = -9.81;
            g
        }
    }
}

/// Builds the simulation for a validated scene of dimension `D`: the materials, the particles of
/// the blocks, the bodies and the dummy walls (in this order, which fixes their indices), the
/// physics parameters and the neighbour grid.
pub fn build<const D: usize>(scene: &Scene) -> SceneSetup<D> {
    assert_eq!(scene.simulation.dimension, D, "scene dimension mismatch");
    let sim = &scene.simulation;
    let dx = sim.spacing;
    let kernel = Kernel::new(sim.kernel, sim.smoothing_ratio * dx, D);
    let materials = materials_of(scene);
    let gravity = gravity_of::<D>(scene);
    let lower = vector_from_slice::<D>(&scene.domain.min).expect("validated");
    let upper = vector_from_slice::<D>(&scene.domain.max).expect("validated");
    let shapes: Vec<Shape<D>> = scene
        .bodies
        .iter()
        .enumerate()
        .map(|(i, b)| body_shape::<D>(i, b).expect("validated"))
        .collect();
    let mut particles = Particles::<D>::default();
    let blocks = fill_blocks(scene, &materials, &shapes, &lower, &gravity, &mut particles);
    let rest_density = materials.first().map_or(1000.0, Material::density);
    let bodies = add_bodies(scene, &shapes, &lower, rest_density, &mut particles);
    let layers = scene
        .walls
        .layers
        .unwrap_or_else(|| layers_for_support(kernel.support_radius(), dx));
    add_walls(scene, &lower, &upper, layers, rest_density, &mut particles);
    // The grid covers the domain, the wall layers and a margin of one support radius. A material
    // particle beyond an open face of the domain is removed at the end of its step
    // (`Pass::Escape`), inside the margin; one beyond the grid has left in a single step, which
    // only a numerical failure does, and the run stops.
    let margin = (layers as f64 + 1.0) * dx + kernel.support_radius();
    let mut grid_lower = lower;
    let mut grid_upper = upper;
    for a in 0..D {
        grid_lower[a] -= margin;
        grid_upper[a] += margin;
    }
    let physics = physics_of(scene, kernel, materials, gravity, (lower, upper));
    let mut simulation = Simulation::new(physics, particles, grid_lower, grid_upper);
    simulation.set_bodies(bodies);
    SceneSetup {
        simulation,
        domain: (lower, upper),
        wall_layers: layers,
        blocks,
    }
}

/// The materials of the scene, in the order of their names (a particle's material index).
fn materials_of(scene: &Scene) -> Vec<Material> {
    scene
        .materials
        .values()
        .map(|m| match m {
            MaterialSection::DruckerPrager(p) => Material::Soil(DruckerPrager::new(p)),
            MaterialSection::Water(p) => Material::Water(Water::new(p)),
        })
        .collect()
}

/// The earth pressure coefficient at rest of a block: its `k0`, else Jaky's K0 = 1 - sin(phi) of
/// its material's friction angle phi (0 for water, K0 = 1).
fn k0_of(scene: &Scene, block: &BlockSection) -> f64 {
    let friction = match &scene.materials[&block.material] {
        MaterialSection::DruckerPrager(p) => p.friction_angle,
        MaterialSection::Water(_) => 0.0,
    };
    block
        .k0
        .unwrap_or_else(|| 1.0 - friction.to_radians().sin())
}

/// The lattice indices, counted from the domain's lower corner `lower` with spacing `dx`, whose
/// cell centre lies inside the box `bmin`..`bmax`.
fn cells_of_block<const D: usize>(
    lower: &Vector<D>,
    dx: f64,
    bmin: &Vector<D>,
    bmax: &Vector<D>,
) -> impl Iterator<Item = [i64; D]> {
    let mut first = [0i64; D];
    let mut count = [0i64; D];
    for a in 0..D {
        first[a] = ((bmin[a] - lower[a]) / dx - 1e-9).round() as i64;
        let last = ((bmax[a] - lower[a]) / dx + 1e-9).round() as i64;
        count[a] = (last - first[a]).max(0);
    }
    lattice_block(first, count)
}

/// The initial stress of a particle under the ground's weight: zero; geostatic, `vertical` (Pa)
/// for syy, `k0 vertical` for the other normal stresses and, where gravity `g` leans, the shear
/// `s_ay = mass g_a` (a in x, z) that carries its slope-wise pull on the ground above (`mass`: the
/// ground's mass per unit area above the particle, kg/m^2); or hydrostatic, `vertical` on the
/// diagonal.
fn initial_stress<const D: usize>(
    kind: InitialStress,
    k0: f64,
    (mass, vertical): (f64, f64),
    g: &Vector<D>,
) -> Tensor {
    match kind {
        InitialStress::Zero => Tensor::zeros(),
        InitialStress::Geostatic => {
            let mut s = Tensor::identity() * (k0 * vertical);
            s[(1, 1)] = vertical;
            for a in (0..D).filter(|&a| a != 1 && g[a] != 0.0) {
                s[(a, 1)] = mass * g[a];
                s[(1, a)] = mass * g[a];
            }
            s
        }
        InitialStress::Hydrostatic => Tensor::identity() * vertical,
    }
}

/// Fills the blocks, in order, with particles at the centres of the lattice cells of their box
/// below their surface: a cell an earlier block took, one inside a cut, or one inside a body (the
/// bodies carve their place out of the blocks), is left out. Each particle starts at its
/// block's velocity and initial stress, under the weight of the ground in the column above it
/// ([`overburden`]) and the gravity `gravity`. Returns what each block filled.
fn fill_blocks<const D: usize>(
    scene: &Scene,
    materials: &[Material],
    shapes: &[Shape<D>],
    lower: &Vector<D>,
    gravity: &Vector<D>,
    particles: &mut Particles<D>,
) -> Vec<BlockFill> {
    let dx = scene.simulation.spacing;
    let volume = dx.powi(D as i32);
    let mut occupied = HashSet::new();
    let soil_density_from_stress = scene.stabilisation.soil_density.treatment().from_stress();
    let material_of = |block: &BlockSection| {
        scene
            .materials
            .keys()
            .position(|n| *n == block.material)
            .expect("validated")
    };
    let cuts: Vec<Shape<D>> = (scene.cuts.iter().enumerate())
        .map(|(i, c)| cut_shape::<D>(i, c).expect("validated"))
        .collect();
    // The intervals of each lattice column inside the cuts and inside each block's region shape,
    // found once per column.
    let mut columns: HashMap<[i64; D], (Vec<[f64; 2]>, Vec<Vec<[f64; 2]>>)> = HashMap::new();
    let regions: Vec<BlockRegion<D>> = (0..scene.blocks.len())
        .map(|i| {
            let density = materials[material_of(&scene.blocks[i])].density();
            BlockRegion::of(scene, i, density)
        })
        .collect();
    let g_down = -gravity[1];
    let mut fills = Vec::new();
    for (block, region) in scene.blocks.iter().zip(&regions) {
        let mut fill = BlockFill {
            particles: 0,
            top: (f64::NAN, f64::NAN),
        };
        let mi = material_of(block);
        let material = &materials[mi];
        let velocity = block.velocity.as_ref().map_or(Vector::<D>::zeros(), |v| {
            vector_from_slice(v).expect("validated")
        });
        let k0 = k0_of(scene, block);
        for idx in cells_of_block(lower, dx, &region.min, &region.max) {
            let x = Vector::<D>::from_fn(|a, _| lower[a] + (idx[a] as f64 + 0.5) * dx);
            if !region.holds(&x) || !occupied.insert(idx) {
                continue;
            }
            if shapes.iter().chain(&cuts).any(|s| s.contains(&x)) {
                continue;
            }
            let weight = match block.initial_stress {
                InitialStress::Zero => (0.0, 0.0),
                _ => {
                    let mut column = idx;
                    column[1] = 0;
                    let (cut, inside) = columns.entry(column).or_insert_with(|| {
                        let within = |s: &Shape<D>| column_inside(s, &x, dx);
                        (
                            cuts.iter().flat_map(within).collect(),
                            regions
                                .iter()
                                .map(|r| r.shape.as_ref().map_or_else(Vec::new, within))
                                .collect(),
                        )
                    });
                    overburden(&regions, &x, g_down, cut, inside)
                }
            };
            let sigma = initial_stress(block.initial_stress, k0, weight, gravity);
            // Water starts at the density its equation of state gives for its pressure, soil
            // whose density follows its stress at the density of its initial stress.
            let density = material.initial_density(
                &sigma,
                weight.1,
                block.initial_stress == InitialStress::Hydrostatic,
                soil_density_from_stress,
            );
            particles.push(
                material.kind(),
                mi as u16,
                x,
                velocity,
                density,
                volume,
                sigma,
                Vector::<D>::zeros(),
            );
            let top = region.top(&x);
            fill.particles += 1;
            fill.top = (fill.top.0.min(top), fill.top.1.max(top));
        }
        fills.push(fill);
    }
    fills
}

/// The rigid bodies of the scene, each voxelised on the lattice into particles (appended to
/// `particles`, at the body's velocity and the density `rest_density`, kg/m^3) that carry its
/// surface.
fn add_bodies<const D: usize>(
    scene: &Scene,
    shapes: &[Shape<D>],
    lower: &Vector<D>,
    rest_density: f64,
    particles: &mut Particles<D>,
) -> Vec<RigidBody<D>> {
    let dx = scene.simulation.spacing;
    let volume = dx.powi(D as i32);
    let mut bodies = Vec::new();
    for (k, (b, shape)) in scene.bodies.iter().zip(shapes).enumerate() {
        let x = shape.voxelise(lower, dx);
        let motion = body_motion::<D>(k, b).expect("validated");
        let mut body = RigidBody::new(
            b.name.clone(),
            motion,
            &x,
            b.density * volume,
            particles.len() as u32,
            0.5 * dx,
        );
        body.surface_friction = b.friction_angle.map(|delta| delta.to_radians().tan());
        for p in &x {
            particles.push_body_particle(k as u16, *p, body.velocity_at(p), rest_density, volume);
        }
        bodies.push(body);
    }
    bodies
}

/// Appends the `layers` of dummy wall particles outside the sides of the domain
/// `lower`..`upper` that the scene closes, each with its wall normal, at rest at the density
/// `rest_density`, kg/m^3.
fn add_walls<const D: usize>(
    scene: &Scene,
    lower: &Vector<D>,
    upper: &Vector<D>,
    layers: usize,
    rest_density: f64,
    particles: &mut Particles<D>,
) {
    let dx = scene.simulation.spacing;
    let volume = dx.powi(D as i32);
    for (x, n) in dummy_walls(lower, upper, dx, layers, &scene.walls.sides) {
        particles.push(
            Kind::Wall,
            0,
            x,
            Vector::<D>::zeros(),
            rest_density,
            volume,
            Tensor::zeros(),
            n,
        );
    }
}

/// The physics parameters of the scene: its kernel, materials and gravity, the stabilisation
/// terms it enables, the wall condition and box of the domain `lower`..`upper`, and the time
/// integration settings.
fn physics_of<const D: usize>(
    scene: &Scene,
    kernel: Kernel,
    materials: Vec<Material>,
    gravity: Vector<D>,
    (lower, upper): (Vector<D>, Vector<D>),
) -> Physics<D> {
    let sim = &scene.simulation;
    let st = &scene.stabilisation;
    Physics {
        kernel,
        spacing: sim.spacing,
        materials,
        gravity,
        artificial_viscosity: st
            .artificial_viscosity
            .enabled
            .then_some(ArtificialViscosity {
                alpha: st.artificial_viscosity.alpha,
                beta: st.artificial_viscosity.beta,
            }),
        damping: st.damping.enabled.then_some(st.damping.coefficient),
        xsph: st.xsph.enabled.then_some(st.xsph.epsilon),
        density_diffusion: st.density_diffusion.enabled.then_some(DensityDiffusion {
            delta: st.density_diffusion.delta,
            hydrostatic_correction: st.density_diffusion.hydrostatic_correction,
        }),
        regularisation: st.regularisation.enabled.then_some(Regularisation {
            every: st.regularisation.every,
            filter: st.regularisation.filter,
        }),
        soil_density: st.soil_density.treatment(),
        wall_conditions: scene.walls.conditions(),
        wall_extrapolation: scene.walls.extrapolation,
        walls: WallBox::new(lower, upper, &scene.walls.sides),
        integrator: sim.integrator,
        cfl: sim.cfl,
        time_step: sim.time_step,
        reorder_every: sim.reorder_every,
        reorder: sim.reorder,
        neighbour_skin: sim.neighbour_skin * kernel.smoothing_length(),
        sleep: scene.sleep.enabled.then_some(SleepSettings {
            speed: scene.sleep.speed,
            settle_time: scene.sleep.settle_time,
            margin: scene.sleep.margin,
            wake_speed: scene.sleep.wake_speed.unwrap_or(scene.sleep.speed),
            average: scene.sleep.average,
            body_zone: scene.sleep.body_zone,
        }),
    }
}
