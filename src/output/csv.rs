//! CSV output: one row per particle (`final.csv`) and probe time series (`probes.csv`).

use super::write_atomic;
use crate::materials::invariants::mean_pressure;
use crate::math::to_xyz;
use crate::particles::Particles;
use std::path::Path;

/// Header of the particle table.
pub const PARTICLE_HEADER: &str =
    "id,kind,x,y,z,vx,vy,vz,rho,p,sxx,syy,szz,sxy,sxz,syz,eps_eq,eps_p,mass";

/// Writes every particle as one row (`kind` is soil, water, wall or rigid; z parts 0 in 2D).
pub fn write_particles<const D: usize>(path: &Path, p: &Particles<D>) -> std::io::Result<()> {
    write_atomic(path, |w| {
        writeln!(w, "{PARTICLE_HEADER}")?;
        let s = &p.state;
        for i in 0..p.len() {
            let x = to_xyz(&s.x[i]);
            let v = to_xyz(&s.v[i]);
            let t = &s.sigma[i];
            writeln!(
                w,
                "{},{},{:e},{:e},{:e},{:e},{:e},{:e},{:e},{:e},{:e},{:e},{:e},{:e},{:e},{:e},{:e},{:e},{:e}",
                p.id[i],
                p.kind[i].name(),
                x[0],
                x[1],
                x[2],
                v[0],
                v[1],
                v[2],
                s.rho[i],
                mean_pressure(t),
                t[(0, 0)],
                t[(1, 1)],
                t[(2, 2)],
                t[(0, 1)],
                t[(0, 2)],
                t[(1, 2)],
                s.eps_eq[i],
                s.eps_p[i],
                p.mass[i],
            )?;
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
