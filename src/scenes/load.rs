//! Reading a scene: TOML text, `--set KEY=VALUE` overrides by dotted path, typed
//! deserialisation (unknown keys and wrong types rejected with the key named), then the
//! physical checks that types cannot express.

use super::schema::{
    BlockSection, InitialStress, MaterialSection, OutputSection, ProbeSection, Scene,
    SimulationSection, SoilDensityMethod, StabilisationSection, SurfaceSection,
};
use super::terrain::{block_region_shape, block_surface, cut_shape};
use crate::boundaries::Side;
use std::fmt;
use std::path::Path;

/// A problem with a scene, naming the key at fault.
#[derive(Clone, Debug, PartialEq)]
pub struct SceneError {
    /// Dotted path of the offending key (empty for whole-file problems).
    pub key: String,
    /// What is wrong.
    pub message: String,
}

impl SceneError {
    pub(crate) fn new(key: impl Into<String>, message: impl Into<String>) -> Self {
        SceneError {
            key: key.into(),
            message: message.into(),
        }
    }
}

impl fmt::Display for SceneError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.key.is_empty() {
            write!(f, "{}", self.message)
        } else {
            write!(f, "key `{}`: {}", self.key, self.message)
        }
    }
}

impl std::error::Error for SceneError {}

/// Reads, overrides and validates the scene file at `path`.
pub fn load_scene(path: &Path, overrides: &[String]) -> Result<Scene, SceneError> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| SceneError::new("", format!("cannot read {}: {e}", path.display())))?;
    let mut scene = parse_scene_in(&text, overrides, path.parent())?;
    if scene.simulation.name.is_none() {
        scene.simulation.name = path.file_stem().map(|s| s.to_string_lossy().into_owned());
    }
    Ok(scene)
}

/// Parses scene text, applies `KEY=VALUE` overrides and validates the result.
pub fn parse_scene(text: &str, overrides: &[String]) -> Result<Scene, SceneError> {
    parse_scene_in(text, overrides, None)
}

/// [`parse_scene`] for a scene file in `directory`: the body files it names (meshes, tables) are
/// taken relative to it.
pub fn parse_scene_in(
    text: &str,
    overrides: &[String],
    directory: Option<&Path>,
) -> Result<Scene, SceneError> {
    let mut value: toml::Value = toml::from_str(text).map_err(|e| {
        let line = e
            .span()
            .map(|s| {
                let before = &text.as_bytes()[..s.start.min(text.len())];
                format!(
                    " at line {}",
                    before.iter().filter(|&&b| b == b'\n').count() + 1
                )
            })
            .unwrap_or_default();
        SceneError::new("", format!("malformed TOML{line}: {}", e.message().trim()))
    })?;
    for o in overrides {
        apply_override(&mut value, o)?;
    }
    let scene: Scene = serde_path_to_error::deserialize(value).map_err(|e| {
        let path = e.path().to_string();
        let inner = e.into_inner();
        let message = inner.message().trim().to_string();
        describe_type_error(&path, &message)
    })?;
    let mut scene = scene;
    if let Some(dir) = directory.filter(|d| !d.as_os_str().is_empty()) {
        let relative = |file: &mut String| {
            if Path::new(file.as_str()).is_relative() {
                *file = dir.join(&*file).to_string_lossy().into_owned();
            }
        };
        for b in &mut scene.bodies {
            [&mut b.file, &mut b.table]
                .into_iter()
                .flatten()
                .for_each(relative);
        }
        for b in &mut scene.blocks {
            if let Some(SurfaceSection::HeightMap { file, .. }) = &mut b.surface {
                relative(file);
            }
            if let Some(r) = &mut b.region {
                r.file.iter_mut().for_each(relative);
            }
        }
        for c in &mut scene.cuts {
            c.file.iter_mut().for_each(relative);
        }
        if let Some(file) = &mut scene.simulation.start_from {
            relative(file);
        }
    }
    validate(&scene)?;
    Ok(scene)
}

