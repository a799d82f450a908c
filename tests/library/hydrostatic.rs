//! Coarse hydrostatic boxes in 2D and 3D against the analytic geostatic profile
//! `sigma_yy = -rho g (H - y)` (tiSPHi paper, section 3.1), and earth pressure cells in the
//! walls of the 3D box reading that stress.

use crate::common;

use common::{run, scene, soil};
use tisphi::math::Vector;
use tisphi::probes::SensorFace;
use tisphi::simulation::Simulation;

const RHO: f64 = 2040.0;
const G: f64 = 9.81;
const H: f64 = 0.1;

struct Measured {
    rms: f64,
    centre_error: f64,
    max_displacement: f64,
    lateral_ratio: f64,
}

fn measure<const D: usize>(sim: &Simulation<D>, dx: f64, initial: &[(u32, f64, f64)]) -> Measured {
    let p = &sim.particles;
    let mut sq = 0.0;
    let mut n = 0;
    let mut ratio = (0.0, 0);
    let mut max_disp: f64 = 0.0;
    for i in soil(sim) {
        let y = p.state.x[i][1];
        let syy = p.state.sigma[i][(1, 1)];
        if y < H - 3.0 * dx {
            let e = (syy - (-RHO * G * (H - y))) / (RHO * G * H);
            sq += e * e;
            n += 1;
        }
        if y < 0.6 * H {
            ratio.0 += p.state.sigma[i][(0, 0)] / syy;
            ratio.1 += 1;
        }
        let (_, x0, y0) = initial.iter().find(|(id, _, _)| *id == p.id[i]).unwrap();
        let d = ((p.state.x[i][0] - x0).powi(2) + (y - y0).powi(2)).sqrt();
        max_disp = max_disp.max(d);
    }
    // The particle nearest the box centre.
    let distance_to_centre = |i: usize| {
        let x = p.state.x[i];
        let mut d = (x[0] - 0.1).powi(2) + (x[1] - 0.05).powi(2);
        if D == 3 {
            d += (x[2] - 0.025).powi(2);
        }
        d
    };
    let centre = soil(sim)
        .into_iter()
        .min_by(|&a, &b| distance_to_centre(a).total_cmp(&distance_to_centre(b)))
        .unwrap();
    let y = p.state.x[centre][1];
    let exact = -RHO * G * (H - y);
    Measured {
        rms: (sq / n as f64).sqrt(),
        centre_error: (p.state.sigma[centre][(1, 1)] - exact) / exact,
        max_displacement: max_disp / dx,
        lateral_ratio: ratio.0 / ratio.1 as f64,
    }
}

fn initial_positions<const D: usize>(scene: &tisphi::scenes::Scene) -> Vec<(u32, f64, f64)> {
    let sim = tisphi::scenes::build::<D>(scene).simulation;
    soil(&sim)
        .into_iter()
        .map(|i| {
            (
                sim.particles.id[i],
                sim.particles.state.x[i][0],
                sim.particles.state.x[i][1],
            )
        })
        .collect()
}

#[test]
fn coarse_2d_box_settles_to_the_geostatic_profile() {
    let dx = 0.01;
    let s = scene("hydrostatic.toml", &["simulation.spacing=0.01"]);
    let initial = initial_positions::<2>(&s);
    let sim = run::<2>(&s);
    let m = measure(&sim, dx, &initial);
    println!(
        "2D dx=0.01: RMS {:.3}%, centre {:.3}%, max displacement {:.3} dx, sxx/syy {:.3}",
        100.0 * m.rms,
        100.0 * m.centre_error,
        m.max_displacement,
        m.lateral_ratio
    );
    // At ten particles over the depth the near-wall and near-surface rows carry a few per cent.
    assert!(m.rms < 0.025, "RMS error {}", m.rms);
    assert!(
        m.centre_error.abs() < 0.01,
        "centre error {}",
        m.centre_error
    );
    assert!(m.max_displacement < 0.5, "moved {} dx", m.max_displacement);
    // The settled state lies on the Drucker-Prager surface, between the elastic
    // nu/(1-nu) = 0.43 and the at-rest 1 - sin(phi) = 0.63.
    assert!(
        m.lateral_ratio > 0.45 && m.lateral_ratio < 0.7,
        "ratio {}",
        m.lateral_ratio
    );
}

