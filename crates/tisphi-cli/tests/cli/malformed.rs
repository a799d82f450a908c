//! Malformed scenes through the binary: each is refused with exit status 2 and its own message,
//! naming the line and the key where the file has them, before anything is built or written.

use std::path::Path;
use std::process::Command;

const PLATE: &str = include_str!("../../../../scenes/plate_drag.toml");
const CYLINDER: &str = include_str!("../../../../scenes/cylinder_drop.toml");
const WATER: &str = include_str!("../../../../scenes/dambreak_ko.toml");
const FOOT: &str = include_str!("../../../../scenes/mesh_foot.toml");

/// `base` with `from` replaced by `to` (which must occur).
fn edit(base: &str, from: &str, to: &str) -> String {
    assert!(base.contains(from), "the scene has no `{from}`");
    base.replacen(from, to, 1)
}

/// Runs `tisphi VERB scene` on `text` written to `dir/name.toml`; exit status and stderr.
fn refuse(dir: &Path, name: &str, text: &str, verb: &str) -> (Option<i32>, String) {
    let path = dir.join(format!("{name}.toml"));
    std::fs::write(&path, text).unwrap();
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_tisphi"));
    cmd.arg(verb).arg(&path);
    if verb == "run" {
        cmd.arg("--out")
            .arg(dir.join(format!("out-{name}")))
            .arg("--quiet");
    }
    let o = cmd.output().unwrap();
    (
        o.status.code(),
        String::from_utf8_lossy(&o.stderr).into_owned(),
    )
}