/// Turns serde's message into one that names the key.
fn describe_type_error(path: &str, message: &str) -> SceneError {
    let path = if path == "." { "" } else { path };
    if let Some(rest) = message.strip_prefix("unknown field `") {
        let (name, tail) = rest.split_once('`').unwrap_or((rest, ""));
        let key = if path.is_empty() {
            name.to_string()
        } else if path.ends_with(name) {
            path.to_string()
        } else {
            format!("{path}.{name}")
        };
        let expected = tail.trim_start_matches(',').trim();
        return SceneError::new(key, format!("unknown key ({expected})"));
    }
    if let Some(rest) = message.strip_prefix("missing field `") {
        let name = rest.split('`').next().unwrap_or(rest);
        let key = if path.is_empty() {
            name.to_string()
        } else {
            format!("{path}.{name}")
        };
        return SceneError::new(key, "missing required key");
    }
    SceneError::new(path, message.to_string())
}

/// Sets the scalar at dotted path `KEY` (e.g. `simulation.spacing`, `blocks.0.max.1`) to `VALUE`,
/// parsed as a TOML value (a bare word that is not valid TOML is taken as a string).
pub fn apply_override(root: &mut toml::Value, assignment: &str) -> Result<(), SceneError> {
    let (key, raw) = assignment.split_once('=').ok_or_else(|| {
        SceneError::new(
            assignment,
            "an override must have the form KEY=VALUE, e.g. simulation.spacing=0.004",
        )
    })?;
    let key = key.trim();
    let raw = raw.trim();
    let value = toml::from_str::<toml::Table>(&format!("v = {raw}"))
        .ok()
        .and_then(|mut t| t.remove("v"))
        .unwrap_or_else(|| toml::Value::String(raw.to_string()));
    let parts: Vec<&str> = key
        .split(['.', '[', ']'])
        .filter(|s| !s.is_empty())
        .collect();
    if parts.is_empty() {
        return Err(SceneError::new(key, "empty key in override"));
    }
    let mut node = root;
    for (depth, part) in parts.iter().enumerate() {
        let last = depth + 1 == parts.len();
        let here = parts[..=depth].join(".");
        node = match node {
            toml::Value::Table(t) => {
                if last {
                    t.insert(part.to_string(), value);
                    return Ok(());
                }
                t.entry(part.to_string())
                    .or_insert_with(|| toml::Value::Table(toml::Table::new()))
            }
            toml::Value::Array(a) => {
                let idx: usize = part
                    .parse()
                    .map_err(|_| SceneError::new(&here, "expected an array index here"))?;
                let len = a.len();
                let slot = a.get_mut(idx).ok_or_else(|| {
                    SceneError::new(&here, format!("index out of range (array has {len} items)"))
                })?;
                if last {
                    *slot = value;
                    return Ok(());
                }
                slot
            }
            _ => {
                return Err(SceneError::new(&here, "cannot descend into a scalar value"));
            }
        };
    }
    unreachable!("the loop returns at the last part")
}

fn check_vector(key: &str, v: &[f64], dim: usize) -> Result<(), SceneError> {
    if v.len() != dim {
        return Err(SceneError::new(
            key,
            format!(
                "expected {dim} components for a {dim}D scene, got {}",
                v.len()
            ),
        ));
    }
    if v.iter().any(|c| !c.is_finite()) {
        return Err(SceneError::new(key, "components must be finite numbers"));
    }
    Ok(())
}

fn positive(key: &str, v: f64) -> Result<(), SceneError> {
    if v > 0.0 && v.is_finite() {
        Ok(())
    } else {
        Err(SceneError::new(key, format!("must be positive (got {v})")))
    }
}

