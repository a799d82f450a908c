//! The wgpu backend's passes against the CPU's on the same input.
//!
//! Tolerances: in f64 (lavapipe has SHADER_F64) relative 1e-12 of the quantity's scale; in f32,
//! where the inputs are first rounded to f32 and the CPU computes from the rounded values,
//! relative 1e-5 of the scale (a handful of f32 roundings, 6e-8 each). Cell lists are integers
//! and must agree exactly.
//!
//! They run where the build expects an adapter (the cfg `tisphi_gpu` of `build.rs`: a Vulkan
//! driver manifest such as Mesa's lavapipe, macOS, Windows, or `TISPHI_GPU_TESTS=1`), and fail
//! there if none is found; elsewhere `cargo test` reports them as ignored, with the reason.

mod common;

use common::gpu;
use rand::{RngExt, SeedableRng};
use tisphi::gpu::constitutive::ConstraintPass;
use tisphi::gpu::grid::GpuGrid;
use tisphi::gpu::{Gpu, Precision};
use tisphi::materials::soil::DruckerPragerParameters;
use tisphi::materials::{DruckerPrager, Material};
use tisphi::math::{Tensor, Vector};
use tisphi::neighbour::CellGrid;
use tisphi::particles::{Kind, Particles};

/// Rounds to the precision's `real`.
fn round(p: Precision, v: f64) -> f64 {
    match p {
        Precision::F32 => v as f32 as f64,
        Precision::F64 => v,
    }
}

/// Random positions in `[0, extent)^D`; in f32, kept within 0.4 cell of a cell centre, so that
/// rounding cannot move a particle across a cell face and both sides must agree exactly.
fn positions<const D: usize>(
    p: Precision,
    n: usize,
    extent: f64,
    cell: f64,
    seed: u64,
) -> Vec<Vector<D>> {
    let mut rng = rand::rngs::StdRng::seed_from_u64(seed);
    (0..n)
        .map(|_| {
            Vector::<D>::from_fn(|_, _| {
                let v = rng.random::<f64>() * extent;
                match p {
                    Precision::F64 => v,
                    Precision::F32 => {
                        let c = ((v / cell).floor() + 0.5) * cell;
                        round(p, c + (rng.random::<f64>() - 0.5) * 0.8 * cell)
                    }
                }
            })
        })
        .collect()
}

fn grid_parity<const D: usize>(p: Precision) {
    let gpu = gpu(p);
    let (extent, cell) = (1.0, 0.013);
    for (n, seed) in [(1usize, 1u64), (1000, 2), (60_000, 3)] {
        let x = positions::<D>(p, n, extent, cell, seed);
        let lower = Vector::<D>::zeros();
        let upper = Vector::<D>::repeat(extent);
        let mut cpu = CellGrid::new(lower, upper, cell);
        cpu.build(&x).unwrap();
        let flat: Vec<f64> = x.iter().flat_map(|v| v.iter().copied()).collect();
        let xb = gpu_positions(&gpu, &flat);
        let grid = GpuGrid::new(&gpu, lower, upper, cell, n, &xb, D, 0);
        grid.build(&gpu).unwrap().unwrap();
        assert_eq!(
            grid.read_cell_start(&gpu).unwrap(),
            cpu.cell_starts(),
            "{D}D n = {n}"
        );
        assert_eq!(
            grid.read_sorted(&gpu).unwrap(),
            cpu.sorted_indices(),
            "{D}D n = {n}"
        );
        eprintln!(
            "{D}D {p:?}: {n} particles in {} cells: identical",
            grid.cells()
        );
    }
    // A particle outside the grid (and a NaN one after it) is reported by its index, as the
    // CPU reports it.
    let mut x = positions::<D>(p, 500, extent, cell, 4);
    x[317][0] = -0.01;
    x[400][D - 1] = f64::NAN;
    let mut cpu = CellGrid::new(Vector::<D>::zeros(), Vector::<D>::repeat(extent), cell);
    let cpu_error = cpu.build(&x).unwrap_err();
    let flat: Vec<f64> = x.iter().flat_map(|v| v.iter().copied()).collect();
    let xb = gpu_positions(&gpu, &flat);
    let grid = GpuGrid::new(
        &gpu,
        Vector::<D>::zeros(),
        Vector::<D>::repeat(extent),
        cell,
        500,
        &xb,
        D,
        0,
    );
    assert_eq!(grid.build(&gpu).unwrap().unwrap_err(), cpu_error);
}

fn gpu_positions(gpu: &Gpu, flat: &[f64]) -> wgpu::Buffer {
    use wgpu::util::DeviceExt;
    gpu.device()
        .create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("x"),
            contents: &gpu.precision.encode(flat),
            usage: wgpu::BufferUsages::STORAGE,
        })
}

#[test]
#[cfg_attr(
    not(tisphi_gpu),
    ignore = "no GPU adapter expected: no Vulkan driver, or TISPHI_GPU_TESTS=0 (see build.rs)"
)]
fn grid_2d_f64() {
    grid_parity::<2>(Precision::F64);
}

#[test]
#[cfg_attr(
    not(tisphi_gpu),
    ignore = "no GPU adapter expected: no Vulkan driver, or TISPHI_GPU_TESTS=0 (see build.rs)"
)]
fn grid_3d_f64() {
    grid_parity::<3>(Precision::F64);
}

#[test]
#[cfg_attr(
    not(tisphi_gpu),
    ignore = "no GPU adapter expected: no Vulkan driver, or TISPHI_GPU_TESTS=0 (see build.rs)"
)]
fn grid_2d_f32() {
    grid_parity::<2>(Precision::F32);
}

#[test]
#[cfg_attr(
    not(tisphi_gpu),
    ignore = "no GPU adapter expected: no Vulkan driver, or TISPHI_GPU_TESTS=0 (see build.rs)"
)]
fn grid_3d_f32() {
    grid_parity::<3>(Precision::F32);
}

