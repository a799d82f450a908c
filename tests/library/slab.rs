//! A 3D slab between free-slip back and front walls is the plane-strain problem of its
//! cross-section: the column collapse as a slab (`column_collapse_slab.toml`) against the 2D
//! column (`column_collapse.toml`) at a coarse spacing, and the wall values of the free-slip faces
//! and of their edges with the no-slip floor against their definition.

use crate::common;

use common::{extrapolated_walls, run, scene};
use tisphi::boundaries::WallExtrapolation;
use tisphi::boundaries::extrapolation::WallSetting;
use tisphi::math::{Tensor, Vector};
use tisphi::particles::Kind;
use tisphi::probes::{potential_energy, surface_profile};
use tisphi::scenes::build;

/// The slab two particles deep at dx = 0.01 m (its bundled depth, 8 mm, is under one spacing).
const COARSE_SLAB_DEPTH: &[&str] = &["domain.max.2=0.02", "blocks.0.max.2=0.02"];

/// The deposit of a column-collapse run: run-out (where it thins below 10 mm), height at the
/// wall and the share of the initial energy dissipated.
fn deposit<const D: usize>(s: &tisphi::scenes::Scene) -> (f64, f64, f64) {
    let dx = s.simulation.spacing;
    let start = build::<D>(s).simulation;
    let g = start.physics.gravity;
    let e0 = start.particles.kinetic_energy() + potential_energy(&start.particles, &g);
    let sim = run::<D>(s);
    let p = &sim.particles;
    let depth = if D == 3 {
        s.domain.max[2] - s.domain.min[2]
    } else {
        1.0
    };
    let profile = surface_profile(p, 0.0, 0.5, dx, 0.0, depth);
    let dissipated = (e0 - p.kinetic_energy() - potential_energy(p, &g)) / e0;
    (
        profile.runout(0.01),
        profile.height_at(0.5 * dx),
        dissipated,
    )
}

/// At dx = 0.01 m (200 particles in the cross-section, the slab two particles deep) to 0.6 s,
/// when both deposits have stopped: measured run-out 0.375 m in 2D against 0.355 m for the slab
/// (0.365 against 0.355 m with the Shepard stress filter: the run-out at a deposit 10 mm thick,
/// one particle here, moves in steps of one spacing), wall height 0.0982 against 0.0984 m,
/// 24.0 against 24.7% of the energy dissipated. The bands: two and a half spacings in run-out,
/// 2% in height, 1.5 points of dissipated share; docs/VALIDATION.md gives the comparison at the
/// bundled spacing.
#[test]
fn a_free_slip_slab_collapses_as_the_plane_strain_column() {
    let dx = 0.01;
    let spacing = format!("simulation.spacing={dx}");
    let end = "simulation.end_time=0.6";
    let plane = scene("column_collapse.toml", &[spacing.as_str(), end]);
    let slab = scene(
        "column_collapse_slab.toml",
        &[&[spacing.as_str(), end], COARSE_SLAB_DEPTH].concat(),
    );
    let (r2, h2, e2) = deposit::<2>(&plane);
    let (r3, h3, e3) = deposit::<3>(&slab);
    println!(
        "dx = {dx}: 2D run-out {r2:.4} m, wall height {h2:.4} m, dissipated {:.2}%; \
         slab {r3:.4} m, {h3:.4} m, {:.2}%",
        100.0 * e2,
        100.0 * e3
    );
    assert!((r3 - r2).abs() <= 2.5 * dx, "run-out {r3} against {r2}");
    assert!(
        (h3 - h2).abs() <= 0.02 * h2,
        "wall height {h3} against {h2}"
    );
    assert!((e3 - e2).abs() <= 0.015, "dissipated {e3} against {e2}");
}

/// The values of the slab's wall particles beyond a free-slip face, and at its edges with the
/// no-slip floor, against the Shepard averages of their material neighbours summed here
/// directly: beyond the back or front only, the velocity across the face and the shear stresses
/// with z change sign; at an edge with the floor the whole velocity does (no-slip), and the
/// stress is mirrored across the free-slip face as well.
#[test]
fn free_slip_faces_mirror_and_meet_the_no_slip_floor() {
    let s = scene(
        "column_collapse_slab.toml",
        &[&["simulation.spacing=0.01"], COARSE_SLAB_DEPTH].concat(),
    );
    let mut sim = build::<3>(&s).simulation;
    // A field with every component: velocity (x, y and z parts) and a full stress.
    let soil = common::soil(&sim);
    for &i in &soil {
        let x = sim.particles.state.x[i];
        sim.particles.state.v[i] = Vector::<3>::new(0.3 * x[1], -0.2 * x[0], 0.1 + x[2]);
        sim.particles.state.sigma[i] = Tensor::new(
            -900.0 - 1e4 * x[1],
            40.0 * x[0],
            25.0 + 300.0 * x[0],
            40.0 * x[0],
            -1500.0 - 2e4 * x[1],
            -30.0 + 500.0 * x[1],
            25.0 + 300.0 * x[0],
            -30.0 + 500.0 * x[1],
            -800.0,
        );
    }
    let setting = WallSetting {
        conditions: s.walls.conditions(),
        gravity: Vector::<3>::zeros(),
        rest_density: 2040.0,
        water: None,
        extrapolation: WallExtrapolation::BodyForce,
    };
    let before = sim.particles.state.clone();
    let walls = extrapolated_walls(&mut sim, &setting);
    let kernel = sim.physics.kernel;
    let support = kernel.support_radius();
    let (mut faces, mut edges) = (0, 0);
    for &w in &walls {
        let w = w as usize;
        let n = sim.particles.wall_normal[w];
        let xw = before.x[w];
        let (mut sum_w, mut v, mut sigma) = (0.0, Vector::<3>::zeros(), Tensor::zeros());
        for &f in &soil {
            let r = (xw - before.x[f]).norm();
            if r < support {
                let wk = kernel.value(r);
                sum_w += wk;
                v += before.v[f] * wk;
                sigma += before.sigma[f] * wk;
            }
        }
        if sum_w == 0.0 || n[2] == 0.0 || n[0] != 0.0 {
            continue;
        }
        let (v, sigma) = (v / sum_w, sigma / sum_w);
        let got_v = sim.particles.state.v[w];
        let got = sim.particles.state.sigma[w];
        let mirrored = Vector::<3>::new(1.0, 1.0, -1.0);
        let expect_v = if n[1] != 0.0 {
            edges += 1;
            -v
        } else {
            faces += 1;
            v.component_mul(&mirrored)
        };
        let expect = Tensor::from_fn(|a, b| sigma[(a, b)] * mirrored[a] * mirrored[b]);
        assert!(
            (got_v - expect_v).norm() <= 1e-12 * v.norm(),
            "{w}: {got_v} against {expect_v}"
        );
        assert!(
            (got - expect).norm() <= 1e-12 * sigma.norm(),
            "{w}: {got} against {expect}"
        );
    }
    assert!(
        faces > 100 && edges > 20,
        "{faces} face and {edges} edge particles checked"
    );
    assert!(
        sim.particles
            .kind
            .iter()
            .filter(|&&k| k == Kind::Wall)
            .count()
            > 1000
    );
}
