//! Helpers of the command-line tests.
// Each test binary uses a part of these helpers.
#![allow(dead_code)]

/// The bundled scene `NAME` (`scenes/` of the repository).
pub fn scene_path(name: &str) -> String {
    format!("{}/../../scenes/{name}", env!("CARGO_MANIFEST_DIR"))
}

/// Runs `tisphi run scenes/SCENE --out OUT --quiet` with `--set KEY=VALUE` for each of `sets`
/// and the further arguments `extra`, and asserts that it succeeds.
pub fn run_binary(scene: &str, sets: &[String], extra: &[&str], out: &std::path::Path) {
    let mut cmd = std::process::Command::new(env!("CARGO_BIN_EXE_tisphi"));
    cmd.arg("run").arg(scene_path(scene));
    for set in sets {
        cmd.args(["--set", set]);
    }
    cmd.args(extra).arg("--out").arg(out).arg("--quiet");
    let o = cmd.output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}