/// Soil particles with random stresses: elastic, beyond the cone, in tension beyond its apex;
/// two materials (cohesionless and non-dilatant; cohesive and dilatant); and water particles among
/// them, half below the rest density, which take the stress of the equation of state (without
/// tension: the density floored at rest).
fn constraint_parity(p: Precision) {
    let gpu = gpu(p);
    let sand = DruckerPrager::new(&DruckerPragerParameters {
        density: 2040.0,
        youngs_modulus: 5.84e6,
        poisson_ratio: 0.3,
        friction_angle: 21.9,
        cohesion: 0.0,
        dilatancy_angle: 0.0,
    });
    let clay = DruckerPrager::new(&DruckerPragerParameters {
        density: 1800.0,
        youngs_modulus: 2.0e7,
        poisson_ratio: 0.35,
        friction_angle: 30.0,
        cohesion: 5.0e3,
        dilatancy_angle: 8.0,
    });
    let water = tisphi::materials::Water::new(&tisphi::materials::water::WaterParameters {
        density: 1000.0,
        sound_speed: 40.0,
        exponent: 7.0,
        viscosity: 1e-6,
        tension: false,
    });
    let materials = vec![
        Material::Soil(sand),
        Material::Soil(clay),
        Material::Water(water),
    ];
    let mut rng = rand::rngs::StdRng::seed_from_u64(11);
    let mut particles = Particles::<2>::default();
    let n = 4000;
    for i in 0..n {
        let pressure = 2.0e4 * (rng.random::<f64>() - 0.15);
        let shear = 2.0e4 * rng.random::<f64>();
        let mut sigma = Tensor::from_fn(|_, _| round(p, shear * (rng.random::<f64>() - 0.5)));
        sigma = (sigma + sigma.transpose()) * 0.5;
        for a in 0..3 {
            sigma[(a, a)] = round(p, sigma[(a, a)] - pressure);
        }
        let sigma = sigma.map(|v| round(p, v));
        // Every tenth particle is water, half of them below the rest density.
        let (kind, material, rho) = if i % 10 == 7 {
            (
                Kind::Water,
                2,
                round(p, 1000.0 * (1.0 + 0.04 * (rng.random::<f64>() - 0.5))),
            )
        } else {
            (Kind::Soil, (i % 2) as u16, 2000.0)
        };
        particles.push(
            kind,
            material,
            Vector::<2>::zeros(),
            Vector::<2>::zeros(),
            rho,
            1e-6,
            sigma,
            Vector::<2>::zeros(),
        );
        particles.state.eps_p[i] = round(p, 0.01 * rng.random::<f64>());
    }
    let mut pass = ConstraintPass::new(&gpu, &particles, &materials, true);
    let out = pass.run(&gpu).unwrap();
    let (sigma, eps_p, rho) = (out.sigma, out.eps_p, out.rho);
    let tol = match p {
        Precision::F64 => 1e-12,
        Precision::F32 => 1e-5,
    };
    let (mut plastic, mut capped) = (0, 0);
    for i in 0..n {
        let mut s = particles.state.sigma[i];
        let (mut e, mut r) = (particles.state.eps_p[i], particles.state.rho[i]);
        if particles.kind[i] == Kind::Soil {
            let Material::Soil(m) = &materials[particles.material[i] as usize] else {
                unreachable!()
            };
            if -m.alpha_phi * s.trace() + m.k_c < 0.0 {
                capped += 1;
            }
            let de = m.return_mapping(&mut s);
            if de > 0.0 {
                plastic += 1;
            }
            e += de;
            r = m.density_at(&s, e);
        } else {
            s = water.constrain(&mut r);
        }
        // Water's pressure B ((rho/rho_0)^7 - 1) is a difference of numbers near B: its
        // resolution is that of B (in f32 about 7 x 6e-8 B), whatever the pressure.
        let scale = match particles.kind[i] {
            Kind::Water => water.stiffness,
            _ => particles.state.sigma[i].norm().max(1.0),
        };
        for k in 0..9 {
            let d = (sigma[9 * i + k] - s.as_slice()[k]).abs();
            assert!(
                d <= tol * scale,
                "{p:?} particle {i} sigma[{k}]: {} vs {} (scale {scale})",
                sigma[9 * i + k],
                s.as_slice()[k]
            );
        }
        // The plastic strain increment is a difference (1 - r) of order one; its scale is the
        // strain of the stress itself.
        let strain_scale = e.abs().max(scale / 5.84e6);
        assert!(
            (eps_p[i] - e).abs() <= tol * strain_scale,
            "{p:?} particle {i} eps_p: {} vs {e}",
            eps_p[i]
        );
        assert!(
            (rho[i] - r).abs() <= tol * r,
            "{p:?} particle {i} rho: {} vs {r}",
            rho[i]
        );
    }
    eprintln!(
        "constraint {p:?}: {n} particles, {plastic} returned, {capped} capped at the apex: within {tol:e}"
    );
    assert!(
        plastic > n / 4 && capped > 10 && plastic < n - 100,
        "the sample covers every branch"
    );
}

#[test]
#[cfg_attr(
    not(tisphi_gpu),
    ignore = "no GPU adapter expected: no Vulkan driver, or TISPHI_GPU_TESTS=0 (see build.rs)"
)]
fn constraint_f64() {
    constraint_parity(Precision::F64);
}

#[test]
#[cfg_attr(
    not(tisphi_gpu),
    ignore = "no GPU adapter expected: no Vulkan driver, or TISPHI_GPU_TESTS=0 (see build.rs)"
)]
fn constraint_f32() {
    constraint_parity(Precision::F32);
}

/// Rounds the state and the masses to f32, as an upload in f32 does.
fn round_to_f32<const D: usize>(particles: &mut Particles<D>) {
    let s = &mut particles.state;
    let r = |v: &mut f64| *v = *v as f32 as f64;
    s.x.iter_mut().flat_map(|v| v.iter_mut()).for_each(r);
    s.v.iter_mut().flat_map(|v| v.iter_mut()).for_each(r);
    s.rho.iter_mut().for_each(r);
    s.sigma.iter_mut().flat_map(|v| v.iter_mut()).for_each(r);
    particles.mass.iter_mut().for_each(r);
}

