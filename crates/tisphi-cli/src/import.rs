//! `tisphi import-tisphi`: a scene file of the original tiSPHi (JSON: Configuration, Materials,
//! Blocks, Motions; `crates/tisphi-cli/tests/fixtures/tisphi-scenes/FORMAT.md`) converted to the equivalent
//! TOML scene. Every field it understands is mapped; the others are listed, with the reason,
//! in the scene's header comment and on the terminal.
//!
//! Mapping: particleRadius r gives the spacing 2r; kh the smoothing length h = kh x spacing
//! (tisphi's `smoothing_ratio`); kappa the support radius kappa x h, fixed at 2h by tisphi's
//! kernels. (FORMAT.md words the two the other way round; this reading is the one that gives the
//! scenes' kh = 1.5, kappa = 2 the paper's h = 1.5 dx and the Wendland support 2h, where the other
//! would give a support of 1.5 x 2r, too small for the kernel.) simulationMethod 1 (WCSPH) makes the fluid materials water with the sound speed
//! sqrt(stiffness x exponent / density0) of the Tait coefficient and the kinematic viscosity
//! `viscosity`, 3 (Drucker-Prager) the granular ones soil; a block of a rigid material (matType
//! 11) is a box body, prescribed at its velocity where isDynamic is 0, else free; a motion makes
//! the velocity of the body it drives a schedule (velocityInit from startTime to endTime, at rest
//! after); any boundary but 0 puts dummy-particle walls on every face of the domain. The
//! original's `viscosity` is taken as the kinematic viscosity (m^2/s) and `stopAtTime` (a pause
//! there) as the end where no `exitAtTime` is given; both are said in the notes.

use serde_json::Value;
use std::fmt::Write as _;
use std::path::Path;

/// Fields of the Configuration that only the original's GUI or its exporter reads.
const GUI_ONLY: &[&str] = &[
    "GPUmemoryPercent",
    "colorTitle",
    "colorGroup",
    "comment",
    "stepsPerRenderUpdate",
    "pauseAtStart",
    "stopEveryStep",
    "showBdyPts",
    "kradius",
    "givenMax",
    "givenMin",
    "fixMax",
    "fixMin",
    "exportEveryRender",
    "exportFrame",
    "exportVTK",
    "exportCSV",
];

/// Fields of the Configuration the conversion reads.
const MAPPED: &[&str] = &[
    "is2D",
    "domainStart",
    "domainEnd",
    "gravitation",
    "particleRadius",
    "kappa",
    "kh",
    "simulationMethod",
    "timeStepSizeMin",
    "boundary",
    "kernel",
    "kernelCorrection",
    "timeIntegration",
    "xsph",
    "stopAtTime",
    "exitAtTime",
    "stopAtStep",
    "exitAtStep",
    "exportEveryTime",
];

/// A converted scene: its TOML text and the fields left out, each with its reason.
pub struct Converted {
    /// The scene.
    pub toml: String,
    /// `field: reason` for every field not mapped.
    pub ignored: Vec<String>,
}

fn number(v: &Value, what: &str) -> Result<f64, String> {
    v.as_f64()
        .filter(|x| x.is_finite())
        .ok_or_else(|| format!("`{what}` must be a number (got {v})"))
}

fn vector(v: &Value, what: &str, dim: usize) -> Result<Vec<f64>, String> {
    let a = v
        .as_array()
        .ok_or_else(|| format!("`{what}` must be an array of numbers"))?;
    if a.len() < dim {
        return Err(format!("`{what}` has {} components, {dim} needed", a.len()));
    }
    a.iter().take(dim).map(|x| number(x, what)).collect()
}

fn list(v: &[f64]) -> String {
    let items: Vec<String> = v.iter().map(|x| format!("{x:?}")).collect();
    format!("[{}]", items.join(", "))
}

