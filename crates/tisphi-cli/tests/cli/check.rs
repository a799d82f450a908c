//! `tisphi check` on every bundled scene prints its estimate (particles as built, the memory
//! estimate of the footprint within reach of the count), `tisphi scenes` lists them all, and
//! `tisphi new` writes a copy that checks, with its mesh, and refuses to overwrite it.

use std::process::Command;

fn tisphi(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_tisphi"))
        .args(args)
        .output()
        .unwrap()
}

fn stdout(o: &std::process::Output) -> String {
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    String::from_utf8_lossy(&o.stdout).into_owned()
}

#[test]
fn every_bundled_scene_checks_with_an_estimate() {
    let dir = format!("{}/../../scenes", env!("CARGO_MANIFEST_DIR"));
    let mut scenes: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    scenes.sort();
    let listed = stdout(&tisphi(&["scenes"]));
    assert_eq!(listed.lines().count(), scenes.len(), "{listed}");
    for scene in &scenes {
        let path = scene.to_str().unwrap();
        let name = scene.file_stem().unwrap().to_str().unwrap();
        assert!(
            listed.lines().any(|l| l.starts_with(&format!("{name} "))),
            "{name} not listed"
        );
        let report = stdout(&tisphi(&["check", path, "--calibration", "0"]));
        for needle in [
            "valid",
            "particles: ",
            "smoothing length h = ",
            "wave speed ",
            "first time step ",
            "steps at the first time step",
            "memory: ",
            "expected wall time",
        ] {
            assert!(
                report.contains(needle),
                "{name}: no `{needle}` in\n{report}"
            );
        }
        // The footprint's estimate (blocks counted whole) bounds the particles built, closely.
        let scene = tisphi::scenes::load_scene(scene, &[]).unwrap();
        let estimate = tisphi::scenes::footprint::estimate(&scene).particles as f64;
        let built: f64 = report
            .lines()
            .find_map(|l| l.trim().strip_prefix("particles: "))
            .and_then(|l| l.split(' ').next()?.parse().ok())
            .unwrap();
        assert!(
            estimate >= 0.95 * built && estimate <= 1.5 * built,
            "{name}: footprint {estimate} particles against {built} built"
        );
    }
}

#[test]
fn new_writes_a_copy_with_its_mesh_and_keeps_existing_files() {
    let dir = std::env::temp_dir().join(format!("tisphi-new-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let target = dir.join("my_foot");
    let t = target.to_str().unwrap();
    let written = stdout(&tisphi(&["new", t, "--from", "mesh_foot"]));
    assert_eq!(written.lines().count(), 2, "{written}");
    assert!(dir.join("meshes/foot.obj").exists());
    let copy = dir.join("my_foot.toml");
    assert_eq!(
        std::fs::read_to_string(&copy).unwrap(),
        include_str!("../../../../scenes/mesh_foot.toml")
    );
    stdout(&tisphi(&[
        "check",
        copy.to_str().unwrap(),
        "--calibration",
        "0",
    ]));
    let again = tisphi(&["new", t, "--from", "mesh_foot"]);
    assert_eq!(again.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&again.stderr).contains("exists"));
    let unknown = tisphi(&["new", t, "--from", "no_such_scene"]);
    assert_eq!(unknown.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&unknown.stderr).contains("no bundled scene `no_such_scene`"));
    std::fs::remove_dir_all(&dir).ok();
}
