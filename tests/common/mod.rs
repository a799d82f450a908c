//! Helpers shared by the physics tests: run a bundled scene with overrides in memory, and the
//! GPU device the device tests run on.

#![allow(dead_code)]

use tisphi::boundaries::WallExtrapolation;
use tisphi::boundaries::extrapolation::{WallBuffer, WallSetting, extrapolate_walls};
use tisphi::boundaries::stress_gradient::StressGradients;
use tisphi::gpu::{Gpu, Precision};
use tisphi::math::{Tensor, Vector};
use tisphi::particles::Kind;
use tisphi::scenes::{Scene, build, parse_scene};
use tisphi::simulation::Simulation;

/// Reads `scenes/NAME` and applies the overrides.
pub fn scene(name: &str, overrides: &[&str]) -> Scene {
    let path = format!("{}/scenes/{name}", env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(&path).unwrap();
    let o: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
    parse_scene(&text, &o).unwrap()
}

/// Builds the scene and steps it to its end time.
pub fn run<const D: usize>(scene: &Scene) -> Simulation<D> {
    let mut sim = build::<D>(scene).simulation;
    while sim.time < scene.simulation.end_time {
        sim.step()
            .unwrap_or_else(|e| panic!("t = {}: {e}", sim.time));
    }
    sim
}

/// Indices of the soil particles.
pub fn soil<const D: usize>(sim: &Simulation<D>) -> Vec<usize> {
    (0..sim.particles.len())
        .filter(|&i| sim.particles.kind[i] == Kind::Soil)
        .collect()
}

/// Extrapolates the wall values of `sim` on its current positions with `setting` and returns the
/// indices of the wall particles.
pub fn extrapolated_walls<const D: usize>(
    sim: &mut Simulation<D>,
    setting: &WallSetting<D>,
) -> Vec<u32> {
    sim.refresh_neighbours().unwrap();
    let neighbours = sim.neighbours().clone();
    let walls: Vec<u32> = (0..sim.particles.len() as u32)
        .filter(|&i| sim.particles.kind[i as usize] == Kind::Wall)
        .collect();
    let mut gradients = StressGradients::default();
    if setting.extrapolation == WallExtrapolation::Linear {
        gradients.compute(&sim.particles, &neighbours, &sim.physics.kernel, &walls);
    }
    let mut buffer = WallBuffer::default();
    extrapolate_walls(
        &mut sim.particles,
        &walls,
        &neighbours,
        &sim.physics.kernel,
        setting,
        &gradients,
        &mut buffer,
        |_, _| None,
    );
    walls
}

/// Steps `sim` until its time reaches `end`.
pub fn run_until<const D: usize>(sim: &mut Simulation<D>, end: f64) {
    while sim.time < end {
        sim.step()
            .unwrap_or_else(|e| panic!("t = {}: {e}", sim.time));
    }
}

/// The device of `precision`; a test that calls it fails, saying why, where there is none.
pub fn gpu(precision: Precision) -> Gpu {
    match Gpu::new(precision) {
        Ok(g) => {
            eprintln!("GPU tests ({precision:?}) on {}", g.adapter);
            g
        }
        Err(e) => panic!(
            "{e} (the build expected an adapter; TISPHI_GPU_TESTS=0 reports these tests as \
             ignored instead)"
        ),
    }
}

/// A stress field with a gradient in every component and every direction, Pa (the gradients of
/// the order of rho g, 2e4 Pa/m), not in equilibrium with gravity: what a first-order consistent
/// approximation must reproduce.
pub fn linear_stress<const D: usize>(x: &Vector<D>) -> Tensor {
    let mut t = Tensor::zeros();
    for a in 0..3 {
        for b in a..3 {
            let mut v = -1000.0 - 150.0 * (a + 2 * b) as f64;
            for c in 0..D {
                v += 2.0e4 * (1.0 + (a + b + c) as f64) / (1.0 + c as f64) * x[c];
            }
            t[(a, b)] = v;
            t[(b, a)] = v;
        }
    }
    t
}
