//! The geostatic initial state and the wall stress extrapolation against the analytic
//! profile `sigma_yy = -rho g (H - y)`, which continues below the floor into the wall layers.

mod common;

use common::{scene, soil};
use tisphi::boundaries::extrapolation::WallSetting;
use tisphi::scenes::build;

const RHO: f64 = 2040.0;
const G: f64 = 9.81;
const H: f64 = 0.1;

#[test]
fn geostatic_blocks_start_on_the_analytic_profile_and_stay_there() {
    let s = scene(
        "hydrostatic.toml",
        &[
            "simulation.spacing=0.01",
            "simulation.end_time=0.1",
            "blocks.0.initial_stress=geostatic",
        ],
    );
    let mut sim = build::<2>(&s).simulation;
    let k0 = 1.0 - 21.9f64.to_radians().sin();
    for i in soil(&sim) {
        let y = sim.particles.state.x[i][1];
        let sigma = sim.particles.state.sigma[i];
        let exact = -RHO * G * (H - y);
        assert!((sigma[(1, 1)] - exact).abs() < 1e-9 * RHO * G * H);
        assert!((sigma[(0, 0)] - k0 * exact).abs() < 1e-9 * RHO * G * H);
        assert!((sigma[(2, 2)] - k0 * exact).abs() < 1e-9 * RHO * G * H);
    }
    // In equilibrium from the start: no wave from a sudden load, the stress barely moves.
    while sim.time < 0.1 {
        sim.step().unwrap();
    }
    let mut worst: f64 = 0.0;
    for i in soil(&sim) {
        let y = sim.particles.state.x[i][1];
        if y < H - 3.0 * 0.01 {
            let exact = -RHO * G * (H - y);
            worst = worst.max((sim.particles.state.sigma[i][(1, 1)] - exact).abs() / (RHO * G * H));
        }
    }
    assert!(
        worst < 0.03,
        "largest deviation {worst} of rho g H after 0.1 s"
    );
}

#[test]
fn wall_stress_continues_the_hydrostatic_gradient_below_the_floor() {
    let s = scene(
        "hydrostatic.toml",
        &[
            "simulation.spacing=0.005",
            "blocks.0.initial_stress=geostatic",
        ],
    );
    let mut sim = build::<2>(&s).simulation;
    let setting = WallSetting {
        condition: s.walls.condition,
        gravity: sim.physics.gravity,
        rest_density: RHO,
        water: None,
    };
    let walls = common::extrapolated_walls(&mut sim, &setting);
    let mut checked = 0;
    let support = sim.physics.kernel.support_radius();
    for &w in &walls {
        let x = sim.particles.state.x[w as usize];
        // Bottom layers away from the side walls that some soil particle sees (the deepest
        // layer lies exactly one support below the first soil row and has no soil neighbour).
        if x[1] < 0.0 && x[1] > 0.0025 - support + 1e-9 && x[0] > 0.03 && x[0] < 0.17 {
            let exact = -RHO * G * (H - x[1]);
            let syy = sim.particles.state.sigma[w as usize][(1, 1)];
            assert!(
                (syy - exact).abs() < 0.01 * exact.abs(),
                "wall at y = {:.4}: syy {syy:.1} vs {exact:.1}",
                x[1]
            );
            checked += 1;
        }
    }
    assert!(checked > 50, "only {checked} wall particles checked");
}
