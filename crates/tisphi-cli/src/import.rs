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

use serde_json::{Map, Value};
use std::collections::{BTreeMap, BTreeSet};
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

/// Converts the JSON text of an original tiSPHi scene named `name`: the Configuration to the
/// settings, the Materials, the Motions and the Blocks to materials, blocks and bodies, in this
/// order (the first error found is the one returned); the fields left out head the scene.
pub fn convert(json: &str, name: &str) -> Result<Converted, String> {
    let root: Value = serde_json::from_str(json).map_err(|e| format!("not JSON: {e}"))?;
    let config = root
        .get("Configuration")
        .and_then(Value::as_object)
        .ok_or("no `Configuration` object")?;
    let mut ignored = Vec::new();
    let settings = Settings::read(config, &mut ignored)?;
    let mut toml = String::new();
    let _ = writeln!(
        toml,
        "# Converted by `tisphi import-tisphi` from the original tiSPHi scene {name}.json."
    );
    let header_at = toml.len();
    settings.write(&mut toml, name);
    let materials = write_materials(&root, settings.method, &mut toml, &mut ignored)?;
    let motions = read_motions(&root, settings.dim, &mut ignored)?;
    let blocks = BlockConverter {
        dim: settings.dim,
        materials: &materials,
        motions: &motions,
    };
    let driven = blocks.write(&root, &mut toml, &mut ignored)?;
    for (id, motion) in &motions {
        if !driven.contains(id) {
            ignored.push(format!(
                "Motions[{}]: drives object {id}, which is not a prescribed rigid body (tisphi moves bodies only)",
                motion.index
            ));
        }
    }
    let _ = writeln!(toml, "\n[stabilisation.xsph]\nenabled = {}", settings.xsph);
    if let Some(dt) = settings.export {
        let _ = writeln!(toml, "\n[output]\ninterval = {dt:?}");
    }
    toml.insert_str(header_at, &not_mapped_header(&ignored));
    tisphi::scenes::parse_scene(&toml, &[])
        .map_err(|e| format!("the converted scene is not valid ({e}):\n{toml}"))?;
    Ok(Converted { toml, ignored })
}

/// The comment that lists the fields left out, empty if none is.
fn not_mapped_header(ignored: &[String]) -> String {
    let mut header = String::new();
    if !ignored.is_empty() {
        header.push_str("# Not mapped:\n");
        for i in ignored {
            let _ = writeln!(header, "#   {i}");
        }
    }
    header
}

/// The settings of the original's Configuration, as the conversion maps them.
struct Settings {
    /// A 2D scene (`is2D`).
    two_d: bool,
    /// Its dimension, 2 or 3.
    dim: usize,
    /// Particle spacing, m: twice `particleRadius`.
    spacing: f64,
    /// `simulationMethod`: 1 WCSPH (water), 3 Drucker-Prager (soil).
    method: i64,
    /// `kh`, the smoothing ratio h / spacing.
    kh: f64,
    /// tisphi's name of the kernel.
    kernel: &'static str,
    /// tisphi's name of the time integrator.
    integrator: &'static str,
    /// End time, s.
    end_time: f64,
    /// Step limit, where the original has one.
    steps: Option<u64>,
    /// Lower corner of the domain, m.
    lo: Vec<f64>,
    /// Upper corner of the domain, m.
    hi: Vec<f64>,
    /// Gravity, m/s^2, where given.
    gravity: Option<Vec<f64>>,
    /// `boundary`: 0 none, else walls on every face.
    boundary: i64,
    /// `xsph`.
    xsph: bool,
    /// Simulated time between frames, s (`exportEveryTime`).
    export: Option<f64>,
}

