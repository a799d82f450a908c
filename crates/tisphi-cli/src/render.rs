//! `tisphi render`: the ParaView frames of a run drawn as the paper's figures are, particles as
//! discs coloured by a field (viridis), walls and bodies in grey, a colour bar with the field's
//! name and units and the simulated time; in 3D a slab through the middle of the depth or an
//! orthographic view along z. Frames assemble into a GIF (the `gif` encoder) or, where `ffmpeg`
//! is on the PATH, an MP4.

use crate::picture::{colour, fill_disc};
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use std::path::{Path, PathBuf};
use tisphi::output::vtk::{Frame, read_pvd, read_vtu};

/// The font of every label: DejaVu Sans, subset (assets/DejaVu-LICENSE.txt).
const FONT: &[u8] = include_bytes!("../assets/DejaVuSans-subset.ttf");

/// Registers [`FONT`] with plotters as "sans-serif" (once).
pub fn register_font() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        if plotters::style::register_font("sans-serif", FontStyle::Normal, FONT).is_err() {
            eprintln!("warning: the bundled font did not load; labels will be missing");
        }
    });
}

/// How a 3D run is drawn.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum View {
    /// The particles within one spacing of the middle of the depth (z).
    Slice,
    /// Every particle, seen along -z (the nearest in front), walls across the view left out.
    Side,
    /// The material and bodies seen from above, along -y (the highest on top), x to the right
    /// and z down the picture, as a height map is laid out; walls left out. `--field y` colours
    /// by height.
    Top,
}

/// What to draw and how.
#[derive(Clone, Debug)]
pub struct Style {
    /// Frame array to colour by, or `speed` (the velocity's magnitude).
    pub field: String,
    /// Width of the particle area, pixels.
    pub width: u32,
    /// 3D view.
    pub view: View,
    /// Logarithmic colour scale over three decades below the top.
    pub log: bool,
    /// Colour range (default: the 1st to 99th percentile of the material, over every frame
    /// drawn, so that a few splashed particles do not wash it out).
    pub range: Option<(f64, f64)>,
}

/// A label and the SI unit of a field.
pub fn label_of(field: &str) -> (String, &'static str) {
    let stress = |c: &str| format!("stress σ{c}");
    match field {
        "p" => ("pressure p".into(), "Pa"),
        "sxx" | "syy" | "szz" | "sxy" | "sxz" | "syz" => (stress(&field[1..]), "Pa"),
        "rho" => ("density ρ".into(), "kg/m³"),
        "speed" => ("speed |v|".into(), "m/s"),
        "vx" | "vy" | "vz" => (format!("velocity {field}"), "m/s"),
        "eps_eq" => ("equivalent strain ε_eq".into(), "-"),
        "eps_p" => ("equivalent plastic strain ε_p".into(), "-"),
        "mass" => ("mass".into(), "kg"),
        "awake" => ("awake (1) or asleep (0)".into(), "-"),
        "x" | "y" | "z" => (format!("position {field}"), "m"),
        other => (other.to_string(), ""),
    }
}

/// The frames of a run's output folder (its `particles.pvd`), by time.
pub fn frames_of(out: &Path) -> Result<Vec<(f64, PathBuf)>, String> {
    let pvd = out.join("particles.pvd");
    if !pvd.exists() {
        return Err(format!(
            "{} holds no particles.pvd: is it the output folder of `tisphi run` (with output.vtk)?",
            out.display()
        ));
    }
    let frames = read_pvd(&pvd)?;
    if frames.is_empty() {
        return Err(format!("{}: no frames", pvd.display()));
    }
    Ok(frames)
}

/// The particle spacing of a run, from its `run.json` (else estimated from a frame).
pub fn spacing_of(out: &Path, frame: &Frame) -> f64 {
    std::fs::read_to_string(out.join("run.json"))
        .ok()
        .and_then(|t| serde_json::from_str::<serde_json::Value>(&t).ok())
        .and_then(|j| j["scene"]["simulation"]["spacing"].as_f64())
        .unwrap_or_else(|| estimate_spacing(&frame.arrays["Points"].1))
}

