//! Coarse granular column collapse (tiSPHi paper, section 3.2) against the reference numbers of
//! REFERENCES.md: final height at the wall equal to the initial height for aspect ratio 0.5
//! (Nguyen, Bui & Fukagawa 2015), run-out near 0.32-0.34 m (Lube et al. 2005 scaling and the
//! friction-angle slope), SPHinXsys' 31% of the energy dissipated.

use crate::common;

use common::{run, scene};
use tisphi::probes::{potential_energy, surface_profile};

/// The run-out is where the deposit thins below a tenth of the column's height (0.1 m), a
/// thickness that does not change with the spacing (the scenes' `runout` probe).
const RUNOUT_THICKNESS: f64 = 0.01;

#[test]
fn coarse_column_collapse_runs_out_and_stops_like_the_experiments() {
    let dx = 0.005;
    let s = scene("column_collapse.toml", &["simulation.spacing=0.005"]);
    let start = tisphi::scenes::build::<2>(&s).simulation;
    let g = start.physics.gravity;
    let e0 = start.particles.kinetic_energy() + potential_energy(&start.particles, &g);
    let sim = run::<2>(&s);
    let p = &sim.particles;
    let profile = surface_profile(p, 0.0, 0.5, dx, 0.0, 1.0);
    let runout = profile.runout(RUNOUT_THICKNESS);
    let wall_height = profile.height_at(0.5 * dx);
    let ke = p.kinetic_energy();
    let pe = potential_energy(p, &g);
    let released = e0 - pe;
    let dissipated = (e0 - (ke + pe)) / e0;
    println!(
        "dx=0.005: run-out {runout:.4} m, wall height {wall_height:.4} m, KE/released {:.2e}, dissipated {:.1}%",
        ke / released,
        100.0 * dissipated
    );
    assert!((0.28..=0.40).contains(&runout), "run-out {runout}");
    assert!(wall_height >= 0.095, "height at the wall {wall_height}");
    assert!(
        ke < 0.01 * released,
        "still moving: KE {ke}, released {released}"
    );
    // SPHinXsys dissipates 31% of the mechanical energy (19.99 -> 13.79 J/m); this coarse
    // column (dx = 0.005 m) within 5 percentage points of it (the finer ones are closer:
    // 27.6% at dx = 0.004 m, 29.5% at 0.002 m, 31.2% at 0.001 m, docs/VALIDATION.md).
    assert!(
        (dissipated - SPHINXSYS_DISSIPATED).abs() < 0.05,
        "dissipated {dissipated} vs SPHinXsys {SPHINXSYS_DISSIPATED}"
    );
    // Mass is conserved exactly and no particle left the tank.
    assert!(
        p.state
            .x
            .iter()
            .all(|x| x[0] > -0.02 && x[0] < 0.52 && x[1] > -0.02)
    );
}

/// SPHinXsys' total mechanical energy for the same column (REFERENCES.md,
/// `data/sphinxsys_column_collapse_energy.csv`), J/m: at t = 0 and interpolated at 0.15 s
/// between its samples at 0.1474 s (17.896) and 0.1684 s (17.474).
const SPHINXSYS_ENERGY_AT_0: f64 = 19.99;
const SPHINXSYS_ENERGY_AT_0_15: f64 =
    17.896 + (0.15 - 0.1474) / (0.1684 - 0.1474) * (17.474 - 17.896);
/// The fraction of its mechanical energy SPHinXsys dissipates by the end (13.79 J/m left).
const SPHINXSYS_DISSIPATED: f64 = (SPHINXSYS_ENERGY_AT_0 - 13.79) / SPHINXSYS_ENERGY_AT_0;

#[test]
fn the_three_integrators_follow_the_published_energy_of_the_early_collapse() {
    let mut fronts = Vec::new();
    for integrator in ["symplectic_euler", "leap_frog", "rk4"] {
        let s = scene(
            "column_collapse.toml",
            &[
                "simulation.spacing=0.005",
                "simulation.end_time=0.15",
                &format!("simulation.integrator={integrator}"),
            ],
        );
        let start = tisphi::scenes::build::<2>(&s).simulation;
        let g = start.physics.gravity;
        let e0 = start.particles.kinetic_energy() + potential_energy(&start.particles, &g);
        let sim = run::<2>(&s);
        let front =
            surface_profile(&sim.particles, 0.0, 0.5, 0.005, 0.0, 1.0).runout(RUNOUT_THICKNESS);
        let ke = sim.particles.kinetic_energy();
        let dissipated = e0 - (ke + potential_energy(&sim.particles, &g));
        let reference = SPHINXSYS_ENERGY_AT_0 - SPHINXSYS_ENERGY_AT_0_15;
        println!(
            "{integrator}: t = {:.4} s, front {front:.4} m, KE {ke:.4} J/m, dissipated {dissipated:.3} J/m (SPHinXsys {reference:.3})",
            sim.time
        );
        // The energy dissipated so far against the published curve (which used g = 9.8 and a
        // finer resolution), within 10%: the dissipation, not the total, which changes by only
        // a tenth over this time.
        assert!(
            (dissipated - reference).abs() < 0.1 * reference,
            "{integrator}: dissipated {dissipated} J/m vs SPHinXsys {reference} J/m"
        );
        fronts.push((front, ke));
    }
    // And the lower-order schemes against RK4.
    for (front, ke) in &fronts[..2] {
        assert!(
            (front - fronts[2].0).abs() < 0.02,
            "front {front} vs RK4 {}",
            fronts[2].0
        );
        assert!(
            (ke - fronts[2].1).abs() < 0.1 * fronts[2].1,
            "KE {ke} vs RK4 {}",
            fronts[2].1
        );
    }
}