impl Settings {
    /// Reads the Configuration `config`, noting in `ignored` what it leaves out.
    fn read(config: &Map<String, Value>, ignored: &mut Vec<String>) -> Result<Settings, String> {
        let get = |k: &str| config.get(k);
        let two_d = get("is2D").and_then(Value::as_bool).unwrap_or(false);
        let dim = if two_d { 2 } else { 3 };
        let (spacing, method, kh) = resolution(config, ignored)?;
        let (kernel, integrator) = schemes(config, ignored)?;
        let (end_time, steps) = end_of_run(config, ignored);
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
            1 => {
                ignored.push("boundary 1 (enforced collision): dummy-particle walls instead".into())
            }
            3 | 4 => ignored.push(format!(
                "boundary {boundary} (repulsive particles): dummy-particle walls only"
            )),
            b => return Err(format!("unknown boundary {b}")),
        }
        let xsph = get("xsph").and_then(Value::as_bool).unwrap_or(false);
        let export = positive_time(config, "exportEveryTime");
        note_unread_fields(config, two_d, ignored);
        Ok(Settings {
            two_d,
            dim,
            spacing,
            method,
            kh,
            kernel,
            integrator,
            end_time,
            steps,
            lo,
            hi,
            gravity,
            boundary,
            xsph,
            export,
        })
    }

    /// Writes the `[simulation]`, `[domain]` and (for any boundary but 0) `[walls]` tables of
    /// the scene `name`: free-slip walls for water, no-slip for soil.
    fn write(&self, w: &mut String, name: &str) {
        let (dim, spacing, end_time) = (self.dim, self.spacing, self.end_time);
        let (integrator, kernel, kh) = (self.integrator, self.kernel, self.kh);
        let _ = writeln!(
            w,
            "\n[simulation]\nname = {name:?}\ndimension = {dim}\nspacing = {spacing:?}\nend_time = {end_time:?}"
        );
        let _ = writeln!(
            w,
            "integrator = \"{integrator}\"\nkernel = \"{kernel}\"\nsmoothing_ratio = {kh:?}"
        );
        if let Some(g) = &self.gravity {
            let _ = writeln!(w, "gravity = {}", list(g));
        }
        if let Some(s) = self.steps {
            let _ = writeln!(w, "max_steps = {s}");
        }
        let _ = writeln!(
            w,
            "\n[domain]\nmin = {}\nmax = {}",
            list(&self.lo),
            list(&self.hi)
        );
        if self.boundary != 0 {
            let sides = if self.two_d {
                "[\"left\", \"right\", \"bottom\", \"top\"]"
            } else {
                "[\"left\", \"right\", \"bottom\", \"top\", \"back\", \"front\"]"
            };
            let condition = if self.method == 1 {
                "free_slip"
            } else {
                "no_slip"
            };
            let _ = writeln!(w, "\n[walls]\nsides = {sides}\ncondition = \"{condition}\"");
        }
    }
}

/// The spacing 2r (m) of `particleRadius` r, the `simulationMethod` (1 or 3; 2, mu(I) rheology,
/// has no equivalent) and the smoothing ratio `kh` (default 1.5); a `kappa` other than 2 is noted.
fn resolution(
    config: &Map<String, Value>,
    ignored: &mut Vec<String>,
) -> Result<(f64, i64, f64), String> {
    let get = |k: &str| config.get(k);
    let radius = number(
        get("particleRadius").ok_or("no `particleRadius`")?,
        "particleRadius",
    )?;
    if radius <= 0.0 {
        return Err(format!("`particleRadius` must be positive (got {radius})"));
    }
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
    Ok((2.0 * radius, method, kh))
}

/// tisphi's names of the `kernel` (0 cubic spline, 1 Wendland C2) and of the `timeIntegration`
/// (1 symplectic Euler, 2 leap-frog, 4 RK4); a kernel correction and a least time step are noted.
fn schemes(
    config: &Map<String, Value>,
    ignored: &mut Vec<String>,
) -> Result<(&'static str, &'static str), String> {
    let get = |k: &str| config.get(k);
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
    Ok((kernel, integrator))
}

/// The time `key` of the Configuration, s, where it is positive.
fn positive_time(config: &Map<String, Value>, key: &str) -> Option<f64> {
    config.get(key).and_then(Value::as_f64).filter(|t| *t > 0.0)
}

/// The end time (s) and the step limit: `exitAtTime`, else `stopAtTime` (a pause in the
/// original, noted), else 1e9 s under a step limit (`exitAtStep` or `stopAtStep`), else 1 s.
fn end_of_run(config: &Map<String, Value>, ignored: &mut Vec<String>) -> (f64, Option<u64>) {
    let (exit, stop) = (
        positive_time(config, "exitAtTime"),
        positive_time(config, "stopAtTime"),
    );
    let steps = ["exitAtStep", "stopAtStep"]
        .iter()
        .find_map(|k| config.get(*k).and_then(Value::as_u64).filter(|s| *s > 0));
    if exit.is_none() && stop.is_some() {
        ignored.push("stopAtTime (a pause in the original) taken as the end time".into());
    }
    let end_time = match (exit.or(stop), steps) {
        (Some(t), _) => t,
        (None, Some(_)) => 1e9,
        (None, None) => {
            ignored.push(
                "no end: neither exitAtTime, stopAtTime nor a step limit; end_time = 1 s".into(),
            );
            1.0
        }
    };
    (end_time, steps)
}