/// The soil right-hand side of a collapsing column (coarse, after enough steps that the sand
/// moves and yields, the wall values extrapolated by the CPU) against the CPU's.
fn soil_rates_parity(p: Precision) {
    use tisphi::gpu::device::DeviceParticles;
    use tisphi::gpu::rates::{RatesPass, cell_size};
    use tisphi::scenes::{build, parse_scene};
    let gpu = gpu(p);
    let scene = parse_scene(
        include_str!("../scenes/column_collapse.toml"),
        &["simulation.spacing=0.004".into()],
    )
    .unwrap();
    let mut sim = build::<2>(&scene).simulation;
    for _ in 0..400 {
        sim.step().unwrap();
    }
    let exact = sim.rates_now().unwrap();
    // In f32 the device starts from the rounded state, and the CPU reference is evaluated on the
    // same rounded state (its wall values, extrapolated in f64, reach the device rounded).
    if p == Precision::F32 {
        round_to_f32(&mut sim.particles);
    }
    let cpu = sim.rates_now().unwrap();
    let (lower, upper) = sim.region;
    let dev = DeviceParticles::upload(&gpu, &sim.particles, false);
    let n = sim.particles.len();
    let x_offset = 0;
    let grid = GpuGrid::new(
        &gpu,
        lower,
        upper,
        cell_size(&sim.physics),
        n,
        &dev.state,
        dev.layout.stride,
        x_offset,
    );
    grid.build(&gpu).unwrap().unwrap();
    let pass = RatesPass::new(
        &gpu,
        &dev,
        &sim.particles,
        &sim.physics,
        &grid,
        lower,
        sim.damping_rates(),
    );
    let mut encoder = gpu.device().create_command_encoder(&Default::default());
    pass.encode(&mut encoder, tisphi::dynamics::Terms::All);
    gpu.queue().submit([encoder.finish()]);
    let out = dev.read_rates(&gpu).unwrap();
    let k = dev.layout.rate_stride();
    let soil: Vec<usize> = (0..sim.particles.len())
        .filter(|&i| sim.particles.kind[i] == Kind::Soil)
        .collect();
    let tol = match p {
        Precision::F64 => 1e-12,
        Precision::F32 => 2e-5,
    };
    // Each quantity against the largest of its magnitude over the soil (its scale).
    type Field<'a> = (
        &'static str,
        Box<dyn Fn(usize) -> Vec<f64> + 'a>,
        usize,
        usize,
    );
    let fields: [Field; 6] = [
        (
            "x rate",
            Box::new(|i| cpu.x[i].iter().copied().collect()),
            0,
            2,
        ),
        (
            "acceleration",
            Box::new(|i| cpu.v[i].iter().copied().collect()),
            2,
            2,
        ),
        ("density rate", Box::new(|i| vec![cpu.rho[i]]), 4, 1),
        (
            "stress rate",
            Box::new(|i| cpu.sigma[i].iter().copied().collect()),
            5,
            9,
        ),
        (
            "strain rates",
            Box::new(|i| vec![cpu.eps_eq[i], cpu.eps_p[i]]),
            14,
            2,
        ),
        ("approach rate", Box::new(|i| vec![cpu.approach[i]]), 16, 1),
    ];
    // In f32 a stress on the yield surface is on it only to f32 resolution: rounding puts about
    // half of the yielding particles just inside the cone, where the CPU, evaluating the rounded
    // stress in f64, takes the elastic branch, while the device, with a tolerance of the f32
    // resolution, still takes the plastic one (as the CPU does on the unrounded state). Such
    // particles, all within 1e-5 of the surface, are compared apart.
    let on_surface = |i: usize| {
        let Material::Soil(m) = &sim.physics.materials[sim.particles.material[i] as usize] else {
            unreachable!()
        };
        let s = &sim.particles.state.sigma[i];
        let strength = m.k_c - m.alpha_phi * s.trace();
        m.yield_function(s).abs() <= 1e-5 * strength.abs().max(1.0)
    };
    let branch_differs = |i: usize| (out[k * i + 15] > 0.0) != (cpu.eps_p[i] > 0.0);
    let mut apart = Vec::new();
    for &i in &soil {
        if branch_differs(i) {
            assert!(
                p == Precision::F32 && on_surface(i),
                "{p:?} particle {i} takes another branch of the plasticity model away from the yield surface"
            );
            apart.push(i);
        }
    }
    for (name, value, at, len) in &fields {
        let scale = soil
            .iter()
            .flat_map(|&i| value(i))
            .fold(0.0f64, |m, v| m.max(v.abs()));
        let mut worst = 0.0f64;
        for &i in soil.iter().filter(|&&i| !branch_differs(i)) {
            let reference = value(i);
            for c in 0..*len {
                let d = (out[k * i + at + c] - reference[c]).abs() / scale;
                worst = worst.max(d);
                assert!(
                    d <= tol,
                    "{p:?} {name} of particle {i}: {} vs {} (scale {scale:e})",
                    out[k * i + at + c],
                    reference[c]
                );
            }
        }
        eprintln!(
            "soil rates {p:?} {name}: largest difference {worst:.2e} of the scale {scale:.3e}"
        );
    }
    let plastic = soil.iter().filter(|&&i| exact.eps_p[i] > 0.0).count();
    let unlike_exact: Vec<usize> = soil
        .iter()
        .copied()
        .filter(|&i| (out[k * i + 15] > 0.0) != (exact.eps_p[i] > 0.0))
        .collect();
    eprintln!(
        "soil rates {p:?}: {} soil particles, {plastic} yielding in f64; {} on the yield surface take the other branch than the CPU on the same input; the device's yielding set differs from the f64 one in {}, all on the surface",
        soil.len(),
        apart.len(),
        unlike_exact.len()
    );
    assert!(
        plastic > 10,
        "the sample yields somewhere ({plastic} particles)"
    );
    assert!(
        unlike_exact.iter().all(|&i| on_surface(i)),
        "the device yields where the f64 state does, but for particles on the yield surface"
    );
}

#[test]
#[cfg_attr(
    not(tisphi_gpu),
    ignore = "no GPU adapter expected: no Vulkan driver, or TISPHI_GPU_TESTS=0 (see build.rs)"
)]
fn soil_rates_f64() {
    soil_rates_parity(Precision::F64);
}

#[test]
#[cfg_attr(
    not(tisphi_gpu),
    ignore = "no GPU adapter expected: no Vulkan driver, or TISPHI_GPU_TESTS=0 (see build.rs)"
)]
fn soil_rates_f32() {
    soil_rates_parity(Precision::F32);
}

/// Whole leap-frog steps of the coarse column collapse on the device against the CPU from the
/// same start (see [`whole_scene_steps`]).
fn whole_steps(p: Precision, integrator: &str, kernel: &str, steps: u64, tol: f64, moving: Moving) {
    let dx = 0.008;
    whole_scene_steps(
        p,
        include_str!("../scenes/column_collapse.toml"),
        &[
            format!("simulation.spacing={dx}"),
            format!("simulation.integrator={integrator}"),
            format!("simulation.kernel={kernel}"),
        ],
        steps,
        tol,
        moving,
    );
}

/// How much of the material must be in motion at the end of a comparison, so that it compares
/// a flow and not a state at rest: at least `0` particles faster than `1` m/s.
#[derive(Clone, Copy, Debug)]
struct Moving(usize, f64);

