//! ParaView output: one VTK XML unstructured-grid file (`.vtu`, raw appended binary) per frame,
//! each particle a vertex cell, and a `.pvd` collection indexing the frames by time. The arrays
//! of the integrated fields follow their declaration ([`super::columns`]).

use super::columns::{FieldArray, field_arrays};
use super::write_atomic;
use crate::particles::Particles;
use std::path::Path;

/// Writes the particles to a `.vtu` file.
pub fn write_vtu<const D: usize>(path: &Path, p: &Particles<D>, time: f64) -> std::io::Result<()> {
    let arrays = appended_arrays(p);
    write_atomic(path, |w| {
        writeln!(w, "<?xml version=\"1.0\"?>")?;
        writeln!(
            w,
            "<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\">"
        )?;
        writeln!(w, "  <UnstructuredGrid>")?;
        writeln!(w, "    <FieldData>")?;
        writeln!(
            w,
            "      <DataArray type=\"Float64\" Name=\"TimeValue\" NumberOfTuples=\"1\" format=\"ascii\">{time:e}</DataArray>"
        )?;
        writeln!(w, "    </FieldData>")?;
        let n = p.len();
        writeln!(
            w,
            "    <Piece NumberOfPoints=\"{n}\" NumberOfCells=\"{n}\">"
        )?;
        writeln!(w, "      <PointData Scalars=\"rho\" Vectors=\"velocity\">")?;
        w.write_all(arrays.point_data.as_bytes())?;
        writeln!(w, "      </PointData>")?;
        writeln!(w, "      <Points>")?;
        w.write_all(arrays.points.as_bytes())?;
        writeln!(w, "      </Points>")?;
        writeln!(w, "      <Cells>")?;
        w.write_all(arrays.cells.as_bytes())?;
        writeln!(w, "      </Cells>")?;
        writeln!(w, "    </Piece>")?;
        writeln!(w, "  </UnstructuredGrid>")?;
        write!(w, "  <AppendedData encoding=\"raw\">\n   _")?;
        for b in &arrays.blocks {
            w.write_all(&(b.len() as u64).to_le_bytes())?;
            w.write_all(b)?;
        }
        writeln!(w, "\n  </AppendedData>")?;
        writeln!(w, "</VTKFile>")
    })
}

/// The arrays of a `.vtu` file in raw appended form: the XML line of each array, by the section
/// it belongs to, and the data blocks in the order the lines' offsets count them.
#[derive(Default)]
struct AppendedArrays {
    /// The `<DataArray>` line of the points.
    points: String,
    /// The `<DataArray>` lines of the point data.
    point_data: String,
    /// The `<DataArray>` lines of the cells.
    cells: String,
    /// The data of every array, in appended order.
    blocks: Vec<Vec<u8>>,
    /// Offset of the next block in the appended data, bytes (each block is preceded by its
    /// `UInt64` size).
    offset: usize,
}

impl AppendedArrays {
    /// Appends the array `data` and writes its line, `header` (`<DataArray` and its type and
    /// name) completed with its offset, to the section `section`.
    fn add(&mut self, section: Section, header: &str, data: Vec<u8>) {
        let xml = match section {
            Section::Points => &mut self.points,
            Section::PointData => &mut self.point_data,
            Section::Cells => &mut self.cells,
        };
        xml.push_str(&format!(
            "{header} format=\"appended\" offset=\"{}\"/>\n",
            self.offset
        ));
        self.offset += 8 + data.len();
        self.blocks.push(data);
    }
}

/// The section of a `.vtu` piece an array belongs to.
#[derive(Clone, Copy)]
enum Section {
    /// `<Points>`: the positions.
    Points,
    /// `<PointData>`: the fields of the particles.
    PointData,
    /// `<Cells>`: one vertex cell per particle.
    Cells,
}

/// Little-endian bytes of `f64` values.
fn bytes_f64(v: &[f64]) -> Vec<u8> {
    v.iter().flat_map(|x| x.to_le_bytes()).collect()
}

