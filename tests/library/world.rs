//! The library facade (`tisphi::World`): a loop of `advance` calls that commands a plate's
//! velocity against the plain time loop of the equivalent prescribed-motion scene, the landing on
//! `t + dt`, the interval-averaged force, and bad calls answered with errors that name the
//! problem.

use tisphi::integrators::time_step::{LANDING_TOLERANCE, landing_step};
use tisphi::rigid::Schedule;
use tisphi::scenes::{build, parse_scene};
use tisphi::{World, WorldError, WorldOf};

const PLATE_DRAG: &str = include_str!("../../scenes/plate_drag.toml");

/// The plate drag at a coarse spacing with `extra` overrides.
fn plate_drag(extra: &[&str]) -> tisphi::scenes::Scene {
    let mut o = vec!["simulation.spacing=0.004".to_string()];
    o.extend(extra.iter().map(|s| s.to_string()));
    parse_scene(PLATE_DRAG, &o).unwrap()
}

/// `tisphi run` of `scene` (through the library's runner) into a fresh folder; its `final.csv`.
fn run_to_files(scene: &tisphi::scenes::Scene, name: &str) -> String {
    use tisphi::runner::{RunOptions, run_scene};
    let out = std::env::temp_dir().join(format!("tisphi-world-{name}-{}", std::process::id()));
    let options = RunOptions::new(out.clone());
    run_scene(scene, &options).unwrap();
    let table = std::fs::read_to_string(out.join("final.csv")).unwrap();
    std::fs::remove_dir_all(&out).ok();
    table
}

/// The particle table of a world's current state, as `final.csv` writes it.
fn table_of(world: &WorldOf<2>, name: &str) -> String {
    let path = std::env::temp_dir().join(format!("tisphi-world-{name}-{}.csv", std::process::id()));
    tisphi::output::csv::write_particles(&path, &world.simulation().particles).unwrap();
    let table = std::fs::read_to_string(&path).unwrap();
    std::fs::remove_file(&path).ok();
    table
}

/// With a fixed time step, one `advance(dt)` per step that commands the velocity of the scene's
/// ramp at the step's end reproduces `tisphi run` of the scene with its prescribed ramp (probes
/// every step) bit for bit: `final.csv` byte for byte, and the plate's state against the plain
/// step loop.
#[test]
fn commanded_plate_reproduces_the_prescribed_run_bit_for_bit() {
    let scene = plate_drag(&["simulation.time_step=fixed"]);
    let mut reference = build::<2>(&scene).simulation;
    let dt = reference.stable_time_step();
    let steps = 300;
    let end = (0..steps).fold(0.0, |t, _| t + dt);
    let run = parse_scene(
        PLATE_DRAG,
        &[
            "simulation.spacing=0.004".into(),
            "simulation.time_step=fixed".into(),
            format!("simulation.end_time={end}"),
            format!("output.probe_interval={dt}"),
            format!("output.interval={end}"),
        ],
    )
    .unwrap();
    let from_run = run_to_files(&run, "fixed");
    let mut world = WorldOf::<2>::from_scene(&scene).unwrap();
    let ramp = Schedule::new(vec![
        (0.0, tisphi::math::Vector::<2>::new(0.0, 0.0)),
        (0.005, tisphi::math::Vector::<2>::new(0.2, 0.0)),
    ]);
    let plate = world.body_index("plate").unwrap();
    for _ in 0..steps {
        reference.step().unwrap();
        let v = ramp.at(world.time() + dt);
        world
            .set_body_velocity(plate, &[v[0], v[1]], &[0.0, 0.0, 0.0])
            .unwrap();
        world.advance(dt).unwrap();
    }
    let sim = world.simulation();
    assert_eq!(sim.steps, steps);
    assert_eq!(sim.time.to_bits(), reference.time.to_bits());
    assert!(table_of(&world, "fixed") == from_run, "final.csv differs");
    assert_eq!(sim.bodies[0].state, reference.bodies[0].state);
    assert!(
        reference.bodies[0].state.velocity[0] > 0.05,
        "the plate moves"
    );
    assert!(
        reference.bodies[0].state.force.norm() > 1.0,
        "the sand pushes back"
    );
}