/// `steps` whole steps of a scene on the device against the CPU from the same start, the
/// material particles compared by identity (the CPU reorders them by cell, the device does not),
/// and the bodies' pose, velocity and force. The two sum neighbours in different orders, so they
/// part by roundings that the flow amplifies; positions must agree to `tol` of the spacing,
/// stresses to `10 tol` of the largest, body forces to `10 tol` of the largest over the run.
fn whole_scene_steps(
    p: Precision,
    source: &str,
    overrides: &[String],
    steps: u64,
    tol: f64,
    min_moving: Moving,
) {
    use tisphi::gpu::step::GpuSimulation;
    use tisphi::scenes::{build, parse_scene};
    let gpu = gpu(p);
    let scene = parse_scene(source, overrides).unwrap();
    let dx = scene.simulation.spacing;
    let mut cpu = build::<2>(&scene).simulation;
    let mut on_device = build::<2>(&scene).simulation;
    let mut device = GpuSimulation::new(gpu, &on_device).unwrap();
    let mut force_scale = vec![0.0f64; cpu.bodies.len()];
    for _ in 0..steps {
        cpu.step().unwrap();
        for (scale, body) in force_scale.iter_mut().zip(&cpu.bodies) {
            *scale = scale.max(body.state.force.norm());
        }
    }
    device.advance_steps(steps).unwrap();
    device.download(&mut on_device).unwrap();
    assert_eq!(on_device.steps, cpu.steps);
    let rel_time = (on_device.time - cpu.time).abs() / cpu.time;
    let (mut worst_x, mut worst_sigma, mut moving) = (0.0f64, 0.0f64, 0);
    let (mut asleep, mut asleep_differs, mut worst_average) = (0, 0, 0.0f64);
    let sigma_scale = cpu
        .particles
        .state
        .sigma
        .iter()
        .map(|s| s.norm())
        .fold(0.0, f64::max);
    for i in 0..cpu.particles.len() {
        if !cpu.particles.kind[i].is_material() {
            continue;
        }
        let j = on_device.particles.index_of(cpu.particles.id[i]).unwrap();
        let dxi = (cpu.particles.state.x[i] - on_device.particles.state.x[j]).norm();
        worst_x = worst_x.max(dxi / dx);
        let ds = (cpu.particles.state.sigma[i] - on_device.particles.state.sigma[j]).norm();
        worst_sigma = worst_sigma.max(ds / sigma_scale);
        if cpu.particles.state.v[i].norm() > min_moving.1 {
            moving += 1;
        }
        asleep += usize::from(cpu.particles.asleep[i]);
        asleep_differs += usize::from(cpu.particles.asleep[i] != on_device.particles.asleep[j]);
        let da = cpu.particles.average_v[i] - on_device.particles.average_v[j];
        worst_average = worst_average.max(da.norm() / min_moving.1);
    }
    let mut bodies = String::new();
    let mut bodies_agree = true;
    for ((c, d), scale) in cpu.bodies.iter().zip(&on_device.bodies).zip(&force_scale) {
        let (c, d) = (&c.state, &d.state);
        let dp = (c.position - d.position).norm() / dx;
        let dv = (c.velocity - d.velocity).norm() / c.velocity.norm().max(1e-3);
        let df = (c.force - d.force).norm() / scale;
        let dm = (c.moment - d.moment).norm() / c.moment.norm().max(scale * dx);
        bodies += &format!(
            "; body at {:.5?}: position {dp:.1e} dx, velocity {dv:.1e}, force {:.4e} N/m ({df:.1e} of the largest), moment {dm:.1e}",
            c.position.as_slice(),
            c.force.norm()
        );
        bodies_agree &= dp <= tol && dv <= 10.0 * tol && df <= 10.0 * tol && dm <= 10.0 * tol;
        assert!(*scale > 0.0, "the body feels the material");
    }
    eprintln!(
        "whole steps {p:?} {overrides:?}: {steps} steps to t = {:.5} s (device {:.5} s, relative {rel_time:.1e}); {moving} material particles faster than {} m/s, {asleep} asleep ({asleep_differs} asleep on one backend only), averaged velocities within {worst_average:.1e} of that speed; largest position difference {worst_x:.2e} dx, stress {worst_sigma:.2e} of the largest{bodies}",
        cpu.time, on_device.time, min_moving.1
    );
    assert!(
        moving >= min_moving.0,
        "{moving} particles moving, not {min_moving:?}"
    );
    assert!(worst_x <= tol && worst_sigma <= tol * 10.0 && rel_time <= tol && bodies_agree);
    assert!(worst_average <= tol, "averaged velocities differ");
    assert_eq!(
        asleep_differs, 0,
        "the backends put different particles to sleep"
    );
}

/// Soil that sleeps (`[sleep]`): the coarse wheel on a 1 m bed, settling in 5 ms, through the
/// steps in which most of the bed falls asleep while the wheel lands and rolls: the same particles
/// asleep on both backends, and the same flow and forces.
#[test]
#[cfg_attr(
    not(tisphi_gpu),
    ignore = "no GPU adapter expected: no Vulkan driver, or TISPHI_GPU_TESTS=0 (see build.rs)"
)]
fn whole_sleeping_wheel_steps_f64() {
    sleeping_wheel_steps(&[]);
}

/// The same with the velocity averaged over 2 ms and a wake speed of 3 mm/s: the moving averages
/// and the hysteresis agree too.
#[test]
#[cfg_attr(
    not(tisphi_gpu),
    ignore = "no GPU adapter expected: no Vulkan driver, or TISPHI_GPU_TESTS=0 (see build.rs)"
)]
fn whole_sleeping_wheel_steps_averaged_f64() {
    sleeping_wheel_steps(&["sleep.average=0.002", "sleep.wake_speed=0.003"]);
}

/// The same with a zone about the wheel kept awake (`body_zone`) and a rest speed of 3 mm/s:
/// the zones agree too.
#[test]
#[cfg_attr(
    not(tisphi_gpu),
    ignore = "no GPU adapter expected: no Vulkan driver, or TISPHI_GPU_TESTS=0 (see build.rs)"
)]
fn whole_sleeping_wheel_steps_body_zone_f64() {
    sleeping_wheel_steps(&["sleep.body_zone=1", "sleep.speed=0.003"]);
}

/// 800 steps of the coarse sleeping wheel on both backends, with `extra` overrides of `[sleep]`.
fn sleeping_wheel_steps(extra: &[&str]) {
    let overrides: Vec<String> = [
        "simulation.spacing=0.008",
        "domain.max=[1.0, 0.2]",
        "blocks.0.max=[1.0, 0.08]",
        "sleep.enabled=true",
        "sleep.speed=0.001",
        "sleep.settle_time=0.005",
    ]
    .iter()
    .chain(extra)
    .map(|s| s.to_string())
    .collect();
    let scene =
        tisphi::scenes::parse_scene(include_str!("../scenes/wheel.toml"), &overrides).unwrap();
    let mut probe = tisphi::scenes::build::<2>(&scene).simulation;
    let steps = 800;
    for _ in 0..steps {
        probe.step().unwrap();
    }
    let share = tisphi::simulation::sleep::awake_share(&probe.particles);
    assert!(
        share < 0.7,
        "too little of the bed sleeps to test it: {share} awake"
    );
    whole_scene_steps(
        Precision::F64,
        include_str!("../scenes/wheel.toml"),
        &overrides,
        steps,
        1e-12,
        Moving(10, 0.05),
    );
}