/// The arrays of the particles in the order they are appended: the points; kind, id, the vector
/// and the scalar fields (from their declaration, [`field_arrays`]), the mass and whether the
/// particle is awake; then the cells,
/// one vertex (VTK type 1) per particle.
fn appended_arrays<const D: usize>(p: &Particles<D>) -> AppendedArrays {
    let n = p.len();
    let mut points = Vec::new();
    let mut vectors = Vec::new();
    let mut scalars = Vec::new();
    for array in field_arrays(&p.state) {
        match array {
            FieldArray::Points(xyz) => points = xyz,
            FieldArray::Vector(name, values) => vectors.push((name, values)),
            FieldArray::Scalar(name, values) => scalars.push((name, values)),
        }
    }
    scalars.push(("mass", p.mass.clone()));
    scalars.push(("awake", awake(p)));
    let kind = p.kind.iter().map(|k| *k as i32);
    let id = p.id.iter().map(|&i| i as i32);
    let connectivity = 0..n as i64;
    let offsets = 1..=n as i64;

    let mut arrays = AppendedArrays::default();
    arrays.add(
        Section::Points,
        "        <DataArray type=\"Float64\" NumberOfComponents=\"3\" Name=\"Points\"",
        bytes_f64(&points),
    );
    arrays.add(
        Section::PointData,
        "        <DataArray type=\"Int32\" Name=\"kind\"",
        kind.flat_map(i32::to_le_bytes).collect(),
    );
    arrays.add(
        Section::PointData,
        "        <DataArray type=\"Int32\" Name=\"id\"",
        id.flat_map(i32::to_le_bytes).collect(),
    );
    for (name, values) in &vectors {
        arrays.add(
            Section::PointData,
            &format!(
                "        <DataArray type=\"Float64\" NumberOfComponents=\"3\" Name=\"{name}\""
            ),
            bytes_f64(values),
        );
    }
    for (name, values) in &scalars {
        arrays.add(
            Section::PointData,
            &format!("        <DataArray type=\"Float64\" Name=\"{name}\""),
            bytes_f64(values),
        );
    }
    arrays.add(
        Section::Cells,
        "        <DataArray type=\"Int64\" Name=\"connectivity\"",
        connectivity.flat_map(i64::to_le_bytes).collect(),
    );
    arrays.add(
        Section::Cells,
        "        <DataArray type=\"Int64\" Name=\"offsets\"",
        offsets.flat_map(i64::to_le_bytes).collect(),
    );
    arrays.add(
        Section::Cells,
        "        <DataArray type=\"UInt8\" Name=\"types\"",
        vec![1; n],
    );
    arrays
}

/// Writes a `.pvd` collection listing `(time, file name)` frames.
pub fn write_pvd(path: &Path, frames: &[(f64, String)]) -> std::io::Result<()> {
    write_atomic(path, |w| {
        writeln!(w, "<?xml version=\"1.0\"?>")?;
        writeln!(
            w,
            "<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">"
        )?;
        writeln!(w, "  <Collection>")?;
        for (t, file) in frames {
            writeln!(
                w,
                "    <DataSet timestep=\"{t:e}\" group=\"\" part=\"0\" file=\"{file}\"/>"
            )?;
        }
        writeln!(w, "  </Collection>")?;
        writeln!(w, "</VTKFile>")
    })
}

/// A frame read back from a `.vtu` file this module wrote: its time and its point arrays by
/// name (`Points` and the vectors with three components per point, integers as `f64`).
#[derive(Clone, Debug)]
pub struct Frame {
    /// Simulated time of the frame, s.
    pub time: f64,
    /// Arrays by name: (components per point, values point by point).
    pub arrays: std::collections::BTreeMap<String, (usize, Vec<f64>)>,
}

impl Frame {
    /// Number of particles.
    pub fn len(&self) -> usize {
        self.arrays.get("Points").map_or(0, |(_, v)| v.len() / 3)
    }

    /// Whether the frame holds no particle.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The scalar array `name`, or the magnitude of the vector array `name`.
    pub fn scalar(&self, name: &str) -> Option<Vec<f64>> {
        let (c, v) = self.arrays.get(name)?;
        Some(match c {
            1 => v.clone(),
            _ => v
                .chunks(*c)
                .map(|x| x.iter().map(|a| a * a).sum::<f64>().sqrt())
                .collect(),
        })
    }
}

/// The frame [`write_vtu`] would write of the particles at `time`, in memory (a live view).
pub fn frame_of<const D: usize>(p: &Particles<D>, time: f64) -> Frame {
    let mut arrays = std::collections::BTreeMap::new();
    for array in field_arrays(&p.state) {
        match array {
            FieldArray::Points(xyz) => arrays.insert("Points".to_string(), (3, xyz)),
            FieldArray::Vector(name, v) => arrays.insert(name.to_string(), (3, v)),
            FieldArray::Scalar(name, v) => arrays.insert(name.to_string(), (1, v)),
        };
    }
    let kind = p.kind.iter().map(|k| *k as i32 as f64).collect();
    arrays.insert("kind".into(), (1, kind));
    arrays.insert(
        "id".into(),
        (1, p.id.iter().map(|&i| f64::from(i)).collect()),
    );
    arrays.insert("mass".into(), (1, p.mass.clone()));
    arrays.insert("awake".into(), (1, awake(p)));
    Frame { time, arrays }
}

