//! Rigid bodies coupled with soil: momentum exchange, prescribed motion, rigidity, and the
//! drag of a plate against depth.

use crate::common;

use tisphi::particles::Kind;
use tisphi::scenes::{build, parse_scene};
use tisphi::simulation::Simulation;

/// A block of sand floating in space (no gravity, no walls) and a free steel disc thrown into
/// it at 2 m/s.
const THROWN_DISC: &str = r#"
[simulation]
dimension = 2
spacing = 0.002
end_time = 0.01
integrator = "leap_frog"
gravity = [0.0, 0.0]

[domain]
min = [0.0, 0.0]
max = [0.2, 0.12]

[walls]
sides = []

[materials.sand]
model = "drucker_prager"
density = 2000.0
youngs_modulus = 5.0e6
poisson_ratio = 0.3
friction_angle = 30.0

[[blocks]]
material = "sand"
min = [0.04, 0.02]
max = [0.16, 0.08]

[[bodies]]
name = "disc"
shape = "ball"
centre = [0.1, 0.095]
radius = 0.01
density = 7800.0
motion = "free"
velocity = [0.5, -2.0]
angular_velocity = [20.0]

[stabilisation.artificial_viscosity]
enabled = true
alpha = 0.1
beta = 0.1

[stabilisation.xsph]
enabled = true
epsilon = 0.5
"#;

/// Sum of `|m v|` over the soil and the bodies: the scale of rounding in momentum sums.
fn momentum_scale(sim: &Simulation<2>) -> f64 {
    let p = &sim.particles;
    let soil: f64 = (0..p.len())
        .filter(|&i| p.kind[i].is_material())
        .map(|i| p.mass[i] * p.state.v[i].norm())
        .sum();
    soil + sim
        .bodies
        .iter()
        .map(|b| b.mass * b.state.velocity.norm())
        .sum::<f64>()
}

fn momentum(sim: &Simulation<2>) -> [f64; 2] {
    let p = &sim.particles;
    let mut total = tisphi::math::Vector::<2>::zeros();
    for i in 0..p.len() {
        if p.kind[i].is_material() {
            total += p.state.v[i] * p.mass[i];
        }
    }
    for b in &sim.bodies {
        total += b.state.velocity * b.mass;
    }
    [total[0], total[1]]
}

#[test]
fn a_free_body_thrown_into_soil_conserves_total_momentum() {
    let scene = parse_scene(THROWN_DISC, &[]).unwrap();
    let mut sim = build::<2>(&scene).simulation;
    let start = momentum(&sim);
    let body_start = sim.bodies[0].state.velocity;
    let scale = (start[0].powi(2) + start[1].powi(2)).sqrt();
    let mut touched = false;
    while sim.time < scene.simulation.end_time {
        sim.step().unwrap();
        let now = momentum(&sim);
        let drift = ((now[0] - start[0]).powi(2) + (now[1] - start[1]).powi(2)).sqrt();
        assert!(
            drift < 0.01 * scale,
            "t = {}: momentum {now:?} from {start:?}",
            sim.time
        );
        touched |= sim.bodies[0].state.force.norm() > 0.0;
    }
    // The disc hit the sand and was slowed by it, passing its momentum on.
    let v = sim.bodies[0].state.velocity;
    assert!(touched, "the disc never touched the sand");
    assert!(
        v[1] > 0.9 * body_start[1],
        "the disc was not slowed: {v:?} from {body_start:?}"
    );
}

#[test]
fn momentum_exchange_with_soil_is_equal_and_opposite_at_every_step() {
    // Over one step the body's change of momentum is minus the soil's, to rounding.
    let scene = parse_scene(THROWN_DISC, &["simulation.end_time=0.004".to_string()]).unwrap();
    let mut sim = build::<2>(&scene).simulation;
    let mut steps_in_contact = 0;
    while sim.time < scene.simulation.end_time {
        let before = momentum(&sim);
        let body_before = sim.bodies[0].state.velocity * sim.bodies[0].mass;
        sim.step().unwrap();
        let after = momentum(&sim);
        let body_change = sim.bodies[0].state.velocity * sim.bodies[0].mass - body_before;
        if body_change.norm() > 0.0 {
            steps_in_contact += 1;
            let soil_change = [
                after[0] - before[0] - body_change[0],
                after[1] - before[1] - body_change[1],
            ];
            let tolerance = 1e-13 * momentum_scale(&sim) + 1e-9 * body_change.norm();
            for a in 0..2 {
                assert!(
                    (soil_change[a] + body_change[a]).abs() <= tolerance,
                    "t = {}: body {body_change:?}, soil {soil_change:?}",
                    sim.time
                );
            }
        }
    }
    assert!(
        steps_in_contact > 10,
        "only {steps_in_contact} steps in contact"
    );
}