/// Notes the Configuration's fields the conversion does not read: the display and export
/// settings of the original's GUI, the fields not part of the format, and the z components of a
/// 2D scene.
fn note_unread_fields(config: &Map<String, Value>, two_d: bool, ignored: &mut Vec<String>) {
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
}

/// An entry of one of the scene's lists, read field by field; an error names the field.
struct Entry<'a> {
    /// The entry.
    value: &'a Value,
    /// Its name in errors: the list and the index, e.g. `Materials[2]`.
    at: String,
}

impl Entry<'_> {
    /// The field's name in errors, e.g. `Materials[2].density0`.
    fn what(&self, field: &str) -> String {
        format!("{}.{field}", self.at)
    }

    /// The value of a required field.
    fn get(&self, field: &str) -> Result<&Value, String> {
        self.value
            .get(field)
            .ok_or_else(|| format!("no `{}`", self.what(field)))
    }

    /// A required number.
    fn number(&self, field: &str) -> Result<f64, String> {
        number(self.get(field)?, &self.what(field))
    }

    /// A number, `default` where the field is missing.
    fn number_or(&self, field: &str, default: f64) -> Result<f64, String> {
        let v = self.value.get(field).map(|v| number(v, &self.what(field)));
        Ok(v.transpose()?.unwrap_or(default))
    }

    /// A required integer.
    fn integer(&self, field: &str) -> Result<i64, String> {
        self.value
            .get(field)
            .and_then(Value::as_i64)
            .ok_or_else(|| format!("no `{}`", self.what(field)))
    }

    /// A required vector of `dim` numbers (further components dropped).
    fn vector(&self, field: &str, dim: usize) -> Result<Vec<f64>, String> {
        vector(self.get(field)?, &self.what(field), dim)
    }
}

/// What a material of the original becomes: a tisphi material, or the density of rigid bodies.
struct MaterialOf {
    /// The tisphi material's name (empty for a rigid one).
    name: String,
    /// Density, kg/m^3.
    density: f64,
    /// A rigid material (matType 11): its blocks are bodies.
    rigid: bool,
}

/// Writes the Materials the `simulationMethod` simulates (water for 1, soil for 3) as tisphi
/// materials and returns what each material id becomes; the others are noted.
fn write_materials(
    root: &Value,
    method: i64,
    w: &mut String,
    ignored: &mut Vec<String>,
) -> Result<BTreeMap<i64, MaterialOf>, String> {
    let materials = root
        .get("Materials")
        .and_then(Value::as_array)
        .ok_or("no `Materials` list")?;
    let mut kinds = BTreeMap::new();
    for (k, value) in materials.iter().enumerate() {
        let m = Entry {
            value,
            at: format!("Materials[{k}]"),
        };
        let id = m.integer("matId")?;
        let mat_type = m.integer("matType")?;
        match (mat_type, method) {
            (1, 1) => {
                kinds.insert(id, write_water(&m, id, w)?);
                ignored.push(format!(
                    "Materials[{k}].viscosity taken as the kinematic viscosity in m^2/s (the format gives no unit)"
                ));
            }
            (2, 3) => {
                kinds.insert(id, write_soil(&m, id, w)?);
            }
            (11, _) => {
                let rigid = MaterialOf {
                    name: String::new(),
                    density: m.number("density0")?,
                    rigid: true,
                };
                kinds.insert(id, rigid);
            }
            (1 | 2, _) => ignored.push(format!(
                "material {id} (matType {mat_type}): not simulated by simulationMethod {method}"
            )),
            (t, _) => return Err(format!("{}: unknown matType {t}", m.what("matType"))),
        }
    }
    if materials.iter().any(|m| m.get("color").is_some()) {
        ignored.push("Materials[].color: display setting".into());
    }
    Ok(kinds)
}

