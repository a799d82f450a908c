//! Ground of any shape (issue 25): height maps in each format against the box they describe, bit
//! for bit; a sampled inclined plane against the plane; the initial stress against the weight of
//! the column above each particle, `-rho g d`, under a profile, across layers and under a leaning
//! gravity; and malformed terrain refused with the problem named.

use npyz::WriterBuilder;
use std::path::{Path, PathBuf};
use tisphi::particles::Kind;
use tisphi::scenes::initial_state::prepare;
use tisphi::scenes::load::parse_scene_in;
use tisphi::scenes::{Scene, SceneError, build};

const RHO: f64 = 2040.0;
const G: f64 = 9.81;

/// A fresh folder for this test's files.
fn folder(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("tisphi-terrain-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// The bundled box of `file` with geostatic sand, its block given the extra keys `block` (TOML
/// lines).
fn scene_text(file: &str, block: &str) -> String {
    let path = format!("{}/scenes/{file}", env!("CARGO_MANIFEST_DIR"));
    std::fs::read_to_string(path).unwrap().replace(
        "initial_stress = \"zero\"",
        &format!("initial_stress = \"geostatic\"\n{block}"),
    )
}

/// `text` with the overrides `set`, read as a scene in `dir`.
fn parse_text(text: &str, set: &[&str], dir: &Path) -> Result<Scene, SceneError> {
    let overrides: Vec<String> = set.iter().map(|s| s.to_string()).collect();
    parse_scene_in(text, &overrides, Some(dir))
}

fn parse(file: &str, block: &str, set: &[&str], dir: &Path) -> Result<Scene, SceneError> {
    parse_text(&scene_text(file, block), set, dir)
}

/// Positions, stresses and densities of the material particles.
type State = Vec<(Vec<f64>, [f64; 9], f64)>;

fn state<const D: usize>(scene: &Scene) -> State {
    let sim = build::<D>(scene).simulation;
    let p = &sim.particles;
    (0..p.len())
        .filter(|&i| p.kind[i] == Kind::Soil || p.kind[i] == Kind::Water)
        .map(|i| {
            let s = p.state.sigma[i];
            (
                p.state.x[i].iter().copied().collect(),
                std::array::from_fn(|k| s[(k / 3, k % 3)]),
                p.state.rho[i],
            )
        })
        .collect()
}

fn write_csv(path: &Path, rows: &[Vec<f64>]) {
    let text: String = rows
        .iter()
        .map(|r| {
            r.iter()
                .map(|v| format!("{v:?}"))
                .collect::<Vec<_>>()
                .join(",")
                + "\n"
        })
        .collect();
    std::fs::write(path, text).unwrap();
}

fn write_npy(path: &Path, rows: &[Vec<f64>]) {
    let mut file = std::fs::File::create(path).unwrap();
    let mut writer = npyz::WriteOptions::new()
        .default_dtype()
        .shape(&[rows.len() as u64, rows[0].len() as u64])
        .writer(&mut file)
        .begin_nd()
        .unwrap();
    writer.extend(rows.iter().flatten().copied()).unwrap();
    writer.finish().unwrap();
}

/// A 16-bit greyscale image of `levels`, one row of the image per row.
fn write_png(path: &Path, levels: &[Vec<u16>]) {
    let file = std::fs::File::create(path).unwrap();
    let mut encoder = png::Encoder::new(file, levels[0].len() as u32, levels.len() as u32);
    encoder.set_color(png::ColorType::Grayscale);
    encoder.set_depth(png::BitDepth::Sixteen);
    let mut writer = encoder.write_header().unwrap();
    let bytes: Vec<u8> = levels
        .iter()
        .flatten()
        .flat_map(|l| l.to_be_bytes())
        .collect();
    writer.write_image_data(&bytes).unwrap();
}

#[test]
fn a_flat_height_map_in_every_format_is_the_box_bit_for_bit() {
    let dir = folder("flat");
    let box_2d =
        state::<2>(&parse("hydrostatic.toml", "", &["simulation.spacing=0.005"], &dir).unwrap());
    let box_3d = state::<3>(
        &parse(
            "hydrostatic_3d.toml",
            "",
            &["simulation.spacing=0.01"],
            &dir,
        )
        .unwrap(),
    );
    assert!(box_2d.len() > 500 && box_3d.len() > 800);
    write_csv(&dir.join("flat2.csv"), &[vec![0.1; 9]]);
    write_npy(&dir.join("flat2.npy"), &[vec![0.1; 5]]);
    write_png(&dir.join("flat2.png"), &[vec![65535; 3]]);
    write_csv(&dir.join("flat3.csv"), &vec![vec![0.1; 6]; 4]);
    write_npy(&dir.join("flat3.npy"), &vec![vec![0.1; 3]; 3]);
    write_png(&dir.join("flat3.png"), &vec![vec![65535; 4]; 2]);
    for f in ["flat2.csv", "flat2.npy", "flat2.png"] {
        let block = format!(
            "surface = {{ kind = \"height_map\", file = \"{f}\", extent = [[0.0, 0.2]]{} }}",
            if f.ends_with("png") {
                ", heights = [0.0, 0.1]"
            } else {
                ""
            }
        );
        let s = parse(
            "hydrostatic.toml",
            &block,
            &["simulation.spacing=0.005"],
            &dir,
        );
        assert_eq!(state::<2>(&s.unwrap()), box_2d, "{f}");
    }
    for f in ["flat3.csv", "flat3.npy", "flat3.png"] {
        let block = format!(
            "surface = {{ kind = \"height_map\", file = \"{f}\", extent = [[0.0, 0.2], [0.0, 0.05]]{} }}",
            if f.ends_with("png") {
                ", heights = [0.0, 0.1]"
            } else {
                ""
            }
        );
        let s = parse(
            "hydrostatic_3d.toml",
            &block,
            &["simulation.spacing=0.01"],
            &dir,
        );
        assert_eq!(state::<3>(&s.unwrap()), box_3d, "{f}");
    }
}

/// The block's box reaches the domain's top; its surface takes the material off below that.
fn tall_box(text: &str) -> String {
    text.replace("max = [0.2, 0.1]\n", "max = [0.2, 0.12]\n")
        .replace("max = [0.2, 0.1, 0.05]\n", "max = [0.2, 0.12, 0.05]\n")
}

fn parse_tall(file: &str, block: &str, set: &[&str], dir: &Path) -> Result<Scene, SceneError> {
    parse_text(&tall_box(&scene_text(file, block)), set, dir)
}

#[test]
fn a_sampled_inclined_plane_gives_the_particles_of_the_plane() {
    let dir = folder("plane");
    let tan = 10f64.to_radians().tan();
    let (tan_x, tan_z) = (tan, 4f64.to_radians().tan());
    // 2D: 11 samples over 0.2 m of a plane through (0.1, 0.07) rising at 10 degrees.
    let row: Vec<f64> = (0..11)
        .map(|k| 0.07 + tan * (0.02 * k as f64 - 0.1))
        .collect();
    write_csv(&dir.join("incline.csv"), &[row]);
    let plane = state::<2>(
        &parse_tall(
            "hydrostatic.toml",
            "surface = { kind = \"plane\", point = [0.1, 0.07], slope = [10.0] }",
            &["simulation.spacing=0.004"],
            &dir,
        )
        .unwrap(),
    );
    let map = state::<2>(
        &parse_tall(
            "hydrostatic.toml",
            "surface = { kind = \"height_map\", file = \"incline.csv\", extent = [[0.0, 0.2]], spacing = [0.02] }",
            &["simulation.spacing=0.004"],
            &dir,
        )
        .unwrap(),
    );
    // 3D: rising along x and z.
    let rows: Vec<Vec<f64>> = (0..6)
        .map(|r| {
            (0..9)
                .map(|c| 0.06 + tan_x * (0.025 * c as f64 - 0.1) + tan_z * (0.01 * r as f64 - 0.02))
                .collect()
        })
        .collect();
    write_npy(&dir.join("incline3.npy"), &rows);
    let plane_3d = state::<3>(
        &parse_tall(
            "hydrostatic_3d.toml",
            "surface = { kind = \"plane\", point = [0.1, 0.06, 0.02], slope = [10.0, 4.0] }",
            &["simulation.spacing=0.01"],
            &dir,
        )
        .unwrap(),
    );
    let map_3d = state::<3>(
        &parse_tall(
            "hydrostatic_3d.toml",
            "surface = { kind = \"height_map\", file = \"incline3.npy\", extent = [[0.0, 0.2], [0.0, 0.05]] }",
            &["simulation.spacing=0.01"],
            &dir,
        )
        .unwrap(),
    );
    for (a, b, name) in [(&plane, &map, "2D"), (&plane_3d, &map_3d, "3D")] {
        let positions = |s: &State| s.iter().map(|p| p.0.clone()).collect::<Vec<_>>();
        assert_eq!(positions(a), positions(b), "{name}: the same particles");
        for (p, q) in a.iter().zip(b) {
            assert!(
                (p.1[4] - q.1[4]).abs() < 1e-9 * RHO * G * 0.1,
                "{name}: same stress"
            );
        }
    }
    // The plane cuts the box: fewer particles than the full box, more than its lowest column.
    let full = 50 * 30;
    assert!(
        plane.len() > full / 2 && plane.len() < full,
        "{}",
        plane.len()
    );
}

/// `sigma_yy` of every material particle against `expected(x, y)`, to rounding of `rho g H`.
fn check_vertical_stress<const D: usize>(scene: &Scene, expected: impl Fn(&[f64]) -> f64) {
    let s = state::<D>(scene);
    assert!(s.len() > 100);
    let mut worst: f64 = 0.0;
    for (x, sigma, _) in &s {
        worst = worst.max((sigma[4] - expected(x)).abs());
    }
    assert!(worst < 1e-9 * RHO * G * 0.1, "largest deviation {worst} Pa");
}

#[test]
fn the_initial_stress_is_the_weight_of_the_column_above() {
    let dir = folder("depth");
    // A mound: sigma_yy = -rho g (s(x) - y) under the profile, K0 sigma_yy across.
    let profile = "surface = { kind = \"profile\", points = [[0.0, 0.04], [0.08, 0.1], [0.12, 0.1], [0.2, 0.05]] }";
    let s = parse_tall(
        "hydrostatic.toml",
        profile,
        &["simulation.spacing=0.004"],
        &dir,
    )
    .unwrap();
    let height = |x: f64| {
        if x < 0.08 {
            0.04 + 0.06 * x / 0.08
        } else if x < 0.12 {
            0.1
        } else {
            0.1 - 0.05 * (x - 0.12) / 0.08
        }
    };
    check_vertical_stress::<2>(&s, |x| -RHO * G * (height(x[0]) - x[1]));
    let k0 = 1.0 - 21.9f64.to_radians().sin();
    for (x, sigma, _) in state::<2>(&s) {
        assert!(x[1] < height(x[0]));
        assert!((sigma[0] - k0 * sigma[4]).abs() < 1e-9 * RHO * G * 0.1);
        assert_eq!(sigma[1], 0.0);
    }

    // Two layers: a 0.03 m crust of denser sand (2400 kg/m^3) on the box's sand. The sand is
    // listed first (a cell belongs to the first block that covers it); the crust fills the rest
    // up to its own top, 0.03 m above the sand's.
    let text = tall_box(&scene_text(
        "hydrostatic.toml",
        "surface = { kind = \"profile\", points = [[0.0, 0.06], [0.2, 0.08]] }",
    )) + "\n[materials.crust]\nmodel = \"drucker_prager\"\ndensity = 2400.0\n\
          youngs_modulus = 5.84e6\npoisson_ratio = 0.3\nfriction_angle = 30.0\ncohesion = 0.0\n\
          dilatancy_angle = 0.0\n\n[[blocks]]\nmaterial = \"crust\"\nmin = [0.0, 0.0]\n\
          max = [0.2, 0.12]\ninitial_stress = \"geostatic\"\n\
          surface = { kind = \"profile\", points = [[0.0, 0.09], [0.2, 0.11]] }\n";
    let s = parse_text(&text, &["simulation.spacing=0.004"], &dir).unwrap();
    let top = |x: f64| 0.09 + 0.1 * x;
    let sand_top = |x: f64| 0.06 + 0.1 * x;
    check_vertical_stress::<2>(&s, |x| {
        let (x, y) = (x[0], x[1]);
        if y >= sand_top(x) {
            -2400.0 * G * (top(x) - y)
        } else {
            -2400.0 * G * 0.03 - RHO * G * (sand_top(x) - y)
        }
    });
    let crust = state::<2>(&s)
        .iter()
        .filter(|p| p.0[1] > sand_top(p.0[0]))
        .count();
    assert!(crust > 300, "{crust} crust particles");

    // Gravity leaning 20 degrees along +x (a box as a slope): the column's weight W per unit area
    // is carried on horizontal planes as sigma_yy = -W g cos, sigma_xy = W g sin.
    let (sin, cos) = 20f64.to_radians().sin_cos();
    let text = scene_text("hydrostatic.toml", "").replace(
        "cfl = 0.2",
        &format!("cfl = 0.2\ngravity = [{}, {}]", G * sin, -G * cos),
    );
    let s = parse_text(&text, &["simulation.spacing=0.004"], &dir).unwrap();
    for (x, sigma, _) in state::<2>(&s) {
        let w = RHO * (0.1 - x[1]);
        assert!((sigma[4] + w * G * cos).abs() < 1e-9 * RHO * G * 0.1);
        assert!((sigma[1] - w * G * sin).abs() < 1e-9 * RHO * G * 0.1);
        assert_eq!(sigma[1], sigma[3]);
    }
}

/// The error of the 2D box with the surface `surface` and files written by `write`.
fn refused(name: &str, write: impl Fn(&Path), surface: &str) -> SceneError {
    let dir = folder(name);
    write(&dir);
    match parse_tall(
        "hydrostatic.toml",
        surface,
        &["simulation.spacing=0.005"],
        &dir,
    ) {
        Ok(_) => panic!("{name}: accepted"),
        Err(e) => e,
    }
}

fn map(file: &str, extra: &str) -> String {
    format!(
        "surface = {{ kind = \"height_map\", file = \"{file}\", extent = [[0.0, 0.2]]{extra} }}"
    )
}

#[test]
fn malformed_terrain_is_refused_with_the_problem_named() {
    let cases: Vec<(&str, SceneError, &[&str])> = vec![
        (
            "nan",
            refused(
                "nan",
                |d| std::fs::write(d.join("m.csv"), "0.1,0.1,NaN,0.1\n").unwrap(),
                &map("m.csv", ""),
            ),
            &["m.csv", "row 1, column 3", "NaN"],
        ),
        (
            "hole",
            refused(
                "hole",
                |d| std::fs::write(d.join("m.csv"), "0.1,,0.1\n").unwrap(),
                &map("m.csv", ""),
            ),
            &["row 1, column 2 is empty", "hole"],
        ),
        (
            "ragged",
            refused(
                "ragged",
                |d| std::fs::write(d.join("m.csv"), "0.1,0.1,0.1\n0.1,0.1\n").unwrap(),
                &map("m.csv", ""),
            ),
            &["row 2 has 2 values"],
        ),
        (
            "word",
            refused(
                "word",
                |d| std::fs::write(d.join("m.csv"), "0.1,high,0.1\n").unwrap(),
                &map("m.csv", ""),
            ),
            &["`high` is not a number"],
        ),
        (
            "missing",
            refused("missing", |_| {}, &map("none.csv", "")),
            &["none.csv", "cannot read"],
        ),
        (
            "extension",
            refused(
                "extension",
                |d| std::fs::write(d.join("m.txt"), "0.1,0.1\n").unwrap(),
                &map("m.txt", ""),
            ),
            &[".csv, .npy or .png"],
        ),
        (
            "not npy",
            refused(
                "notnpy",
                |d| std::fs::write(d.join("m.npy"), "0.1,0.1\n").unwrap(),
                &map("m.npy", ""),
            ),
            &["m.npy", "not a NumPy"],
        ),
        (
            "size",
            refused(
                "size",
                |d| write_csv(&d.join("m.csv"), &[vec![0.1; 11]]),
                &map("m.csv", ", spacing = [0.01]"),
            ),
            &[
                "11 samples along x",
                "span 0.1 m",
                "extent along x is 0.2 m",
            ],
        ),
        (
            "rows in 2D",
            refused(
                "rows",
                |d| write_csv(&d.join("m.csv"), &[vec![0.1; 4], vec![0.1; 4]]),
                &map("m.csv", ""),
            ),
            &["one row", "2 rows"],
        ),
        (
            "png without heights",
            refused(
                "pngh",
                |d| write_png(&d.join("m.png"), &[vec![0; 4]]),
                &map("m.png", ""),
            ),
            &["heights = [low, high]"],
        ),
        (
            "below",
            refused(
                "below",
                |d| write_csv(&d.join("m.csv"), &[vec![-0.05; 4]]),
                &map("m.csv", ""),
            ),
            &["lies below the block", "y = -0.05"],
        ),
        (
            "short",
            refused(
                "short",
                |_| {},
                "surface = { kind = \"profile\", points = [[0.0, 0.05], [0.15, 0.06]] }",
            ),
            &["defined for x in 0..0.15", "spans 0..0.2"],
        ),
        (
            "order",
            refused(
                "order",
                |_| {},
                "surface = { kind = \"profile\", points = [[0.0, 0.05], [0.1, 0.06], [0.1, 0.07], [0.2, 0.0]] }",
            ),
            &["x must increase", "point 3"],
        ),
        (
            "slope",
            refused(
                "slope",
                |_| {},
                "surface = { kind = \"plane\", point = [0.1, 0.05], slope = [95.0] }",
            ),
            &["between -90 and 90"],
        ),
        (
            "unknown key",
            refused(
                "key",
                |_| {},
                "surface = { kind = \"plane\", point = [0.1, 0.05], slope = [5.0], tilt = 3 }",
            ),
            &["tilt"],
        ),
    ];
    for (name, error, words) in cases {
        let text = error.to_string();
        assert!(
            error.key.starts_with("blocks[0].surface"),
            "{name}: key {}",
            error.key
        );
        for w in words {
            assert!(text.contains(w), "{name}: `{text}` lacks `{w}`");
        }
    }
}

/// The displacement of the soil of the middle third of `scene`'s 1 m layer over its 0.5 s,
/// after its settling stage: the largest and the mean, m.
fn middle_third_displacement(scene: &Scene) -> (f64, f64) {
    let mut sim = build::<2>(scene).simulation;
    prepare(scene, &mut sim).unwrap();
    let start: std::collections::HashMap<u32, [f64; 2]> = (0..sim.particles.len())
        .filter(|&i| sim.particles.kind[i] == Kind::Soil)
        .map(|i| {
            (
                sim.particles.id[i],
                [sim.particles.state.x[i][0], sim.particles.state.x[i][1]],
            )
        })
        .collect();
    while sim.time < scene.simulation.end_time {
        sim.step().unwrap();
    }
    let moved: Vec<f64> = (0..sim.particles.len())
        .filter(|&i| sim.particles.kind[i] == Kind::Soil)
        .filter_map(|i| {
            let x0 = start.get(&sim.particles.id[i])?;
            let x = sim.particles.state.x[i];
            (x0[0] > 1.0 / 3.0 && x0[0] < 2.0 / 3.0).then(|| (x[0] - x0[0]).hypot(x[1] - x0[1]))
        })
        .collect();
    assert!(moved.len() > 100);
    let mean = moved.iter().sum::<f64>() / moved.len() as f64;
    (moved.iter().copied().fold(0.0, f64::max), mean)
}

#[test]
fn a_coarse_infinite_slope_stands_below_its_limit_and_flows_above() {
    // scenes/infinite_slope.toml at dx = 0.01 m (four particles deep), phi = 21.9 degrees.
    let dir = folder("slope");
    let slope = |theta: f64| {
        let (sin, cos) = theta.to_radians().sin_cos();
        let path = format!("{}/scenes/infinite_slope.toml", env!("CARGO_MANIFEST_DIR"));
        let text = std::fs::read_to_string(path).unwrap();
        parse_text(
            &text,
            &[
                "simulation.spacing=0.01",
                "settling.max_time=0.3",
                &format!("simulation.gravity.0={}", G * sin),
                &format!("simulation.gravity.1={}", -G * cos),
            ],
            &dir,
        )
        .unwrap()
    };
    let (largest, _) = middle_third_displacement(&slope(21.9 - 3.0));
    assert!(
        largest < 0.01,
        "phi - 3: moved up to {largest} m, a spacing is 0.01 m"
    );
    let (_, mean) = middle_third_displacement(&slope(21.9 + 3.0));
    assert!(
        mean > 0.03,
        "phi + 3: moved {mean} m on average, under three spacings"
    );
}

#[test]
fn cuts_leave_their_region_empty_and_the_weight_above_without_it() {
    let dir = folder("cuts");
    // A trench 4 cm wide and 2.8 cm deep, and a cave: a disc of radius 2 cm centred 4 cm deep
    // (the cuts' edges off the cell centres, which lie at 0.002 + 0.004 k).
    let text = scene_text("hydrostatic.toml", "")
        + "\n[[cuts]]\nshape = \"box\"\nmin = [0.032, 0.072]\nmax = [0.072, 0.2]\n\
           \n[[cuts]]\nshape = \"ball\"\ncentre = [0.14, 0.06]\nradius = 0.02\n";
    let s = parse_text(&text, &["simulation.spacing=0.004"], &dir).unwrap();
    let built = state::<2>(&s);
    let full =
        state::<2>(&parse("hydrostatic.toml", "", &["simulation.spacing=0.004"], &dir).unwrap());
    let in_trench = |x: &[f64]| x[0] > 0.032 && x[0] < 0.072 && x[1] > 0.072;
    let in_cave = |x: &[f64]| (x[0] - 0.14).hypot(x[1] - 0.06) < 0.02;
    assert!(built.iter().all(|p| !in_trench(&p.0) && !in_cave(&p.0)));
    let kept = full
        .iter()
        .filter(|p| !in_trench(&p.0) && !in_cave(&p.0))
        .count();
    assert_eq!(built.len(), kept, "every other cell is filled");
    check_vertical_stress::<2>(&s, |x| {
        let (x, y) = (x[0], x[1]);
        let mut depth = 0.1 - y;
        if x > 0.032 && x < 0.072 {
            depth -= 0.028;
        }
        let half = (0.02f64.powi(2) - (x - 0.14).powi(2)).max(0.0).sqrt();
        if half > 0.0 && y < 0.06 - half {
            depth -= 2.0 * half;
        }
        -RHO * G * depth
    });
    let e = parse_text(
        &(scene_text("hydrostatic.toml", "")
            + "\n[[cuts]]\nshape = \"ball\"\ncentre = [0.1, 0.05]\nradius = -1.0\n"),
        &[],
        &dir,
    )
    .unwrap_err();
    assert_eq!(e.key, "cuts[0].radius", "{e}");
}

#[test]
fn a_block_fills_its_region_a_mound_and_a_closed_mesh() {
    let dir = folder("region");
    // A half-disc mound of radius 3.1 cm on a bed 5 cm deep, listed after the bed (which takes the
    // disc's lower half): the top is s(x) = 0.05 + sqrt(r^2 - (x - 0.1)^2) over the disc. (No
    // column of cell centres, at 0.002 + 0.004 k, is tangent to the disc, where the chord that
    // `contains` gives is a rounding's length.)
    let text = scene_text("hydrostatic.toml", "")
        .replace("max = [0.2, 0.1]\n", "max = [0.2, 0.05]\n")
        + "\n[[blocks]]\nmaterial = \"sand\"\nmin = [0.0, 0.0]\nmax = [0.2, 0.12]\n\
           initial_stress = \"geostatic\"\nregion = { shape = \"ball\", centre = [0.1, 0.05], radius = 0.031 }\n";
    let s = parse_text(&text, &["simulation.spacing=0.004"], &dir).unwrap();
    let top = |x: f64| 0.05 + (0.031f64.powi(2) - (x - 0.1).powi(2)).max(0.0).sqrt();
    let built = state::<2>(&s);
    let above = built.iter().filter(|p| p.0[1] > 0.05).count();
    assert!(above > 20 && built.iter().all(|p| p.0[1] <= top(p.0[0]) + 1e-12));
    check_vertical_stress::<2>(&s, |x| -RHO * G * (top(x[0]) - x[1]));

    // The foot of mesh_foot.toml as a block's region fills the cells its body would take.
    let foot = format!("{}/scenes/meshes/foot.obj", env!("CARGO_MANIFEST_DIR"));
    let text = scene_text("hydrostatic_3d.toml", "").replace(
        "initial_stress = \"geostatic\"\n",
        &format!(
            "initial_stress = \"geostatic\"\nregion = {{ shape = \"mesh\", file = \"{foot}\", offset = [0.1, 0.05, 0.025] }}\n"
        ),
    );
    let s = parse_text(&text, &["simulation.spacing=0.005"], &dir).unwrap();
    let filled: Vec<Vec<f64>> = state::<3>(&s).into_iter().map(|p| p.0).collect();
    let body = format!(
        "[[bodies]]\nname = \"foot\"\nshape = \"mesh\"\nfile = \"{foot}\"\noffset = [0.1, 0.05, 0.025]\ndensity = 1000.0\n"
    );
    let with_body = parse_text(
        &(scene_text("hydrostatic_3d.toml", "") + &body),
        &["simulation.spacing=0.005"],
        &dir,
    )
    .unwrap();
    let sim = build::<3>(&with_body).simulation;
    let p = &sim.particles;
    let voxels: Vec<Vec<f64>> = (0..p.len())
        .filter(|&i| p.kind[i] == Kind::Rigid)
        .map(|i| p.state.x[i].iter().copied().collect())
        .collect();
    assert!(filled.len() > 50, "{} particles", filled.len());
    assert_eq!(filled, voxels);
}
