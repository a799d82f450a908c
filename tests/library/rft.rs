//! Intrusion against resistive force theory (Li, Zhang & Goldman 2013) at a coarse spacing: the
//! plate of `scenes/rft_plate.toml` (2 cm long, its centre 5 cm deep) pushed down, dragged
//! sideways and pulled up at dx = 0.004 m, its stress per depth against RFT's generic shape
//! (`validation/data/rft_li2013_coefficients.csv`) times the scale that the grid of
//! `validation/rft.py` fits at dx = 0.002 m (docs/VALIDATION.md, "Intrusion in any direction").

use crate::common;

use common::scene;
use tisphi::scenes::build;

/// The plate's length, the sand's surface and the window of `validation/rft.py`.
const LENGTH: f64 = 0.02;
const SURFACE: f64 = 0.12;
const WINDOW: (f64, f64) = (0.11, 0.17);

/// RFT's generic `(alpha_x, alpha_z)` at attack angle `beta` and intrusion angle `gamma`
/// (degrees), from the Fourier coefficients of Li et al. (2013).
fn li2013(beta: f64, gamma: f64) -> (f64, f64) {
    let table = include_str!("../../validation/data/rft_li2013_coefficients.csv");
    let mut lines = table.lines();
    let names: Vec<&str> = lines.next().unwrap().split(',').collect();
    let row: Vec<&str> = lines
        .find(|l| l.starts_with("generic_Li2013,"))
        .unwrap()
        .split(',')
        .collect();
    let c = |name: &str| -> f64 {
        let k = names.iter().position(|n| *n == name).unwrap();
        row[k].parse().unwrap()
    };
    let (b, g) = (beta.to_radians(), gamma.to_radians());
    let az = c("A00")
        + c("A10") * (2.0 * b).cos()
        + c("B11") * (2.0 * b + g).sin()
        + c("B01") * g.sin()
        + c("B_m11") * (-2.0 * b + g).sin();
    let ax = c("C11") * (2.0 * b + g).cos()
        + c("C01") * g.cos()
        + c("C_m11") * (-2.0 * b + g).cos()
        + c("D10") * (2.0 * b).sin();
    (ax, az)
}

/// The plate's stress per depth `(alpha_x, alpha_z)` (N/m^3) averaged over the window, at
/// dx = 0.004 m, moving at 0.1 m/s along `velocity` (a unit vector).
fn stress_per_depth(velocity: (f64, f64)) -> (f64, f64) {
    let schedule = format!(
        "bodies.0.velocity_schedule=[[0.0, 0.0, 0.0], [0.005, {}, {}]]",
        0.1 * velocity.0,
        0.1 * velocity.1
    );
    let s = scene(
        "rft_plate.toml",
        &["simulation.spacing=0.004", schedule.as_str()],
    );
    let mut sim = build::<2>(&s).simulation;
    let (mut ax, mut az, mut n) = (0.0, 0.0, 0);
    while sim.time < WINDOW.1 {
        sim.step().unwrap();
        if sim.time >= WINDOW.0 {
            let plate = &sim.bodies[0].state;
            let depth = SURFACE - plate.position[1];
            ax -= plate.force[0] / (LENGTH * depth);
            az += plate.force[1] / (LENGTH * depth);
            n += 1;
        }
    }
    (ax / n as f64, az / n as f64)
}

/// The scale of RFT's generic shape fitted to the grid of `validation/rft.py` at this test's
/// spacing, dx = 0.004 m (`validation/rft.py fit`, docs/VALIDATION.md).
const ZETA: f64 = 1.464e5;

/// A horizontal plate pushed straight down (beta = 0, gamma = 90 deg) and dragged sideways
/// (gamma = 0) at dx = 0.004 m, where the 4 mm plate is one particle thick, against zeta RFT with
/// the zeta of the whole grid at this spacing. The bands are those that grid found: the downward
/// stress per depth 18.5% over zeta RFT there (+16.5% here, within 25% asked), and the shape,
/// sideways drag over downward resistance, 0.104 in the grid and 0.106 here against RFT's 0.136
/// (within 30% asked; with the Shepard stress filter it was 0.123 here and 0.128 at
/// dx = 0.002 m; docs/VALIDATION.md).
#[test]
fn a_coarse_plate_resists_as_resistive_force_theory() {
    let (_, down) = stress_per_depth((0.0, -1.0));
    let (sideways, _) = stress_per_depth((1.0, 0.0));
    let (rft_x, _) = li2013(0.0, 0.0);
    let (_, rft_down) = li2013(0.0, 90.0);
    let shape = sideways / down;
    println!(
        "dx = 0.004: alpha_z(0, 90) = {down:.0} N/m^3 against zeta RFT {:.0}; alpha_x(0, 0) = {sideways:.0}; \
         ratio {shape:.3} against RFT's {:.3}",
        ZETA * rft_down,
        rft_x / rft_down
    );
    assert!(
        (down - ZETA * rft_down).abs() <= 0.25 * ZETA * rft_down,
        "{down}"
    );
    assert!(
        (shape - rft_x / rft_down).abs() <= 0.3 * rft_x / rft_down,
        "{shape}"
    );
}