/// Writes a fluid material `id` as water: the sound speed c = sqrt(B gamma / rho0) of its Tait
/// coefficient B (`stiffness`, Pa) and exponent gamma (default 7), its `viscosity` (default 0)
/// as the kinematic viscosity, m^2/s.
fn write_water(m: &Entry, id: i64, w: &mut String) -> Result<MaterialOf, String> {
    let rho = m.number("density0")?;
    let exponent = m.number_or("exponent", 7.0)?;
    let stiffness = m.number("stiffness")?;
    let c = (stiffness * exponent / rho).sqrt();
    let viscosity = m.number_or("viscosity", 0.0)?;
    let _ = writeln!(
        w,
        "\n# Tait coefficient {stiffness} Pa: sound speed sqrt(B gamma / rho0)."
    );
    let _ = writeln!(
        w,
        "[materials.water{id}]\nmodel = \"water\"\ndensity = {rho:?}\nsound_speed = {c:?}\nexponent = {exponent:?}\nviscosity = {viscosity:?}"
    );
    Ok(MaterialOf {
        name: format!("water{id}"),
        density: rho,
        rigid: false,
    })
}

/// Writes a granular material `id` as Drucker-Prager soil: Young's modulus (Pa), Poisson's
/// ratio, friction angle (degrees), cohesion (Pa, default 0) and dilatancy angle (default 0).
fn write_soil(m: &Entry, id: i64, w: &mut String) -> Result<MaterialOf, String> {
    let rho = m.number("density0")?;
    let youngs_modulus = m.number("EYoungMod")?;
    let poisson_ratio = m.number("poison")?;
    let friction_angle = m.number("friction")?;
    let cohesion = m.number_or("cohesion", 0.0)?;
    let dilatancy_angle = m.number_or("dilatancy", 0.0)?;
    let _ = writeln!(
        w,
        "\n[materials.soil{id}]\nmodel = \"drucker_prager\"\ndensity = {rho:?}\nyoungs_modulus = {youngs_modulus:?}\npoisson_ratio = {poisson_ratio:?}\nfriction_angle = {friction_angle:?}\ncohesion = {cohesion:?}\ndilatancy_angle = {dilatancy_angle:?}"
    );
    Ok(MaterialOf {
        name: format!("soil{id}"),
        density: rho,
        rigid: false,
    })
}

/// A motion of the original: a constant velocity from `start` to `stop`.
struct Motion {
    /// Its index in the Motions list.
    index: usize,
    /// Start time, s (default 0).
    start: f64,
    /// End time, s (default: never).
    stop: f64,
    /// Velocity, m/s.
    velocity: Vec<f64>,
}

/// The Motions by the object they drive (a varying one is read as constant, and noted).
fn read_motions(
    root: &Value,
    dim: usize,
    ignored: &mut Vec<String>,
) -> Result<BTreeMap<i64, Motion>, String> {
    let mut motions = BTreeMap::new();
    for (k, value) in root
        .get("Motions")
        .and_then(Value::as_array)
        .into_iter()
        .flatten()
        .enumerate()
    {
        let m = Entry {
            value,
            at: format!("Motions[{k}]"),
        };
        let id = m.integer("motionId")?;
        let start = m.number_or("startTime", 0.0)?;
        let stop = m.number_or("endTime", f64::MAX)?;
        let velocity = m.vector("velocityInit", dim)?;
        if value.get("constant").and_then(Value::as_bool) == Some(false) {
            ignored.push(format!(
                "{}: a varying motion is read as constant",
                m.what("constant")
            ));
        }
        let motion = Motion {
            index: k,
            start,
            stop,
            velocity,
        };
        motions.insert(id, motion);
    }
    Ok(motions)
}

/// What the Blocks are converted with: the dimension, the materials and the motions.
struct BlockConverter<'a> {
    /// Dimension of the scene.
    dim: usize,
    /// What each material id became.
    materials: &'a BTreeMap<i64, MaterialOf>,
    /// The motions by the object they drive.
    motions: &'a BTreeMap<i64, Motion>,
}

