//! Malformed scenes are rejected with a message naming the key, and the binary exits with 2.

use std::process::Command;
use tisphi::boundaries::{Side, WallCondition};
use tisphi::scenes::{load_scene, parse_scene};

const HYDROSTATIC: &str = include_str!("../../../../scenes/hydrostatic.toml");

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
        "column_collapse_slab.toml",
        "hydrostatic_water.toml",
        "dambreak.toml",
        "dambreak_ko.toml",
        "dambreak_3d.toml",
        "dambreak_lobovsky.toml",
        "plate_drag.toml",
        "plate_vertical.toml",
        "cylinder_drop.toml",
        "rft_plate.toml",
        "rft_plate_3d.toml",
        "wheel.toml",
        "wheel_3d.toml",
        "mesh_foot.toml",
    ] {
        let path = format!("{}/../../scenes/{f}", env!("CARGO_MANIFEST_DIR"));
        load_scene(std::path::Path::new(&path), &[]).unwrap_or_else(|e| panic!("{f}: {e}"));
    }
}

const PLATE_DRAG: &str = include_str!("../../../../scenes/plate_drag.toml");

#[test]
fn malformed_bodies_are_named() {
    let e = error_of(PLATE_DRAG, &["bodies.0.max.0=0.03"]);
    assert_eq!(
        e,
        "key `bodies[0].max`: must exceed the body's min in every component"
    );
    let e = error_of(PLATE_DRAG, &["bodies.0.max.1=0.5"]);
    assert!(e.starts_with("key `bodies[0]`: body `plate`"), "{e}");
    assert!(e.contains("lies outside the domain"), "{e}");
    let e = error_of(PLATE_DRAG, &["bodies.0.max.0=0.0404"]);
    assert!(e.contains("holds no particle at spacing"), "{e}");
    let e = error_of(PLATE_DRAG, &["bodies.0.density=-1"]);
    assert_eq!(e, "key `bodies[0].density`: must be positive (got -1)");
    let e = error_of(PLATE_DRAG, &["bodies.0.shape=ball"]);
    assert_eq!(e, "key `bodies[0].centre`: required for this shape");
    let e = error_of(PLATE_DRAG, &["bodies.0.shape=mesh"]);
    assert_eq!(
        e,
        "key `bodies[0].shape`: a mesh is a 3D shape (use a polygon in 2D)"
    );
    let text = PLATE_DRAG.replace(
        "motion = \"prescribed\"",
        "motion = \"prescribed\"\nfree = [\"z\"]",
    );
    let e = error_of(&text, &[]);
    assert_eq!(
        e,
        "key `bodies[0].free`: unknown degree of freedom `z` (in 2D: x, y, rz)"
    );
    let text = PLATE_DRAG.replace(
        "motion = \"prescribed\"",
        "motion = \"table\"\ntable = \"/nonexistent/path.csv\"",
    );
    let e = error_of(&text, &[]);
    assert!(
        e.starts_with("key `bodies[0].table`: cannot read /nonexistent/path.csv"),
        "{e}"
    );
}

