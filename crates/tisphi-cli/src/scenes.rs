//! The bundled scenes, compiled into the binary so that `tisphi scenes` and `tisphi new` work
//! from any folder: `scenes` lists them, `new` writes a copy to edit (with the meshes it uses).

use std::path::{Path, PathBuf};

/// Name and text of every scene under `scenes/`.
pub const BUNDLED: &[(&str, &str)] = &[
    (
        "column_collapse",
        include_str!("../../../scenes/column_collapse.toml"),
    ),
    (
        "column_collapse_3d",
        include_str!("../../../scenes/column_collapse_3d.toml"),
    ),
    (
        "column_collapse_slab",
        include_str!("../../../scenes/column_collapse_slab.toml"),
    ),
    (
        "crater_field",
        include_str!("../../../scenes/crater_field.toml"),
    ),
    (
        "cylinder_drop",
        include_str!("../../../scenes/cylinder_drop.toml"),
    ),
    ("dambreak", include_str!("../../../scenes/dambreak.toml")),
    (
        "dambreak_3d",
        include_str!("../../../scenes/dambreak_3d.toml"),
    ),
    (
        "dambreak_ko",
        include_str!("../../../scenes/dambreak_ko.toml"),
    ),
    (
        "dambreak_lobovsky",
        include_str!("../../../scenes/dambreak_lobovsky.toml"),
    ),
    (
        "hydrostatic",
        include_str!("../../../scenes/hydrostatic.toml"),
    ),
    (
        "hydrostatic_3d",
        include_str!("../../../scenes/hydrostatic_3d.toml"),
    ),
    (
        "hydrostatic_water",
        include_str!("../../../scenes/hydrostatic_water.toml"),
    ),
    (
        "infinite_slope",
        include_str!("../../../scenes/infinite_slope.toml"),
    ),
    (
        "layered_ground",
        include_str!("../../../scenes/layered_ground.toml"),
    ),
    ("mesh_foot", include_str!("../../../scenes/mesh_foot.toml")),
    (
        "plate_drag",
        include_str!("../../../scenes/plate_drag.toml"),
    ),
    (
        "plate_vertical",
        include_str!("../../../scenes/plate_vertical.toml"),
    ),
    ("rft_plate", include_str!("../../../scenes/rft_plate.toml")),
    ("slope", include_str!("../../../scenes/slope.toml")),
    (
        "slope_stability",
        include_str!("../../../scenes/slope_stability.toml"),
    ),
    (
        "rft_plate_3d",
        include_str!("../../../scenes/rft_plate_3d.toml"),
    ),
    ("wheel", include_str!("../../../scenes/wheel.toml")),
    ("wheel_3d", include_str!("../../../scenes/wheel_3d.toml")),
];

/// The meshes and height maps the bundled scenes read, by their path relative to the scene.
const FILES: &[(&str, &[u8])] = &[
    (
        "meshes/foot.obj",
        include_bytes!("../../../scenes/meshes/foot.obj"),
    ),
    (
        "meshes/rft_plate.obj",
        include_bytes!("../../../scenes/meshes/rft_plate.obj"),
    ),
    (
        "meshes/wheel.obj",
        include_bytes!("../../../scenes/meshes/wheel.obj"),
    ),
    (
        "terrain/crater.png",
        include_bytes!("../../../scenes/terrain/crater.png"),
    ),
];

/// The first sentence of a scene's leading comment, on one line.
pub fn summary(text: &str) -> String {
    let comment: Vec<&str> = text
        .lines()
        .take_while(|l| l.starts_with('#'))
        .map(|l| l.trim_start_matches('#').trim())
        .collect();
    let joined = comment.join(" ");
    let end = joined
        .char_indices()
        .find(|&(i, c)| {
            (c == '.' || c == ':') && joined[i + 1..].starts_with(' ')
                || i + c.len_utf8() == joined.len()
        })
        .map_or(joined.len(), |(i, c)| i + c.len_utf8());
    joined[..end].trim_end_matches([':', '.']).to_string()
}

/// `tisphi scenes`: one line per bundled scene.
pub fn list() -> String {
    let width = BUNDLED.iter().map(|(n, _)| n.len()).max().unwrap_or(0);
    BUNDLED
        .iter()
        .map(|(name, text)| format!("{name:width$}  {}\n", summary(text)))
        .collect()
}

/// The bundled scene `name` (with or without `.toml`).
pub fn find(name: &str) -> Option<&'static str> {
    let name = name.strip_suffix(".toml").unwrap_or(name);
    BUNDLED.iter().find(|(n, _)| *n == name).map(|(_, t)| *t)
}

/// `tisphi new NAME --from SCENE`: writes the bundled scene as `NAME.toml` (NAME may be a path)
/// and the meshes and height maps it reads beside it; refuses to overwrite a file unless `force`.
pub fn new_scene(name: &Path, from: &str, force: bool) -> Result<Vec<PathBuf>, String> {
    let text = find(from).ok_or_else(|| {
        let names: Vec<&str> = BUNDLED.iter().map(|(n, _)| *n).collect();
        format!(
            "no bundled scene `{from}` (the bundled ones: {})",
            names.join(", ")
        )
    })?;
    let path = if name.extension().is_some_and(|e| e == "toml") {
        name.to_path_buf()
    } else {
        let mut p = name.as_os_str().to_owned();
        p.push(".toml");
        PathBuf::from(p)
    };
    let mut files = vec![(path.clone(), text.as_bytes())];
    let dir = path.parent().unwrap_or(Path::new(""));
    for (file, data) in FILES {
        if text.contains(&format!("\"{file}\"")) {
            files.push((dir.join(file), data));
        }
    }
    for (p, _) in &files {
        if p.exists() && !force {
            return Err(format!(
                "{} exists; choose another name or pass --force",
                p.display()
            ));
        }
    }
    let mut written = Vec::new();
    for (p, data) in files {
        if let Some(parent) = p.parent().filter(|d| !d.as_os_str().is_empty()) {
            std::fs::create_dir_all(parent).map_err(|e| format!("{}: {e}", parent.display()))?;
        }
        std::fs::write(&p, data).map_err(|e| format!("{}: {e}", p.display()))?;
        written.push(p);
    }
    Ok(written)
}