#[test]
#[cfg_attr(
    not(tisphi_gpu),
    ignore = "no GPU adapter expected: no Vulkan driver, or TISPHI_GPU_TESTS=0 (see build.rs)"
)]
fn whole_steps_f64() {
    whole_steps(
        Precision::F64,
        "leap_frog",
        "wendland_c2",
        1000,
        1e-12,
        Moving(50, 0.05),
    );
}

/// The cubic spline in every neighbour pass (soil rates, walls, regularisation).
#[test]
#[cfg_attr(
    not(tisphi_gpu),
    ignore = "no GPU adapter expected: no Vulkan driver, or TISPHI_GPU_TESTS=0 (see build.rs)"
)]
fn whole_steps_cubic_spline_f64() {
    whole_steps(
        Precision::F64,
        "leap_frog",
        "cubic_spline",
        500,
        1e-12,
        Moving(50, 0.05),
    );
}

/// The paper's Shepard stress filter in place of the default linear fit.
#[test]
#[cfg_attr(
    not(tisphi_gpu),
    ignore = "no GPU adapter expected: no Vulkan driver, or TISPHI_GPU_TESTS=0 (see build.rs)"
)]
fn whole_steps_shepard_filter_f64() {
    whole_scene_steps(
        Precision::F64,
        include_str!("../scenes/column_collapse.toml"),
        &[
            "simulation.spacing=0.008".to_string(),
            "stabilisation.regularisation.filter=shepard".to_string(),
        ],
        500,
        1e-12,
        Moving(50, 0.05),
    );
}

/// RK4 over the first 120 steps (the collapse starting). Beyond them the RK4 run amplifies any
/// rounding by about 1.17 per step in a few particles at this spacing: on the CPU alone, one ulp
/// added to one position grows to 2e-3 of the stress in 300 steps (leap-frog: 7e-16), and the
/// device differs from the CPU by as much (1.2e-3), so a longer comparison measures that
/// sensitivity, not the device.
#[test]
#[cfg_attr(
    not(tisphi_gpu),
    ignore = "no GPU adapter expected: no Vulkan driver, or TISPHI_GPU_TESTS=0 (see build.rs)"
)]
fn whole_rk4_steps_f64() {
    whole_steps(
        Precision::F64,
        "rk4",
        "wendland_c2",
        120,
        1e-12,
        Moving(50, 0.01),
    );
}

#[test]
#[cfg_attr(
    not(tisphi_gpu),
    ignore = "no GPU adapter expected: no Vulkan driver, or TISPHI_GPU_TESTS=0 (see build.rs)"
)]
fn whole_steps_f32() {
    whole_steps(
        Precision::F32,
        "leap_frog",
        "wendland_c2",
        1000,
        1e-3,
        Moving(50, 0.05),
    );
}

/// A scene the device passes do not cover is refused with a message naming what is missing.
#[test]
#[cfg_attr(
    not(tisphi_gpu),
    ignore = "no GPU adapter expected: no Vulkan driver, or TISPHI_GPU_TESTS=0 (see build.rs)"
)]
fn unsupported_scenes_are_refused_by_name() {
    use tisphi::gpu::step::GpuSimulation;
    use tisphi::scenes::{build, parse_scene};
    let gpu = gpu(Precision::F32);
    let scene = parse_scene(
        include_str!("../scenes/column_collapse.toml"),
        &[
            "simulation.spacing=0.02".into(),
            "stabilisation.soil_density.method=shepard".into(),
            "stabilisation.soil_density.every=20".into(),
        ],
    )
    .unwrap();
    let sim = build::<2>(&scene).simulation;
    let e = GpuSimulation::new(gpu, &sim)
        .err()
        .expect("the Shepard soil density is not on the device");
    let message = e.to_string();
    assert!(message.contains("shepard"), "{message}");
}

/// As on the CPU (tests/library/geostatic_and_walls.rs), a grain thrown out through the open top is
/// removed at the end of its step, counted, and left out of what comes back; the others go on.
#[test]
#[cfg_attr(
    not(tisphi_gpu),
    ignore = "no GPU adapter expected: no Vulkan driver, or TISPHI_GPU_TESTS=0 (see build.rs)"
)]
fn a_particle_leaving_through_an_open_face_is_removed_on_the_device() {
    use tisphi::gpu::step::GpuSimulation;
    use tisphi::scenes::{build, parse_scene};
    let gpu = gpu(Precision::F64);
    let scene = parse_scene(
        include_str!("../scenes/hydrostatic.toml"),
        &["simulation.spacing=0.01".into()],
    )
    .unwrap();
    let setup = build::<2>(&scene);
    let (_, upper) = setup.domain;
    let mut sim = setup.simulation;
    let n = sim.particles.len();
    let top = (0..n)
        .filter(|&i| sim.particles.kind[i] == Kind::Soil)
        .max_by(|&a, &b| sim.particles.state.x[a][1].total_cmp(&sim.particles.state.x[b][1]))
        .unwrap();
    let id = sim.particles.id[top];
    sim.particles.state.x[top][1] = upper[1] + 0.002;
    sim.particles.state.v[top][1] = 3.0;
    let mut device = GpuSimulation::new(gpu, &sim).unwrap();
    device.advance_steps(1).unwrap();
    device.download(&mut sim).unwrap();
    assert_eq!(sim.escaped, 1);
    assert_eq!(sim.particles.len(), n - 1);
    assert_eq!(sim.particles.index_of(id), None);
    device.advance_steps(20).unwrap();
    device.download(&mut sim).unwrap();
    assert_eq!(sim.escaped, 1, "nothing else leaves");
    assert_eq!(sim.particles.count(Kind::Soil), 200 - 1);
}

/// Whole leap-frog steps of a coarse 3D column on the device against the CPU (f64), particles
/// compared by identity.
#[test]
#[cfg_attr(
    not(tisphi_gpu),
    ignore = "no GPU adapter expected: no Vulkan driver, or TISPHI_GPU_TESTS=0 (see build.rs)"
)]
fn whole_steps_3d_f64() {
    whole_3d_column_steps(
        include_str!("../scenes/column_collapse_3d.toml"),
        &["simulation.spacing=0.01", "domain.max.0=0.3"],
    );
}

/// The column as a slab between free-slip back and front walls over no-slip walls (their
/// edges with the floor mixing the two conditions) on the device.
#[test]
#[cfg_attr(
    not(tisphi_gpu),
    ignore = "no GPU adapter expected: no Vulkan driver, or TISPHI_GPU_TESTS=0 (see build.rs)"
)]
fn whole_slab_steps_f64() {
    whole_3d_column_steps(
        include_str!("../scenes/column_collapse_slab.toml"),
        &[
            "simulation.spacing=0.01",
            "domain.max.0=0.3",
            "domain.max.2=0.02",
            "blocks.0.max.2=0.02",
        ],
    );
}

