//! Soil that sleeps (`[sleep]`, `simulation/sleep/`): a coarse wheel reads the same forces and
//! sinkage with sleeping as without while much of its bed sleeps; a body that starts moving wakes
//! the soil beside it within one step; the scene's check window compares both ways; what is kept
//! for sleeping material (the walls' values beside it) equals what a fresh computation gives.

use crate::common::scene;
use tisphi::WorldOf;
use tisphi::boundaries::WallExtrapolation;
use tisphi::boundaries::extrapolation::{WallBuffer, WallSetting, extrapolate_walls};
use tisphi::boundaries::stress_gradient::StressGradients;
use tisphi::particles::{Kind, Particles};
use tisphi::scenes::{build, parse_scene};
use tisphi::simulation::sleep::awake_share;

const WHEEL: &str = include_str!("../../scenes/wheel.toml");
const PLATE_DRAG: &str = include_str!("../../scenes/plate_drag.toml");

/// The mean over the last tenth of a series.
fn last_tenth(v: &[f64]) -> f64 {
    let tail = (v.len() / 10).max(1);
    v[v.len() - tail..].iter().sum::<f64>() / tail as f64
}

/// The wheel at dx = 0.008 m on a 1 m bed for 0.4 s (at rest below 1 mm/s: at this spacing the
/// bed rings above the default 0.3 mm/s), sampled every 2 ms: the wheel's horizontal and
/// vertical force and its height, and the share of the soil awake.
fn coarse_wheel(sleep: bool) -> (Vec<[f64; 3]>, f64) {
    let overrides: Vec<String> = [
        "simulation.spacing=0.008",
        "domain.max=[1.0, 0.2]",
        "blocks.0.max=[1.0, 0.08]",
        "simulation.end_time=0.4",
    ]
    .iter()
    .map(|s| s.to_string())
    .chain([format!("sleep.enabled={sleep}"), "sleep.speed=0.001".into()])
    .collect();
    let scene = parse_scene(WHEEL, &overrides).unwrap();
    let mut world = WorldOf::<2>::from_scene(&scene).unwrap();
    let (mut samples, mut awake) = (Vec::new(), Vec::new());
    for _ in 0..200 {
        world.advance(0.002).unwrap();
        let b = world.body(0).unwrap();
        samples.push([b.mean_force[0], b.mean_force[1], b.position[1]]);
        awake.push(awake_share(&world.simulation().particles));
    }
    (samples, awake.iter().sum::<f64>() / awake.len() as f64)
}

/// A sleeping run of a coarse wheel equals the full run within 1% in force and sinkage (means
/// over the last tenth; the horizontal force, which changes sign, within 1% of the vertical
/// force), with most of the bed asleep on average.
#[test]
fn a_sleeping_coarse_wheel_reads_the_forces_and_sinkage_of_the_full_run() {
    let (full, full_awake) = coarse_wheel(false);
    let (slept, awake) = coarse_wheel(true);
    assert_eq!(full_awake, 1.0);
    assert!(
        awake < 0.6,
        "the bed hardly slept: mean awake share {awake}"
    );
    let column = |s: &[[f64; 3]], k: usize| s.iter().map(|r| r[k]).collect::<Vec<_>>();
    let (fx, fy, y) = (0, 1, 2);
    let fy_full = last_tenth(&column(&full, fy));
    let fy_slept = last_tenth(&column(&slept, fy));
    assert!(
        (fy_slept - fy_full).abs() <= 0.01 * fy_full.abs(),
        "vertical force {fy_slept} against {fy_full}"
    );
    let fx_full = last_tenth(&column(&full, fx));
    let fx_slept = last_tenth(&column(&slept, fx));
    assert!(
        (fx_slept - fx_full).abs() <= 0.01 * fy_full.abs(),
        "horizontal force {fx_slept} against {fx_full} (vertical {fy_full})"
    );
    let y0 = full[0][y];
    let sinkage_full = y0 - last_tenth(&column(&full, y));
    let sinkage_slept = y0 - last_tenth(&column(&slept, y));
    eprintln!(
        "mean awake share {awake:.3}; fx {fx_slept:.5} against {fx_full:.5} N/m, fy {fy_slept:.5} \
         against {fy_full:.5} N/m, sinkage {sinkage_slept:.6} against {sinkage_full:.6} m"
    );
    assert!(sinkage_full > 0.0);
    assert!(
        (sinkage_slept - sinkage_full).abs() <= 0.01 * sinkage_full,
        "sinkage {sinkage_slept} against {sinkage_full}"
    );
}