/// 1 for a particle that is awake, 0 for one that sleeps (`[sleep]`).
fn awake<const D: usize>(p: &Particles<D>) -> Vec<f64> {
    p.asleep
        .iter()
        .map(|&a| if a { 0.0 } else { 1.0 })
        .collect()
}

/// Reads a `.vtu` file written by [`write_vtu`] (raw appended binary, little endian, UInt64
/// block headers); an error names the file and what is wrong with it.
pub fn read_vtu(path: &Path) -> Result<Frame, String> {
    let bytes = std::fs::read(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let bad = |what: &str| format!("{}: not a tisphi frame ({what})", path.display());
    let marker = b"<AppendedData encoding=\"raw\">";
    let start = bytes
        .windows(marker.len())
        .position(|w| w == marker)
        .ok_or_else(|| bad("no raw appended data"))?;
    let header = std::str::from_utf8(&bytes[..start]).map_err(|_| bad("header not UTF-8"))?;
    let data = start
        + marker.len()
        + bytes[start + marker.len()..]
            .iter()
            .position(|&b| b == b'_')
            .ok_or_else(|| bad("no `_` before the data"))?
        + 1;
    let attribute = |line: &str, key: &str| -> Option<String> {
        let from = line.find(&format!("{key}=\""))? + key.len() + 2;
        let to = from + line[from..].find('"')?;
        Some(line[from..to].to_string())
    };
    let time = header
        .lines()
        .find(|l| l.contains("Name=\"TimeValue\""))
        .and_then(|l| l.split('>').nth(1)?.split('<').next()?.trim().parse().ok())
        .ok_or_else(|| bad("no TimeValue"))?;
    let len: usize = header
        .lines()
        .find_map(|l| attribute(l, "NumberOfPoints")?.parse().ok())
        .ok_or_else(|| bad("no NumberOfPoints"))?;
    let mut arrays = std::collections::BTreeMap::new();
    for line in header.lines().filter(|l| l.contains("format=\"appended\"")) {
        let name = attribute(line, "Name").ok_or_else(|| bad("an array without a name"))?;
        if matches!(name.as_str(), "connectivity" | "offsets" | "types") {
            continue;
        }
        let kind = attribute(line, "type").ok_or_else(|| bad("an array without a type"))?;
        let components: usize = attribute(line, "NumberOfComponents")
            .map_or(Ok(1), |c| c.parse())
            .ok()
            .filter(|c| (1..=9).contains(c))
            .ok_or_else(|| bad(&format!("array `{name}` has a bad NumberOfComponents")))?;
        let offset: usize = attribute(line, "offset")
            .and_then(|o| o.parse().ok())
            .ok_or_else(|| bad("an array without an offset"))?;
        let at = data
            .checked_add(offset)
            .ok_or_else(|| bad("an offset out of range"))?;
        let size = bytes
            .get(at..at.saturating_add(8))
            .map(|b| u64::from_le_bytes(b.try_into().expect("eight bytes")) as usize)
            .ok_or_else(|| bad("truncated"))?;
        let block = at
            .checked_add(8)
            .and_then(|from| Some((from, from.checked_add(size)?)))
            .and_then(|(from, to)| bytes.get(from..to))
            .ok_or_else(|| bad("truncated"))?;
        let values: Vec<f64> = match kind.as_str() {
            "Float64" => block
                .chunks_exact(8)
                .map(|b| f64::from_le_bytes(b.try_into().expect("eight bytes")))
                .collect(),
            "Int32" => block
                .chunks_exact(4)
                .map(|b| i32::from_le_bytes(b.try_into().expect("four bytes")) as f64)
                .collect(),
            other => return Err(bad(&format!("array `{name}` of type {other}"))),
        };
        if Some(values.len()) != len.checked_mul(components) {
            return Err(bad(&format!(
                "array `{name}` has {} values for {len} points",
                values.len()
            )));
        }
        arrays.insert(name, (components, values));
    }
    for (needed, components) in [("Points", 3), ("kind", 1), ("velocity", 3)] {
        match arrays.get(needed) {
            Some((c, _)) if *c == components => {}
            Some(_) => {
                return Err(bad(&format!(
                    "array `{needed}` has not {components} components"
                )));
            }
            None if needed == "velocity" => {}
            None => return Err(bad(&format!("no array `{needed}`"))),
        }
    }
    Ok(Frame { time, arrays })
}

/// The frames listed in a `.pvd` collection: `(time, path)`, paths relative to the collection.
pub fn read_pvd(path: &Path) -> Result<Vec<(f64, std::path::PathBuf)>, String> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let dir = path.parent().unwrap_or(Path::new("."));
    let mut frames = Vec::new();
    for line in text.lines().filter(|l| l.contains("<DataSet")) {
        let get = |key: &str| {
            let from = line.find(&format!("{key}=\""))? + key.len() + 2;
            Some(&line[from..from + line[from..].find('"')?])
        };
        let (Some(t), Some(file)) = (get("timestep"), get("file")) else {
            return Err(format!(
                "{}: a DataSet without timestep or file",
                path.display()
            ));
        };
        let t: f64 = t
            .parse()
            .map_err(|_| format!("{}: timestep `{t}` is not a number", path.display()))?;
        frames.push((t, dir.join(file)));
    }
    Ok(frames)
}