#[test]
fn malformed_scenes_are_refused_each_with_its_own_message() {
    let dir = std::env::temp_dir().join(format!("tisphi-malformed-{}", std::process::id()));
    std::fs::create_dir_all(dir.join("meshes")).unwrap();
    std::fs::write(
        dir.join("meshes/garbage.obj"),
        [0u8, 159, 146, 150, 255, 0, 7, 1],
    )
    .unwrap();
    let mesh = |file: &str| {
        FOOT.replace(
            "file = \"meshes/foot.obj\"",
            &format!("file = \"meshes/{file}\""),
        )
    };
    let ball = |name: &str, centre: &str| {
        format!(
            "{PLATE}\n[[bodies]]\nname = \"{name}\"\nshape = \"ball\"\ncentre = {centre}\nradius = 0.01\ndensity = 7000.0\n"
        )
    };
    let cases: Vec<(&str, String, &str)> = vec![
        ("syntax", edit(PLATE, "spacing = 0.001", "spacing = = 0.001"), "malformed TOML at line"),
        ("wrong type", edit(PLATE, "spacing = 0.001", "spacing = \"fine\""), "line 14: key `simulation.spacing`"),
        ("unknown key", edit(PLATE, "cfl = 0.2", "cfl = 0.2\nspacng = 0.1"), "key `simulation.spacng`: unknown key"),
        ("unknown table", edit(PLATE, "[domain]", "[domian]"), "key `domian`: unknown key"),
        ("missing key", edit(PLATE, "end_time = 0.1\n", ""), "key `simulation.end_time`: missing required key"),
        ("negative spacing", edit(PLATE, "spacing = 0.001", "spacing = -0.001"), "key `simulation.spacing`: must be positive"),
        ("dimension 4", edit(PLATE, "dimension = 2", "dimension = 4"), "key `simulation.dimension`: must be 2 or 3"),
        ("cfl above 1", edit(PLATE, "cfl = 0.2", "cfl = 1.5"), "key `simulation.cfl`: must lie in (0, 1]"),
        ("unknown integrator", edit(PLATE, "integrator = \"leap_frog\"", "integrator = \"euler2\""), "simulation.integrator"),
        ("inverted domain", edit(PLATE, "max = [0.24, 0.16]", "max = [-0.24, 0.16]"), "key `domain.max`: must exceed domain.min"),
        ("3D corner in 2D", edit(PLATE, "max = [0.24, 0.16]", "max = [0.24, 0.16, 0.1]"), "key `domain.max`: expected 2 components"),
        ("front wall in 2D", edit(PLATE, "sides = [\"left\", \"right\", \"bottom\"]", "sides = [\"left\", \"front\"]"), "key `walls.sides`"),
        ("block outside", edit(PLATE, "max = [0.24, 0.08]", "max = [0.3, 0.08]"), "lies outside the domain"),
        ("unknown material", edit(PLATE, "material = \"sand\"", "material = \"clay\""), "no material named `clay`"),
        ("no block", format!("blocks = []\n{}", PLATE.replace("[[blocks]]\nmaterial = \"sand\"\nmin = [0.0, 0.0]\nmax = [0.24, 0.08]\ninitial_stress = \"geostatic\"\n", "")), "a scene needs at least one block"),
        ("Poisson 0.5", edit(PLATE, "poisson_ratio = 0.3", "poisson_ratio = 0.5"), "key `materials.sand.poisson_ratio`: must lie in [0, 0.5)"),
        ("friction 95", edit(PLATE, "friction_angle = 30.0", "friction_angle = 95.0"), "line 34: key `materials.sand.friction_angle`"),
        ("dilatancy above friction", edit(PLATE, "dilatancy_angle = 0.0", "dilatancy_angle = 40.0"), "key `materials.sand.dilatancy_angle`"),
        ("negative sound speed", edit(WATER, "sound_speed = ", "sound_speed = -"), "sound_speed`: must be positive"),
        ("geostatic water", edit(WATER, "initial_stress = \"hydrostatic\"", "initial_stress = \"geostatic\""), "water carries no K0 state"),
        ("body outside", edit(PLATE, "max = [0.044, 0.066]", "max = [0.044, 0.2]"), "body `plate` ([0.04, 0.05]..[0.044, 0.2]) lies outside"),
        ("overlapping bodies", ball("ball", "[0.042, 0.058]"), "body `ball` overlaps body `plate`"),
        ("duplicate body", ball("plate", "[0.12, 0.12]"), "must be non-empty, without commas, and unique"),
        ("thin body", edit(PLATE, "max = [0.044, 0.066]", "max = [0.0403, 0.066]"), "thinner than one spacing"),
        ("negative body density", edit(PLATE, "density = 7000.0", "density = -7000.0"), "key `bodies[0].density`: must be positive"),
        ("body friction 90", edit(PLATE, "density = 7000.0", "density = 7000.0\nfriction_angle = 90.0"), "key `bodies[0].friction_angle`: must be at least 0 and below 90"),
        ("unknown dof", edit(CYLINDER, "motion = \"free\"", "motion = \"prescribed\"\nfree = [\"q\"]"), "bodies[0].free"),
        ("negative radius", edit(CYLINDER, "radius = 0.02", "radius = -0.02"), "line 41: key `bodies[0].radius`"),
        ("missing mesh", mesh("none.obj"), "none.obj: No such file"),
        ("garbage mesh", mesh("garbage.obj"), "garbage.obj: the mesh has no triangles"),
        ("duplicate probe", edit(PLATE, "name = \"kinetic_energy\"", "name = \"kinetic_energy\"\nquantity = \"kinetic_energy\"\n\n[[probes]]\ntype = \"global\"\nname = \"kinetic_energy\""), "duplicate probe name"),
        ("negative frame interval", edit(PLATE, "interval = 0.01", "interval = -0.01"), "key `output.interval`: must be non-negative"),
        ("spacing beyond memory", edit(PLATE, "spacing = 0.001", "spacing = 0.000001"), "more than the"),
    ];
    assert!(cases.len() >= 25);
    let mut messages = std::collections::HashSet::new();
    let mut failures = Vec::new();
    for (name, text, needle) in &cases {
        let file = name.replace(' ', "_");
        for verb in ["check", "run"] {
            let (code, stderr) = refuse(&dir, &file, text, verb);
            if code != Some(2) || !stderr.contains(needle) || stderr.contains("panicked") {
                failures.push(format!(
                    "{name} ({verb}): status {code:?}, `{}` should say `{needle}`",
                    stderr.trim()
                ));
            }
            if dir.join(format!("out-{file}")).exists() {
                failures.push(format!("{name}: `run` wrote output"));
            }
            messages.insert(stderr.lines().next().unwrap_or_default().replace(&file, ""));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
    assert_eq!(
        messages.len(),
        cases.len(),
        "two malformed scenes share a message"
    );
    std::fs::remove_dir_all(&dir).ok();
}