/// Converts the JSON text of an original tiSPHi scene named `name`.
pub fn convert(json: &str, name: &str) -> Result<Converted, String> {
    let root: Value = serde_json::from_str(json).map_err(|e| format!("not JSON: {e}"))?;
    let config = root
        .get("Configuration")
        .and_then(Value::as_object)
        .ok_or("no `Configuration` object")?;
    let mut ignored = Vec::new();
    let get = |k: &str| config.get(k);
    let two_d = get("is2D").and_then(Value::as_bool).unwrap_or(false);
    let dim = if two_d { 2 } else { 3 };
    let radius = number(
        get("particleRadius").ok_or("no `particleRadius`")?,
        "particleRadius",
    )?;
    if radius <= 0.0 {
        return Err(format!("`particleRadius` must be positive (got {radius})"));
    }
    let spacing = 2.0 * radius;
    let method = get("simulationMethod").and_then(Value::as_i64).unwrap_or(3);
    match method {
        1 | 3 => {}
        2 => return Err("simulationMethod 2 (mu(I) rheology) has no tisphi equivalent".into()),
        m => return Err(format!("unknown simulationMethod {m}")),
    }
    let kh = get("kh")
        .map(|v| number(v, "kh"))
        .transpose()?
        .unwrap_or(1.5);
    if let Some(k) = get("kappa") {
        let k = number(k, "kappa")?;
        if (k - 2.0).abs() > 1e-12 {
            ignored.push(format!("kappa = {k}: tisphi's kernels reach 2 h"));
        }
    }
    let kernel = match get("kernel").and_then(Value::as_i64).unwrap_or(1) {
        0 => "cubic_spline",
        1 => "wendland_c2",
        k => return Err(format!("unknown kernel {k}")),
    };
    let integrator = match get("timeIntegration").and_then(Value::as_i64).unwrap_or(2) {
        1 => "symplectic_euler",
        2 => "leap_frog",
        4 => "rk4",
        k => return Err(format!("unknown timeIntegration {k}")),
    };
    if get("kernelCorrection").and_then(Value::as_i64).unwrap_or(0) != 0 {
        ignored.push("kernelCorrection: tisphi has no CSPM correction".into());
    }
    if let Some(t) = get("timeStepSizeMin") {
        ignored.push(format!(
            "timeStepSizeMin = {t}: tisphi sets the step by the CFL, force and viscous conditions"
        ));
    }
    let time_of = |k: &str| get(k).and_then(Value::as_f64).filter(|t| *t > 0.0);
    let end = time_of("exitAtTime").or(time_of("stopAtTime"));
    let steps = ["exitAtStep", "stopAtStep"]
        .iter()
        .find_map(|k| get(k).and_then(Value::as_u64).filter(|s| *s > 0));
    if time_of("exitAtTime").is_none() && time_of("stopAtTime").is_some() {
        ignored.push("stopAtTime (a pause in the original) taken as the end time".into());
    }
    let end_time = match (end, steps) {
        (Some(t), _) => t,
        (None, Some(_)) => 1e9,
        (None, None) => {
            ignored.push(
                "no end: neither exitAtTime, stopAtTime nor a step limit; end_time = 1 s".into(),
            );
            1.0
        }
    };
    let lo = vector(
        get("domainStart").ok_or("no `domainStart`")?,
        "domainStart",
        dim,
    )?;
    let hi = vector(get("domainEnd").ok_or("no `domainEnd`")?, "domainEnd", dim)?;
    let gravity = get("gravitation")
        .map(|g| vector(g, "gravitation", dim))
        .transpose()?;
    let boundary = get("boundary").and_then(Value::as_i64).unwrap_or(2);
    match boundary {
        0 | 2 => {}
        1 => ignored.push("boundary 1 (enforced collision): dummy-particle walls instead".into()),
        3 | 4 => ignored.push(format!(
            "boundary {boundary} (repulsive particles): dummy-particle walls only"
        )),
        b => return Err(format!("unknown boundary {b}")),
    }
    let xsph = get("xsph").and_then(Value::as_bool).unwrap_or(false);
    let export = time_of("exportEveryTime");
    let display: Vec<&str> = config
        .keys()
        .map(String::as_str)
        .filter(|k| GUI_ONLY.contains(k))
        .collect();
    if !display.is_empty() {
        ignored.push(format!(
            "{}: display and export settings of the original (tisphi writes frames every \
             exportEveryTime)",
            display.join(", ")
        ));
    }
    let unknown: Vec<&str> = config
        .keys()
        .map(String::as_str)
        .filter(|k| !GUI_ONLY.contains(k) && !MAPPED.contains(k))
        .collect();
    if !unknown.is_empty() {
        ignored.push(format!("{}: not part of the format", unknown.join(", ")));
    }
    if two_d {
        ignored.push("z components (2D scene): dropped".into());
    }

    let mut toml = String::new();
    let w = &mut toml;
    let _ = writeln!(
        w,
        "# Converted by `tisphi import-tisphi` from the original tiSPHi scene {name}.json."
    );
    let header_at = w.len();
    let _ = writeln!(
        w,
        "\n[simulation]\nname = {name:?}\ndimension = {dim}\nspacing = {spacing:?}\nend_time = {end_time:?}"
    );
    let _ = writeln!(
        w,
        "integrator = \"{integrator}\"\nkernel = \"{kernel}\"\nsmoothing_ratio = {kh:?}"
    );
    if let Some(g) = &gravity {
        let _ = writeln!(w, "gravity = {}", list(g));
    }
    if let Some(s) = steps {
        let _ = writeln!(w, "max_steps = {s}");
    }
    let _ = writeln!(w, "\n[domain]\nmin = {}\nmax = {}", list(&lo), list(&hi));
    if boundary != 0 {
        let sides = if two_d {
            "[\"left\", \"right\", \"bottom\", \"top\"]"
        } else {
            "[\"left\", \"right\", \"bottom\", \"top\", \"back\", \"front\"]"
        };
        let condition = if method == 1 { "free_slip" } else { "no_slip" };
        let _ = writeln!(w, "\n[walls]\nsides = {sides}\ncondition = \"{condition}\"");
    }

    // Materials by id: fluid and granular ones become materials, rigid ones densities of bodies.
    let materials = root
        .get("Materials")
        .and_then(Value::as_array)
        .ok_or("no `Materials` list")?;
    let mut kinds = std::collections::BTreeMap::new();
    for (k, m) in materials.iter().enumerate() {
        let what = |f: &str| format!("Materials[{k}].{f}");
        let field = |f: &str| {
            m.get(f)
                .ok_or_else(|| format!("no `{}`", what(f)))
                .and_then(|v| number(v, &what(f)))
        };
        let id = m
            .get("matId")
            .and_then(Value::as_i64)
            .ok_or_else(|| format!("no `{}`", what("matId")))?;
        let mat_type = m
            .get("matType")
            .and_then(Value::as_i64)
            .ok_or_else(|| format!("no `{}`", what("matType")))?;
        match (mat_type, method) {
            (1, 1) => {
                let rho = field("density0")?;
                let exponent = m
                    .get("exponent")
                    .map(|v| number(v, &what("exponent")))
                    .transpose()?
                    .unwrap_or(7.0);
                let c = (field("stiffness")? * exponent / rho).sqrt();
                let _ = writeln!(
                    w,
                    "\n# Tait coefficient {} Pa: sound speed sqrt(B gamma / rho0).",
                    field("stiffness")?
                );
                let _ = writeln!(
                    w,
                    "[materials.water{id}]\nmodel = \"water\"\ndensity = {rho:?}\nsound_speed = {c:?}\nexponent = {exponent:?}\nviscosity = {:?}",
                    m.get("viscosity")
                        .map(|v| number(v, &what("viscosity")))
                        .transpose()?
                        .unwrap_or(0.0)
                );
                kinds.insert(id, (format!("water{id}"), rho, false));
                ignored.push(format!(
                    "Materials[{k}].viscosity taken as the kinematic viscosity in m^2/s (the format gives no unit)"
                ));
            }
            (2, 3) => {
                let rho = field("density0")?;
                let _ = writeln!(
                    w,
                    "\n[materials.soil{id}]\nmodel = \"drucker_prager\"\ndensity = {rho:?}\nyoungs_modulus = {:?}\npoisson_ratio = {:?}\nfriction_angle = {:?}\ncohesion = {:?}\ndilatancy_angle = {:?}",
                    field("EYoungMod")?,
                    field("poison")?,
                    field("friction")?,
                    m.get("cohesion")
                        .map(|v| number(v, &what("cohesion")))
                        .transpose()?
                        .unwrap_or(0.0),
                    m.get("dilatancy")
                        .map(|v| number(v, &what("dilatancy")))
                        .transpose()?
                        .unwrap_or(0.0)
                );
                kinds.insert(id, (format!("soil{id}"), rho, false));
            }
            (11, _) => {
                kinds.insert(id, (String::new(), field("density0")?, true));
            }
            (1 | 2, _) => ignored.push(format!(
                "material {id} (matType {mat_type}): not simulated by simulationMethod {method}"
            )),
            (t, _) => return Err(format!("{}: unknown matType {t}", what("matType"))),
        }
    }
    if materials.iter().any(|m| m.get("color").is_some()) {
        ignored.push("Materials[].color: display setting".into());
    }

    // Motions by the object they drive.
    let mut motions = std::collections::BTreeMap::new();
    for (k, m) in root
        .get("Motions")
        .and_then(Value::as_array)
        .into_iter()
        .flatten()
        .enumerate()
    {
        let what = |f: &str| format!("Motions[{k}].{f}");
        let id = m
            .get("motionId")
            .and_then(Value::as_i64)
            .ok_or_else(|| format!("no `{}`", what("motionId")))?;
        let start = number(
            m.get("startTime").unwrap_or(&Value::from(0.0)),
            &what("startTime"),
        )?;
        let stop = number(
            m.get("endTime").unwrap_or(&Value::from(f64::MAX)),
            &what("endTime"),
        )?;
        let v = vector(
            m.get("velocityInit")
                .ok_or_else(|| format!("no `{}`", what("velocityInit")))?,
            &what("velocityInit"),
            dim,
        )?;
        if m.get("constant").and_then(Value::as_bool) == Some(false) {
            ignored.push(format!(
                "{}: a varying motion is read as constant",
                what("constant")
            ));
        }
        motions.insert(id, (k, start, stop, v));
    }

    let blocks = root
        .get("Blocks")
        .and_then(Value::as_array)
        .ok_or("no `Blocks` list")?;
    let mut used_motions = std::collections::BTreeSet::new();
    for (k, b) in blocks.iter().enumerate() {
        let what = |f: &str| format!("Blocks[{k}].{f}");
        let size = vector(
            b.get("size")
                .ok_or_else(|| format!("no `{}`", what("size")))?,
            &what("size"),
            dim,
        )?;
        let at = vector(
            b.get("translation")
                .ok_or_else(|| format!("no `{}`", what("translation")))?,
            &what("translation"),
            dim,
        )?;
        let max: Vec<f64> = at.iter().zip(&size).map(|(a, s)| a + s).collect();
        let v = b
            .get("velocity")
            .map(|v| vector(v, &what("velocity"), dim))
            .transpose()?
            .unwrap_or(vec![0.0; dim]);
        let id = b
            .get("objectId")
            .and_then(Value::as_i64)
            .unwrap_or(k as i64);
        let mat = b
            .get("materialId")
            .and_then(Value::as_i64)
            .ok_or_else(|| format!("no `{}`", what("materialId")))?;
        if b.get("rotationAngle")
            .and_then(Value::as_f64)
            .is_some_and(|a| a != 0.0)
        {
            ignored.push(format!(
                "{}: tisphi's boxes are axis-aligned",
                what("rotationAngle")
            ));
        }
        let Some((material, density, rigid)) = kinds.get(&mat) else {
            ignored.push(format!(
                "Blocks[{k}] (object {id}): its material {mat} is not simulated"
            ));
            continue;
        };
        if *rigid {
            let _ = writeln!(
                w,
                "\n[[bodies]]\nname = \"object{id}\"\nshape = \"box\"\nmin = {}\nmax = {}\ndensity = {density:?}",
                list(&at),
                list(&max)
            );
            let prescribed = b.get("isDynamic").and_then(Value::as_i64) == Some(0);
            let _ = writeln!(
                w,
                "motion = \"{}\"",
                if prescribed { "prescribed" } else { "free" }
            );
            match motions.get(&id) {
                Some((_, start, stop, mv)) if prescribed => {
                    used_motions.insert(id);
                    let row = |t: f64, v: &[f64]| {
                        let mut r = vec![t];
                        r.extend_from_slice(v);
                        list(&r)
                    };
                    let eps = 1e-9;
                    let rest = vec![0.0; dim];
                    let mut rows = vec![row(0.0, &v)];
                    if *start > 0.0 {
                        rows.push(row((start - eps).max(0.0), &v));
                    }
                    rows.push(row(*start, mv));
                    if *stop < 1e300 {
                        rows.push(row(*stop, mv));
                        rows.push(row(stop + eps, &rest));
                    }
                    let _ = writeln!(w, "velocity_schedule = [{}]", rows.join(", "));
                }
                _ => {
                    let _ = writeln!(w, "velocity = {}", list(&v));
                }
            }
        } else {
            let _ = writeln!(
                w,
                "\n[[blocks]]\nmaterial = \"{material}\"\nmin = {}\nmax = {}",
                list(&at),
                list(&max)
            );
            if v.iter().any(|c| *c != 0.0) {
                let _ = writeln!(w, "velocity = {}", list(&v));
            }
        }
    }
    for (id, (k, ..)) in &motions {
        if !used_motions.contains(id) {
            ignored.push(format!(
                "Motions[{k}]: drives object {id}, which is not a prescribed rigid body (tisphi moves bodies only)"
            ));
        }
    }
    let _ = writeln!(w, "\n[stabilisation.xsph]\nenabled = {xsph}");
    if let Some(dt) = export {
        let _ = writeln!(w, "\n[output]\ninterval = {dt:?}");
    }
    let mut header = String::new();
    if !ignored.is_empty() {
        header.push_str("# Not mapped:\n");
        for i in &ignored {
            let _ = writeln!(header, "#   {i}");
        }
    }
    toml.insert_str(header_at, &header);
    tisphi::scenes::parse_scene(&toml, &[])
        .map_err(|e| format!("the converted scene is not valid ({e}):\n{toml}"))?;
    Ok(Converted { toml, ignored })
}

/// `tisphi import-tisphi FILE.json [--out FILE.toml]`: writes the converted scene (default: the
/// JSON file's name with `.toml`, in the current folder); returns its path and the fields left out.
pub fn import(
    json: &Path,
    out: Option<&Path>,
    force: bool,
) -> Result<(std::path::PathBuf, Vec<String>), String> {
    let text = std::fs::read_to_string(json).map_err(|e| format!("{}: {e}", json.display()))?;
    let name = json
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "scene".into());
    let converted = convert(&text, &name).map_err(|e| format!("{}: {e}", json.display()))?;
    let path = out
        .map(Path::to_path_buf)
        .unwrap_or_else(|| Path::new(&name).with_extension("toml"));
    if path.exists() && !force {
        return Err(format!(
            "{} exists; choose --out or pass --force",
            path.display()
        ));
    }
    std::fs::write(&path, &converted.toml).map_err(|e| format!("{}: {e}", path.display()))?;
    Ok((path, converted.ignored))
}
