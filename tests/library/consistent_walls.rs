//! The linear extrapolation of the wall and body values (`walls.extrapolation = "linear"`,
//! `boundaries::stress_gradient`) against a linear field: every wall particle of a box (its
//! plane faces, its edges and corners) and every particle of a ball buried in the material (a
//! curved surface) that sees the material takes the field's value at its own position, to
//! rounding, in 2D and 3D, for soil's stress tensor and for water's pressure, on a lattice and
//! with the material's positions jittered. Adami's body-force extrapolation (the default) does
//! not, except for the field of equilibrium at rest.

use crate::common;

use common::linear_stress;

use rand::{RngExt, SeedableRng};
use tisphi::boundaries::WallExtrapolation;
use tisphi::boundaries::extrapolation::{
    BoundaryMotion, WallBuffer, WallSetting, extrapolate_walls,
};
use tisphi::boundaries::stress_gradient::StressGradients;
use tisphi::materials::invariants::mean_pressure;
use tisphi::math::{Tensor, Vector};
use tisphi::particles::Kind;
use tisphi::scenes::{build, parse_scene};
use tisphi::simulation::Simulation;

/// A water pressure rising in every direction, Pa, positive everywhere (a wall does not pull).
fn linear_pressure<const D: usize>(x: &Vector<D>) -> f64 {
    (0..D).fold(3000.0, |p, c| p + 1.5e4 * (1.0 + c as f64) * x[c])
}

/// The bundled scene `name` with its walls no-slip (a free-slip face mirrors the stress, which
/// is then not the field) and a ball of radius `radius` at `centre` buried in its material.
fn scene_with_ball<const D: usize>(
    name: &str,
    dx: f64,
    centre: &str,
    radius: f64,
) -> Simulation<D> {
    let path = format!("{}/scenes/{name}", env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(path).unwrap()
        + &format!(
            "\n[[bodies]]\nname = \"ball\"\nshape = \"ball\"\ncentre = {centre}\nradius = {radius}\n\
             density = 2700.0\nmotion = \"prescribed\"\n"
        );
    let overrides = [
        format!("simulation.spacing={dx}"),
        "walls.condition=\"no_slip\"".into(),
    ];
    build::<D>(&parse_scene(&text, &overrides).unwrap()).simulation
}

/// The largest deviation of the extrapolated boundary values from the field at the boundary
/// particles' positions, over those with material neighbours, as a share of the field's change
/// over one spacing; and how many boundary particles of each kind were checked.
fn boundary_error<const D: usize>(
    sim: &mut Simulation<D>,
    dx: f64,
    jitter: f64,
    extrapolation: WallExtrapolation,
    water: bool,
) -> (f64, usize, usize) {
    let mut rng = rand::rngs::StdRng::seed_from_u64(11);
    let p = &mut sim.particles;
    for i in 0..p.len() {
        if !p.kind[i].is_material() {
            continue;
        }
        for a in 0..D {
            p.state.x[i][a] += (rng.random::<f64>() - 0.5) * 2.0 * jitter * dx;
        }
        p.state.sigma[i] = if water {
            Tensor::identity() * -linear_pressure(&p.state.x[i])
        } else {
            linear_stress(&p.state.x[i])
        };
    }
    sim.refresh_neighbours().unwrap();
    let neighbours = sim.neighbours().clone();
    let setting = WallSetting {
        conditions: sim.physics.wall_conditions,
        gravity: sim.physics.gravity,
        rest_density: 2040.0,
        water: sim
            .physics
            .materials
            .iter()
            .find_map(|m| m.as_water().copied()),
        extrapolation,
    };
    let boundary: Vec<u32> = (0..sim.particles.len() as u32)
        .filter(|&i| !sim.particles.kind[i as usize].is_material())
        .collect();
    let mut gradients = StressGradients::default();
    gradients.compute(&sim.particles, &neighbours, &sim.physics.kernel, &boundary);
    let mut buffer = WallBuffer::default();
    extrapolate_walls(
        &mut sim.particles,
        &boundary,
        &neighbours,
        &sim.physics.kernel,
        &setting,
        &gradients,
        &mut buffer,
        |p, i| {
            (p.kind[i] == Kind::Rigid).then_some(BoundaryMotion {
                velocity: Vector::<D>::zeros(),
                acceleration: Vector::<D>::zeros(),
                friction: None,
            })
        },
    );
    let step = 2.0e4 * dx;
    let (mut worst, mut walls, mut body) = (0.0_f64, 0, 0);
    let radius = sim.physics.kernel.support_radius();
    for &w in &boundary {
        let w = w as usize;
        let p = &sim.particles;
        let sees_material = (0..p.len())
            .any(|f| p.kind[f].is_material() && (p.state.x[f] - p.state.x[w]).norm() < radius);
        if !sees_material {
            continue;
        }
        let x = &p.state.x[w];
        let error = if water {
            (mean_pressure(&p.state.sigma[w]) - linear_pressure(x)).abs()
        } else {
            (p.state.sigma[w] - linear_stress(x)).abs().max()
        };
        worst = worst.max(error / step);
        match p.kind[w] {
            Kind::Rigid => body += 1,
            _ => walls += 1,
        }
    }
    (worst, walls, body)
}

/// Both extrapolations on the box `name` with a buried ball, on the lattice and jittered by
/// 0.2 dx: the linear one within 1e-9 of the step everywhere, the body-force one off by more
/// than a tenth of it somewhere.
fn linear_extrapolation_holds<const D: usize>(
    name: &str,
    dx: f64,
    centre: &str,
    radius: f64,
    water: bool,
) {
    for jitter in [0.0, 0.2] {
        let mut sim = scene_with_ball::<D>(name, dx, centre, radius);
        let (linear, walls, body) =
            boundary_error(&mut sim, dx, jitter, WallExtrapolation::Linear, water);
        let mut sim = scene_with_ball::<D>(name, dx, centre, radius);
        let (adami, _, _) =
            boundary_error(&mut sim, dx, jitter, WallExtrapolation::BodyForce, water);
        println!(
            "{name} ({D}D, jitter {jitter} dx): {walls} wall and {body} body particles, linear \
             {linear:.2e}, body-force {adami:.2e} of the change over a spacing"
        );
        assert!(
            walls > 50 && body > 20,
            "{walls} wall and {body} body particles checked"
        );
        assert!(
            linear < 1e-9,
            "linear extrapolation off by {linear:e} steps"
        );
        assert!(
            adami > 0.1,
            "the body-force extrapolation met the linear field ({adami:e})"
        );
    }
}

#[test]
fn soil_stress_is_reproduced_at_walls_corners_and_a_ball_in_2d() {
    linear_extrapolation_holds::<2>("hydrostatic.toml", 0.004, "[0.1, 0.05]", 0.02, false);
}

#[test]
fn soil_stress_is_reproduced_at_walls_edges_corners_and_a_ball_in_3d() {
    linear_extrapolation_holds::<3>(
        "hydrostatic_3d.toml",
        0.01,
        "[0.1, 0.05, 0.025]",
        0.02,
        false,
    );
}

#[test]
fn water_pressure_is_reproduced_at_walls_corners_and_a_ball_in_2d() {
    linear_extrapolation_holds::<2>("hydrostatic_water.toml", 0.02, "[0.5, 0.25]", 0.08, true);
}