/// With the adaptive step, `advance(dt)` lands every interval on `t + dt` by shortening its last
/// step, as `tisphi run` lands on its probe times: intervals of several steps with a constant
/// commanded velocity reach the state of the run of the scene with that velocity prescribed
/// and probes at the same interval, to 1e-9 of each quantity's scale (the run's probe times are
/// multiples of the interval, the facade's sums of it: the landings part by an ulp or so).
#[test]
fn adaptive_advance_lands_as_the_run_does() {
    let text = PLATE_DRAG.replace(
        "velocity_schedule = [[0.0, 0.0, 0.0], [0.005, 0.2, 0.0]]",
        "velocity = [0.2, 0.0]",
    );
    let interval = 2.5e-4;
    let intervals = 20;
    let end = (0..intervals).fold(0.0, |t, _| t + interval);
    let run = parse_scene(
        &text,
        &[
            "simulation.spacing=0.004".into(),
            format!("simulation.end_time={end}"),
            format!("output.probe_interval={interval}"),
            format!("output.interval={end}"),
        ],
    )
    .unwrap();
    let from_run = run_to_files(&run, "adaptive");
    let scene = parse_scene(&text, &["simulation.spacing=0.004".into()]).unwrap();
    let mut world = WorldOf::<2>::from_scene(&scene).unwrap();
    for _ in 0..intervals {
        world
            .set_body_velocity(0, &[0.2, 0.0], &[f64::NAN, f64::NAN, 0.0])
            .unwrap();
        let expect = world.time() + interval;
        world.advance(interval).unwrap();
        assert_eq!(world.time(), expect, "lands on t + dt");
    }
    let parse = |table: &str| -> Vec<Vec<f64>> {
        table
            .lines()
            .skip(1)
            .map(|l| {
                l.split(',')
                    .skip(2)
                    .map(|v| v.parse::<f64>().unwrap())
                    .collect()
            })
            .collect()
    };
    let (a, b) = (parse(&table_of(&world, "adaptive")), parse(&from_run));
    assert_eq!(a.len(), b.len());
    let columns = a[0].len();
    let mut worst = 0.0f64;
    for c in 0..columns {
        let scale = b.iter().map(|r| r[c].abs()).fold(0.0, f64::max).max(1e-300);
        for (x, y) in a.iter().zip(&b) {
            worst = worst.max((x[c] - y[c]).abs() / scale);
        }
    }
    eprintln!(
        "adaptive: {} steps in {intervals} intervals; final.csv within {worst:.1e} of each column's scale",
        world.simulation().steps
    );
    assert!(worst <= 1e-9);
}

/// The interval-averaged force is the impulse over the interval divided by its length, and the
/// last-step force is the body's.
#[test]
fn mean_force_is_the_impulse_over_the_interval() {
    let scene = plate_drag(&[]);
    let mut world = WorldOf::<2>::from_scene(&scene).unwrap();
    world.advance(4e-3).unwrap();
    let mut copy = WorldOf::<2>::from_scene(&scene).unwrap();
    copy.advance(4e-3).unwrap();
    let interval = 1e-3;
    let mut impulse = [0.0f64; 2];
    let target = copy.time() + interval;
    loop {
        let sim = copy.simulation_mut();
        let stable = sim.stable_time_step();
        let Some((dt, last)) = landing_step(target - sim.time, stable, LANDING_TOLERANCE) else {
            break;
        };
        sim.step_at_most(dt).unwrap();
        for (a, i) in impulse.iter_mut().enumerate() {
            *i += sim.bodies[0].state.force[a] * sim.dt;
        }
        if last {
            break;
        }
    }
    world.advance(interval).unwrap();
    let reading = world.body(0).unwrap();
    for (mean, summed) in reading.mean_force.iter().zip(impulse) {
        let expect = summed / interval;
        assert!(
            (mean - expect).abs() <= 1e-9 * expect.abs().max(1.0),
            "{mean} vs {expect}"
        );
    }
    assert_eq!(
        reading.force[0],
        world.simulation().bodies[0].state.force[0]
    );
    assert!(reading.mean_force[0].abs() > 0.1);
}

