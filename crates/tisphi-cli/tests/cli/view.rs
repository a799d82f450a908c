//! `tisphi run --view` under a virtual X server (Xvfb): the window shows the run (its last
//! picture is saved and is not blank) and the results are those of a run without the view, bit
//! for bit; without a display the run goes on without it. Reported as ignored where Xvfb was not
//! on the PATH at build time (the cfg `tisphi_xvfb` of `build.rs`), unless TISPHI_REQUIRE_XVFB=1
//! (as in .ci/run), under which it runs and fails without Xvfb.

use crate::common;

use std::process::{Command, Stdio};

fn run(out: &std::path::Path, display: Option<&str>, view: &[&str]) -> std::process::Output {
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_tisphi"));
    cmd.arg("run")
        .arg(common::scene_path("column_collapse.toml"));
    for set in [
        "simulation.spacing=0.01",
        "simulation.end_time=0.05",
        "output.vtk=false",
    ] {
        cmd.args(["--set", set]);
    }
    cmd.arg("--out").arg(out).arg("--quiet");
    if !view.is_empty() {
        cmd.arg("--view").arg("--view-fps").arg("50");
        cmd.arg("--view-screenshot").arg(out.join("view.png"));
        cmd.args(view);
    }
    match display {
        Some(d) => cmd.env("DISPLAY", d),
        None => cmd.env_remove("DISPLAY"),
    };
    let o = cmd.output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    o
}

#[test]
#[cfg_attr(not(tisphi_xvfb), ignore = "no Xvfb on the PATH (see build.rs)")]
fn the_live_view_shows_the_run_and_leaves_its_results_unchanged() {
    let xvfb = Command::new("Xvfb")
        .arg("-help")
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .status();
    assert!(xvfb.is_ok(), "Xvfb cannot be run: {xvfb:?}");
    let display = format!(":{}", 90 + std::process::id() % 100);
    let mut server = Command::new("Xvfb")
        .args([display.as_str(), "-screen", "0", "1400x900x24"])
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    std::thread::sleep(std::time::Duration::from_millis(800));
    let base = std::env::temp_dir().join(format!("tisphi-view-{}", std::process::id()));
    let (plain, viewed, headless) = (
        base.join("plain"),
        base.join("viewed"),
        base.join("headless"),
    );
    run(&plain, Some(&display), &[]);
    let shown = run(&viewed, Some(&display), &["--view-field", "speed"]);
    let said = String::from_utf8_lossy(&shown.stderr);
    assert!(!said.contains("cannot open a window"), "{said}");
    let o = run(&headless, None, &["--view-field", "speed"]);
    // A field the frames lack closes the view with a note; the run goes on.
    let wrong = run(
        &base.join("wrong"),
        Some(&display),
        &["--view-field", "nope"],
    );
    let said_wrong = String::from_utf8_lossy(&wrong.stderr);
    assert!(
        said_wrong.contains("the view closes") && said_wrong.contains("nope"),
        "{said_wrong}"
    );
    server.kill().ok();
    server.wait().ok();
    assert!(String::from_utf8_lossy(&o.stderr).contains("no display"));
    let table = |d: &std::path::Path| std::fs::read_to_string(d.join("final.csv")).unwrap();
    assert_eq!(
        table(&plain),
        table(&viewed),
        "the view changed the results"
    );
    assert_eq!(table(&plain), table(&headless));
    let file =
        std::fs::File::open(viewed.join("view.png")).expect("the view saved its last picture");
    let mut reader = png::Decoder::new(std::io::BufReader::new(file))
        .read_info()
        .unwrap();
    let mut buf = vec![0; reader.output_buffer_size().unwrap()];
    let info = reader.next_frame(&mut buf).unwrap();
    let inked = buf[..info.buffer_size()]
        .chunks(3)
        .filter(|p| *p != [255, 255, 255])
        .count();
    assert!(
        inked * 10 > (info.width * info.height) as usize,
        "the view's picture is blank"
    );
    std::fs::remove_dir_all(&base).ok();
}