/// Nearest-neighbour distance among the first points, as the lattice spacing.
pub fn estimate_spacing(xyz: &[f64]) -> f64 {
    let n = xyz.len() / 3;
    let mut best = f64::MAX;
    for i in 0..n.min(200) {
        for j in 0..n {
            let d2: f64 = (0..3)
                .map(|a| (xyz[3 * i + a] - xyz[3 * j + a]).powi(2))
                .sum();
            if i != j && d2 > 0.0 {
                best = best.min(d2.sqrt());
            }
        }
    }
    if best.is_finite() { best } else { 1.0 }
}

/// The values of `field` per particle: a scalar array, `speed`, or a velocity component.
pub fn field_values(frame: &Frame, field: &str) -> Result<Vec<f64>, String> {
    let component = |a: usize| {
        frame
            .arrays
            .get("velocity")
            .map(|(c, v)| v.chunks(*c).map(|x| x[a]).collect())
    };
    let values = match field {
        "speed" => frame.scalar("velocity"),
        "vx" => component(0),
        "vy" => component(1),
        "vz" => component(2),
        "x" | "y" | "z" => {
            let a = (field.as_bytes()[0] - b'x') as usize;
            Some(frame.arrays["Points"].1.chunks(3).map(|x| x[a]).collect())
        }
        _ => frame
            .arrays
            .get(field)
            .filter(|(c, _)| *c == 1)
            .map(|(_, v)| v.clone()),
    };
    values.ok_or_else(|| {
        let mut known: Vec<&str> = frame
            .arrays
            .iter()
            .filter(|(k, (c, _))| *c == 1 && !matches!(k.as_str(), "kind" | "id"))
            .map(|(k, _)| k.as_str())
            .collect();
        known.extend(["speed", "vx", "vy", "vz", "x", "y", "z"]);
        format!(
            "no field `{field}` in the frames (known: {})",
            known.join(", ")
        )
    })
}

/// Particle kinds as written in the frames (`Kind as i32`): soil 0, water 1, wall 2, rigid 3.
fn is_material(kind: f64) -> bool {
    kind < 1.5
}

/// The 1st and 99th percentiles of `field` over the material of one frame (`None` without
/// material).
fn percentiles(frame: &Frame, field: &str) -> Result<Option<(f64, f64)>, String> {
    let values = field_values(frame, field)?;
    let kind = &frame.arrays["kind"].1;
    let mut v: Vec<f64> = values
        .iter()
        .zip(kind)
        .filter(|(x, k)| is_material(**k) && x.is_finite())
        .map(|(x, _)| *x)
        .collect();
    if v.is_empty() {
        return Ok(None);
    }
    v.sort_by(f64::total_cmp);
    let at = |q: usize| v[((v.len() - 1) * q) / 100];
    Ok(Some((at(1), at(99))))
}

/// The colour range from the frames' percentiles: `style.range`, else from the lowest 1st to the
/// highest 99th percentile of the material (logarithmic: three decades below the highest 99th),
/// so that a few splashed particles do not wash the picture out.
pub fn colour_range(percentiles: &[(f64, f64)], style: &Style) -> (f64, f64) {
    if let Some(r) = style.range {
        return r;
    }
    if percentiles.is_empty() {
        return (0.0, 1.0);
    }
    let lo = percentiles
        .iter()
        .map(|p| p.0)
        .fold(f64::INFINITY, f64::min);
    let hi = percentiles
        .iter()
        .map(|p| p.1)
        .fold(f64::NEG_INFINITY, f64::max);
    let (lo, hi) = if style.log {
        let hi = hi.max(f64::MIN_POSITIVE);
        (hi / 1000.0, hi)
    } else {
        (lo, hi)
    };
    if hi > lo {
        (lo, hi)
    } else {
        (lo - 0.5, lo + 0.5)
    }
}