/// Physical consistency checks, section by section; the first problem found is returned.
pub fn validate(scene: &Scene) -> Result<(), SceneError> {
    let dim = scene.simulation.dimension;
    if dim != 2 && dim != 3 {
        return Err(SceneError::new(
            "simulation.dimension",
            format!("must be 2 or 3 (got {dim})"),
        ));
    }
    validate_simulation(&scene.simulation)?;
    validate_domain(scene)?;
    for (name, m) in &scene.materials {
        validate_material(name, m)?;
    }
    validate_blocks(scene)?;
    for (i, c) in scene.cuts.iter().enumerate() {
        match dim {
            2 => cut_shape::<2>(i, c).map(|_| ())?,
            _ => cut_shape::<3>(i, c).map(|_| ())?,
        }
    }
    validate_stabilisation(&scene.stabilisation)?;
    validate_sleep(scene)?;
    validate_settling(scene)?;
    validate_output(&scene.output)?;
    validate_probes(&scene.probes, dim)?;
    // The bodies, and (once their shapes are read, before they are voxelised) the memory.
    match dim {
        2 => super::bodies::check_bodies::<2>(scene)?,
        _ => super::bodies::check_bodies::<3>(scene)?,
    }
    Ok(())
}

/// The `[simulation]` numbers: spacing, end time and smoothing ratio positive, the CFL number in
/// (0, 1], the neighbour skin (a fraction of h) in [0, 1], and gravity a finite vector.
fn validate_simulation(sim: &SimulationSection) -> Result<(), SceneError> {
    positive("simulation.spacing", sim.spacing)?;
    positive("simulation.end_time", sim.end_time)?;
    positive("simulation.smoothing_ratio", sim.smoothing_ratio)?;
    if !(sim.cfl > 0.0 && sim.cfl <= 1.0) {
        return Err(SceneError::new(
            "simulation.cfl",
            format!("must lie in (0, 1] (got {})", sim.cfl),
        ));
    }
    if !(sim.neighbour_skin >= 0.0 && sim.neighbour_skin <= 1.0) {
        return Err(SceneError::new(
            "simulation.neighbour_skin",
            format!("must lie in [0, 1] (got {})", sim.neighbour_skin),
        ));
    }
    if let Some(g) = &sim.gravity {
        check_vector("simulation.gravity", g, sim.dimension)?;
    }
    Ok(())
}

/// The `[settling]` numbers: a positive ramp and fraction, a damping not negative, the longest
/// time beyond the ramp; and not together with `simulation.start_from`, a state already settled.
fn validate_settling(scene: &Scene) -> Result<(), SceneError> {
    let s = &scene.settling;
    if !s.enabled {
        return Ok(());
    }
    if scene.simulation.start_from.is_some() {
        return Err(SceneError::new(
            "settling.enabled",
            "a scene that starts from a saved state (simulation.start_from) does not settle again",
        ));
    }
    positive("settling.ramp", s.ramp)?;
    positive("settling.kinetic_fraction", s.kinetic_fraction)?;
    if !(s.damping >= 0.0 && s.damping.is_finite()) {
        return Err(SceneError::new(
            "settling.damping",
            format!("must be a non-negative number (got {})", s.damping),
        ));
    }
    if !(s.max_time > s.ramp) {
        return Err(SceneError::new(
            "settling.max_time",
            format!("must exceed the ramp, {} s (got {})", s.ramp, s.max_time),
        ));
    }
    Ok(())
}

