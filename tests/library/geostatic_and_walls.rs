//! The geostatic initial state and the wall stress extrapolation against the analytic
//! profile `sigma_yy = -rho g (H - y)`, which continues below the floor into the wall layers.

use crate::common;

use common::{scene, soil};
use tisphi::boundaries::WallExtrapolation;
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
        conditions: s.walls.conditions(),
        gravity: sim.physics.gravity,
        rest_density: RHO,
        water: None,
        extrapolation: WallExtrapolation::BodyForce,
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

/// A grain thrown out through the open top is removed at the end of its step and counted; the
/// run goes on with the others, and a closed box removes nothing.
#[test]
fn a_particle_leaving_through_an_open_face_is_removed_and_counted() {
    use tisphi::particles::Kind;
    let s = scene("hydrostatic.toml", &["simulation.spacing=0.01"]);
    let setup = build::<2>(&s);
    let (_, upper) = setup.domain;
    let mut sim = setup.simulation;
    let n = sim.particles.len();
    let top = (0..n)
        .filter(|&i| sim.particles.kind[i] == Kind::Soil)
        .max_by(|&a, &b| sim.particles.state.x[a][1].total_cmp(&sim.particles.state.x[b][1]))
        .unwrap();
    let id = sim.particles.id[top];
    // Above the open top, moving up: beyond the domain but inside the grid's margin.
    sim.particles.state.x[top][1] = upper[1] + 0.002;
    sim.particles.state.v[top][1] = 3.0;
    sim.step().unwrap();
    assert_eq!(sim.escaped, 1);
    assert_eq!(sim.particles.len(), n - 1);
    assert_eq!(sim.particles.index_of(id), None);
    for _ in 0..20 {
        sim.step().unwrap();
    }
    assert_eq!(sim.escaped, 1, "nothing else leaves");
    assert_eq!(sim.particles.count(Kind::Soil), 200 - 1);
}