/// 200 leap-frog steps of a 3D column scene on both backends (its domain cut to 0.3 m in x,
/// where the front does not reach in them, to spare the wall particles): the soil's positions
/// within 1e-12 dx.
fn whole_3d_column_steps(source: &str, overrides: &[&str]) {
    use tisphi::gpu::step::GpuSimulation;
    use tisphi::scenes::{build, parse_scene};
    let gpu = gpu(Precision::F64);
    let overrides: Vec<String> = overrides.iter().map(|o| o.to_string()).collect();
    let scene = parse_scene(source, &overrides).unwrap();
    let dx = scene.simulation.spacing;
    let mut cpu = build::<3>(&scene).simulation;
    let mut on_device = build::<3>(&scene).simulation;
    let mut device = GpuSimulation::new(gpu, &on_device).unwrap();
    let steps = 200;
    for _ in 0..steps {
        cpu.step().unwrap();
    }
    device.advance_steps(steps).unwrap();
    device.download(&mut on_device).unwrap();
    let mut worst = 0.0f64;
    let mut fastest = 0.0f64;
    for i in 0..cpu.particles.len() {
        if cpu.particles.kind[i] == Kind::Soil {
            let j = on_device.particles.index_of(cpu.particles.id[i]).unwrap();
            let d = (cpu.particles.state.x[i] - on_device.particles.state.x[j]).norm() / dx;
            worst = worst.max(d);
            fastest = fastest.max(cpu.particles.state.v[i].norm());
        }
    }
    eprintln!(
        "whole steps 3D F64: {} particles, {steps} steps to t = {:.5} s, fastest {fastest:.3} m/s; largest position difference {worst:.2e} dx",
        cpu.particles.len(),
        cpu.time
    );
    assert!(fastest > 0.05, "the column is collapsing");
    assert!(worst <= 1e-12 && (on_device.time - cpu.time).abs() <= 1e-12 * cpu.time);
}

/// Symplectic Euler (a momentum and a kinematic evaluation per step) on the device.
#[test]
#[cfg_attr(
    not(tisphi_gpu),
    ignore = "no GPU adapter expected: no Vulkan driver, or TISPHI_GPU_TESTS=0 (see build.rs)"
)]
fn whole_symplectic_euler_steps_f64() {
    whole_steps(
        Precision::F64,
        "symplectic_euler",
        "wendland_c2",
        1000,
        1e-12,
        Moving(50, 0.05),
    );
}

/// The dam break (water: the WCSPH rates with density diffusion and its hydrostatic correction,
/// artificial and laminar viscosity; free-slip walls with the water's pressure; the Verlet scheme
/// with its Euler steps every 40) at a coarse spacing, as the surge starts.
#[test]
#[cfg_attr(
    not(tisphi_gpu),
    ignore = "no GPU adapter expected: no Vulkan driver, or TISPHI_GPU_TESTS=0 (see build.rs)"
)]
fn whole_dam_break_steps_f64() {
    whole_scene_steps(
        Precision::F64,
        include_str!("../scenes/dambreak.toml"),
        &["simulation.spacing=0.05".into()],
        400,
        1e-12,
        Moving(500, 0.05),
    );
}

#[test]
#[cfg_attr(
    not(tisphi_gpu),
    ignore = "no GPU adapter expected: no Vulkan driver, or TISPHI_GPU_TESTS=0 (see build.rs)"
)]
fn whole_dam_break_steps_f32() {
    whole_scene_steps(
        Precision::F32,
        include_str!("../scenes/dambreak.toml"),
        &["simulation.spacing=0.05".into()],
        400,
        1e-3,
        Moving(500, 0.05),
    );
}

/// The plate drag (a rigid body with a prescribed velocity in sand: the boundary values at its
/// particles, the body's force from its particles, its update on the host and its particles
/// placed on the device) at a coarse spacing, the plate starting to move.
#[test]
#[cfg_attr(
    not(tisphi_gpu),
    ignore = "no GPU adapter expected: no Vulkan driver, or TISPHI_GPU_TESTS=0 (see build.rs)"
)]
fn whole_plate_drag_steps_f64() {
    whole_scene_steps(
        Precision::F64,
        include_str!("../scenes/plate_drag.toml"),
        &["simulation.spacing=0.002".into()],
        300,
        1e-12,
        Moving(100, 0.05),
    );
}

/// A free body (the cylinder dropped onto sand: its weight, the ground's force and moment,
/// Newton-Euler and shape matching) as it lands, released 1 mm above the sand.
#[test]
#[cfg_attr(
    not(tisphi_gpu),
    ignore = "no GPU adapter expected: no Vulkan driver, or TISPHI_GPU_TESTS=0 (see build.rs)"
)]
fn whole_cylinder_drop_steps_f64() {
    let scene = include_str!("../scenes/cylinder_drop.toml");
    assert!(scene.contains("centre = [0.15, 0.16]"));
    whole_scene_steps(
        Precision::F64,
        &scene.replace("centre = [0.15, 0.16]", "centre = [0.15, 0.123]"),
        &["simulation.spacing=0.004".into()],
        1200,
        1e-12,
        Moving(10, 0.05),
    );
}

/// The linear wall extrapolation (`walls.extrapolation = "linear"`: the stress gradients beside
/// the boundaries, then the walls and the body's particles along them), in sand with the plate
/// and in the dam break's water.
#[test]
#[cfg_attr(
    not(tisphi_gpu),
    ignore = "no GPU adapter expected: no Vulkan driver, or TISPHI_GPU_TESTS=0 (see build.rs)"
)]
fn whole_linear_wall_steps_f64() {
    let linear = "walls.extrapolation=\"linear\"".to_string();
    whole_scene_steps(
        Precision::F64,
        include_str!("../scenes/plate_drag.toml"),
        &["simulation.spacing=0.002".into(), linear.clone()],
        150,
        1e-12,
        Moving(25, 0.05),
    );
    whole_scene_steps(
        Precision::F64,
        include_str!("../scenes/dambreak.toml"),
        &["simulation.spacing=0.05".into(), linear],
        200,
        1e-12,
        Moving(500, 0.05),
    );
}