/// A plate at rest in a bed that has fallen asleep around it: once commanded to move, the soil
/// within a kernel support of it is awake after one step.
#[test]
fn a_particle_next_to_a_body_that_starts_moving_wakes_within_one_step() {
    let scene = parse_scene(
        PLATE_DRAG,
        &[
            "simulation.spacing=0.004".into(),
            "sleep.enabled=true".into(),
            "sleep.speed=0.001".into(),
            "sleep.settle_time=0.005".into(),
        ],
    )
    .unwrap();
    let mut world = WorldOf::<2>::from_scene(&scene).unwrap();
    let plate = world.body_index("plate").unwrap();
    let nan = f64::NAN;
    world
        .set_body_velocity(plate, &[0.0, 0.0], &[nan, nan, 0.0])
        .unwrap();
    let support = 2.0 * world.simulation().physics.kernel.smoothing_length();
    let near_plate = |world: &WorldOf<2>| -> Vec<usize> {
        let p = &world.simulation().particles;
        let plate: Vec<_> = (0..p.len()).filter(|&i| p.kind[i] == Kind::Rigid).collect();
        (0..p.len())
            .filter(|&i| {
                p.kind[i] == Kind::Soil
                    && plate
                        .iter()
                        .any(|&j| (p.state.x[i] - p.state.x[j]).norm() < support)
            })
            .collect()
    };
    let mut asleep_near = 0;
    for _ in 0..100 {
        world.advance(0.001).unwrap();
        let p = &world.simulation().particles;
        asleep_near = near_plate(&world).iter().filter(|&&i| p.asleep[i]).count();
        if asleep_near > 0 {
            break;
        }
    }
    assert!(
        asleep_near > 0,
        "no soil beside the plate fell asleep in 0.1 s"
    );
    world
        .set_body_velocity(plate, &[0.05, 0.0], &[nan, nan, 0.0])
        .unwrap();
    let dt = world.simulation().stable_time_step();
    world.advance(dt).unwrap();
    assert_eq!(world.simulation().steps > 0, true);
    let p = &world.simulation().particles;
    let near = near_plate(&world);
    let still_asleep = near.iter().filter(|&&i| p.asleep[i]).count();
    assert_eq!(
        still_asleep,
        0,
        "{still_asleep} of {} particles beside the plate still sleep",
        near.len()
    );
}

/// A sleeping run continued without `[sleep]` (a checkpoint resumed with sleeping turned off)
/// integrates every particle again: the snapshot's sleeping material wakes.
#[test]
fn a_sleeping_snapshot_restored_without_sleep_wakes() {
    let sleeping = [
        "simulation.spacing=0.008".to_string(),
        "sleep.enabled=true".into(),
        "sleep.speed=0.01".into(),
        "sleep.settle_time=0.002".into(),
    ];
    let scene = parse_scene(PLATE_DRAG, &sleeping).unwrap();
    let mut world = WorldOf::<2>::from_scene(&scene).unwrap();
    world.advance(0.02).unwrap();
    let snapshot = world.simulation().snapshot();
    assert!(
        awake_share(&snapshot.particles) < 0.9,
        "too little slept to test: {}",
        awake_share(&snapshot.particles)
    );
    let awake = parse_scene(PLATE_DRAG, &sleeping[..1]).unwrap();
    let mut world = WorldOf::<2>::from_scene(&awake).unwrap();
    world.simulation_mut().restore(snapshot);
    assert_eq!(awake_share(&world.simulation().particles), 1.0);
    let p = &world.simulation().particles;
    assert!(p.quiet_for.iter().all(|&q| q == 0.0));
}