#[test]
fn an_open_mesh_is_rejected_with_a_clear_message() {
    let dir = std::env::temp_dir().join(format!("tisphi-open-mesh-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    // A tetrahedron with one face missing.
    std::fs::write(
        dir.join("open.obj"),
        "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 2 3 4\n",
    )
    .unwrap();
    let scene = include_str!("../../../../scenes/mesh_foot.toml")
        .replace("meshes/foot.obj", "open.obj")
        .replace("scale = 1.0\n", "");
    let path = dir.join("scene.toml");
    std::fs::write(&path, scene).unwrap();
    let e = load_scene(&path, &[]).unwrap_err().to_string();
    assert!(e.starts_with("key `bodies[0].file`: "), "{e}");
    assert!(
        e.contains("open.obj: the mesh is not closed: the edge between vertices"),
        "{e}"
    );
    let o = Command::new(env!("CARGO_BIN_EXE_tisphi"))
        .args(["run", path.to_str().unwrap(), "--quiet"])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("the mesh is not closed"));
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
    let e = error_of(HYDROSTATIC, &["walls.extrapolation=quadratic"]);
    assert!(
        e.starts_with("key `walls.extrapolation`: unknown variant `quadratic`, expected `body_force` or `linear`"),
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
            concat!(env!("CARGO_MANIFEST_DIR"), "/../../scenes/hydrostatic.toml"),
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
fn a_particle_leaving_the_grid_stops_the_run_with_status_3_and_keeps_its_output() {
    let dir = std::env::temp_dir().join(format!("tisphi-nan-{}", std::process::id()));
    // Soil thrown upwards at 1e6 m/s crosses the grid's margin beyond the open top within one
    // step, which only a numerical failure does.
    let out = Command::new(env!("CARGO_BIN_EXE_tisphi"))
        .args([
            "run",
            concat!(env!("CARGO_MANIFEST_DIR"), "/../../scenes/hydrostatic.toml"),
            "--set",
            "simulation.spacing=0.01",
            "--set",
            "blocks.0.velocity=[0.0, 1e6]",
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
fn sand_thrown_out_through_the_open_top_is_removed_and_the_run_goes_on() {
    let dir = std::env::temp_dir().join(format!("tisphi-escape-{}", std::process::id()));
    // At 3 m/s upwards the whole bed leaves the open-topped box (0.02 m of headroom) in 0.05 s.
    let out = Command::new(env!("CARGO_BIN_EXE_tisphi"))
        .args([
            "run",
            concat!(env!("CARGO_MANIFEST_DIR"), "/../../scenes/hydrostatic.toml"),
            "--set",
            "simulation.spacing=0.01",
            "--set",
            "blocks.0.velocity=[0.0, 3.0]",
            "--set",
            "simulation.end_time=0.06",
            "--out",
            dir.to_str().unwrap(),
            "--quiet",
        ])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    let summary = String::from_utf8_lossy(&out.stdout);
    assert_eq!(out.status.code(), Some(0), "{err}");
    assert!(
        err.contains("left the domain through a face without a wall"),
        "{err}"
    );
    assert!(summary.contains("200 left the domain"), "{summary}");
    let report = std::fs::read_to_string(dir.join("run.json")).unwrap();
    assert!(report.contains("\"escaped_particles\": 200"), "{report}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn bad_water_parameters_are_named() {
    let water = include_str!("../../../../scenes/dambreak.toml");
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

#[test]
fn malformed_soil_density_runout_and_sensor_settings_are_named() {
    let set = |v: &str| format!("stabilisation.soil_density={v}");
    let e = error_of(PLATE_DRAG, &[&set(r#"{method="shepard"}"#)]);
    assert_eq!(
        e,
        "key `stabilisation.soil_density.every`: `shepard` needs the period of its re-initialisation in steps"
    );
    let e = error_of(PLATE_DRAG, &[&set(r#"{method="shepard",every=0}"#)]);
    assert_eq!(
        e,
        "key `stabilisation.soil_density.every`: must be at least 1"
    );
    let e = error_of(PLATE_DRAG, &[&set(r#"{method="continuity",every=5}"#)]);
    assert_eq!(
        e,
        r#"key `stabilisation.soil_density.every`: is a setting of `method = "shepard"` only"#
    );
    let e = error_of(PLATE_DRAG, &[&set(r#"{method="elastic"}"#)]);
    assert!(
        e.starts_with("key `stabilisation.soil_density.method`: unknown variant `elastic`"),
        "{e}"
    );
    let column = include_str!("../../../../scenes/column_collapse.toml");
    let e = error_of(column, &["probes.2.thickness=-0.01"]);
    assert_eq!(e, "key `probes[2].thickness`: must be positive (got -0.01)");
    let sensors = include_str!("../../../../scenes/dambreak_lobovsky.toml");
    let e = error_of(sensors, &["probes.0.normal=[0.0, 0.0]"]);
    assert_eq!(
        e,
        "key `probes[0].normal`: must not be zero: it is the direction the sensor faces"
    );
    let e = error_of(sensors, &["probes.1.diameter=0.0"]);
    assert_eq!(e, "key `probes[1].diameter`: must be positive (got 0)");
    let e = error_of(sensors, &["probes.2.at=[1.61, 0.03, 0.0]"]);
    assert_eq!(
        e,
        "key `probes[2].at`: expected 2 components for a 2D scene, got 3"
    );
}

#[test]
fn an_unknown_precision_is_named() {
    let e = error_of(
        include_str!("../../../../scenes/column_collapse.toml"),
        &["simulation.precision=f16"],
    );
    assert!(
        e.contains("simulation.precision") && e.contains("f32"),
        "{e}"
    );
}

#[test]
fn a_face_condition_needs_a_wall_and_a_known_condition() {
    let with = |faces: &str| {
        HYDROSTATIC.replace(
            "condition = \"free_slip\"\n",
            &format!("condition = \"free_slip\"\n\n[walls.faces]\n{faces}\n"),
        )
    };
    let e = error_of(&with("top = \"no_slip\""), &[]);
    assert_eq!(
        e,
        "key `walls.faces.top`: `top` is not a wall: add it to walls.sides or remove its condition"
    );
    let e = error_of(&with("bottom = \"sticky\""), &[]);
    assert!(e.starts_with("key `walls.faces"), "{e}");
    assert!(e.contains("sticky"), "{e}");
    let scene = parse_scene(&with("bottom = \"no_slip\""), &[]).unwrap();
    let c = scene.walls.conditions();
    assert_eq!(c.of(Side::Bottom), WallCondition::NoSlip);
    assert_eq!(c.of(Side::Left), WallCondition::FreeSlip);
}