/// The right-hand side of the water and of a rigid body's particles, with the boundary values it
/// starts from (walls among water, a body in sand), on the device against the CPU on the same
/// state: a scene run on the CPU for `steps`, then evaluated by both. Each quantity is compared
/// over the particles of `kinds` against the largest of its magnitude there (its scale), and the
/// boundary values (velocity, stress, density, mass) over the boundary particles.
fn rates_and_boundary_parity(
    p: Precision,
    source: &str,
    overrides: &[String],
    steps: u64,
    kinds: &[Kind],
    tol: f64,
) {
    use tisphi::gpu::layout::StateLayout;
    use tisphi::gpu::step::GpuSimulation;
    use tisphi::scenes::{build, parse_scene};
    let gpu = gpu(p);
    let scene = parse_scene(source, overrides).unwrap();
    let mut sim = build::<2>(&scene).simulation;
    for _ in 0..steps {
        sim.step().unwrap();
    }
    if p == Precision::F32 {
        round_to_f32(&mut sim.particles);
    }
    let mut on_device = build::<2>(&scene).simulation;
    on_device.restore(sim.snapshot());
    let mut device = GpuSimulation::new(gpu, &on_device).unwrap();
    let out = device.rates_now(&mut on_device).unwrap();
    let cpu = sim.rates_now().unwrap();
    let layout = StateLayout::new::<2>();
    let k = layout.rate_stride();
    let at = |name: &str| layout.offsets.iter().find(|(n, _)| *n == name).unwrap().1;
    type Field<'a> = (&'static str, Box<dyn Fn(usize) -> Vec<f64> + 'a>, usize);
    let fields: [Field; 8] = [
        (
            "x rate",
            Box::new(|i| cpu.x[i].iter().copied().collect()),
            at("x"),
        ),
        (
            "acceleration",
            Box::new(|i| cpu.v[i].iter().copied().collect()),
            at("v"),
        ),
        ("density rate", Box::new(|i| vec![cpu.rho[i]]), at("rho")),
        (
            "stress rate",
            Box::new(|i| cpu.sigma[i].iter().copied().collect()),
            at("sigma"),
        ),
        (
            "strain rates",
            Box::new(|i| vec![cpu.eps_eq[i], cpu.eps_p[i]]),
            at("eps_eq"),
        ),
        (
            "approach rate",
            Box::new(|i| vec![cpu.approach[i]]),
            layout.stride,
        ),
        (
            "density diffusion",
            Box::new(|i| vec![cpu.rho_diffusion[i]]),
            layout.stride + 1,
        ),
        ("(nothing)", Box::new(|_| vec![]), 0),
    ];
    // Particles by identity (the CPU has reordered them, the device holds them as uploaded).
    let pairs: Vec<(usize, usize)> = (0..sim.particles.len())
        .map(|i| {
            (
                i,
                on_device.particles.index_of(sim.particles.id[i]).unwrap(),
            )
        })
        .collect();
    let compare = |name: &str,
                   selected: &[(usize, usize)],
                   value: &dyn Fn(usize) -> Vec<f64>,
                   device: &dyn Fn(usize, usize) -> f64| {
        let scale = selected
            .iter()
            .flat_map(|&(i, _)| value(i))
            .fold(0.0f64, |m, v| m.max(v.abs()));
        let mut worst = 0.0f64;
        for &(i, j) in selected {
            for (c, reference) in value(i).into_iter().enumerate() {
                let d = (device(j, c) - reference).abs() / scale.max(f64::MIN_POSITIVE);
                worst = worst.max(d);
                assert!(
                    d <= tol,
                    "{p:?} {name} of particle {i}: {} vs {reference} (scale {scale:e})",
                    device(j, c)
                );
            }
        }
        eprintln!(
            "{p:?} {name}: {} particles, largest difference {worst:.2e} of the scale {scale:.3e}",
            selected.len()
        );
    };
    let of_kinds: Vec<(usize, usize)> = pairs
        .iter()
        .copied()
        .filter(|&(i, _)| kinds.contains(&sim.particles.kind[i]))
        .collect();
    assert!(!of_kinds.is_empty());
    for (name, value, offset) in fields.iter().filter(|f| f.0 != "(nothing)") {
        compare(name, &of_kinds, value.as_ref(), &|j, c| {
            out[k * j + offset + c]
        });
    }
    // The boundary values the evaluation started from, where the boundary sees material.
    let nb = sim.neighbours();
    let boundary: Vec<(usize, usize)> = pairs
        .iter()
        .copied()
        .filter(|&(i, _)| !sim.particles.kind[i].is_material() && nb.has_neighbours(i))
        .collect();
    assert!(boundary.len() > 10);
    let (c, d) = (&sim.particles, &on_device.particles);
    compare(
        "boundary velocity",
        &boundary,
        &|i| c.state.v[i].iter().copied().collect(),
        &|j, a| d.state.v[j][a],
    );
    compare(
        "boundary stress",
        &boundary,
        &|i| c.state.sigma[i].iter().copied().collect(),
        &|j, a| d.state.sigma[j].as_slice()[a],
    );
    compare(
        "boundary density",
        &boundary,
        &|i| vec![c.state.rho[i]],
        &|j, _| d.state.rho[j],
    );
    compare("boundary mass", &boundary, &|i| vec![c.mass[i]], &|j, _| {
        d.mass[j]
    });
}

#[test]
#[cfg_attr(
    not(tisphi_gpu),
    ignore = "no GPU adapter expected: no Vulkan driver, or TISPHI_GPU_TESTS=0 (see build.rs)"
)]
fn water_rates_f64() {
    rates_and_boundary_parity(
        Precision::F64,
        include_str!("../scenes/dambreak.toml"),
        &["simulation.spacing=0.05".into()],
        300,
        &[Kind::Water],
        1e-12,
    );
}

/// With a viscosity large enough that the laminar term matters.
#[test]
#[cfg_attr(
    not(tisphi_gpu),
    ignore = "no GPU adapter expected: no Vulkan driver, or TISPHI_GPU_TESTS=0 (see build.rs)"
)]
fn viscous_water_rates_f64() {
    rates_and_boundary_parity(
        Precision::F64,
        include_str!("../scenes/dambreak.toml"),
        &[
            "simulation.spacing=0.05".into(),
            "materials.water.viscosity=5.0".into(),
            "simulation.integrator=leap_frog".into(),
        ],
        20,
        &[Kind::Water],
        1e-12,
    );
}

#[test]
#[cfg_attr(
    not(tisphi_gpu),
    ignore = "no GPU adapter expected: no Vulkan driver, or TISPHI_GPU_TESTS=0 (see build.rs)"
)]
fn water_rates_f32() {
    rates_and_boundary_parity(
        Precision::F32,
        include_str!("../scenes/dambreak.toml"),
        &["simulation.spacing=0.05".into()],
        300,
        &[Kind::Water],
        1e-5,
    );
}