#[cfg(test)]
mod tests {
    use super::{read_pvd, read_vtu, write_pvd, write_vtu};
    use crate::scenes::{build, parse_scene};

    /// A frame read back holds every array as written, bit for bit, and its time; the pvd
    /// lists the frames; a file that is not a frame is refused with its name.
    #[test]
    fn a_frame_reads_back_as_written() {
        let text = include_str!("../../scenes/column_collapse.toml");
        let scene = parse_scene(text, &["simulation.spacing=0.01".into()]).unwrap();
        let mut sim = build::<2>(&scene).simulation;
        for _ in 0..5 {
            sim.step().unwrap();
        }
        let dir = std::env::temp_dir().join(format!("tisphi-vtu-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("particles_00001.vtu");
        write_vtu(&path, &sim.particles, 0.125).unwrap();
        write_pvd(
            &dir.join("particles.pvd"),
            &[(0.125, "particles_00001.vtu".into())],
        )
        .unwrap();
        let frame = read_vtu(&path).unwrap();
        let p = &sim.particles;
        assert_eq!(frame.time, 0.125);
        assert_eq!(frame.len(), p.len());
        let points = &frame.arrays["Points"];
        assert_eq!(points.0, 3);
        for (i, x) in p.state.x.iter().enumerate() {
            assert_eq!(points.1[3 * i].to_bits(), x[0].to_bits());
            assert_eq!(points.1[3 * i + 1].to_bits(), x[1].to_bits());
        }
        let rho = frame.scalar("rho").unwrap();
        assert!(
            rho.iter()
                .zip(&p.state.rho)
                .all(|(a, b)| a.to_bits() == b.to_bits())
        );
        let kind = frame.scalar("kind").unwrap();
        assert!(
            kind.iter()
                .zip(&p.kind)
                .all(|(a, k)| *a == *k as i32 as f64)
        );
        let speed = frame.scalar("velocity").unwrap();
        assert!(
            speed
                .iter()
                .zip(&p.state.v)
                .all(|(s, v)| (s - v.norm()).abs() <= 1e-15 * (1.0 + v.norm()))
        );
        let live = super::frame_of(p, 0.125);
        assert_eq!(
            live.arrays.keys().collect::<Vec<_>>(),
            frame.arrays.keys().collect::<Vec<_>>()
        );
        for (name, (c, v)) in &frame.arrays {
            let (lc, lv) = &live.arrays[name];
            assert!(
                c == lc && v.iter().zip(lv).all(|(a, b)| a.to_bits() == b.to_bits()),
                "{name}"
            );
        }
        let listed = read_pvd(&dir.join("particles.pvd")).unwrap();
        assert_eq!(listed, vec![(0.125, dir.join("particles_00001.vtu"))]);
        let bad = dir.join("bad.vtu");
        std::fs::write(&bad, b"<VTKFile>garbage").unwrap();
        let e = read_vtu(&bad).unwrap_err();
        assert!(
            e.contains("bad.vtu") && e.contains("not a tisphi frame"),
            "{e}"
        );
        std::fs::remove_dir_all(&dir).ok();
    }
}