impl BlockConverter<'_> {
    /// Writes each block of the Blocks list, as a body for a rigid material and as a block of
    /// particles for another, and returns the objects a motion drives (prescribed bodies).
    fn write(
        &self,
        root: &Value,
        w: &mut String,
        ignored: &mut Vec<String>,
    ) -> Result<BTreeSet<i64>, String> {
        let blocks = root
            .get("Blocks")
            .and_then(Value::as_array)
            .ok_or("no `Blocks` list")?;
        let mut driven = BTreeSet::new();
        for (k, value) in blocks.iter().enumerate() {
            let block = self.read_block(k, value, ignored)?;
            let Some(material) = self.materials.get(&block.material) else {
                ignored.push(format!(
                    "Blocks[{k}] (object {}): its material {} is not simulated",
                    block.id, block.material
                ));
                continue;
            };
            if !material.rigid {
                write_block(&block, &material.name, w);
            } else if self.write_body(&block, material.density, w) {
                driven.insert(block.id);
            }
        }
        Ok(driven)
    }

    /// Reads block `k` of the Blocks list (a rotation, which tisphi's boxes cannot take, noted).
    fn read_block(
        &self,
        k: usize,
        value: &Value,
        ignored: &mut Vec<String>,
    ) -> Result<Block, String> {
        let b = Entry {
            value,
            at: format!("Blocks[{k}]"),
        };
        let size = b.vector("size", self.dim)?;
        let min = b.vector("translation", self.dim)?;
        let max: Vec<f64> = min.iter().zip(&size).map(|(a, s)| a + s).collect();
        let velocity = value
            .get("velocity")
            .map(|v| vector(v, &b.what("velocity"), self.dim))
            .transpose()?
            .unwrap_or(vec![0.0; self.dim]);
        let id = value
            .get("objectId")
            .and_then(Value::as_i64)
            .unwrap_or(k as i64);
        let material = b.integer("materialId")?;
        if value
            .get("rotationAngle")
            .and_then(Value::as_f64)
            .is_some_and(|a| a != 0.0)
        {
            ignored.push(format!(
                "{}: tisphi's boxes are axis-aligned",
                b.what("rotationAngle")
            ));
        }
        Ok(Block {
            id,
            material,
            min,
            max,
            velocity,
            prescribed: value.get("isDynamic").and_then(Value::as_i64) == Some(0),
        })
    }

    /// Writes a rigid block as a box body of `density` (kg/m^3), free or prescribed; a
    /// prescribed body that a motion drives moves by [`BlockConverter::velocity_schedule`], and
    /// the return is whether one does.
    fn write_body(&self, block: &Block, density: f64, w: &mut String) -> bool {
        let _ = writeln!(
            w,
            "\n[[bodies]]\nname = \"object{}\"\nshape = \"box\"\nmin = {}\nmax = {}\ndensity = {density:?}",
            block.id,
            list(&block.min),
            list(&block.max),
        );
        let motion = if block.prescribed {
            "prescribed"
        } else {
            "free"
        };
        let _ = writeln!(w, "motion = \"{motion}\"");
        match self.motions.get(&block.id) {
            Some(motion) if block.prescribed => {
                let rows = self.velocity_schedule(&block.velocity, motion);
                let _ = writeln!(w, "velocity_schedule = [{}]", rows.join(", "));
                true
            }
            _ => {
                let _ = writeln!(w, "velocity = {}", list(&block.velocity));
                false
            }
        }
    }

    /// The rows `[t, v...]` of the velocity schedule of a body at `initial` velocity driven by
    /// `motion`: the initial velocity until the motion starts, its velocity until it stops, then
    /// rest (each change within 1e-9 s).
    fn velocity_schedule(&self, initial: &[f64], motion: &Motion) -> Vec<String> {
        let row = |t: f64, v: &[f64]| {
            let mut r = vec![t];
            r.extend_from_slice(v);
            list(&r)
        };
        let eps = 1e-9;
        let rest = vec![0.0; self.dim];
        let mut rows = vec![row(0.0, initial)];
        if motion.start > 0.0 {
            rows.push(row((motion.start - eps).max(0.0), initial));
        }
        rows.push(row(motion.start, &motion.velocity));
        if motion.stop < 1e300 {
            rows.push(row(motion.stop, &motion.velocity));
            rows.push(row(motion.stop + eps, &rest));
        }
        rows
    }
}

/// Writes a block of the tisphi material `material` (with its velocity, where not at rest).
fn write_block(block: &Block, material: &str, w: &mut String) {
    let _ = writeln!(
        w,
        "\n[[blocks]]\nmaterial = \"{material}\"\nmin = {}\nmax = {}",
        list(&block.min),
        list(&block.max)
    );
    if block.velocity.iter().any(|c| *c != 0.0) {
        let _ = writeln!(w, "velocity = {}", list(&block.velocity));
    }
}

/// A block of the original: an axis-aligned box of one material.
struct Block {
    /// The object id (a body is named `object<id>`).
    id: i64,
    /// The id of its material.
    material: i64,
    /// Lower corner (`translation`), m.
    min: Vec<f64>,
    /// Upper corner (`translation` + `size`), m.
    max: Vec<f64>,
    /// Initial velocity, m/s.
    velocity: Vec<f64>,
    /// Prescribed (`isDynamic` 0) rather than free, for a rigid block.
    prescribed: bool,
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
