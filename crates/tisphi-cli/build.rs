//! Whether this machine can run the tests that need what Cargo does not install: the cfg
//! `tisphi_python` (the Python package's pytest suite, `tests/cli/python.rs`) where `TISPHI_PYTHON`
//! names a Python, and `tisphi_xvfb` (the live view, `tests/cli/view.rs`) where `Xvfb` is on the
//! `PATH`. Without them `cargo test` reports those tests as ignored, with the reason.
//! `TISPHI_REQUIRE_PYTHON=1` and `TISPHI_REQUIRE_XVFB=1` (set by `.ci/run`) set them, so that
//! the tests run and fail if they cannot.

fn main() {
    println!("cargo::rustc-check-cfg=cfg(tisphi_python)");
    println!("cargo::rustc-check-cfg=cfg(tisphi_xvfb)");
    println!("cargo::rerun-if-changed=build.rs");
    for var in [
        "TISPHI_PYTHON",
        "TISPHI_REQUIRE_PYTHON",
        "TISPHI_REQUIRE_XVFB",
        "PATH",
    ] {
        println!("cargo::rerun-if-env-changed={var}");
    }
    let required = |var: &str| std::env::var(var).as_deref() == Ok("1");
    if required("TISPHI_REQUIRE_PYTHON") || std::env::var_os("TISPHI_PYTHON").is_some() {
        println!("cargo::rustc-cfg=tisphi_python");
    }
    let on_path = std::env::var_os("PATH")
        .is_some_and(|path| std::env::split_paths(&path).any(|d| d.join("Xvfb").is_file()));
    if required("TISPHI_REQUIRE_XVFB") || on_path {
        println!("cargo::rustc-cfg=tisphi_xvfb");
    }
}