/// The disc's particles stay at their rest distances from each other, within 1e-9 relative.
#[test]
fn shape_matching_keeps_the_body_rigid_in_a_run() {
    let scene = parse_scene(THROWN_DISC, &["simulation.end_time=0.006".to_string()]).unwrap();
    let mut sim = build::<2>(&scene).simulation;
    let rigid = |sim: &Simulation<2>| {
        let p = &sim.particles;
        let mut x: Vec<(u32, [f64; 2])> = (0..p.len())
            .filter(|&i| p.kind[i] == Kind::Rigid)
            .map(|i| (p.id[i], [p.state.x[i][0], p.state.x[i][1]]))
            .collect();
        x.sort_by_key(|e| e.0);
        x
    };
    let rest = rigid(&sim);
    common::run_until(&mut sim, 0.006);
    let moved = rigid(&sim);
    assert!(
        sim.bodies[0].state.orientation.angle() > 0.05,
        "the disc did not turn"
    );
    for i in (0..rest.len()).step_by(5) {
        for j in (i + 1..rest.len()).step_by(7) {
            let d = |x: &[(u32, [f64; 2])]| {
                ((x[i].1[0] - x[j].1[0]).powi(2) + (x[i].1[1] - x[j].1[1]).powi(2)).sqrt()
            };
            let (d0, d1) = (d(&rest), d(&moved));
            assert!((d1 - d0).abs() <= 1e-9 * d0, "{i}-{j}: {d0} -> {d1}");
        }
    }
}