/// The walls' values kept beside sleeping material are the values computed afresh: a geostatic
/// box whose left half sleeps, extrapolated once, then again after the awake soil's stress and
/// velocity changed, equals the same extrapolation into a new buffer bit for bit, with the walls
/// beside the awake half changed and those beside the sleeping half kept; and once the sleeping
/// half wakes, the buffer told so computes those walls again.
#[test]
fn wall_values_kept_beside_sleeping_soil_are_those_computed_afresh() {
    let s = scene(
        "hydrostatic.toml",
        &[
            "simulation.spacing=0.005",
            "blocks.0.initial_stress=geostatic",
        ],
    );
    let mut sim = build::<2>(&s).simulation;
    sim.refresh_neighbours().unwrap();
    let setting = WallSetting {
        conditions: s.walls.conditions(),
        gravity: sim.physics.gravity,
        rest_density: 2000.0,
        water: None,
        extrapolation: WallExtrapolation::BodyForce,
    };
    let neighbours = sim.neighbours().clone();
    let kernel = sim.physics.kernel.clone();
    let p = &mut sim.particles;
    let middle = 0.5 * p.state.x.iter().map(|x| x[0]).fold(0.0, f64::max);
    for i in 0..p.len() {
        p.asleep[i] = p.kind[i] == Kind::Soil && p.state.x[i][0] < middle;
    }
    let walls: Vec<u32> = (0..p.len() as u32)
        .filter(|&i| p.kind[i as usize] == Kind::Wall)
        .collect();
    let gradients = StressGradients::default();
    let extrapolate = |p: &mut _, buffer: &mut WallBuffer<2>| {
        extrapolate_walls(
            p,
            &walls,
            &neighbours,
            &kernel,
            &setting,
            &gradients,
            buffer,
            |_, _| None,
        );
    };
    let values = |p: &Particles<2>| -> Vec<_> {
        walls
            .iter()
            .map(|&w| {
                let w = w as usize;
                (p.state.sigma[w], p.state.v[w], p.state.rho[w])
            })
            .collect()
    };
    let mut kept = WallBuffer::default();
    extrapolate(p, &mut kept);
    let first = values(p);
    for i in 0..p.len() {
        if p.kind[i] == Kind::Soil && !p.asleep[i] {
            p.state.sigma[i] *= 1.1;
            p.state.v[i][1] -= 0.01;
        }
    }
    extrapolate(p, &mut kept);
    let again = values(p);
    extrapolate(p, &mut WallBuffer::default());
    let fresh = values(p);
    assert!(
        again == fresh,
        "kept wall values differ from those computed afresh"
    );
    let changed = first.iter().zip(&again).filter(|(a, b)| a.0 != b.0).count();
    let quiet = walls
        .iter()
        .filter(|&&w| {
            neighbours
                .row(w as usize)
                .iter()
                .all(|&j| p.asleep[j as usize])
                && neighbours.has_neighbours(w as usize)
        })
        .count();
    assert!(
        changed > 10 && quiet > 10,
        "{changed} walls changed, {quiet} beside sleeping soil only"
    );
    // The sleeping half wakes and its stress changes: the buffer sees the flags that changed
    // since it read them, and every wall beside the woken soil computes its values again.
    for i in 0..p.len() {
        if p.kind[i] == Kind::Soil && p.asleep[i] {
            p.asleep[i] = false;
            p.state.sigma[i] *= 1.1;
        }
    }
    extrapolate(p, &mut kept);
    let woken = values(p);
    extrapolate(p, &mut WallBuffer::default());
    assert!(
        woken == values(p),
        "walls beside soil that woke kept their values"
    );
    // Walls whose values the waking changed: a buffer that kept its walls among sleepers would
    // have held them at their old values.
    let recomputed = again.iter().zip(&woken).filter(|(a, b)| a.0 != b.0).count();
    assert!(recomputed > 10, "{recomputed} walls computed again");
}