/// The colour range of one frame (the live view).
pub fn frame_range(frame: &Frame, style: &Style) -> Result<(f64, f64), String> {
    let p = percentiles(frame, &style.field)?;
    Ok(colour_range(p.as_slice(), style))
}

/// The x-y box of the particles of a frame.
pub fn bounds(frame: &Frame) -> ([f64; 2], [f64; 2]) {
    let (mut lo, mut hi) = ([f64::MAX; 2], [f64::MIN; 2]);
    for x in frame.arrays["Points"].1.chunks(3) {
        for a in 0..2 {
            lo[a] = lo[a].min(x[a]);
            hi[a] = hi[a].max(x[a]);
        }
    }
    (lo, hi)
}

/// The box around two boxes.
pub fn union(a: ([f64; 2], [f64; 2]), b: ([f64; 2], [f64; 2])) -> ([f64; 2], [f64; 2]) {
    (
        [a.0[0].min(b.0[0]), a.0[1].min(b.0[1])],
        [a.1[0].max(b.1[0]), a.1[1].max(b.1[1])],
    )
}

/// An RGB picture.
pub struct Picture {
    /// Row-major RGB bytes.
    pub rgb: Vec<u8>,
    /// Pixels.
    pub width: u32,
    /// Pixels.
    pub height: u32,
}

const TOP: u32 = 40;
const RIGHT: u32 = 150;
const MARGIN: u32 = 12;

/// Draws one frame: `box_` the x-y extent, `range` the colour range, `name` the run's name.
pub fn draw(
    frame: &Frame,
    spacing: f64,
    box_: ([f64; 2], [f64; 2]),
    range: (f64, f64),
    style: &Style,
    name: &str,
) -> Result<Picture, String> {
    let values = field_values(frame, &style.field)?;
    let xyz = &frame.arrays["Points"].1;
    let kind = &frame.arrays["kind"].1;
    let three_d = xyz.chunks(3).any(|x| x[2] != 0.0);
    let (z_lo, z_hi) = xyz
        .chunks(3)
        .zip(kind)
        .filter(|(_, k)| **k != 2.0)
        .fold((f64::MAX, f64::MIN), |(a, b), (x, _)| {
            (a.min(x[2]), b.max(x[2]))
        });
    let top = three_d && style.view == View::Top;
    // The picture's axes: x to the right, and y up (z down the picture from above).
    let (lo, hi) = if top {
        ([box_.0[0], -z_hi], [box_.1[0], -z_lo])
    } else {
        box_
    };
    let up = |i: usize| if top { -xyz[3 * i + 2] } else { xyz[3 * i + 1] };
    let pad = spacing;
    let scale = f64::from(style.width) / (hi[0] - lo[0] + 2.0 * pad);
    // At most 8000 pixels high (a tall, narrow domain at a large width).
    let plot_h = ((hi[1] - lo[1] + 2.0 * pad) * scale)
        .ceil()
        .clamp(1.0, 8000.0) as u32;
    let width = MARGIN + style.width + RIGHT;
    let height = TOP + plot_h.max(160) + MARGIN;
    let mut rgb = vec![255u8; (width * height * 3) as usize];
    let z_mid = 0.5 * (z_lo + z_hi);
    let mut order: Vec<usize> = (0..frame.len())
        .filter(|&i| {
            let z = xyz[3 * i + 2];
            !three_d
                || match style.view {
                    View::Slice => (z - z_mid).abs() < spacing,
                    View::Side => kind[i] != 2.0 || (z >= z_lo && z <= z_hi),
                    View::Top => kind[i] != 2.0,
                }
        })
        .collect();
    if three_d && style.view != View::Slice {
        // The nearest drawn last: the front (largest z) from the side, the highest from above.
        let axis = if top { 1 } else { 2 };
        order.sort_by(|&a, &b| xyz[3 * a + axis].total_cmp(&xyz[3 * b + axis]));
    }
    let t = |v: f64| {
        if style.log {
            1.0 + (v / range.1).max(1e-300).log10() / 3.0
        } else {
            (v - range.0) / (range.1 - range.0)
        }
    };
    let radius = (0.5 * spacing * scale).max(0.7);
    let clip = [
        i64::from(MARGIN),
        i64::from(TOP),
        i64::from(MARGIN + style.width),
        i64::from(TOP + plot_h),
    ];
    for &i in &order {
        let c = match kind[i] as i32 {
            2 => [170, 170, 170],
            3 => [90, 90, 90],
            _ => colour(t(values[i])),
        };
        let cx = (MARGIN as f64 + (xyz[3 * i] - lo[0] + pad) * scale).round() as i64;
        let cy = (TOP as f64 + (hi[1] + pad - up(i)) * scale).round() as i64;
        fill_disc(&mut rgb, width, clip, (cx, cy), radius, c);
    }
    let plot_bottom = TOP + plot_h.max(160);
    annotate(
        &mut rgb,
        (width, height),
        plot_bottom,
        range,
        style,
        frame.time,
        name,
    )?;
    Ok(Picture { rgb, width, height })
}

