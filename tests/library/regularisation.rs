//! The stress filters of the regularisation against a linear stress field: the linear fit
//! (`stabilisation::linear_filter`, the default) reproduces it to rounding at every soil
//! particle, in the corners, beside the walls and under the free surface of a box, on a lattice
//! and on jittered positions, in 2D and 3D; the Shepard average does not where its kernel is cut.
//! Where the neighbours span no area (a filament one particle thick) the fit is the Shepard
//! average.

use crate::common;

use common::{linear_stress, scene, soil};
use rand::{RngExt, SeedableRng};
use tisphi::math::Tensor;
use tisphi::scenes::build;
use tisphi::simulation::Simulation;
use tisphi::stabilisation::linear_filter::linear_filter;
use tisphi::stabilisation::shepard_filter::shepard_filter;

/// The box of `name` at `dx`, its soil positions jittered by up to `jitter` spacings, with the
/// linear field as its stress and its neighbours found.
fn box_with_linear_stress<const D: usize>(
    name: &str,
    dx: f64,
    jitter: f64,
    extra: &[&str],
) -> Simulation<D> {
    let spacing = format!("simulation.spacing={dx}");
    let overrides: Vec<&str> = [&[spacing.as_str()][..], extra].concat();
    let mut sim = build::<D>(&scene(name, &overrides)).simulation;
    let mut rng = rand::rngs::StdRng::seed_from_u64(5);
    for i in soil(&sim) {
        for a in 0..D {
            sim.particles.state.x[i][a] += (rng.random::<f64>() - 0.5) * 2.0 * jitter * dx;
        }
        sim.particles.state.sigma[i] = linear_stress(&sim.particles.state.x[i]);
    }
    sim.refresh_neighbours().unwrap();
    sim
}

/// The largest deviation of the filtered stress from the field, over the soil particles, as a
/// share of the field's change over one spacing (`2e4 Pa/m x dx` and more): by the linear fit,
/// then by the Shepard average.
fn filter_errors<const D: usize>(sim: &Simulation<D>, dx: f64) -> (f64, f64) {
    let p = &sim.particles;
    let kernel = &sim.physics.kernel;
    let (mut linear, mut shepard) = (Vec::new(), Vec::new());
    linear_filter(p, sim.neighbours(), kernel, &p.state.sigma, &mut linear);
    shepard_filter(p, sim.neighbours(), kernel, &p.state.sigma, &mut shepard);
    let step = 2.0e4 * dx;
    let worst = |filtered: &[Tensor]| {
        soil(sim)
            .into_iter()
            .map(|i| (filtered[i] - linear_stress(&p.state.x[i])).abs().max() / step)
            .fold(0.0, f64::max)
    };
    (worst(&linear), worst(&shepard))
}

/// The box of `name` at `dx`, on the lattice and jittered: the linear fit within 1e-9 of the
/// step, the Shepard average off by more than a tenth of it.
fn linear_fit_holds_in_box<const D: usize>(name: &str, dx: f64) {
    for jitter in [0.0, 0.2] {
        let sim = box_with_linear_stress::<D>(name, dx, jitter, &[]);
        let (linear, shepard) = filter_errors(&sim, dx);
        println!(
            "{D}D, jitter {jitter} dx: linear fit {linear:.2e}, Shepard {shepard:.3} of the step"
        );
        assert!(linear < 1e-9, "linear fit off by {linear} of the step");
        assert!(
            shepard > 0.1,
            "the Shepard average is cut at the walls: {shepard}"
        );
    }
}

#[test]
fn the_linear_fit_reproduces_a_linear_stress_at_walls_corners_and_the_surface_in_2d() {
    linear_fit_holds_in_box::<2>("hydrostatic.toml", 0.01);
}

#[test]
fn the_linear_fit_reproduces_a_linear_stress_at_walls_corners_and_the_surface_in_3d() {
    linear_fit_holds_in_box::<3>("hydrostatic_3d.toml", 0.0125);
}

#[test]
fn a_filament_one_particle_thick_keeps_the_shepard_average() {
    let dx = 0.01;
    let top = format!("blocks.0.max.1={dx}");
    let sim = box_with_linear_stress::<2>("hydrostatic.toml", dx, 0.0, &[top.as_str()]);
    let p = &sim.particles;
    let kernel = &sim.physics.kernel;
    let (mut linear, mut shepard) = (Vec::new(), Vec::new());
    linear_filter(p, sim.neighbours(), kernel, &p.state.sigma, &mut linear);
    shepard_filter(p, sim.neighbours(), kernel, &p.state.sigma, &mut shepard);
    let ids = soil(&sim);
    assert_eq!(ids.len(), 20);
    for i in ids {
        assert!(
            (linear[i] - shepard[i]).abs().max() <= 1e-12 * shepard[i].abs().max(),
            "particle {i}: {} against {}",
            linear[i],
            shepard[i]
        );
    }
}
