//! ParaView output: one VTK XML unstructured-grid file (`.vtu`, raw appended binary) per frame,
//! each particle a vertex cell, and a `.pvd` collection indexing the frames by time. The arrays
//! of the integrated fields follow their declaration ([`super::columns`]).

use super::columns::{FieldArray, field_arrays};
use super::write_atomic;
use crate::particles::Particles;
use std::path::Path;

/// Writes the particles to a `.vtu` file.
pub fn write_vtu<const D: usize>(path: &Path, p: &Particles<D>, time: f64) -> std::io::Result<()> {
    let n = p.len();
    let kind: Vec<i32> = p.kind.iter().map(|k| *k as i32).collect();
    let id: Vec<i32> = p.id.iter().map(|&i| i as i32).collect();
    let connectivity: Vec<i64> = (0..n as i64).collect();
    let offsets: Vec<i64> = (1..=n as i64).collect();
    let types: Vec<u8> = vec![1; n];

    // The arrays of the integrated fields (from their declaration), the points among them.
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

    // Collect arrays as (xml header, bytes) in appended order.
    let mut blocks: Vec<Vec<u8>> = Vec::new();
    let bytes_f64 = |v: &[f64]| v.iter().flat_map(|x| x.to_le_bytes()).collect::<Vec<u8>>();
    let mut point_data = String::new();
    let mut offset = 0usize;
    let mut add = |xml: &mut String, header: String, data: Vec<u8>, blocks: &mut Vec<Vec<u8>>| {
        xml.push_str(&format!(
            "{header} format=\"appended\" offset=\"{offset}\"/>\n"
        ));
        offset += 8 + data.len();
        blocks.push(data);
    };
    let mut points_xml = String::new();
    add(
        &mut points_xml,
        "        <DataArray type=\"Float64\" NumberOfComponents=\"3\" Name=\"Points\"".into(),
        bytes_f64(&points),
        &mut blocks,
    );
    add(
        &mut point_data,
        "        <DataArray type=\"Int32\" Name=\"kind\"".into(),
        kind.iter().flat_map(|x| x.to_le_bytes()).collect(),
        &mut blocks,
    );
    add(
        &mut point_data,
        "        <DataArray type=\"Int32\" Name=\"id\"".into(),
        id.iter().flat_map(|x| x.to_le_bytes()).collect(),
        &mut blocks,
    );
    for (name, values) in &vectors {
        add(
            &mut point_data,
            format!("        <DataArray type=\"Float64\" NumberOfComponents=\"3\" Name=\"{name}\""),
            bytes_f64(values),
            &mut blocks,
        );
    }
    for (name, values) in &scalars {
        add(
            &mut point_data,
            format!("        <DataArray type=\"Float64\" Name=\"{name}\""),
            bytes_f64(values),
            &mut blocks,
        );
    }
    let mut cells_xml = String::new();
    add(
        &mut cells_xml,
        "        <DataArray type=\"Int64\" Name=\"connectivity\"".into(),
        connectivity.iter().flat_map(|x| x.to_le_bytes()).collect(),
        &mut blocks,
    );
    add(
        &mut cells_xml,
        "        <DataArray type=\"Int64\" Name=\"offsets\"".into(),
        offsets.iter().flat_map(|x| x.to_le_bytes()).collect(),
        &mut blocks,
    );
    add(
        &mut cells_xml,
        "        <DataArray type=\"UInt8\" Name=\"types\"".into(),
        types,
        &mut blocks,
    );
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
        writeln!(
            w,
            "    <Piece NumberOfPoints=\"{n}\" NumberOfCells=\"{n}\">"
        )?;
        writeln!(w, "      <PointData Scalars=\"rho\" Vectors=\"velocity\">")?;
        w.write_all(point_data.as_bytes())?;
        writeln!(w, "      </PointData>")?;
        writeln!(w, "      <Points>")?;
        w.write_all(points_xml.as_bytes())?;
        writeln!(w, "      </Points>")?;
        writeln!(w, "      <Cells>")?;
        w.write_all(cells_xml.as_bytes())?;
        writeln!(w, "      </Cells>")?;
        writeln!(w, "    </Piece>")?;
        writeln!(w, "  </UnstructuredGrid>")?;
        write!(w, "  <AppendedData encoding=\"raw\">\n   _")?;
        for b in &blocks {
            w.write_all(&(b.len() as u64).to_le_bytes())?;
            w.write_all(b)?;
        }
        writeln!(w, "\n  </AppendedData>")?;
        writeln!(w, "</VTKFile>")
    })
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
