//! End to end: a short column collapse is run, rendered (a frame, every frame, a GIF) and
//! plotted; the PNGs decode, have the expected size, are not blank, and the colour bar is there.

use crate::common;

use std::path::Path;
use std::process::Command;

/// Width, height and RGB bytes of a PNG.
fn decode(path: &Path) -> (u32, u32, Vec<u8>) {
    let file = std::fs::File::open(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let mut reader = png::Decoder::new(std::io::BufReader::new(file))
        .read_info()
        .unwrap();
    let mut buf = vec![0; reader.output_buffer_size().unwrap()];
    let info = reader.next_frame(&mut buf).unwrap();
    assert_eq!(info.color_type, png::ColorType::Rgb, "{}", path.display());
    buf.truncate(info.buffer_size());
    (info.width, info.height, buf)
}

/// Fraction of pixels that are not white, and the number of distinct colours.
fn statistics(rgb: &[u8]) -> (f64, usize) {
    let pixels: Vec<[u8; 3]> = rgb.chunks(3).map(|c| [c[0], c[1], c[2]]).collect();
    let inked = pixels.iter().filter(|p| **p != [255, 255, 255]).count();
    let distinct: std::collections::HashSet<[u8; 3]> = pixels.iter().copied().collect();
    (inked as f64 / pixels.len() as f64, distinct.len())
}

fn tisphi(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_tisphi"))
        .args(args)
        .output()
        .unwrap()
}

fn lines(o: &std::process::Output) -> Vec<String> {
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    String::from_utf8_lossy(&o.stdout)
        .lines()
        .map(str::to_string)
        .collect()
}

#[test]
fn a_run_renders_and_plots_to_pictures_that_are_not_blank() {
    let out = std::env::temp_dir().join(format!("tisphi-render-{}", std::process::id()));
    let sets = [
        "simulation.spacing=0.01".to_string(),
        "simulation.end_time=0.05".to_string(),
        "output.interval=0.01".to_string(),
    ];
    common::run_binary("column_collapse.toml", &sets, &[], &out);
    let o = out.to_str().unwrap();

    // The last frame by its equivalent strain: the particle area is 1000 px wide, the colour
    // bar (viridis, dark at the bottom, yellow at the top) right of it.
    let written = lines(&tisphi(&["render", o, "--field", "eps_eq"]));
    assert_eq!(written.len(), 1, "{written:?}");
    let (w, h, rgb) = decode(Path::new(&written[0]));
    assert_eq!(w, 12 + 1000 + 150);
    assert!(h > 200 && h < 1000, "height {h}");
    let (inked, colours) = statistics(&rgb);
    assert!(inked > 0.1, "{:.1}% of the picture drawn", 100.0 * inked);
    assert!(colours > 30, "{colours} colours");
    let bar_x = w - 150 + 24 + 9;
    let column: Vec<[u8; 3]> = (0..h)
        .map(|y| {
            let k = ((y * w + bar_x) * 3) as usize;
            [rgb[k], rgb[k + 1], rgb[k + 2]]
        })
        .filter(|p| *p != [255, 255, 255])
        .collect();
    assert!(column.len() > 100, "no colour bar at x = {bar_x}");
    let (top, bottom) = (column[0], column[column.len() - 1]);
    assert!(
        top[0] > 200 && top[1] > 200 && top[2] < 80,
        "bar top {top:?} is not yellow"
    );
    assert!(
        bottom[0] < 90 && bottom[1] < 30 && bottom[2] > 60,
        "bar bottom {bottom:?} is not purple"
    );

    // Every frame, by speed, and a GIF of them.
    let gif = out.join("collapse.gif");
    let written = lines(&tisphi(&[
        "render",
        o,
        "--field",
        "speed",
        "--all",
        "--video",
        gif.to_str().unwrap(),
    ]));
    assert_eq!(written.len(), 7, "6 frames and the GIF: {written:?}");
    for png in &written[..6] {
        let (w2, h2, rgb) = decode(Path::new(png));
        assert_eq!((w2, h2), (w, h), "{png}: frames of one run have one size");
        assert!(statistics(&rgb).0 > 0.1, "{png} is blank");
    }
    let bytes = std::fs::read(&gif).unwrap();
    assert!(
        bytes.starts_with(b"GIF89a") && bytes.len() > 10_000,
        "{} bytes",
        bytes.len()
    );

    // The probes and their charts (800 x 500, axes and a line drawn).
    let written = lines(&tisphi(&["plot", o]));
    assert!(
        written.iter().any(|p| p.ends_with("probe_runout.png")),
        "{written:?}"
    );
    for png in &written {
        let (w, h, rgb) = decode(Path::new(png));
        assert_eq!((w, h), (800, 500), "{png}");
        let (inked, colours) = statistics(&rgb);
        assert!(
            inked > 0.02 && colours > 10,
            "{png}: {:.1}% drawn, {colours} colours",
            100.0 * inked
        );
    }

    // Bad requests: exit status 2 and a message naming the problem.
    for (args, needle) in [
        (vec!["render", o, "--field", "nope"], "no field `nope`"),
        (vec!["render", "/nonexistent/run"], "particles.pvd"),
        (
            vec!["render", o, "--video", "/tmp/x.avi"],
            "a .gif or an .mp4",
        ),
        (vec!["render", o, "--range", "1,0"], "MIN must be below MAX"),
        (
            vec!["plot", o, "--reference", "/nonexistent.csv"],
            "nonexistent.csv",
        ),
        (
            vec!["plot", o, "--compare", "/nonexistent/run"],
            "no such folder",
        ),
    ] {
        let r = tisphi(&args);
        assert_eq!(r.status.code(), Some(2), "{args:?}");
        let e = String::from_utf8_lossy(&r.stderr);
        assert!(
            e.contains(needle),
            "{args:?}: `{e}` does not say `{needle}`"
        );
    }
    std::fs::remove_dir_all(&out).ok();
}

#[test]
fn a_3d_terrain_renders_from_above_as_its_height_map_is_laid_out() {
    let dir = std::env::temp_dir().join(format!("tisphi-render-top-{}", std::process::id()));
    let out = dir.to_str().unwrap();
    let scene = format!(
        "{}/../../scenes/crater_field.toml",
        env!("CARGO_MANIFEST_DIR")
    );
    lines(&tisphi(&[
        "run",
        &scene,
        "--out",
        out,
        "--quiet",
        "--set",
        "simulation.spacing=0.02",
        "--set",
        "simulation.max_steps=2",
        "--set",
        "settling.enabled=false",
    ]));
    // Coloured by z from above, a row of the picture is one depth, a column spans them all.
    let top = lines(&tisphi(&[
        "render", out, "--width", "300", "--field", "z", "--view", "top",
    ]));
    let (width, height, rgb) = decode(Path::new(top.last().unwrap()));
    let colours = |pixels: Vec<usize>| {
        pixels
            .into_iter()
            .map(|p| [rgb[3 * p], rgb[3 * p + 1], rgb[3 * p + 2]])
            .filter(|c| c[0] != c[1] || c[1] != c[2])
            .collect::<std::collections::HashSet<_>>()
            .len()
    };
    let (w, h) = (width as usize, height as usize);
    let row = colours((0..w).map(|x| (h / 2) * w + x).collect());
    let column = colours((0..h).map(|y| y * w + w / 4).collect());
    assert!(
        row <= 3 && column > 8,
        "{row} colours along a row, {column} down a column"
    );
}