/// The `[sleep]` numbers: speed and settling time positive, an averaging time not negative, a
/// wake speed not below the speed, a margin of at least one kernel support; a check window
/// inside the run, in a scene that sleeps and has bodies to compare.
fn validate_sleep(scene: &Scene) -> Result<(), SceneError> {
    let sleep = &scene.sleep;
    let end_time = scene.simulation.end_time;
    positive("sleep.speed", sleep.speed)?;
    positive("sleep.settle_time", sleep.settle_time)?;
    if !(sleep.average >= 0.0 && sleep.average.is_finite()) {
        return Err(SceneError::new(
            "sleep.average",
            format!("must be finite and not negative (got {})", sleep.average),
        ));
    }
    if !(sleep.body_zone >= 0.0 && sleep.body_zone.is_finite()) {
        return Err(SceneError::new(
            "sleep.body_zone",
            format!("must be finite and not negative (got {})", sleep.body_zone),
        ));
    }
    if let Some(wake) = sleep.wake_speed
        && !(wake >= sleep.speed && wake.is_finite())
    {
        return Err(SceneError::new(
            "sleep.wake_speed",
            format!(
                "must be finite and at least sleep.speed ({}) (got {wake})",
                sleep.speed
            ),
        ));
    }
    if sleep.margin == 0 {
        return Err(SceneError::new(
            "sleep.margin",
            "must be at least 1 (kernel supports)",
        ));
    }
    let Some([start, end]) = sleep.check else {
        return Ok(());
    };
    if !(start >= 0.0 && start < end && end <= end_time) {
        return Err(SceneError::new(
            "sleep.check",
            format!(
                "must be [start, end] with 0 <= start < end <= simulation.end_time ({end_time}) (got [{start}, {end}])"
            ),
        ));
    }
    if !sleep.enabled {
        return Err(SceneError::new(
            "sleep.check",
            "compares a run with sleeping against one without: set sleep.enabled = true",
        ));
    }
    if scene.bodies.is_empty() {
        return Err(SceneError::new(
            "sleep.check",
            "compares the bodies' forces and positions, and the scene has no [[bodies]]",
        ));
    }
    Ok(())
}

/// The `[domain]` box (finite corners, max above min in every axis) and the wall sides, which
/// name only faces the dimension has.
fn validate_domain(scene: &Scene) -> Result<(), SceneError> {
    let dim = scene.simulation.dimension;
    check_vector("domain.min", &scene.domain.min, dim)?;
    check_vector("domain.max", &scene.domain.max, dim)?;
    for a in 0..dim {
        if scene.domain.max[a] <= scene.domain.min[a] {
            return Err(SceneError::new(
                "domain.max",
                "must exceed domain.min in every component",
            ));
        }
    }
    for s in &scene.walls.sides {
        if dim == 2 && matches!(s, Side::Back | Side::Front) {
            return Err(SceneError::new(
                "walls.sides",
                format!("side `{s:?}` exists only in 3D").to_lowercase(),
            ));
        }
    }
    for side in scene.walls.faces.keys() {
        if !scene.walls.sides.contains(side) {
            let name = format!("{side:?}").to_lowercase();
            return Err(SceneError::new(
                format!("walls.faces.{name}"),
                format!("`{name}` is not a wall: add it to walls.sides or remove its condition"),
            ));
        }
    }
    Ok(())
}

/// The parameters of the material `name`: for soil a positive density and Young's modulus
/// E (Pa), Poisson's ratio nu in [0, 0.5), the friction angle phi in [0, 90) degrees, a
/// non-negative cohesion c (Pa) and the dilatancy angle psi in [0, phi]; for water a positive
/// density and sound speed (m/s), the Tait exponent at least 1 and a non-negative viscosity.
fn validate_material(name: &str, m: &MaterialSection) -> Result<(), SceneError> {
    let key = |k: &str| format!("materials.{name}.{k}");
    match m {
        MaterialSection::DruckerPrager(p) => {
            positive(&key("density"), p.density)?;
            positive(&key("youngs_modulus"), p.youngs_modulus)?;
            if !(p.poisson_ratio >= 0.0 && p.poisson_ratio < 0.5) {
                return Err(SceneError::new(
                    key("poisson_ratio"),
                    format!("must lie in [0, 0.5) (got {})", p.poisson_ratio),
                ));
            }
            if !(p.friction_angle >= 0.0 && p.friction_angle < 90.0) {
                return Err(SceneError::new(
                    key("friction_angle"),
                    format!("must lie in [0, 90) degrees (got {})", p.friction_angle),
                ));
            }
            if !(p.cohesion >= 0.0 && p.cohesion.is_finite()) {
                return Err(SceneError::new(
                    key("cohesion"),
                    format!("must be non-negative (got {})", p.cohesion),
                ));
            }
            if !(p.dilatancy_angle >= 0.0 && p.dilatancy_angle <= p.friction_angle) {
                return Err(SceneError::new(
                    key("dilatancy_angle"),
                    format!(
                        "must lie between 0 and the friction angle (got {})",
                        p.dilatancy_angle
                    ),
                ));
            }
        }
        MaterialSection::Water(p) => {
            positive(&key("density"), p.density)?;
            positive(&key("sound_speed"), p.sound_speed)?;
            if !(p.exponent >= 1.0 && p.exponent.is_finite()) {
                return Err(SceneError::new(
                    key("exponent"),
                    format!("must be at least 1 (got {})", p.exponent),
                ));
            }
            if !(p.viscosity >= 0.0 && p.viscosity.is_finite()) {
                return Err(SceneError::new(
                    key("viscosity"),
                    format!("must be non-negative (got {})", p.viscosity),
                ));
            }
        }
    }
    Ok(())
}

