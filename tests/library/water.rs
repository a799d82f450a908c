//! Water (weakly compressible SPH): wall pressure extrapolation, still water against
//! `p = rho g d` (in the water and on pressure sensors in its walls), the dam-break surge front
//! against Koshizuka & Oka (1996), and the adaptive time step against the fixed one.

use crate::common;

use common::scene;
use tisphi::boundaries::WallExtrapolation;
use tisphi::boundaries::extrapolation::WallSetting;
use tisphi::materials::Material;
use tisphi::materials::invariants::mean_pressure;
use tisphi::math::Vector;
use tisphi::particles::Kind;
use tisphi::probes::{SensorFace, interpolate, surge_front};
use tisphi::scenes::build;
use tisphi::scenes::schema::Field;
use tisphi::simulation::Simulation;

const RHO: f64 = 1000.0;
const G: f64 = 9.81;

fn water_indices<const D: usize>(sim: &Simulation<D>) -> Vec<usize> {
    (0..sim.particles.len())
        .filter(|&i| sim.particles.kind[i] == Kind::Water)
        .collect()
}

#[test]
fn wall_pressure_continues_the_hydrostatic_profile_into_the_wall() {
    let s = scene("hydrostatic_water.toml", &["simulation.spacing=0.02"]);
    let mut sim = build::<2>(&s).simulation;
    let h = 0.5;
    // The initial state is hydrostatic, with the density of the equation of state.
    let Material::Water(water) = sim.physics.materials[0].clone() else {
        panic!("the scene's material is water")
    };
    for i in water_indices(&sim) {
        let y = sim.particles.state.x[i][1];
        let p = mean_pressure(&sim.particles.state.sigma[i]);
        assert!((p - RHO * G * (h - y)).abs() < 1e-9 * RHO * G * h);
        assert!((water.pressure(sim.particles.state.rho[i]) - p).abs() < 1e-6 * RHO * G * h);
    }
    let setting = WallSetting {
        conditions: s.walls.conditions(),
        gravity: sim.physics.gravity,
        rest_density: RHO,
        water: Some(water),
        extrapolation: WallExtrapolation::BodyForce,
    };
    let walls = common::extrapolated_walls(&mut sim, &setting);
    let mut checked = 0;
    let mut worst: f64 = 0.0;
    for &w in &walls {
        let w = w as usize;
        let x = sim.particles.state.x[w];
        // The two layers within the kernel support of the water (the third only completes the
        // support of the water particles and takes the rest state): floor particles away from
        // the corners, and side-wall particles below the surface layer.
        let dx = sim.physics.spacing;
        let floor = x[1] < 0.0 && x[1] > -2.0 * dx && x[0] > 0.1 && x[0] < 0.9;
        let side = x[1] > 0.05 && x[1] < h - 0.1 && (x[0] > -2.0 * dx && x[0] < 1.0 + 2.0 * dx);
        if !(floor || side) {
            continue;
        }
        let p = mean_pressure(&sim.particles.state.sigma[w]);
        let exact = RHO * G * (h - x[1]);
        worst = worst.max((p - exact).abs() / (RHO * G * h));
        // The wall density is the one the equation of state gives for that pressure.
        let rho = sim.particles.state.rho[w];
        assert!((water.pressure(rho) - p).abs() < 1e-6 * RHO * G * h);
        checked += 1;
    }
    assert!(checked > 50, "only {checked} wall particles checked");
    assert!(
        worst < 0.005,
        "wall pressure deviates by {worst} of rho g H from the hydrostatic profile"
    );
}

