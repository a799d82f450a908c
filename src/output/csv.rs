//! CSV output: one row per particle (`final.csv`) and probe time series (`probes.csv`).

use super::columns::{field_columns, particle_values};
use super::write_atomic;
use crate::particles::Particles;
use std::path::Path;

/// Header of the particle table: identity and kind, the columns of the integrated fields
/// ([`field_columns`]), the mass.
pub fn particle_header<const D: usize>() -> String {
    let fields: Vec<&str> = field_columns::<D>().collect();
    format!("id,kind,{},mass", fields.join(","))
}

/// Writes every particle as one row (`kind` is soil, water, wall or rigid; z parts 0 in 2D).
pub fn write_particles<const D: usize>(path: &Path, p: &Particles<D>) -> std::io::Result<()> {
    write_atomic(path, |w| {
        writeln!(w, "{}", particle_header::<D>())?;
        let mut values = Vec::new();
        for i in 0..p.len() {
            values.clear();
            particle_values(&p.state, i, &mut values);
            write!(w, "{},{}", p.id[i], p.kind[i].name())?;
            for v in &values {
                write!(w, ",{v:e}")?;
            }
            writeln!(w, ",{:e}", p.mass[i])?;
        }
        Ok(())
    })
}

/// Columns of `bodies.csv` after `time,body`: centre of mass, its velocity, the force and moment
/// of the soil and water on the body (N, N m; per metre of depth in 2D), the rotation vector
/// (axis times angle, rad; in 2D `rz` is the angle) and the angular velocity (rad/s).
pub const BODY_COLUMNS: [&str; 18] = [
    "x", "y", "z", "vx", "vy", "vz", "fx", "fy", "fz", "mx", "my", "mz", "rx", "ry", "rz", "wx",
    "wy", "wz",
];

/// Writes `bodies.csv`: one line per body per sampled time; each row of `rows` holds the
/// [`BODY_COLUMNS`] of every body in the order of `names`.
pub fn write_bodies(
    path: &Path,
    names: &[String],
    rows: &[(f64, Vec<f64>)],
) -> std::io::Result<()> {
    write_atomic(path, |w| {
        writeln!(w, "time,body,{}", BODY_COLUMNS.join(","))?;
        for (t, values) in rows {
            for (name, body) in names.iter().zip(values.chunks(BODY_COLUMNS.len())) {
                write!(w, "{t:e},{name}")?;
                for v in body {
                    write!(w, ",{v:e}")?;
                }
                writeln!(w)?;
            }
        }
        Ok(())
    })
}

/// Writes `probes.csv`: a `time` column and one column per probe.
pub fn write_probes(
    path: &Path,
    names: &[String],
    rows: &[(f64, Vec<f64>)],
) -> std::io::Result<()> {
    write_atomic(path, |w| {
        write!(w, "time")?;
        for n in names {
            write!(w, ",{n}")?;
        }
        writeln!(w)?;
        for (t, values) in rows {
            write!(w, "{t:e}")?;
            for v in values {
                write!(w, ",{v:e}")?;
            }
            writeln!(w)?;
        }
        Ok(())
    })
}

#[cfg(test)]
mod tests {
    /// The particle table keeps the columns that scripts read by name, in their order.
    #[test]
    fn the_particle_header_is_unchanged() {
        let header = "id,kind,x,y,z,vx,vy,vz,rho,p,sxx,syy,szz,sxy,sxz,syz,eps_eq,eps_p,mass";
        assert_eq!(super::particle_header::<2>(), header);
        assert_eq!(super::particle_header::<3>(), header);
    }
}
