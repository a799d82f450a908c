//! A run gives the same results to the last bit on one thread and on two: every pass writes
//! only its own particle's outputs, and the sums over particles (the energy probes) add fixed
//! blocks in a fixed order.

use crate::common;

use std::path::Path;

fn run(scene: &str, spacing: &str, end_time: &str, threads: &str, out: &Path) {
    let sets = [
        format!("simulation.spacing={spacing}"),
        format!("simulation.end_time={end_time}"),
        "output.vtk=false".to_string(),
    ];
    common::run_binary(scene, &sets, &["--threads", threads], out);
}

fn same_on_one_and_two_threads(scene: &str, spacing: &str, end_time: &str) {
    let base = std::env::temp_dir().join(format!(
        "tisphi-threads-{}-{}",
        scene.trim_end_matches(".toml"),
        std::process::id()
    ));
    let (one, two) = (base.join("one"), base.join("two"));
    run(scene, spacing, end_time, "1", &one);
    run(scene, spacing, end_time, "2", &two);
    for file in ["final.csv", "probes.csv"] {
        let a = std::fs::read_to_string(one.join(file)).unwrap();
        let b = std::fs::read_to_string(two.join(file)).unwrap();
        assert!(a.lines().count() > 10, "{file}: {a}");
        assert_eq!(a, b, "{scene}: {file} differs between one and two threads");
    }
    std::fs::remove_dir_all(&base).ok();
}

#[test]
fn water_run_is_the_same_on_one_and_two_threads() {
    same_on_one_and_two_threads("dambreak_ko.toml", "0.0146", "0.03");
}

#[test]
fn soil_run_is_the_same_on_one_and_two_threads() {
    same_on_one_and_two_threads("column_collapse.toml", "0.01", "0.05");
}