/// With `body_zone = 2`, the soil within three times the wheel's radius of its centre stays awake
/// however slowly it moves, while the rest of the bed, below a speed of 0.1 m/s that the wheel's
/// rim exceeds, falls asleep; without the zone, some of that ball sleeps. The zone wakes nothing
/// around it: the soil in the margin's width beyond it, far from the rim, sleeps (a zone that
/// woke its margin, as the zone's first version did, leaves all of it awake).
#[test]
fn the_soil_in_a_moving_bodys_zone_stays_awake() {
    let zone_run = |zone: f64| {
        let overrides: Vec<String> = [
            "simulation.spacing=0.008",
            "domain.max=[1.0, 0.2]",
            "blocks.0.max=[1.0, 0.08]",
            "sleep.enabled=true",
            "sleep.speed=0.1",
            "sleep.settle_time=0.005",
        ]
        .iter()
        .map(|s| s.to_string())
        .chain([format!("sleep.body_zone={zone}")])
        .collect();
        let scene = parse_scene(WHEEL, &overrides).unwrap();
        let mut world = WorldOf::<2>::from_scene(&scene).unwrap();
        world.advance(0.05).unwrap();
        let centre = world.body(0).unwrap().position;
        let p = &world.simulation().particles;
        let distance = |i: usize| {
            let x = &p.state.x[i];
            ((x[0] - centre[0]).powi(2) + (x[1] - centre[1]).powi(2)).sqrt()
        };
        let radius = (0..p.len())
            .filter(|&i| p.kind[i] == Kind::Rigid)
            .map(distance)
            .fold(0.0, f64::max);
        let support = 2.0 * world.simulation().physics.kernel.smoothing_length();
        let soil: Vec<usize> = (0..p.len()).filter(|&i| p.kind[i] == Kind::Soil).collect();
        let inside = soil.iter().filter(|&&i| distance(i) < 3.0 * radius);
        let asleep_inside = inside.clone().filter(|&&i| p.asleep[i]).count();
        let far = soil
            .iter()
            .filter(|&&i| distance(i) > 3.0 * radius + 3.0 * support);
        let awake_far = far.clone().filter(|&&i| !p.asleep[i]).count();
        let shell: Vec<usize> = soil
            .iter()
            .copied()
            .filter(|&i| {
                let d = distance(i) - 3.0 * radius;
                d > 0.5 * support && d < 2.0 * support
            })
            .collect();
        let asleep_shell = shell.iter().filter(|&&i| p.asleep[i]).count();
        (
            (asleep_inside, inside.count()),
            (awake_far, far.count()),
            (asleep_shell, shell.len()),
        )
    };
    let ((asleep_inside, inside), (awake_far, far), (asleep_shell, shell)) = zone_run(2.0);
    eprintln!(
        "zone: {asleep_inside} of {inside} inside asleep, {awake_far} of {far} far awake, \
         {asleep_shell} of {shell} in the margin's width beyond the zone asleep"
    );
    assert!(
        inside > 100 && far > 100 && shell > 50,
        "{inside} inside, {far} far, {shell} beyond"
    );
    assert!(
        asleep_shell * 2 > shell,
        "{asleep_shell} of {shell} just beyond the zone sleep: the zone wakes its margin"
    );
    assert_eq!(
        asleep_inside, 0,
        "{asleep_inside} of {inside} in the zone sleep"
    );
    assert!(
        awake_far * 20 < far,
        "{awake_far} of {far} beyond the zone and its margin are awake"
    );
    let ((asleep_inside, inside), _, _) = zone_run(0.0);
    eprintln!("no zone: {asleep_inside} of {inside} inside asleep");
    assert!(
        asleep_inside * 4 > inside,
        "without a zone only {asleep_inside} of {inside} sleep there: the test would not see it"
    );
}

