//! The settling stage (`[settling]`) and the start from a saved state (`simulation.start_from`):
//! a slope with a ball above it settles, restarts at t = 0 at rest with the ball where it was
//! built; the state it saved starts a second scene bit for bit; a state that does not fit the
//! scene, and settling together with a saved start, are refused.

use std::collections::HashMap;
use std::path::PathBuf;
use tisphi::runner::{RunOptions, run_scene};
use tisphi::scenes::initial_state::{Start, prepare};
use tisphi::scenes::load::parse_scene_in;
use tisphi::scenes::{Scene, build};

/// A 2D sand slope at 15 degrees (friction angle 21.9) on a rough base, rollers at its sides,
/// geostatic from the local depth, with a ball resting 1 cm above its crest.
const SLOPE: &str = r#"
[simulation]
dimension = 2
spacing = 0.01
end_time = 0.02
cfl = 0.2

[domain]
min = [0.0, 0.0]
max = [0.5, 0.3]

[walls]
sides = ["left", "right", "bottom"]
condition = "no_slip"
faces = { left = "free_slip", right = "free_slip" }

[materials.sand]
model = "drucker_prager"
density = 2040.0
youngs_modulus = 5.84e6
poisson_ratio = 0.3
friction_angle = 21.9

[[blocks]]
material = "sand"
min = [0.0, 0.0]
max = [0.5, 0.3]
initial_stress = "geostatic"
surface = { kind = "profile", points = [[0.0, 0.15], [0.1, 0.15], [0.473, 0.05], [0.5, 0.05]] }

[[bodies]]
name = "ball"
shape = "ball"
centre = [0.05, 0.19]
radius = 0.03
density = 2000.0
motion = "free"

[stabilisation.artificial_viscosity]
enabled = true
alpha = 0.1
beta = 0.1

[settling]
enabled = true
"#;

fn folder(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("tisphi-settling-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn scene(text: &str, set: &[&str]) -> Result<Scene, tisphi::scenes::SceneError> {
    let set: Vec<String> = set.iter().map(|s| s.to_string()).collect();
    parse_scene_in(text, &set, Some(&folder("scenes")))
}

/// Each material particle's position, velocity, density and stress, by identity.
fn material(sim: &tisphi::simulation::Simulation<2>) -> HashMap<u32, Vec<f64>> {
    let p = &sim.particles;
    (0..p.len())
        .filter(|&i| p.kind[i].is_material())
        .map(|i| {
            let s = &p.state;
            let mut row: Vec<f64> = s.x[i].iter().chain(s.v[i].iter()).copied().collect();
            row.push(s.rho[i]);
            row.extend(s.sigma[i].iter());
            row.extend([s.eps_eq[i], s.eps_p[i]]);
            (p.id[i], row)
        })
        .collect()
}

#[test]
fn a_slope_settles_and_restarts_at_rest_with_the_ball_where_it_was_built() {
    let s = scene(SLOPE, &[]).unwrap();
    let mut sim = build::<2>(&s).simulation;
    let built = material(&sim);
    let ball = sim.bodies[0].state;
    let (gravity, rates) = (sim.physics.gravity, sim.damping_rates().to_vec());
    let Start::Settled(report) = prepare(&s, &mut sim).unwrap() else {
        panic!("the scene settles")
    };
    assert!(report.settled, "{report:?}");
    assert!(report.residual < 2e-8 && report.steps > 100, "{report:?}");
    assert!(report.largest_displacement > 0.0 && report.largest_displacement < 0.01);
    assert_eq!((sim.time, sim.steps), (0.0, 0));
    assert_eq!(
        (sim.physics.gravity, sim.damping_rates()),
        (gravity, &rates[..])
    );
    assert_eq!(
        sim.bodies[0].state, ball,
        "the ball is held and restarts as built"
    );
    let settled = material(&sim);
    assert_eq!(settled.len(), built.len());
    let mut moved: f64 = 0.0;
    for (id, row) in &settled {
        assert!(row[2..4].iter().all(|v| *v == 0.0), "at rest");
        assert_eq!(&row[14..16], &[0.0, 0.0], "strains from the settled state");
        moved = moved.max((row[0] - built[id][0]).hypot(row[1] - built[id][1]));
    }
    assert_eq!(moved, report.largest_displacement);
    // The ball, free again, falls onto the settled ground.
    while sim.time < 0.02 {
        sim.step().unwrap();
    }
    assert!(sim.bodies[0].state.velocity[1] < -0.1);
}

#[test]
fn a_saved_settled_state_starts_another_run_bit_for_bit() {
    let out = folder("saved");
    let s = scene(SLOPE, &["simulation.end_time=0.001"]).unwrap();
    run_scene(&s, &RunOptions::new(out.clone())).unwrap();
    let report: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("run.json")).unwrap()).unwrap();
    assert_eq!(report["start"]["settling"]["settled"], true);
    let mut settled = build::<2>(&s).simulation;
    prepare(&s, &mut settled).unwrap();

    let saved = out.join("settled.bin").display().to_string();
    let from = SLOPE.replace("[settling]\nenabled = true", "");
    let s = scene(&from, &[&format!("simulation.start_from={saved}")]).unwrap();
    let mut sim = build::<2>(&s).simulation;
    assert_eq!(prepare(&s, &mut sim).unwrap(), Start::From(saved.clone()));
    assert_eq!(material(&sim), material(&settled));
    assert_eq!(sim.time, 0.0);

    // A state of another scene does not fit.
    let coarse = scene(
        &from,
        &[
            &format!("simulation.start_from={saved}"),
            "simulation.spacing=0.02",
        ],
    )
    .unwrap();
    let mut sim = build::<2>(&coarse).simulation;
    let e = prepare(&coarse, &mut sim).unwrap_err().to_string();
    assert!(
        e.contains("simulation.start_from") && e.contains("does not fit the scene"),
        "{e}"
    );
    let missing = scene(&from, &["simulation.start_from=nowhere.bin"]).unwrap();
    let mut sim = build::<2>(&missing).simulation;
    let e = prepare(&missing, &mut sim).unwrap_err().to_string();
    assert!(e.contains("nowhere.bin"), "{e}");
}

#[test]
fn bad_settling_settings_are_refused_by_name() {
    for (set, key, words) in [
        (
            vec!["simulation.start_from=settled.bin"],
            "settling.enabled",
            "does not settle again",
        ),
        (
            vec!["settling.max_time=0.05"],
            "settling.max_time",
            "must exceed the ramp",
        ),
        (
            vec!["settling.damping=-1"],
            "settling.damping",
            "non-negative",
        ),
        (
            vec!["settling.kinetic_fraction=0"],
            "settling.kinetic_fraction",
            "positive",
        ),
    ] {
        let e = scene(SLOPE, &set).unwrap_err();
        assert_eq!(e.key, key);
        assert!(e.message.contains(words), "{e}");
    }
}