/// The colour bar (right, bottom to top, ticks and their values), the field's name and unit,
/// the time and the run's name.
fn annotate(
    rgb: &mut [u8],
    (width, height): (u32, u32),
    plot_bottom: u32,
    range: (f64, f64),
    style: &Style,
    time: f64,
    name: &str,
) -> Result<(), String> {
    register_font();
    let bar_x = width - RIGHT + 24;
    let (bar_top, bar_bottom) = (TOP + 8, plot_bottom.saturating_sub(8).max(TOP + 40));
    for py in bar_top..bar_bottom {
        let u = f64::from(bar_bottom - 1 - py) / f64::from(bar_bottom - 1 - bar_top);
        let c = colour(u);
        for px in bar_x..bar_x + 18 {
            let k = ((py * width + px) * 3) as usize;
            rgb[k..k + 3].copy_from_slice(&c);
        }
    }
    let root = BitMapBackend::with_buffer(rgb, (width, height)).into_drawing_area();
    let err = |e: DrawingAreaErrorKind<_>| format!("drawing the labels: {e}");
    let font = |size: f64| ("sans-serif", size).into_font().color(&BLACK);
    let (label, unit) = label_of(&style.field);
    let title = format!(
        "{name}   t = {time:.4} s   {label}{}",
        if unit.is_empty() {
            String::new()
        } else {
            format!(" ({unit})")
        }
    );
    root.draw(&Text::new(title, (MARGIN as i32, 10), font(18.0)))
        .map_err(err)?;
    let right = font(13.0).pos(Pos::new(HPos::Left, VPos::Center));
    for k in 0..=4 {
        let u = f64::from(k) / 4.0;
        let v = if style.log {
            range.1 * 10f64.powf(3.0 * (u - 1.0))
        } else {
            range.0 + u * (range.1 - range.0)
        };
        let y = (f64::from(bar_bottom - 1) - u * f64::from(bar_bottom - 1 - bar_top)) as i32;
        let x = (bar_x + 18) as i32;
        root.draw(&PathElement::new(vec![(x, y), (x + 5, y)], BLACK))
            .map_err(err)?;
        root.draw(&Text::new(tick(v), (x + 8, y), right.clone()))
            .map_err(err)?;
    }
    let unit = if unit.is_empty() { "" } else { unit };
    root.draw(&Text::new(
        unit.to_string(),
        (bar_x as i32, bar_bottom as i32 + 4),
        font(13.0),
    ))
    .map_err(err)?;
    root.present().map_err(err)
}

