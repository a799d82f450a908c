//! Malformed scenes are rejected with a message naming the key, and the binary exits with 2.

use std::process::Command;
use tisphi::scenes::parse_scene;

const HYDROSTATIC: &str = include_str!("../scenes/hydrostatic.toml");

fn error_of(text: &str, overrides: &[&str]) -> String {
    let o: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
    match parse_scene(text, &o) {
        Ok(_) => panic!("scene with {overrides:?} was accepted"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn bundled_scenes_are_valid() {
    for f in [
        "hydrostatic.toml",
        "hydrostatic_3d.toml",
        "column_collapse.toml",
        "column_collapse_3d.toml",
        "hydrostatic_water.toml",
        "dambreak.toml",
        "dambreak_ko.toml",
        "dambreak_3d.toml",
    ] {
        let text =
            std::fs::read_to_string(format!("{}/scenes/{f}", env!("CARGO_MANIFEST_DIR"))).unwrap();
        parse_scene(&text, &[]).unwrap_or_else(|e| panic!("{f}: {e}"));
    }
}

#[test]
fn unknown_key_is_named() {
    let text = HYDROSTATIC.replace("spacing = 0.002", "spacing = 0.002\nspacng = 1");
    let e = error_of(&text, &[]);
    assert!(e.starts_with("key `simulation.spacng`: unknown key"), "{e}");
}

#[test]
fn wrong_type_is_named() {
    let e = error_of(HYDROSTATIC, &["simulation.end_time=\"long\""]);
    assert!(e.starts_with("key `simulation.end_time`:"), "{e}");
    assert!(e.contains("invalid type"), "{e}");
}

#[test]
fn negative_or_zero_spacing_is_rejected() {
    let e = error_of(HYDROSTATIC, &["simulation.spacing=-0.002"]);
    assert_eq!(e, "key `simulation.spacing`: must be positive (got -0.002)");
    let e = error_of(HYDROSTATIC, &["simulation.spacing=0"]);
    assert_eq!(e, "key `simulation.spacing`: must be positive (got 0)");
}

#[test]
fn block_outside_the_domain_is_rejected() {
    let e = error_of(HYDROSTATIC, &["blocks.0.max.1=0.5"]);
    assert!(e.starts_with("key `blocks[0]`: block"), "{e}");
    assert!(e.contains("lies outside the domain"), "{e}");
}

#[test]
fn missing_material_is_rejected() {
    let e = error_of(HYDROSTATIC, &["blocks.0.material=clay"]);
    assert_eq!(
        e,
        "key `blocks[0].material`: no material named `clay` (defined: sand)"
    );
}

#[test]
fn missing_required_key_and_bad_values() {
    let text = HYDROSTATIC.replace("end_time = 2.0\n", "");
    assert_eq!(
        error_of(&text, &[]),
        "key `simulation.end_time`: missing required key"
    );
    let e = error_of(HYDROSTATIC, &["simulation.dimension=4"]);
    assert_eq!(e, "key `simulation.dimension`: must be 2 or 3 (got 4)");
    let e = error_of(HYDROSTATIC, &["materials.sand.poisson_ratio=0.5"]);
    assert!(
        e.starts_with("key `materials.sand.poisson_ratio`: must lie in [0, 0.5)"),
        "{e}"
    );
    let e = error_of(HYDROSTATIC, &["simulation.integrator=euler"]);
    assert!(
        e.starts_with("key `simulation.integrator`: unknown variant `euler`"),
        "{e}"
    );
    let e = error_of(HYDROSTATIC, &["simulation.neighbour_skin=-0.1"]);
    assert_eq!(
        e,
        "key `simulation.neighbour_skin`: must lie in [0, 1] (got -0.1)"
    );
    let e = error_of(HYDROSTATIC, &["domain.min=[0.0]"]);
    assert!(
        e.starts_with("key `domain.min`: expected 2 components"),
        "{e}"
    );
    let e = error_of("this is = = not toml", &[]);
    assert!(e.starts_with("malformed TOML"), "{e}");
    let e = error_of(HYDROSTATIC, &["simulation.spacing"]);
    assert!(e.contains("KEY=VALUE"), "{e}");
}

#[test]
fn integrator_and_kernel_default_to_the_papers_choice() {
    let text = HYDROSTATIC
        .replace("integrator = \"leap_frog\"\n", "")
        .replace("kernel = \"wendland_c2\"\n", "");
    assert!(!text.contains("integrator ="));
    let s = parse_scene(&text, &[]).unwrap();
    assert_eq!(
        s.simulation.integrator,
        tisphi::integrators::IntegratorKind::LeapFrog
    );
    assert_eq!(s.simulation.kernel, tisphi::kernel::KernelKind::WendlandC2);
}

#[test]
fn overrides_change_the_scene() {
    let s = parse_scene(
        HYDROSTATIC,
        &[
            "simulation.spacing=0.004".into(),
            "simulation.end_time=0.3".into(),
            "simulation.integrator=rk4".into(),
            "stabilisation.xsph.enabled=true".into(),
        ],
    )
    .unwrap();
    assert_eq!(s.simulation.spacing, 0.004);
    assert_eq!(s.simulation.end_time, 0.3);
    assert_eq!(
        s.simulation.integrator,
        tisphi::integrators::IntegratorKind::Rk4
    );
    assert!(s.stabilisation.xsph.enabled);
}

#[test]
fn the_binary_exits_with_status_2_naming_the_key() {
    let out = Command::new(env!("CARGO_BIN_EXE_tisphi"))
        .args([
            "run",
            concat!(env!("CARGO_MANIFEST_DIR"), "/scenes/hydrostatic.toml"),
            "--set",
            "simulation.spacing=-1",
            "--quiet",
        ])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("key `simulation.spacing`: must be positive"),
        "{err}"
    );
    assert!(!err.contains("panicked"), "{err}");
}

#[test]
fn a_particle_leaving_the_domain_stops_the_run_with_status_3_and_keeps_its_output() {
    let dir = std::env::temp_dir().join(format!("tisphi-nan-{}", std::process::id()));
    // Soil thrown upwards at 50 m/s leaves the open-topped box within a few milliseconds.
    let out = Command::new(env!("CARGO_BIN_EXE_tisphi"))
        .args([
            "run",
            concat!(env!("CARGO_MANIFEST_DIR"), "/scenes/hydrostatic.toml"),
            "--set",
            "simulation.spacing=0.01",
            "--set",
            "blocks.0.velocity=[0.0, 50.0]",
            "--set",
            "output.interval=0.001",
            "--out",
            dir.to_str().unwrap(),
            "--quiet",
        ])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(3), "{err}");
    assert!(err.contains("simulation stopped at t ="), "{err}");
    assert!(err.contains("left the domain at position"), "{err}");
    assert!(!err.contains("panicked"), "{err}");
    assert!(dir.join("particles_00000.vtu").exists());
    assert!(dir.join("run.json").exists());
    let report = std::fs::read_to_string(dir.join("run.json")).unwrap();
    assert!(report.contains("failed"), "{report}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn bad_water_parameters_are_named() {
    let water = include_str!("../scenes/dambreak.toml");
    let e = error_of(water, &["materials.water.sound_speed=0"]);
    assert!(
        e.starts_with("key `materials.water.sound_speed`: must be positive"),
        "{e}"
    );
    let e = error_of(water, &["materials.water.viscosity=-1e-6"]);
    assert!(
        e.starts_with("key `materials.water.viscosity`: must be non-negative"),
        "{e}"
    );
    let e = error_of(water, &["materials.water.exponent=0.5"]);
    assert!(e.starts_with("key `materials.water.exponent`"), "{e}");
    let e = error_of(water, &["blocks.0.initial_stress=geostatic"]);
    assert!(
        e.starts_with("key `blocks[0].initial_stress`: a water block takes"),
        "{e}"
    );
    let e = error_of(water, &["stabilisation.density_diffusion.delta=2"]);
    assert!(
        e.starts_with("key `stabilisation.density_diffusion.delta`"),
        "{e}"
    );
    let e = error_of(water, &["simulation.time_step=\"sometimes\""]);
    assert!(e.contains("simulation.time_step"), "{e}");
}