/// The `[[blocks]]`: at least one, each checked by [`validate_block`].
fn validate_blocks(scene: &Scene) -> Result<(), SceneError> {
    if scene.blocks.is_empty() {
        return Err(SceneError::new(
            "blocks",
            "a scene needs at least one block",
        ));
    }
    for (i, b) in scene.blocks.iter().enumerate() {
        validate_block(scene, i, b)?;
    }
    Ok(())
}

/// Block `i`: a defined material, finite corners and velocity, max above min, the box inside
/// the domain (to within 1e-9 times the larger of the spacing and 1 m), a positive K0, no
/// geostatic initial stress for water, an initial weight only under gravity that does not point
/// up, and a surface that [`block_surface`] accepts.
fn validate_block(scene: &Scene, i: usize, b: &BlockSection) -> Result<(), SceneError> {
    let dim = scene.simulation.dimension;
    let tol = 1e-9 * scene.simulation.spacing.max(1.0);
    let key = |k: &str| format!("blocks[{i}].{k}");
    if !scene.materials.contains_key(&b.material) {
        let known: Vec<&str> = scene.materials.keys().map(String::as_str).collect();
        return Err(SceneError::new(
            key("material"),
            format!(
                "no material named `{}` (defined: {})",
                b.material,
                if known.is_empty() {
                    "none".to_string()
                } else {
                    known.join(", ")
                }
            ),
        ));
    }
    check_vector(&key("min"), &b.min, dim)?;
    check_vector(&key("max"), &b.max, dim)?;
    if let Some(v) = &b.velocity {
        check_vector(&key("velocity"), v, dim)?;
    }
    for a in 0..dim {
        if b.max[a] <= b.min[a] {
            return Err(SceneError::new(
                key("max"),
                "must exceed the block's min in every component",
            ));
        }
        if b.min[a] < scene.domain.min[a] - tol || b.max[a] > scene.domain.max[a] + tol {
            return Err(SceneError::new(
                format!("blocks[{i}]"),
                format!(
                    "block {:?}..{:?} lies outside the domain {:?}..{:?}",
                    b.min, b.max, scene.domain.min, scene.domain.max
                ),
            ));
        }
    }
    if let Some(k0) = b.k0 {
        positive(&key("k0"), k0)?;
    }
    if matches!(scene.materials[&b.material], MaterialSection::Water(_))
        && b.initial_stress == InitialStress::Geostatic
    {
        return Err(SceneError::new(
            key("initial_stress"),
            "a water block takes `zero` or `hydrostatic` (water carries no K0 state)",
        ));
    }
    if b.initial_stress != InitialStress::Zero
        && scene
            .simulation
            .gravity
            .as_ref()
            .is_some_and(|g| g.get(1).is_some_and(|gy| *gy > 0.0))
    {
        return Err(SceneError::new(
            key("initial_stress"),
            "the ground's initial weight needs gravity with no upward (+y) component",
        ));
    }
    block_surface(i, b, dim)?;
    match dim {
        2 => block_region_shape::<2>(i, b).map(|_| ())?,
        _ => block_region_shape::<3>(i, b).map(|_| ())?,
    }
    Ok(())
}