/// Bad calls are errors of the right kind whose messages name the problem; none panics, and the
/// world is usable afterwards.
#[test]
fn bad_calls_are_named_errors() {
    let text = include_str!("../../scenes/wheel.toml");
    let mut world = World::from_toml(text, &["simulation.spacing=0.004".into()]).unwrap();
    let names = world.body_names();
    assert_eq!(names, ["wheel"]);
    let wheel = world.body_index("wheel").unwrap();
    let nan = f64::NAN;
    type Case = (
        &'static str,
        Box<dyn Fn(&mut World) -> Result<(), WorldError>>,
        &'static str,
    );
    let cases: Vec<Case> = vec![
        (
            "dt zero",
            Box::new(|w| w.advance(0.0)),
            "positive, finite dt",
        ),
        (
            "dt negative",
            Box::new(|w| w.advance(-1e-3)),
            "positive, finite dt",
        ),
        (
            "dt NaN",
            Box::new(|w| w.advance(f64::NAN)),
            "positive, finite dt",
        ),
        (
            "dt infinite",
            Box::new(|w| w.advance(f64::INFINITY)),
            "positive, finite dt",
        ),
        (
            "dt below the tolerance",
            Box::new(|w| w.advance(1e-20)),
            "landing tolerance",
        ),
        (
            "unknown body name",
            Box::new(|w| w.body_index("rover").map(|_| ())),
            "`rover`",
        ),
        (
            "body index out of range",
            Box::new(|w| w.body(7).map(|_| ())),
            "index 7",
        ),
        (
            "velocity with three components in 2D",
            Box::new(move |w| w.set_body_velocity(wheel, &[0.1, 0.0, 0.0], &[nan, nan, 0.0])),
            "2 components",
        ),
        (
            "infinite velocity",
            Box::new(move |w| w.set_body_velocity(wheel, &[f64::INFINITY, nan], &[nan, nan, nan])),
            "inf",
        ),
        (
            "velocity on the free vertical",
            Box::new(move |w| w.set_body_velocity(wheel, &[nan, -0.1], &[nan, nan, nan])),
            "the y degree of freedom of body `wheel` is free",
        ),
        (
            "spin about x in 2D",
            Box::new(move |w| w.set_body_velocity(wheel, &[nan, nan], &[1.0, nan, nan])),
            "no rx degree of freedom",
        ),
        (
            "load on a prescribed rotation",
            Box::new(move |w| w.set_body_load(wheel, &[0.0, 0.0], &[0.0, 0.0, 5.0])),
            "rz degree of freedom of body `wheel` is prescribed",
        ),
        (
            "NaN load",
            Box::new(move |w| w.set_body_load(wheel, &[0.0, nan], &[0.0, 0.0, 0.0])),
            "NaN",
        ),
        (
            "pose of a body with a free degree of freedom",
            Box::new(move |w| w.set_body_pose(wheel, &[0.1, 0.1], &[1.0, 0.0, 0.0, 0.0])),
            "free degrees of freedom",
        ),
        (
            "scene with a typo",
            Box::new(|_| World::from_toml("[simulation]\ndimenson = 2\n", &[]).map(|_| ())),
            "dimenson",
        ),
    ];
    assert!(cases.len() >= 10);
    for (what, call, expect) in &cases {
        let e = call(&mut world).expect_err(what);
        let message = e.to_string();
        assert!(
            message.contains(expect),
            "{what}: `{message}` does not name `{expect}`"
        );
        let kind_ok = match e {
            WorldError::InvalidArgument(_) => {
                what.starts_with("dt")
                    || what.contains("components")
                    || what.contains("infinite")
                    || what.contains("NaN")
                    || what.contains("spin")
            }
            WorldError::UnknownBody(_) => what.contains("body"),
            WorldError::NotTheCallers(_) => what.contains("free") || what.contains("prescribed"),
            WorldError::Scene(_) => what.contains("scene"),
            _ => false,
        };
        assert!(kind_ok, "{what}: unexpected kind of error {message}");
    }
    // The world still runs, and a lawful command on the free vertical is a load.
    world
        .set_body_load(wheel, &[0.0, -1.0], &[0.0, 0.0, 0.0])
        .unwrap();
    world.advance(1e-4).unwrap();
    assert!((world.time() - 1e-4).abs() < 1e-15);
}
