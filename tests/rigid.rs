//! Rigid bodies coupled with soil: momentum exchange, prescribed motion, rigidity, and the
//! drag of a plate against depth.

mod common;

use tisphi::particles::Kind;
use tisphi::scenes::{build, parse_scene};
use tisphi::simulation::Simulation;

/// A block of sand floating in space (no gravity, no walls) and a free steel disc thrown into
/// it at 2 m/s.
const THROWN_DISC: &str = r#"
[simulation]
dimension = 2
spacing = 0.002
end_time = 0.01
integrator = "leap_frog"
gravity = [0.0, 0.0]

[domain]
min = [0.0, 0.0]
max = [0.2, 0.12]

[walls]
sides = []

[materials.sand]
model = "drucker_prager"
density = 2000.0
youngs_modulus = 5.0e6
poisson_ratio = 0.3
friction_angle = 30.0

[[blocks]]
material = "sand"
min = [0.04, 0.02]
max = [0.16, 0.08]

[[bodies]]
name = "disc"
shape = "ball"
centre = [0.1, 0.095]
radius = 0.01
density = 7800.0
motion = "free"
velocity = [0.5, -2.0]
angular_velocity = [20.0]

[stabilisation.artificial_viscosity]
enabled = true
alpha = 0.1
beta = 0.1

[stabilisation.xsph]
enabled = true
epsilon = 0.5
"#;

/// Sum of `|m v|` over the soil and the bodies: the scale of rounding in momentum sums.
fn momentum_scale(sim: &Simulation<2>) -> f64 {
    let p = &sim.particles;
    let soil: f64 = (0..p.len())
        .filter(|&i| p.kind[i].is_material())
        .map(|i| p.mass[i] * p.state.v[i].norm())
        .sum();
    soil + sim
        .bodies
        .iter()
        .map(|b| b.mass * b.state.velocity.norm())
        .sum::<f64>()
}

fn momentum(sim: &Simulation<2>) -> [f64; 2] {
    let p = &sim.particles;
    let mut total = tisphi::math::Vector::<2>::zeros();
    for i in 0..p.len() {
        if p.kind[i].is_material() {
            total += p.state.v[i] * p.mass[i];
        }
    }
    for b in &sim.bodies {
        total += b.state.velocity * b.mass;
    }
    [total[0], total[1]]
}

#[test]
fn a_free_body_thrown_into_soil_conserves_total_momentum() {
    let scene = parse_scene(THROWN_DISC, &[]).unwrap();
    let mut sim = build::<2>(&scene).simulation;
    let start = momentum(&sim);
    let body_start = sim.bodies[0].state.velocity;
    let scale = (start[0].powi(2) + start[1].powi(2)).sqrt();
    let mut touched = false;
    while sim.time < scene.simulation.end_time {
        sim.step().unwrap();
        let now = momentum(&sim);
        let drift = ((now[0] - start[0]).powi(2) + (now[1] - start[1]).powi(2)).sqrt();
        assert!(
            drift < 0.01 * scale,
            "t = {}: momentum {now:?} from {start:?}",
            sim.time
        );
        touched |= sim.bodies[0].state.force.norm() > 0.0;
    }
    // The disc hit the sand and was slowed by it, passing its momentum on.
    let v = sim.bodies[0].state.velocity;
    assert!(touched, "the disc never touched the sand");
    assert!(
        v[1] > 0.9 * body_start[1],
        "the disc was not slowed: {v:?} from {body_start:?}"
    );
}

#[test]
fn momentum_exchange_with_soil_is_equal_and_opposite_at_every_step() {
    // Over one step the body's change of momentum is minus the soil's, to rounding.
    let scene = parse_scene(THROWN_DISC, &["simulation.end_time=0.004".to_string()]).unwrap();
    let mut sim = build::<2>(&scene).simulation;
    let mut steps_in_contact = 0;
    while sim.time < scene.simulation.end_time {
        let before = momentum(&sim);
        let body_before = sim.bodies[0].state.velocity * sim.bodies[0].mass;
        sim.step().unwrap();
        let after = momentum(&sim);
        let body_change = sim.bodies[0].state.velocity * sim.bodies[0].mass - body_before;
        if body_change.norm() > 0.0 {
            steps_in_contact += 1;
            let soil_change = [
                after[0] - before[0] - body_change[0],
                after[1] - before[1] - body_change[1],
            ];
            let tolerance = 1e-13 * momentum_scale(&sim) + 1e-9 * body_change.norm();
            for a in 0..2 {
                assert!(
                    (soil_change[a] + body_change[a]).abs() <= tolerance,
                    "t = {}: body {body_change:?}, soil {soil_change:?}",
                    sim.time
                );
            }
        }
    }
    assert!(
        steps_in_contact > 10,
        "only {steps_in_contact} steps in contact"
    );
}

/// The disc's particles stay at their rest distances from each other, within 1e-9 relative.
#[test]
fn shape_matching_keeps_the_body_rigid_in_a_run() {
    let scene = parse_scene(THROWN_DISC, &["simulation.end_time=0.006".to_string()]).unwrap();
    let mut sim = build::<2>(&scene).simulation;
    let rigid = |sim: &Simulation<2>| {
        let p = &sim.particles;
        let mut x: Vec<(u32, [f64; 2])> = (0..p.len())
            .filter(|&i| p.kind[i] == Kind::Rigid)
            .map(|i| (p.id[i], [p.state.x[i][0], p.state.x[i][1]]))
            .collect();
        x.sort_by_key(|e| e.0);
        x
    };
    let rest = rigid(&sim);
    common::run_until(&mut sim, 0.006);
    let moved = rigid(&sim);
    assert!(
        sim.bodies[0].state.orientation.angle() > 0.05,
        "the disc did not turn"
    );
    for i in (0..rest.len()).step_by(5) {
        for j in (i + 1..rest.len()).step_by(7) {
            let d = |x: &[(u32, [f64; 2])]| {
                ((x[i].1[0] - x[j].1[0]).powi(2) + (x[i].1[1] - x[j].1[1]).powi(2)).sqrt()
            };
            let (d0, d1) = (d(&rest), d(&moved));
            assert!((d1 - d0).abs() <= 1e-9 * d0, "{i}-{j}: {d0} -> {d1}");
        }
    }
}