/// Bad `[sleep]` settings are refused with the key that is wrong; a check window needs sleeping
/// on and bodies to compare.
#[test]
fn bad_sleep_settings_name_the_key() {
    const HYDROSTATIC: &str = include_str!("../../scenes/hydrostatic.toml");
    let on = "sleep.enabled=true";
    for (scene, sets, expected) in [
        (WHEEL, vec!["sleep.speed=0"], "sleep.speed"),
        (WHEEL, vec!["sleep.settle_time=-1"], "sleep.settle_time"),
        (WHEEL, vec!["sleep.margin=0"], "sleep.margin"),
        (WHEEL, vec!["sleep.wake_speed=0.0001"], "sleep.wake_speed"),
        (WHEEL, vec!["sleep.average=-0.01"], "sleep.average"),
        (WHEEL, vec!["sleep.body_zone=-1"], "sleep.body_zone"),
        (WHEEL, vec![on, "sleep.check=[0.2, 0.1]"], "sleep.check"),
        (WHEEL, vec![on, "sleep.check=[0.0, 9.0]"], "sleep.check"),
        (
            WHEEL,
            vec!["sleep.check=[0.1, 0.2]"],
            "sleep.enabled = true",
        ),
        (
            HYDROSTATIC,
            vec![on, "sleep.check=[0.1, 0.2]"],
            "no [[bodies]]",
        ),
    ] {
        let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
        let error = parse_scene(scene, &sets)
            .err()
            .expect("refused")
            .to_string();
        assert!(error.contains(expected), "{sets:?}: {error}");
    }
}

/// `[sleep] check` reruns its window without sleeping and reports, in `run.json`, how far each
/// body's force and position differ; the report also holds the awake share over time.
#[test]
fn the_check_window_reports_the_difference_in_run_json() {
    use tisphi::runner::{RunOptions, run_scene};
    let scene = parse_scene(
        WHEEL,
        &[
            "simulation.spacing=0.008".into(),
            "simulation.end_time=0.2".into(),
            "output.vtk=false".into(),
            "sleep.enabled=true".into(),
            "sleep.speed=0.001".into(),
            "sleep.check=[0.1, 0.2]".into(),
        ],
    )
    .unwrap();
    let out = std::env::temp_dir().join(format!("tisphi-sleep-check-{}", std::process::id()));
    run_scene(&scene, &RunOptions::new(out.clone())).unwrap();
    let report: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("run.json")).unwrap()).unwrap();
    std::fs::remove_dir_all(&out).ok();
    let sleep = &report["sleep"];
    let history = sleep["awake_share"].as_array().unwrap();
    assert!(history.len() > 10);
    assert!(sleep["mean_awake_share"].as_f64().unwrap() < 1.0);
    let check = &sleep["check"];
    assert_eq!(check["window"], serde_json::json!([0.1, 0.2]));
    assert!(check["samples"].as_u64().unwrap() > 10);
    let fy = &check["bodies"][0]["columns"]["fy"];
    let with = fy["mean_last_tenth"].as_f64().unwrap();
    let without = fy["mean_last_tenth_without_sleeping"].as_f64().unwrap();
    assert!(with > 10.0 && without > 10.0, "{fy}");
    // On this short bed the waves of the grousers reach the walls and the sleeping soil: the
    // sampled vertical force differs by about 2% of its peak at one sample, 0.4% in the mean.
    let history = fy["history_difference_percent_of_peak"].as_f64().unwrap();
    let mean = fy["mean_difference_percent"].as_f64().unwrap();
    assert!(history > 0.0 && history < 5.0 && mean.abs() < 1.0, "{fy}");
}
