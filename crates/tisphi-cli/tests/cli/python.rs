//! The Python package's tests (`crates/tisphi-python/tests`, pytest), run by `cargo test` with
//! the Python named by `TISPHI_PYTHON`, in which the package is installed (`.ci/run` builds it
//! in a virtual environment). They compare the package with `tisphi run` of this build
//! (`TISPHI_BIN`). Without `TISPHI_PYTHON` when it was built (the cfg `tisphi_python` of
//! `build.rs`) `cargo test` reports the test as ignored; `TISPHI_REQUIRE_PYTHON=1` (set by
//! `.ci/run`) makes it run, and fail without a Python. Where that Python has pytest-xdist
//! (`.ci/run` installs it), the tests are spread over one process per core: alone they keep
//! about one core busy (the suite took 404 s of CPU in 321 s, 2026-12-22).

#[test]
#[cfg_attr(
    not(tisphi_python),
    ignore = "set TISPHI_PYTHON to a Python with the package installed (see build.rs)"
)]
fn python_package_tests_pass() {
    let Ok(python) = std::env::var("TISPHI_PYTHON") else {
        panic!(
            "TISPHI_PYTHON does not name a Python with the package installed \
             (pip install ./crates/tisphi-python)"
        );
    };
    let tests = concat!(env!("CARGO_MANIFEST_DIR"), "/../tisphi-python/tests");
    let mut args: Vec<String> = ["-m", "pytest", tests, "-q", "--durations=12"]
        .map(String::from)
        .into();
    args.extend(workers(&python));
    let out = std::process::Command::new(&python)
        .args(&args)
        .env("TISPHI_BIN", env!("CARGO_BIN_EXE_tisphi"))
        .output()
        .unwrap_or_else(|e| panic!("cannot run {python}: {e}"));
    let text = format!(
        "{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    eprintln!("{text}");
    assert!(out.status.success(), "the Python tests failed:\n{text}");
}

/// pytest-xdist's options for one worker process per core (at most four), or none where the
/// Python lacks pytest-xdist or the machine has one core.
fn workers(python: &str) -> Vec<String> {
    let has_xdist = std::process::Command::new(python)
        .args(["-c", "import xdist"])
        .output()
        .is_ok_and(|o| o.status.success());
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get().min(4));
    if has_xdist && cores > 1 {
        vec![
            "-n".into(),
            cores.to_string(),
            "--dist".into(),
            "worksteal".into(),
        ]
    } else {
        Vec::new()
    }
}