#[test]
fn coarse_3d_box_settles_to_the_geostatic_profile() {
    let dx = 0.0125;
    // Heavier damping settles the box sooner; the static state does not depend on it.
    let s = scene(
        "hydrostatic_3d.toml",
        &[
            "simulation.spacing=0.0125",
            "simulation.end_time=0.5",
            "stabilisation.damping.coefficient=0.01",
        ],
    );
    let initial = initial_positions::<3>(&s);
    let sim = run::<3>(&s);
    let m = measure(&sim, dx, &initial);
    println!(
        "3D dx=0.0125: RMS {:.3}%, centre {:.3}%, max displacement {:.3} dx, sxx/syy {:.3}",
        100.0 * m.rms,
        100.0 * m.centre_error,
        m.max_displacement,
        m.lateral_ratio
    );
    assert!(m.rms < 0.03, "RMS error {}", m.rms);
    assert!(
        m.centre_error.abs() < 0.02,
        "centre error {}",
        m.centre_error
    );
    assert!(m.max_displacement < 0.5, "moved {} dx", m.max_displacement);
}

/// The mean stress error (of rho g H) and the mean settlement (m, below the lattice) of each of
/// the `rows` lowest rows of the 2D box.
fn lowest_rows(sim: &Simulation<2>, dx: f64, rows: usize) -> Vec<(f64, f64)> {
    let p = &sim.particles;
    (0..rows)
        .map(|row| {
            let lattice_y = (row as f64 + 0.5) * dx;
            let in_row: Vec<usize> = soil(sim)
                .into_iter()
                .filter(|&i| (p.state.x[i][1] - lattice_y).abs() < 0.5 * dx)
                .collect();
            let n = in_row.len() as f64;
            let error = in_row
                .iter()
                .map(|&i| {
                    let y = p.state.x[i][1];
                    (p.state.sigma[i][(1, 1)] + RHO * G * (H - y)) / (RHO * G * H)
                })
                .sum::<f64>()
                / n;
            let settlement = in_row
                .iter()
                .map(|&i| lattice_y - p.state.x[i][1])
                .sum::<f64>()
                / n;
            (error, settlement)
        })
        .collect()
}

/// The rows next to the floor carry the weight above them like any other row and sink by the
/// soil's elastic compression only (about 3 um here; the whole layer's settlement under its
/// weight is about 13 um), because the stress filter is exact for linear fields where its
/// kernel is cut. Measured at dx = 0.01 m, 0.5 s: -0.28% and -0.24% of rho g H, 2.9 and 4.9 um;
/// with the Shepard filter the second row is -1.0% and the rows sink by 116 and 137 um.
#[test]
fn the_rows_at_the_floor_carry_the_weight_above_them() {
    let dx = 0.01;
    let s = scene(
        "hydrostatic.toml",
        &[
            "simulation.spacing=0.01",
            "simulation.end_time=0.5",
            "stabilisation.damping.coefficient=0.01",
        ],
    );
    let sim = run::<2>(&s);
    for (row, (error, settlement)) in lowest_rows(&sim, dx, 2).into_iter().enumerate() {
        println!(
            "row {row}: sigma_yy {:+.3}% of rho g H, {:.1} um below the lattice",
            100.0 * error,
            1e6 * settlement
        );
        assert!(error.abs() < 0.005, "row {row}: error {error}");
        assert!(settlement.abs() < 10e-6, "row {row}: sank {settlement} m");
    }
}

#[test]
fn earth_pressure_cells_read_the_geostatic_stress_in_3d() {
    // The 3D box in its geostatic state (sigma_yy = -rho g (H - y), the horizontal stresses k0
    // times it, Jaky's k0 = 1 - sin phi), cells 0.03 m across (three spacings) in its walls.
    let s = scene(
        "hydrostatic_3d.toml",
        &["blocks.0.initial_stress=\"geostatic\""],
    );
    let mut sim = tisphi::scenes::build::<3>(&s).simulation;
    sim.rebuild_grid().unwrap();
    let (rho, g, h) = (2040.0, 9.81, 0.1);
    let k0 = 1.0 - 21.9f64.to_radians().sin();
    let read = |at: [f64; 3], normal: [f64; 3]| {
        let face = SensorFace::new(&Vector::<3>::from(at), &Vector::<3>::from(normal), 0.03);
        assert!(
            face.points.len() > 150,
            "a disc of {} points",
            face.points.len()
        );
        face.reading(
            &sim.particles,
            sim.grid(),
            &sim.physics.kernel,
            &sim.physics.gravity,
        )
    };
    for (name, at, normal, exact) in [
        ("floor", [0.1, 0.0, 0.025], [0.0, 1.0, 0.0], rho * g * h),
        (
            "right wall",
            [0.2, 0.05, 0.025],
            [-1.0, 0.0, 0.0],
            k0 * rho * g * (h - 0.05),
        ),
        (
            "back wall",
            [0.07, 0.04, 0.0],
            [0.0, 0.0, 1.0],
            k0 * rho * g * (h - 0.04),
        ),
    ] {
        let reading = read(at, normal);
        eprintln!("{name}: {reading:.2} Pa against {exact:.2} Pa");
        assert!(
            (reading - exact).abs() < 1e-3 * rho * g * h,
            "{name}: {reading} Pa against {exact} Pa"
        );
    }
}