#[test]
fn still_water_keeps_the_hydrostatic_pressure_and_a_flat_surface() {
    let dx = 0.02;
    let s = scene(
        "hydrostatic_water.toml",
        &["simulation.spacing=0.02", "simulation.end_time=1.5"],
    );
    let sim = common::run::<2>(&s);
    let h = 0.5;
    let water = water_indices(&sim);
    let state = &sim.particles.state;
    // No particle leaves the tank.
    for &i in &water {
        let x = state.x[i];
        assert!(
            x[0] > 0.0 && x[0] < 1.0 && x[1] > 0.0 && x[1] < h + dx,
            "particle at {x:?}"
        );
    }
    // Pressure against rho g d below the top three layers.
    let (mut sum2, mut count) = (0.0, 0);
    for &i in &water {
        let y = state.x[i][1];
        if y < h - 3.0 * dx {
            let e = (mean_pressure(&state.sigma[i]) - RHO * G * (h - y)) / (RHO * G * h);
            sum2 += e * e;
            count += 1;
        }
    }
    let rms = (sum2 / count as f64).sqrt();
    assert!(rms < 0.02, "RMS pressure error {rms} of rho g H");
    // The surface (highest particle of each lattice column) stays flat within half a spacing.
    let columns = (1.0 / dx).round() as usize;
    let mut top = vec![f64::NEG_INFINITY; columns];
    for &i in &water {
        let c = ((state.x[i][0] / dx) as usize).min(columns - 1);
        top[c] = top[c].max(state.x[i][1]);
    }
    let (lo, hi) = top
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &t| {
            (a.min(t), b.max(t))
        });
    assert!(hi - lo < 0.5 * dx, "surface varies by {} m", hi - lo);
}

#[test]
fn a_pressure_sensor_reads_the_hydrostatic_pressure_in_a_side_wall_and_in_the_floor() {
    // Still water 0.5 m deep in its hydrostatic state, sensors 0.05 m across (2.5 spacings).
    let s = scene("hydrostatic_water.toml", &["simulation.spacing=0.02"]);
    let mut sim = build::<2>(&s).simulation;
    sim.rebuild_grid().unwrap();
    let h = 0.5;
    let read = |at: [f64; 2], normal: [f64; 2]| {
        SensorFace::new(&Vector::<2>::from(at), &Vector::<2>::from(normal), 0.05).reading(
            &sim.particles,
            sim.grid(),
            &sim.physics.kernel,
            &sim.physics.gravity,
        )
    };
    for (name, at, normal, exact) in [
        ("right wall", [1.0, 0.2], [-1.0, 0.0], RHO * G * (h - 0.2)),
        ("left wall", [0.0, 0.35], [1.0, 0.0], RHO * G * (h - 0.35)),
        // Without the equilibrium gradient along the normal the floor's sensor would read the
        // pressure at its neighbours' centroid, 0.7 of a spacing up: 2.7% of rho g H low.
        ("floor", [0.5, 0.0], [0.0, 1.0], RHO * G * h),
        ("floor near a corner", [0.03, 0.0], [0.0, 1.0], RHO * G * h),
        // Above the surface by more than the kernel's reach: dry, ambient zero.
        ("dry", [1.0, 0.58], [-1.0, 0.0], 0.0),
    ] {
        let reading = read(at, normal);
        eprintln!("{name}: {reading:.2} Pa against {exact:.2} Pa");
        assert!(
            (reading - exact).abs() < 1e-3 * RHO * G * h,
            "{name}: {reading} Pa against {exact} Pa"
        );
    }
    // A sensor half under the surface averages the wet part with the dry zero.
    let half = read([1.0, h + 0.02], [-1.0, 0.0]);
    assert!(
        half > 0.0 && half < RHO * G * 0.05,
        "sensor at the surface reads {half} Pa"
    );
}

/// Runs the Koshizuka-Oka column (coarse) and returns `(t, front)` samples.
fn koshizuka_oka_front(overrides: &[&str]) -> (Vec<(f64, f64)>, u64) {
    let mut o = vec!["simulation.spacing=0.0073"];
    o.extend_from_slice(overrides);
    let s = scene("dambreak_ko.toml", &o);
    let mut sim = build::<2>(&s).simulation;
    let mut samples = vec![];
    let mut next = 0.0;
    while sim.time < s.simulation.end_time {
        if sim.time >= next {
            sim.rebuild_grid().unwrap();
            let f = surge_front(
                &sim.particles,
                sim.grid(),
                &sim.physics.kernel,
                sim.physics.spacing,
            );
            samples.push((sim.time, f));
            next += 0.002;
        }
        sim.step().unwrap();
    }
    (samples, sim.steps)
}

fn front_at(samples: &[(f64, f64)], t: f64) -> f64 {
    let k = samples.iter().position(|&(ts, _)| ts >= t).unwrap();
    let ((t0, f0), (t1, f1)) = (samples[k - 1], samples[k]);
    f0 + (f1 - f0) * (t - t0) / (t1 - t0)
}