#[test]
fn a_body_follows_its_table_of_poses() {
    let dir = std::env::temp_dir().join(format!("tisphi-table-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let table = dir.join("path.csv");
    // Down into the sand, turning, then sideways.
    std::fs::write(
        &table,
        "time,x,y,angle\n0.0,0.1,0.095,0.0\n0.004,0.1,0.085,0.3\n0.008,0.11,0.085,0.3\n",
    )
    .unwrap();
    let text = THROWN_DISC
        .replace(
            "motion = \"free\"",
            &format!("motion = \"table\"\ntable = {table:?}"),
        )
        .replace("velocity = [0.5, -2.0]\nangular_velocity = [20.0]\n", "");
    let scene = parse_scene(&text, &[]).unwrap();
    let mut sim = build::<2>(&scene).simulation;
    let expected = |t: f64| -> ([f64; 2], f64) {
        let rows = [
            (0.0, 0.1, 0.095, 0.0),
            (0.004, 0.1, 0.085, 0.3),
            (0.008, 0.11, 0.085, 0.3),
        ];
        let k = if t <= 0.004 { 0 } else { 1 };
        let (t0, x0, y0, a0) = rows[k];
        let (t1, x1, y1, a1) = rows[k + 1];
        let s = ((t - t0) / (t1 - t0)).min(1.0);
        ([x0 + s * (x1 - x0), y0 + s * (y1 - y0)], a0 + s * (a1 - a0))
    };
    let mut pushed = false;
    while sim.time < 0.008 {
        sim.step().unwrap();
        let (x, angle) = expected(sim.time);
        let b = &sim.bodies[0].state;
        assert!(
            (b.position[0] - x[0]).abs() < 1e-12 && (b.position[1] - x[1]).abs() < 1e-12,
            "t = {}: {:?} vs {x:?}",
            sim.time,
            b.position
        );
        assert!(
            (b.orientation.angle() - angle).abs() < 1e-12,
            "t = {}",
            sim.time
        );
        pushed |= b.force.norm() > 0.0;
    }
    assert!(pushed, "the body never pushed the sand");
}

/// Mean drag `-fx` of the plate of `plate_drag.toml` at spacing 0.004 m, 0.2 m/s, with its
/// bottom `depth` under the surface, over its displacement from 0.01 to 0.03 m.
fn coarse_drag(depth: f64) -> f64 {
    let bottom = 0.08 - depth;
    let overrides = [
        "simulation.spacing=0.004".to_string(),
        "simulation.end_time=0.16".to_string(),
        format!("bodies.0.min.1={bottom}"),
        format!("bodies.0.max.1={}", bottom + 0.016),
        "bodies.0.max.0=0.048".to_string(),
    ];
    let scene = common::scene(
        "plate_drag.toml",
        &overrides.iter().map(String::as_str).collect::<Vec<_>>(),
    );
    let mut sim = build::<2>(&scene).simulation;
    let x0 = sim.bodies[0].state.position[0];
    let (mut sum, mut n) = (0.0, 0);
    while sim.time < scene.simulation.end_time {
        sim.step().unwrap();
        let b = &sim.bodies[0].state;
        let moved = b.position[0] - x0;
        if (0.01..=0.03).contains(&moved) {
            sum -= b.force[0];
            n += 1;
        }
    }
    assert!(n > 100, "{n} samples");
    sum / n as f64
}

#[test]
fn a_coarse_plate_drag_grows_with_depth() {
    let shallow = coarse_drag(0.03);
    let deep = coarse_drag(0.05);
    eprintln!("drag at 0.03 m: {shallow:.2} N/m, at 0.05 m: {deep:.2} N/m");
    assert!(
        shallow > 0.0,
        "the sand does not resist the plate: {shallow}"
    );
    assert!(
        deep > 1.3 * shallow,
        "drag {shallow} at 0.03 m, {deep} at 0.05 m"
    );
    // Resistive force theory (Li, Zhang & Goldman 2013): the stress on a plate element grows
    // linearly with its depth, so the drag of the 0.016 m plate goes with the depth of its
    // centre, 0.042 m against 0.022 m.
    let rft = (0.05 - 0.008) / (0.03 - 0.008);
    let ratio = deep / shallow;
    assert!(
        (ratio / rft - 1.0).abs() < 0.2,
        "drag ratio {ratio:.3}, depth-linear resistive force theory {rft:.3}"
    );
}

/// A wooden box (500 kg/m^3, 0.1 x 0.06 m) released 0.005 m above its floating depth in a
/// still tank, free to move vertically only.
const FLOATING_BOX: &str = r#"
[simulation]
dimension = 2
spacing = 0.005
end_time = 2.0
integrator = "verlet"
smoothing_ratio = 1.5
cfl = 0.2

[domain]
min = [0.0, 0.0]
max = [0.6, 0.4]

[walls]
sides = ["left", "right", "bottom"]
condition = "free_slip"

[materials.water]
model = "water"
density = 1000.0
sound_speed = 25.0
viscosity = 1e-6

[[blocks]]
material = "water"
min = [0.0, 0.0]
max = [0.6, 0.25]
initial_stress = "hydrostatic"

[[bodies]]
name = "box"
shape = "box"
min = [0.25, 0.225]
max = [0.35, 0.285]
density = 500.0
motion = "prescribed"
free = ["y"]

[stabilisation.artificial_viscosity]
enabled = true
alpha = 0.02
beta = 0.0

[stabilisation.density_diffusion]
enabled = true
delta = 0.1
hydrostatic_correction = true
"#;

#[test]
fn a_light_box_floats_at_the_depth_archimedes_predicts() {
    let scene = parse_scene(FLOATING_BOX, &[]).unwrap();
    let mut sim = build::<2>(&scene).simulation;
    let dx = 0.005;
    // Archimedes: the submerged area carries the weight, draft = (rho_b / rho_w) height.
    let expected = 500.0 / 1000.0 * 0.06;
    let (mut sum, mut n) = (0.0, 0);
    let (mut lowest, mut highest) = (f64::INFINITY, f64::NEG_INFINITY);
    while sim.time < scene.simulation.end_time {
        sim.step().unwrap();
        // Mean over the last second, about three heave periods (2 pi sqrt(m / (rho_w g B))
        // = 0.35 s).
        if sim.time > 1.0 {
            let p = &sim.particles;
            let (mut surface, mut bottom) = (f64::NEG_INFINITY, f64::INFINITY);
            for i in 0..p.len() {
                let x = p.state.x[i];
                match p.kind[i] {
                    Kind::Water if !(0.15..=0.45).contains(&x[0]) => surface = surface.max(x[1]),
                    Kind::Rigid => bottom = bottom.min(x[1]),
                    _ => {}
                }
            }
            // Particle centres lie half a spacing inside the surfaces they stand for.
            let draft = (surface + 0.5 * dx) - (bottom - 0.5 * dx);
            sum += draft;
            n += 1;
            lowest = lowest.min(draft);
            highest = highest.max(draft);
        }
    }
    let draft = sum / n as f64;
    eprintln!("draft {draft:.5} m ({lowest:.5}..{highest:.5}), Archimedes {expected:.5} m");
    assert!(
        (draft / expected - 1.0).abs() < 0.05,
        "draft {draft} m, Archimedes {expected} m"
    );
    // The heave that the release 0.005 m too high started stays a few millimetres.
    assert!(
        highest - lowest < 0.3 * expected,
        "heave {lowest}..{highest} m"
    );
    let x = sim.bodies[0].state.position[0];
    assert!((x - 0.3).abs() < 1e-12, "moved sideways to {x}");
}

#[test]
fn a_free_body_resting_on_sand_settles_without_drifting() {
    // The cylinder of cylinder_drop.toml, placed just on the surface and released.
    let scene = common::scene(
        "cylinder_drop.toml",
        &[
            "simulation.spacing=0.004",
            "simulation.end_time=0.3",
            "bodies.0.centre.1=0.1205",
        ],
    );
    let mut sim = build::<2>(&scene).simulation;
    let start = sim.bodies[0].state.position;
    common::run_until(&mut sim, 0.2);
    sim.bodies[0].take_impulse();
    let (v0, t0) = (sim.bodies[0].state.velocity[1], sim.time);
    common::run_until(&mut sim, 0.3);
    let impulse = sim.bodies[0].take_impulse();
    let b = &sim.bodies[0].state;
    let sink = start[1] - b.position[1];
    eprintln!(
        "drift {:.2e} m, sinkage {sink:.4} m, speed {:.2e} m/s, rotation {:.2e} rad",
        b.position[0] - start[0],
        b.velocity.norm(),
        b.orientation.angle()
    );
    assert!(
        (b.position[0] - start[0]).abs() < 0.1 * 0.004,
        "drifted sideways"
    );
    assert!(b.orientation.angle() < 0.01, "turned");
    assert!(b.velocity.norm() < 0.01, "still moving at {:?}", b.velocity);
    assert!((0.0..0.01).contains(&sink), "sinkage {sink}");
    // The recorded load is the impulse over its time: it balances the change of momentum
    // over the last 0.1 s to rounding, as Newton's second law has it.
    let mass = sim.bodies[0].mass;
    let weight = mass * 9.81;
    let (mean, _) = impulse.mean().expect("steps were taken");
    assert!((impulse.time - (sim.time - t0)).abs() < 1e-12);
    let balance = mass * (b.velocity[1] - v0) / impulse.time + weight;
    assert!(
        (mean[1] - balance).abs() < 1e-9 * weight,
        "mean load {} against the momentum balance {balance} N/m",
        mean[1]
    );
    // At rest the sand carries the weight (within 1%); the force of a single step swings
    // a few per cent about it with the stress filter's cycle.
    eprintln!(
        "sand's mean load over 0.2-0.3 s: {:.5} of the weight",
        mean[1] / weight
    );
    assert!(
        (mean[1] / weight - 1.0).abs() < 0.01,
        "sand carries {} of {weight} N/m",
        mean[1]
    );
}

#[test]
fn a_free_body_is_stopped_by_the_container_walls() {
    // The disc falls freely onto the bare floor of the tank (the sand block lies far away)
    // and is thrown against the right wall: it comes to rest half a spacing from the faces.
    let text = THROWN_DISC
        .replace("sides = []", "sides = [\"left\", \"right\", \"bottom\"]")
        .replace("gravity = [0.0, 0.0]", "gravity = [0.0, -9.81]")
        .replace(
            "min = [0.04, 0.02]\nmax = [0.16, 0.08]",
            "min = [0.0, 0.0]\nmax = [0.02, 0.02]",
        )
        .replace("centre = [0.1, 0.095]", "centre = [0.17, 0.05]")
        .replace("velocity = [0.5, -2.0]", "velocity = [2.0, 0.0]")
        .replace("angular_velocity = [20.0]", "angular_velocity = [0.0]");
    let scene = parse_scene(&text, &["simulation.end_time=0.15".to_string()]).unwrap();
    let mut sim = build::<2>(&scene).simulation;
    common::run_until(&mut sim, 0.15);
    let p = &sim.particles;
    let (mut lowest, mut rightmost) = (f64::INFINITY, f64::NEG_INFINITY);
    for i in 0..p.len() {
        if p.kind[i] == Kind::Rigid {
            lowest = lowest.min(p.state.x[i][1]);
            rightmost = rightmost.max(p.state.x[i][0]);
        }
    }
    let (half, play) = (0.5 * 0.002, 1e-9);
    assert!(
        lowest >= half - 1e-12 && lowest < half + play,
        "lowest particle at {lowest}"
    );
    assert!(
        rightmost <= 0.2 - half + 1e-12 && rightmost > 0.2 - half - play,
        "rightmost particle at {rightmost}"
    );
    let v = sim.bodies[0].state.velocity;
    assert!(v[0].abs() < 1e-12 && v[1].abs() < 0.05, "{v:?}");
}

/// A block (0.08 x 0.016 m, 3000 kg/m^3) resting on the paper's loose sand, free to heave,
/// towed along the surface at 0.1 m/s after 0.1 s of settling; `surface` is an optional line
/// `friction_angle = ...` of the block.
fn sliding_block(surface: &str) -> String {
    format!(
        r#"
[simulation]
dimension = 2
spacing = 0.004
end_time = 0.45
integrator = "leap_frog"
smoothing_ratio = 1.5
cfl = 0.2

[domain]
min = [0.0, 0.0]
max = [0.3, 0.12]

[walls]
sides = ["left", "right", "bottom"]
condition = "no_slip"

[materials.sand]
model = "drucker_prager"
density = 2040.0
youngs_modulus = 5.84e6
poisson_ratio = 0.3
friction_angle = 21.9
cohesion = 0.0
dilatancy_angle = 0.0

[[blocks]]
material = "sand"
min = [0.0, 0.0]
max = [0.3, 0.048]
initial_stress = "geostatic"

[[bodies]]
name = "block"
shape = "box"
min = [0.04, 0.048]
max = [0.12, 0.064]
density = 3000.0
{surface}
velocity_schedule = [[0.0, 0.0, 0.0], [0.1, 0.0, 0.0], [0.15, 0.1, 0.0], [1.0, 0.1, 0.0]]
free = ["y"]
"#
    )
}

/// `f` on a rayon pool of one thread.
fn on_one_thread<R: Send>(f: impl FnOnce() -> R + Send) -> R {
    rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .expect("a pool of one thread")
        .install(f)
}

/// Mean horizontal over vertical force of the sand on the block while it slides (0.25-0.45 s).
fn sliding_force_ratio(surface: &str) -> f64 {
    let scene = parse_scene(&sliding_block(surface), &[]).unwrap();
    let mut sim = build::<2>(&scene).simulation;
    let (mut fx, mut fy) = (0.0, 0.0);
    while sim.time < 0.45 {
        sim.step()
            .unwrap_or_else(|e| panic!("t = {}: {e}", sim.time));
        if sim.time > 0.25 {
            let dt = sim.dt;
            fx -= sim.bodies[0].state.force[0] * dt;
            fy += sim.bodies[0].state.force[1] * dt;
        }
    }
    fx / fy
}

#[test]
fn a_block_slides_on_sand_with_the_coulomb_friction_of_its_surface() {
    // Sliding, the sand's traction on the block is the Coulomb limit of its surface: F_x / F_y =
    // tan(delta) (measured 2026-12-21: 0.009 at 0 deg, 0.156 at 10 deg against 0.176, 0.367 at
    // 20 deg against 0.364), and a rough block drags more of the sand's own strength.
    // The four runs side by side, one thread each (a run's numbers do not depend on its thread
    // count): on two cores sooner than one after another on both.
    let tan = |delta: f64| delta.to_radians().tan();
    let surfaces = [
        "friction_angle = 0.0",
        "friction_angle = 10.0",
        "friction_angle = 20.0",
        "",
    ];
    let ratios: Vec<f64> = std::thread::scope(|scope| {
        let runs: Vec<_> = surfaces
            .iter()
            .map(|surface| scope.spawn(|| on_one_thread(|| sliding_force_ratio(surface))))
            .collect();
        runs.into_iter().map(|run| run.join().unwrap()).collect()
    });
    let [frictionless, ten, twenty, rough]: [f64; 4] = ratios.try_into().unwrap();
    eprintln!(
        "F_x / F_y sliding: {frictionless:.4} at 0 deg, {ten:.4} at 10 deg, {twenty:.4} at 20 deg, {rough:.4} rough"
    );
    assert!(
        frictionless.abs() < 0.02,
        "a frictionless block is dragged at {frictionless:.4}"
    );
    assert!(
        (ten / tan(10.0) - 1.0).abs() < 0.15,
        "10 deg: {ten:.4}, Coulomb {:.4}",
        tan(10.0)
    );
    assert!(
        (twenty / tan(20.0) - 1.0).abs() < 0.05,
        "20 deg: {twenty:.4}, Coulomb {:.4}",
        tan(20.0)
    );
    assert!(rough > 1.3 * twenty, "the rough block slides at {rough:.4}");
}