/// A tick value to three significant digits.
fn tick(v: f64) -> String {
    let a = v.abs();
    if a == 0.0 {
        return "0".into();
    }
    if !(1e-2..1e4).contains(&a) {
        return format!("{v:.2e}");
    }
    let decimals = (2 - a.log10().floor() as i32).max(0) as usize;
    let s = format!("{v:.decimals$}");
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    }
}

/// Writes a picture as PNG (atomically).
pub fn write_png(path: &Path, p: &Picture) -> Result<(), String> {
    tisphi::output::write_atomic(path, |w| {
        let mut enc = png::Encoder::new(w, p.width, p.height);
        enc.set_color(png::ColorType::Rgb);
        enc.set_depth(png::BitDepth::Eight);
        let mut writer = enc.write_header().map_err(std::io::Error::other)?;
        writer
            .write_image_data(&p.rgb)
            .map_err(std::io::Error::other)?;
        writer.finish().map_err(std::io::Error::other)
    })
    .map_err(|e| format!("{}: {e}", path.display()))
}

/// Writes pictures as an endless GIF at `fps` frames per second.
pub fn write_gif(path: &Path, pictures: &[Picture], fps: f64) -> Result<(), String> {
    let first = pictures.first().ok_or("no frames to animate")?;
    let (w, h) = (first.width, first.height);
    if w > u32::from(u16::MAX) || h > u32::from(u16::MAX) {
        return Err(format!("{w} x {h} pixels is too large for a GIF"));
    }
    tisphi::output::write_atomic(path, |out| {
        let mut enc =
            gif::Encoder::new(out, w as u16, h as u16, &[]).map_err(std::io::Error::other)?;
        enc.set_repeat(gif::Repeat::Infinite)
            .map_err(std::io::Error::other)?;
        for p in pictures {
            let mut frame = gif::Frame::from_rgb_speed(w as u16, h as u16, &p.rgb, 10);
            frame.delay = (100.0 / fps).round().max(2.0) as u16;
            enc.write_frame(&frame).map_err(std::io::Error::other)?;
        }
        Ok(())
    })
    .map_err(|e| format!("{}: {e}", path.display()))
}