/// The `[stabilisation]` settings: non-negative artificial viscosity alpha and beta and damping
/// coefficient, a regularisation period of at least one step, a Shepard period given for
/// `shepard` only, the density diffusion delta and the XSPH epsilon in [0, 1].
fn validate_stabilisation(st: &StabilisationSection) -> Result<(), SceneError> {
    if st.artificial_viscosity.alpha < 0.0 || st.artificial_viscosity.beta < 0.0 {
        return Err(SceneError::new(
            "stabilisation.artificial_viscosity",
            "alpha and beta must be non-negative",
        ));
    }
    if st.damping.coefficient < 0.0 {
        return Err(SceneError::new(
            "stabilisation.damping.coefficient",
            "must be non-negative",
        ));
    }
    if st.regularisation.every == 0 {
        return Err(SceneError::new(
            "stabilisation.regularisation.every",
            "must be at least 1",
        ));
    }
    match (st.soil_density.method, st.soil_density.every) {
        (SoilDensityMethod::Shepard, None) => {
            return Err(SceneError::new(
                "stabilisation.soil_density.every",
                "`shepard` needs the period of its re-initialisation in steps",
            ));
        }
        (SoilDensityMethod::Shepard, Some(0)) => {
            return Err(SceneError::new(
                "stabilisation.soil_density.every",
                "must be at least 1",
            ));
        }
        (SoilDensityMethod::Shepard, Some(_)) | (_, None) => {}
        (_, Some(_)) => {
            return Err(SceneError::new(
                "stabilisation.soil_density.every",
                "is a setting of `method = \"shepard\"` only",
            ));
        }
    }
    if !(st.density_diffusion.delta >= 0.0 && st.density_diffusion.delta <= 1.0) {
        return Err(SceneError::new(
            "stabilisation.density_diffusion.delta",
            "must lie in [0, 1]",
        ));
    }
    if !(0.0..=1.0).contains(&st.xsph.epsilon) {
        return Err(SceneError::new(
            "stabilisation.xsph.epsilon",
            "must lie in [0, 1]",
        ));
    }
    Ok(())
}

/// The `[output]` intervals: the frame interval non-negative (0: the first and last frames
/// only), the probe interval positive where given.
fn validate_output(output: &OutputSection) -> Result<(), SceneError> {
    if output.interval.is_nan() || output.interval < 0.0 {
        return Err(SceneError::new("output.interval", "must be non-negative"));
    }
    if let Some(p) = output.probe_interval {
        positive("output.probe_interval", p)?;
    }
    Ok(())
}

/// The `[[probes]]`: names unique, points and directions finite vectors of the dimension `dim`
/// (a sensor's normal not zero), sensor diameters and run-out thicknesses positive.
fn validate_probes(probes: &[ProbeSection], dim: usize) -> Result<(), SceneError> {
    let mut names = std::collections::BTreeSet::new();
    for (i, p) in probes.iter().enumerate() {
        if !names.insert(p.name().to_string()) {
            return Err(SceneError::new(
                format!("probes[{i}].name"),
                format!("duplicate probe name `{}`", p.name()),
            ));
        }
        if let ProbeSection::Point { at, .. } | ProbeSection::Particle { at, .. } = p {
            check_vector(&format!("probes[{i}].at"), at, dim)?;
        }
        if let ProbeSection::Sensor {
            at,
            normal,
            diameter,
            ..
        } = p
        {
            check_vector(&format!("probes[{i}].at"), at, dim)?;
            check_vector(&format!("probes[{i}].normal"), normal, dim)?;
            if normal.iter().all(|c| *c == 0.0) {
                return Err(SceneError::new(
                    format!("probes[{i}].normal"),
                    "must not be zero: it is the direction the sensor faces",
                ));
            }
            positive(&format!("probes[{i}].diameter"), *diameter)?;
        }
        if let ProbeSection::Runout { thickness, .. } = p {
            positive(&format!("probes[{i}].thickness"), *thickness)?;
        }
    }
    Ok(())
}