#[test]
fn koshizuka_oka_surge_front_follows_the_published_curves() {
    let l = 0.146;
    let scale = (2.0 * G / l).sqrt();
    let (samples, _) = koshizuka_oka_front(&["simulation.end_time=0.26"]);
    let read = |name: &str| -> Vec<(f64, f64)> {
        let path = format!(
            "{}/validation/data/koshizuka_oka_1996_{name}_surge.csv",
            env!("CARGO_MANIFEST_DIR")
        );
        std::fs::read_to_string(path)
            .unwrap()
            .lines()
            .skip(1)
            .map(|l| {
                let mut c = l.split(',').map(|v| v.trim().parse::<f64>().unwrap());
                (c.next().unwrap(), c.next().unwrap())
            })
            .collect()
    };
    // Against their MPS computation (an inviscid model, as ours) within 10% over T <= 3.
    for (t_star, z) in read("mps") {
        if t_star > 0.1 && t_star <= 3.0 {
            let zs = front_at(&samples, t_star / scale) / l;
            assert!(
                (zs - z).abs() < 0.1 * z,
                "T = {t_star}: Z = {zs} against MPS {z}"
            );
        }
    }
    // Against the experiment: never more than 5% behind it, and within 10% while the surge is
    // young (T <= 1.6); later the experimental front lags the inviscid computations (theirs and
    // ours) by up to 20%.
    for (t_star, z) in read("exp") {
        if t_star > 0.1 && t_star <= 3.0 {
            let zs = front_at(&samples, t_star / scale) / l;
            assert!(
                zs > 0.95 * z,
                "T = {t_star}: Z = {zs} behind experiment {z}"
            );
            if t_star <= 1.6 {
                assert!(
                    zs < 1.1 * z,
                    "T = {t_star}: Z = {zs} against experiment {z}"
                );
            }
        }
    }
}

#[test]
fn adaptive_step_needs_fewer_steps_than_the_fixed_one_for_the_same_front() {
    let (adaptive, adaptive_steps) = koshizuka_oka_front(&["simulation.end_time=0.2"]);
    let (fixed, fixed_steps) =
        koshizuka_oka_front(&["simulation.end_time=0.2", "simulation.time_step=\"fixed\""]);
    assert!(
        adaptive_steps < fixed_steps,
        "adaptive {adaptive_steps} steps, fixed {fixed_steps}"
    );
    let (a, f) = (front_at(&adaptive, 0.19), front_at(&fixed, 0.19));
    assert!(
        (a - f).abs() < 0.02 * f,
        "front {a} (adaptive) vs {f} (fixed)"
    );
}

#[test]
fn coarse_dam_break_reaches_the_right_wall_and_loads_it() {
    let s = scene(
        "dambreak.toml",
        &["simulation.spacing=0.05", "simulation.end_time=1.5"],
    );
    let mut sim = build::<2>(&s).simulation;
    let n_water = water_indices(&sim).len();
    let wall_point = Vector::<2>::new(5.366, 0.1);
    let (mut peak, mut front) = (0.0f64, 0.0f64);
    while sim.time < s.simulation.end_time {
        sim.step().unwrap();
        if sim.steps.is_multiple_of(20) {
            sim.rebuild_grid().unwrap();
            let p = interpolate(
                &sim.particles,
                sim.grid(),
                &sim.physics.kernel,
                &wall_point,
                Field::P,
            );
            if p.is_finite() {
                peak = peak.max(p);
            }
            front = front.max(surge_front(
                &sim.particles,
                sim.grid(),
                &sim.physics.kernel,
                0.05,
            ));
        }
    }
    assert_eq!(water_indices(&sim).len(), n_water);
    for i in water_indices(&sim) {
        let x = sim.particles.state.x[i];
        assert!(
            x[0] >= 0.0 && x[0] <= 5.366 && x[1] >= 0.0 && x[1] <= 3.0,
            "{x:?}"
        );
    }
    assert!(front > 5.3, "front reached only {front} m");
    // The impact loads the wall beyond the hydrostatic pressure of the initial column's
    // height at that point (rho g (1 - 0.1) = 8.8 kPa).
    assert!(peak > RHO * G * 0.9, "peak wall pressure {peak} Pa");
}