/// Writes pictures as an MP4 through `ffmpeg` (H.264), or says that it is missing.
pub fn write_mp4(path: &Path, pictures: &[Picture], fps: f64) -> Result<(), String> {
    let found = std::process::Command::new("ffmpeg")
        .arg("-version")
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .status()
        .is_ok_and(|s| s.success());
    if !found {
        return Err(format!(
            "cannot write {}: an MP4 needs ffmpeg on the PATH (apt install ffmpeg), or ask for a \
             GIF instead (--video {})",
            path.display(),
            path.with_extension("gif").display()
        ));
    }
    let dir = std::env::temp_dir().join(format!("tisphi-render-{}", std::process::id()));
    std::fs::create_dir_all(&dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    for (k, p) in pictures.iter().enumerate() {
        write_png(&dir.join(format!("frame_{k:05}.png")), p)?;
    }
    let status = std::process::Command::new("ffmpeg")
        .args(["-y", "-loglevel", "error", "-framerate"])
        .arg(format!("{fps}"))
        .arg("-i")
        .arg(dir.join("frame_%05d.png"))
        .args([
            "-vf",
            "pad=ceil(iw/2)*2:ceil(ih/2)*2",
            "-pix_fmt",
            "yuv420p",
        ])
        .arg(path)
        .status();
    std::fs::remove_dir_all(&dir).ok();
    match status {
        Ok(s) if s.success() => Ok(()),
        Ok(s) => Err(format!("ffmpeg failed ({s}) writing {}", path.display())),
        Err(e) => Err(format!("cannot run ffmpeg: {e}")),
    }
}

/// Which frames: the one nearest `time`, every one, or the last.
pub enum Which {
    /// Nearest to this time.
    Time(f64),
    /// Every frame.
    All,
    /// The last frame.
    Last,
}

/// `tisphi render`: draws frames of the run in `out` to PNGs in `to` (default `OUT/render`):
/// every frame, the one nearest a time, or the last (none with `video` alone); and the animation
/// `video` of every frame if asked. Returns the files written.
pub fn render(
    out: &Path,
    which: Which,
    style: &Style,
    to: Option<&Path>,
    video: Option<&Path>,
    fps: f64,
) -> Result<Vec<PathBuf>, String> {
    if let Some(v) = video
        && !matches!(v.extension().and_then(|e| e.to_str()), Some("gif" | "mp4"))
    {
        return Err(format!(
            "{}: the animation is a .gif or an .mp4",
            v.display()
        ));
    }
    if let Some((lo, hi)) = style.range
        && !(lo.is_finite() && hi.is_finite() && hi > lo)
    {
        return Err(format!(
            "--range {lo},{hi}: MIN must be below MAX, both finite"
        ));
    }
    let listed = frames_of(out)?;
    let nearest = |t: f64| {
        (0..listed.len())
            .min_by(|&a, &b| (listed[a].0 - t).abs().total_cmp(&(listed[b].0 - t).abs()))
            .expect("frames_of refuses an empty list")
    };
    let last = listed.len() - 1;
    // The frames to read, and which of them become PNGs.
    let (read, pngs): (Vec<usize>, Vec<usize>) = match (&which, video.is_some()) {
        (Which::All, _) => ((0..listed.len()).collect(), (0..listed.len()).collect()),
        (Which::Time(t), true) => ((0..listed.len()).collect(), vec![nearest(*t)]),
        (Which::Time(t), false) => (vec![nearest(*t)], vec![nearest(*t)]),
        (Which::Last, true) => ((0..listed.len()).collect(), vec![]),
        (Which::Last, false) => (vec![last], vec![last]),
    };
    // First pass: the box and the colour range over every frame drawn, a frame at a time, so
    // that the animation of a large run does not hold them all.
    let mut box_ = ([f64::MAX; 2], [f64::MIN; 2]);
    let mut ranges = Vec::new();
    let mut spacing = None;
    for &k in &read {
        let frame = read_vtu(&listed[k].1)?;
        box_ = union(box_, bounds(&frame));
        ranges.extend(percentiles(&frame, &style.field)?);
        spacing.get_or_insert_with(|| spacing_of(out, &frame));
    }
    let spacing = spacing.expect("frames_of refuses an empty list");
    let range = colour_range(&ranges, style);
    let name = out
        .canonicalize()
        .ok()
        .and_then(|p| p.file_name().map(|s| s.to_string_lossy().into_owned()))
        .unwrap_or_default();
    let to = to
        .map(Path::to_path_buf)
        .unwrap_or_else(|| out.join("render"));
    std::fs::create_dir_all(&to).map_err(|e| format!("{}: {e}", to.display()))?;
    let mut written = Vec::new();
    let mut pictures = Vec::new();
    for &k in &read {
        let frame = read_vtu(&listed[k].1)?;
        let picture = draw(&frame, spacing, box_, range, style, &name)?;
        if pngs.contains(&k) {
            let stem = listed[k]
                .1
                .file_stem()
                .map(|s| s.to_string_lossy().into_owned());
            let path = to.join(format!("{}_{}.png", stem.unwrap_or_default(), style.field));
            write_png(&path, &picture)?;
            written.push(path);
        }
        if video.is_some() {
            pictures.push(picture);
        }
    }
    if let Some(v) = video {
        match v.extension().and_then(|e| e.to_str()) {
            Some("gif") => write_gif(v, &pictures, fps)?,
            Some("mp4") => write_mp4(v, &pictures, fps)?,
            _ => {
                return Err(format!(
                    "{}: the animation is a .gif or an .mp4",
                    v.display()
                ));
            }
        }
        written.push(v.to_path_buf());
    }
    Ok(written)
}
