//! The Python package's tests (`crates/tisphi-python/tests`, pytest), run by `cargo test` with
//! the Python named by `TISPHI_PYTHON`, in which the package is installed (`.ci/run` builds it
//! in a virtual environment). They compare the package with `tisphi run` of this build
//! (`TISPHI_BIN`). Without `TISPHI_PYTHON` when it was built (the cfg `tisphi_python` of
//! `build.rs`) `cargo test` reports the test as ignored; `TISPHI_REQUIRE_PYTHON=1` (set by
//! `.ci/run`) makes it run, and fail without a Python.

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
    let out = std::process::Command::new(&python)
        .args(["-m", "pytest", tests, "-q", "--durations=12"])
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
