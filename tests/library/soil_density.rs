//! The density of sand around a fast body (issue 10; docs/VALIDATION.md, "Soil density").
//!
//! `plate_drag.toml` at a coarse spacing (dx = 0.004 m) with the plate dragged at 2 m/s opens a
//! cavity behind the plate, the mechanism that stopped the bundled scene at its own spacing:
//! with the continuity equation alone, the particle at the plate's front-bottom corner is
//! compressed to about three times the rest density and the sparse floor of the cavity thins
//! to a third of it. With the density of the particle's stress (the default), every soil
//! particle's density is `rho_0 exp(p/K)`, which for cohesionless sand (no tension) lies in
//! `[rho_0, rho_0 exp(p_max/K)]`: within a few per cent of the rest density at these pressures.

use crate::common;

use tisphi::materials::Material;
use tisphi::materials::invariants::mean_pressure;
use tisphi::particles::Kind;
use tisphi::scenes::build;
use tisphi::simulation::Simulation;

/// Extremes of the soil density over a run, the mean drag over the plate's displacement from
/// 0.02 to 0.06 m, and the final simulation.
struct Drag {
    rho_min: f64,
    rho_max: f64,
    mean_drag: f64,
    sim: Simulation<2>,
}

fn fast_plate(method: &str) -> Drag {
    let density = format!("stabilisation.soil_density={{method=\"{method}\"}}");
    let scene = common::scene(
        "plate_drag.toml",
        &[
            "simulation.spacing=0.004",
            "bodies.0.velocity_schedule.1.1=2.0",
            "simulation.end_time=0.035",
            &density,
        ],
    );
    let mut sim = build::<2>(&scene).simulation;
    let x0 = sim.bodies[0].state.position[0];
    let (mut rho_min, mut rho_max) = (f64::INFINITY, 0.0f64);
    let (mut sum, mut n) = (0.0, 0);
    while sim.time < scene.simulation.end_time {
        sim.step()
            .unwrap_or_else(|e| panic!("{method}: t = {}: {e}", sim.time));
        let p = &sim.particles;
        for i in (0..p.len()).filter(|&i| p.kind[i] == Kind::Soil) {
            rho_min = rho_min.min(p.state.rho[i]);
            rho_max = rho_max.max(p.state.rho[i]);
        }
        let b = &sim.bodies[0].state;
        if (0.02..=0.06).contains(&(b.position[0] - x0)) {
            sum -= b.force[0];
            n += 1;
        }
    }
    assert!(n > 500, "{n} samples");
    Drag {
        rho_min,
        rho_max,
        mean_drag: sum / n as f64,
        sim,
    }
}

#[test]
fn sand_behind_and_ahead_of_a_fast_plate_keeps_its_rest_density() {
    let rho0 = 900.0;
    // The mechanism, with the continuity equation alone.
    let drift = fast_plate("continuity");
    println!(
        "continuity: density {:.1}..{:.1} kg/m^3, drag {:.2} N/m",
        drift.rho_min, drift.rho_max, drift.mean_drag
    );
    assert!(
        drift.rho_max > 1.5 * rho0 && drift.rho_min < 0.6 * rho0,
        "the coarse run no longer reproduces the drift: {}..{}",
        drift.rho_min,
        drift.rho_max
    );
    // The cavity is open behind the plate at the end: no sand between 5 and 20 mm behind the
    // plate's rear face, from its bottom up to the surface.
    let plate = &drift.sim.bodies[0].state.position;
    let p = &drift.sim.particles;
    let in_cavity = (0..p.len())
        .filter(|&i| p.kind[i] == Kind::Soil)
        .filter(|&i| {
            let x = p.state.x[i];
            (plate[0] - 0.022..plate[0] - 0.007).contains(&x[0]) && (0.052..0.08).contains(&x[1])
        })
        .count();
    assert_eq!(
        in_cavity, 0,
        "no cavity behind the plate at x = {}",
        plate[0]
    );

    // The cure: the density of the stress.
    let cured = fast_plate("elastic_strain");
    println!(
        "elastic strain: density {:.2}..{:.2} kg/m^3, drag {:.2} N/m",
        cured.rho_min, cured.rho_max, cured.mean_drag
    );
    let Material::Soil(sand) = &cured.sim.physics.materials[0] else {
        panic!("the plate-drag material is soil")
    };
    let k = sand.bulk_modulus;
    let p = &cured.sim.particles;
    let mut p_max = 0.0f64;
    for i in (0..p.len()).filter(|&i| p.kind[i] == Kind::Soil) {
        let (rho, pressure) = (p.state.rho[i], mean_pressure(&p.state.sigma[i]));
        p_max = p_max.max(pressure);
        assert!(
            pressure >= -1e-9 * k,
            "tension {pressure} Pa in cohesionless sand"
        );
        let expected = rho0 * (pressure / k).exp();
        assert!(
            (rho / expected - 1.0).abs() < 1e-12,
            "particle {}: density {rho} against rho_0 exp(p/K) = {expected}",
            p.id[i]
        );
    }
    // Over the whole run: never below the rest density, and above it by no more than the
    // largest pressures of the impact allow (below 80 kPa against K = 1.67 MPa; 2.8% measured).
    assert!(cured.rho_min >= rho0 * (1.0 - 1e-12), "{}", cured.rho_min);
    assert!(cured.rho_max < 1.05 * rho0, "{}", cured.rho_max);
    println!("largest pressure at the end {p_max:.0} Pa");
    // The drag is the physics, not the volume bookkeeping: the two treatments agree on it
    // where the drift is not yet fatal.
    assert!(
        (cured.mean_drag / drift.mean_drag - 1.0).abs() < 0.1,
        "drag {} (elastic strain) against {} (continuity)",
        cured.mean_drag,
        drift.mean_drag
    );
}