#[test]
#[cfg_attr(
    not(tisphi_gpu),
    ignore = "no GPU adapter expected: no Vulkan driver, or TISPHI_GPU_TESTS=0 (see build.rs)"
)]
fn body_rates_f64() {
    rates_and_boundary_parity(
        Precision::F64,
        include_str!("../scenes/plate_drag.toml"),
        &["simulation.spacing=0.002".into()],
        300,
        &[Kind::Rigid, Kind::Soil],
        1e-12,
    );
}

#[test]
#[cfg_attr(
    not(tisphi_gpu),
    ignore = "no GPU adapter expected: no Vulkan driver, or TISPHI_GPU_TESTS=0 (see build.rs)"
)]
fn body_rates_f32() {
    rates_and_boundary_parity(
        Precision::F32,
        include_str!("../scenes/plate_drag.toml"),
        &["simulation.spacing=0.002".into()],
        300,
        &[Kind::Rigid],
        1e-5,
    );
}

/// A viscous dam break, where the viscous limit 0.125 h^2 / nu (1.4e-4 s) sets the time step
/// rather than the CFL condition (2.4e-4 s): the device's next dt is the CPU's. Leap-frog, as
/// the Verlet scheme's two-step rule amplifies so strong a diffusion (integrators/verlet.rs).
#[test]
#[cfg_attr(
    not(tisphi_gpu),
    ignore = "no GPU adapter expected: no Vulkan driver, or TISPHI_GPU_TESTS=0 (see build.rs)"
)]
fn viscous_time_step_f64() {
    whole_scene_steps(
        Precision::F64,
        include_str!("../scenes/dambreak.toml"),
        &[
            "simulation.spacing=0.05".into(),
            "materials.water.viscosity=5.0".into(),
            "simulation.integrator=leap_frog".into(),
        ],
        100,
        1e-12,
        Moving(200, 0.05),
    );
}

/// A run of the cylinder drop (released 1 mm above the sand) through the command line's time
/// loop on the device: its bodies are sampled at the same steps as on the CPU (the device stops
/// at the step at which the CPU takes each sample, reading only its clock in between), with the
/// same values to rounding.
#[test]
#[cfg_attr(
    not(tisphi_gpu),
    ignore = "no GPU adapter expected: no Vulkan driver, or TISPHI_GPU_TESTS=0 (see build.rs)"
)]
fn a_device_run_samples_at_the_cpu_steps() {
    use tisphi::runner::{Backend, RunOptions, run_scene};
    use tisphi::scenes::parse_scene;
    gpu(Precision::F64);
    let text = include_str!("../scenes/cylinder_drop.toml");
    let scene = parse_scene(
        &text.replace("centre = [0.15, 0.16]", "centre = [0.15, 0.123]"),
        &[
            "simulation.spacing=0.004".into(),
            "simulation.end_time=0.02".into(),
            "output.interval=0.01".into(),
            "output.probe_interval=0.0005".into(),
        ],
    )
    .unwrap();
    let dir = std::env::temp_dir().join(format!("tisphi-device-run-{}", std::process::id()));
    let read = |backend: Backend, name: &str| {
        let out = dir.join(name);
        let options = RunOptions {
            backend,
            ..RunOptions::new(out.clone())
        };
        run_scene(&scene, &options).unwrap();
        let text = std::fs::read_to_string(out.join("bodies.csv")).unwrap();
        text.lines()
            .skip(1)
            .map(|l| {
                l.split(',')
                    .enumerate()
                    .filter(|(k, _)| *k != 1)
                    .map(|(_, v)| v.parse::<f64>().unwrap())
                    .collect::<Vec<f64>>()
            })
            .collect::<Vec<_>>()
    };
    let cpu = read(Backend::Cpu, "cpu");
    let device = read(Backend::Gpu, "gpu");
    std::fs::remove_dir_all(&dir).ok();
    assert_eq!(cpu.len(), device.len());
    assert!(cpu.len() > 20);
    assert_eq!(
        cpu.iter().filter(|r| r[0] > 0.0).count(),
        cpu.len() - 1,
        "one body"
    );
    let force_scale = cpu.iter().map(|r| r[8].abs()).fold(0.0, f64::max);
    for (c, d) in cpu.iter().zip(&device) {
        assert!(
            (c[0] - d[0]).abs() <= 1e-12 * c[0].max(1e-3),
            "sampled at t = {} and {}",
            c[0],
            d[0]
        );
        assert!(
            (c[2] - d[2]).abs() <= 1e-12,
            "height {} vs {} at t = {}",
            c[2],
            d[2],
            c[0]
        );
        assert!(
            (c[8] - d[8]).abs() <= 1e-9 * force_scale,
            "force {} vs {} at t = {}",
            c[8],
            d[8],
            c[0]
        );
    }
    assert!(force_scale > 10.0, "the cylinder has landed");
}

/// A run on the device with `[sleep] check` (its reference without sleeping on the CPU) writes
/// the comparison to `run.json`, as on the CPU (tests/library/sleep.rs); the device's sleeping follows the
/// run into the awake-share history.
#[test]
#[cfg_attr(
    not(tisphi_gpu),
    ignore = "no GPU adapter expected: no Vulkan driver, or TISPHI_GPU_TESTS=0 (see build.rs)"
)]
fn the_sleep_check_runs_on_the_device() {
    use tisphi::runner::{Backend, RunOptions, run_scene};
    let scene = tisphi::scenes::parse_scene(
        include_str!("../scenes/wheel.toml"),
        &[
            "simulation.spacing=0.008".into(),
            "simulation.end_time=0.1".into(),
            "simulation.precision=f64".into(),
            "output.vtk=false".into(),
            "sleep.enabled=true".into(),
            "sleep.speed=0.001".into(),
            "sleep.check=[0.06, 0.1]".into(),
        ],
    )
    .unwrap();
    let out = std::env::temp_dir().join(format!("tisphi-gpu-sleep-check-{}", std::process::id()));
    let mut options = RunOptions::new(out.clone());
    options.backend = Backend::Gpu;
    run_scene(&scene, &options).unwrap();
    let report: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("run.json")).unwrap()).unwrap();
    std::fs::remove_dir_all(&out).ok();
    assert!(
        report["backend"].as_str().unwrap().contains("gpu"),
        "{}",
        report["backend"]
    );
    let sleep = &report["sleep"];
    assert!(sleep["mean_awake_share"].as_f64().unwrap() < 0.9, "{sleep}");
    let fy = &sleep["check"]["bodies"][0]["columns"]["fy"];
    let with = fy["mean_last_tenth"].as_f64().unwrap();
    let without = fy["mean_last_tenth_without_sleeping"].as_f64().unwrap();
    assert!(
        with > 10.0 && (with - without).abs() < 0.02 * without,
        "{fy}"
    );
}
