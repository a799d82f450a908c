//! A run stopped and resumed from its checkpoint ends in exactly the state of an uninterrupted
//! run, and keeps the frames and probe rows written before the stop.

use crate::common;

use std::path::Path;
use std::process::Command;

fn run(out: &Path, end_time: &str, resume: bool) {
    run_scene("column_collapse.toml", "0.01", &[], out, end_time, resume);
}

fn run_scene(scene: &str, spacing: &str, more: &[&str], out: &Path, end_time: &str, resume: bool) {
    let mut sets = vec![
        format!("simulation.spacing={spacing}"),
        format!("simulation.end_time={end_time}"),
        "output.interval=0.01".to_string(),
    ];
    sets.extend(more.iter().map(|s| s.to_string()));
    let extra: &[&str] = if resume { &["--resume"] } else { &[] };
    common::run_binary(scene, &sets, extra, out);
}

#[test]
fn resumed_run_matches_an_uninterrupted_one() {
    let base = std::env::temp_dir().join(format!("tisphi-ckpt-{}", std::process::id()));
    let straight = base.join("straight");
    let split = base.join("split");
    run(&straight, "0.03", false);
    run(&split, "0.015", false);
    let first_frame = split.join("particles_00000.vtu");
    let written = std::fs::metadata(&first_frame).unwrap().modified().unwrap();
    std::thread::sleep(std::time::Duration::from_millis(20));
    run(&split, "0.03", true);
    // The resumed run continued: it did not rewrite the frames of the first part.
    let after = std::fs::metadata(&first_frame).unwrap().modified().unwrap();
    assert_eq!(
        written, after,
        "the first frame was rewritten: the run restarted"
    );
    let a = std::fs::read_to_string(straight.join("final.csv")).unwrap();
    let b = std::fs::read_to_string(split.join("final.csv")).unwrap();
    assert!(a.lines().count() > 100);
    assert_eq!(a, b, "resumed state differs from the uninterrupted run");
    let probes = std::fs::read_to_string(split.join("probes.csv")).unwrap();
    let times: Vec<f64> = probes
        .lines()
        .skip(1)
        .map(|l| l.split(',').next().unwrap().parse().unwrap())
        .collect();
    assert!(
        times.windows(2).all(|w| w[1] > w[0]),
        "probe rows out of order"
    );
    assert!(times[0] == 0.0 && *times.last().unwrap() >= 0.03 - 1e-9);
    let pvd = std::fs::read_to_string(split.join("particles.pvd")).unwrap();
    assert!(pvd.matches("<DataSet").count() >= 4, "{pvd}");
    // A missing checkpoint is a clear error, not a panic.
    let o = Command::new(env!("CARGO_BIN_EXE_tisphi"))
        .args([
            "run",
            concat!(
                env!("CARGO_MANIFEST_DIR"),
                "/../../scenes/column_collapse.toml"
            ),
            "--out",
            base.join("nothing-here").to_str().unwrap(),
            "--resume",
            "--quiet",
        ])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(err.contains("cannot resume"), "{err}");
    std::fs::remove_dir_all(&base).ok();
}

/// Runs `scene` straight to `end` and, in a second folder, to `stop` (a probe time of the whole
/// run, where both land) and then resumed to `end`;
/// each of `files` must have more than `min_lines` lines and be identical in both folders.
/// Returns the uninterrupted run's `run.json`.
fn assert_resumed_run_matches(
    (scene, spacing, more): (&str, &str, &[&str]),
    stop: &str,
    end: &str,
    files: &[&str],
    min_lines: usize,
) -> String {
    let base = std::env::temp_dir().join(format!(
        "tisphi-ckpt-{}-{}",
        scene.trim_end_matches(".toml"),
        std::process::id()
    ));
    let (straight, split) = (base.join("straight"), base.join("split"));
    run_scene(scene, spacing, more, &straight, end, false);
    run_scene(scene, spacing, more, &split, stop, false);
    run_scene(scene, spacing, more, &split, end, true);
    for file in files {
        let a = std::fs::read_to_string(straight.join(file)).unwrap();
        let b = std::fs::read_to_string(split.join(file)).unwrap();
        assert!(a.lines().count() > min_lines, "{file}");
        assert_eq!(
            a, b,
            "{scene}: {file} of the resumed run differs from the uninterrupted one"
        );
    }
    let report = std::fs::read_to_string(straight.join("run.json")).unwrap();
    std::fs::remove_dir_all(&base).ok();
    report
}

#[test]
fn resumed_verlet_water_run_matches_an_uninterrupted_one() {
    // The Verlet scheme remembers the previous step; the checkpoint keeps that memory. A run
    // lands on its end time as on its probe times, so the first part ends on a probe time of the
    // whole run (every 0.002 s), where the uninterrupted run also lands.
    let _ = assert_resumed_run_matches(
        ("dambreak_ko.toml", "0.0146", &[]),
        "0.016",
        "0.03",
        &["final.csv"],
        100,
    );
}

#[test]
fn resumed_run_with_a_free_body_matches_an_uninterrupted_one() {
    // The body's pose, velocities and last force are in the checkpoint; its history resumes.
    let _ = assert_resumed_run_matches(
        ("cylinder_drop.toml", "0.005", &[]),
        "0.1",
        "0.12",
        &["final.csv", "bodies.csv"],
        50,
    );
}

#[test]
fn resumed_run_with_sleeping_soil_matches_an_uninterrupted_one() {
    // Which particles sleep, and how long the others have been at rest, are in the checkpoint.
    // The averaged velocities too (`sleep.average`).
    let sleep = [
        "sleep.enabled=true",
        "sleep.speed=0.001",
        "sleep.settle_time=0.01",
        "sleep.average=0.002",
        "sleep.wake_speed=0.003",
    ];
    let report = assert_resumed_run_matches(
        ("wheel.toml", "0.008", &sleep),
        "0.05",
        "0.08",
        &["final.csv", "bodies.csv", "probes.csv"],
        30,
    );
    let report: serde_json::Value = serde_json::from_str(&report).unwrap();
    let awake = report["sleep"]["mean_awake_share"].as_f64().unwrap();
    assert!(awake < 0.9, "too little slept to test the resume: {awake}");
}
