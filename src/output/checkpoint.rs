//! Checkpoints: a simulation's [`Snapshot`] (the complete particle state and clock of a run) in a
//! small binary file, written
//! atomically at every frame so that a run stopped for any reason can be resumed
//! (`tisphi run SCENE --resume`) and continues exactly as if it had not been interrupted.
//!
//! Format (little endian): magic `TSPHCKP5`, `u32` dimension, `u64` particle count, `f64` time,
//! `u64` steps, then per field all particles: kind `u8`, id `u32`, owner `u16` (the material of a
//! material particle, the body of a body particle), volume, mass,
//! wall normal (D), then the integrated fields in their declaration order
//! ([`State::FIELDS`](crate::particles::State::FIELDS): x (D), v (D), rho, sigma (9, column-major),
//! eps_eq, eps_p) as `f64`; then the step signals
//! that set the next adaptive time step (approach rate, acceleration) as `f64`, the wall
//! collision count `u64`, and a `u64` flag followed, when 1, by the Verlet scheme's memory: its step
//! count `u64`, then v (D), rho, sigma (9) of the previous step for all particles as `f64`; then
//! the number of rigid bodies `u64` and per body its position (D), orientation quaternion
//! (w, i, j, k), velocity (D), angular velocity (3), acceleration (D), force (D) and moment (3)
//! as `f64`; last a `u64` flag followed, when 1, by the positions (D per particle, `f64`) the
//! neighbour list was last built on, so that the resumed run rebuilds the very same list; and,
//! only where some particle sleeps, is settling or has an averaged velocity (`simulation/sleep/`),
//! a `u64` 2 followed by the last time step `f64`, each particle's settling time `f64`, sleep
//! flag `u8` and averaged velocity (D, `f64`) (a `u64` 1, which earlier versions wrote, is
//! followed by the settling times and flags only; a file that ends before the flag is of a run
//! where every particle is awake).

use super::write_atomic;
use crate::integrators::VerletMemory;
use crate::integrators::time_step::StepSignals;
use crate::math::{Tensor, Vector};
use crate::particles::{FieldInfo, FieldValue, FieldVisitor, FieldVisitorMut, Kind, Particles};
use crate::rigid::BodyState;
use crate::simulation::Snapshot;
use nalgebra::{Quaternion, UnitQuaternion, Vector3};
use std::io::{Read, Write};
use std::path::Path;

const MAGIC: &[u8; 8] = b"TSPHCKP5";

/// Writes a checkpoint.
pub fn write_checkpoint<const D: usize>(path: &Path, c: &Snapshot<D>) -> std::io::Result<()> {
    let Snapshot {
        time,
        steps,
        dt,
        particles: p,
        signals,
        wall_collisions,
        verlet,
        bodies,
        neighbour_list_positions,
    } = c;
    write_atomic(path, |w| {
        w.write_all(MAGIC)?;
        w.write_all(&(D as u32).to_le_bytes())?;
        w.write_all(&(p.len() as u64).to_le_bytes())?;
        w.write_all(&time.to_le_bytes())?;
        w.write_all(&steps.to_le_bytes())?;
        for k in &p.kind {
            w.write_all(&[*k as u8])?;
        }
        for i in &p.id {
            w.write_all(&i.to_le_bytes())?;
        }
        for i in 0..p.len() {
            w.write_all(&p.owner(i).to_le_bytes())?;
        }
        let f = |w: &mut dyn Write, v: f64| w.write_all(&v.to_le_bytes());
        for &v in p.volume.iter().chain(&p.mass) {
            f(w, v)?;
        }
        for v in &p.wall_normal {
            for &c in v.iter() {
                f(w, c)?;
            }
        }
        let mut fields = FieldWriter { w, result: Ok(()) };
        p.state.visit(&mut fields);
        fields.result?;
        f(w, signals.approach)?;
        f(w, signals.acceleration)?;
        w.write_all(&wall_collisions.to_le_bytes())?;
        match verlet {
            None => w.write_all(&0u64.to_le_bytes())?,
            Some(m) => {
                w.write_all(&1u64.to_le_bytes())?;
                w.write_all(&m.steps.to_le_bytes())?;
                for v in &m.v {
                    for &c in v.iter() {
                        f(w, c)?;
                    }
                }
                for &r in &m.rho {
                    f(w, r)?;
                }
                for t in &m.sigma {
                    for &c in t.iter() {
                        f(w, c)?;
                    }
                }
            }
        }
        w.write_all(&(bodies.len() as u64).to_le_bytes())?;
        for b in bodies {
            let q = b.orientation.quaternion();
            let quaternion = [q.w, q.i, q.j, q.k];
            let values = b
                .position
                .iter()
                .chain(&quaternion)
                .chain(b.velocity.iter())
                .chain(b.angular_velocity.iter())
                .chain(b.acceleration.iter())
                .chain(b.force.iter())
                .chain(b.moment.iter());
            for &c in values {
                f(w, c)?;
            }
        }
        match neighbour_list_positions {
            None => w.write_all(&0u64.to_le_bytes())?,
            Some(x) => {
                w.write_all(&1u64.to_le_bytes())?;
                for v in x {
                    for &c in v.iter() {
                        f(w, c)?;
                    }
                }
            }
        }
        // The sleep section (written only where a run sleeps, so that other checkpoints keep
        // their bytes): the last time step, the settling times, the flags and the averaged
        // velocities.
        let averaged = p.average_v.iter().any(|v| v.iter().any(|&c| c != 0.0));
        if averaged || p.asleep.iter().any(|&a| a) || p.quiet_for.iter().any(|&q| q != 0.0) {
            w.write_all(&2u64.to_le_bytes())?;
            f(w, *dt)?;
            for &q in &p.quiet_for {
                f(w, q)?;
            }
            for &a in &p.asleep {
                w.write_all(&[u8::from(a)])?;
            }
            for v in &p.average_v {
                for &c in v.iter() {
                    f(w, c)?;
                }
            }
        }
        Ok(())
    })
}

/// Writes each field of the state, all particles' numbers in turn.
struct FieldWriter<'a> {
    w: &'a mut dyn Write,
    result: std::io::Result<()>,
}

impl FieldVisitor for FieldWriter<'_> {
    fn visit<T: FieldValue>(&mut self, _: &FieldInfo, values: &[T]) {
        for v in values {
            for &c in v.components() {
                if self.result.is_ok() {
                    self.result = self.w.write_all(&c.to_le_bytes());
                }
            }
        }
    }
}

/// Reads each field of the state as [`FieldWriter`] wrote it, for `n` particles.
struct FieldReader<'a, F> {
    n: usize,
    read: &'a mut F,
    result: std::io::Result<()>,
}

impl<F: FnMut(usize) -> std::io::Result<Vec<f64>>> FieldVisitorMut for FieldReader<'_, F> {
    fn visit<T: FieldValue>(&mut self, _: &FieldInfo, values: &mut Vec<T>) {
        if self.result.is_err() {
            return;
        }
        let k = T::zero().components().len();
        match (self.read)(k * self.n) {
            Ok(numbers) => {
                *values = numbers
                    .chunks_exact(k)
                    .map(|c| {
                        let mut v = T::zero();
                        v.components_mut().copy_from_slice(c);
                        v
                    })
                    .collect();
            }
            Err(e) => self.result = Err(e),
        }
    }
}

fn invalid(msg: impl Into<String>) -> std::io::Error {
    std::io::Error::new(std::io::ErrorKind::InvalidData, msg.into())
}

/// Reads a checkpoint written by [`write_checkpoint`] for dimension `D`.
pub fn read_checkpoint<const D: usize>(path: &Path) -> std::io::Result<Snapshot<D>> {
    let mut bytes = Vec::new();
    std::fs::File::open(path)?.read_to_end(&mut bytes)?;
    let mut r = Reader {
        bytes: &bytes,
        at: 0,
    };
    if r.take(8)? != MAGIC {
        return Err(invalid("not a tisphi checkpoint"));
    }
    let dim = u32::from_le_bytes(r.take(4)?.try_into().expect("4 bytes"));
    if dim as usize != D {
        return Err(invalid(format!("checkpoint is {dim}D, the scene {D}D")));
    }
    let n = r.u64()? as usize;
    let time = f64::from_le_bytes(r.take(8)?.try_into().expect("8 bytes"));
    let steps = r.u64()?;
    let mut particles = read_particles::<D>(&mut r, n)?;
    let s = r.floats(2)?;
    let wall_collisions = r.u64()?;
    let verlet = read_verlet::<D>(&mut r, n)?;
    let bodies = read_bodies::<D>(&mut r)?;
    let neighbour_list_positions = match r.u64()? {
        0 => None,
        1 => Some(r.vectors(n)?),
        f => return Err(invalid(format!("unknown neighbour list flag {f}"))),
    };
    let mut dt = 0.0;
    if r.at < r.bytes.len() {
        // 1: the settling times and flags of an earlier version; 2: the last step before them
        // and the averaged velocities after.
        let flag = r.u64()?;
        if flag == 2 {
            dt = r.floats(1)?[0];
        }
        match flag {
            1 | 2 => {
                particles.quiet_for = r.floats(n)?;
                particles.asleep = r.take(n)?.iter().map(|&a| a != 0).collect();
                if flag == 2 {
                    particles.average_v = r.vectors(n)?;
                }
            }
            f => return Err(invalid(format!("unknown sleep flag {f}"))),
        }
    }
    Ok(Snapshot {
        time,
        steps,
        dt,
        particles,
        signals: StepSignals {
            approach: s[0],
            acceleration: s[1],
        },
        wall_collisions,
        verlet,
        bodies,
        neighbour_list_positions,
    })
}

/// The bytes of a checkpoint, read in order.
struct Reader<'a> {
    /// The whole file.
    bytes: &'a [u8],
    /// Where the next read starts.
    at: usize,
}

impl<'a> Reader<'a> {
    /// The next `n` bytes.
    fn take(&mut self, n: usize) -> std::io::Result<&'a [u8]> {
        let s = self
            .bytes
            .get(self.at..self.at + n)
            .ok_or_else(|| invalid("checkpoint is truncated"))?;
        self.at += n;
        Ok(s)
    }

    /// The next `u64`.
    fn u64(&mut self) -> std::io::Result<u64> {
        Ok(u64::from_le_bytes(
            self.take(8)?.try_into().expect("8 bytes"),
        ))
    }

    /// The next `count` numbers `f64`.
    fn floats(&mut self, count: usize) -> std::io::Result<Vec<f64>> {
        Ok(self
            .take(8 * count)?
            .chunks_exact(8)
            .map(|c| f64::from_le_bytes(c.try_into().expect("8 bytes")))
            .collect())
    }

    /// The next `n` vectors of `D` numbers `f64`.
    fn vectors<const D: usize>(&mut self, n: usize) -> std::io::Result<Vec<Vector<D>>> {
        Ok(self
            .floats(n * D)?
            .chunks_exact(D)
            .map(Vector::<D>::from_column_slice)
            .collect())
    }
}

/// The `n` particles of a checkpoint: kind, id, material, volume, mass, wall normal, then the
/// integrated fields in their declaration order.
fn read_particles<const D: usize>(r: &mut Reader, n: usize) -> std::io::Result<Particles<D>> {
    let mut p = Particles::<D>::default();
    for &k in r.take(n)? {
        p.kind.push(match k {
            0 => Kind::Soil,
            1 => Kind::Water,
            2 => Kind::Wall,
            3 => Kind::Rigid,
            _ => return Err(invalid(format!("unknown particle kind {k}"))),
        });
    }
    p.id = r
        .take(4 * n)?
        .chunks_exact(4)
        .map(|c| u32::from_le_bytes(c.try_into().expect("4 bytes")))
        .collect();
    let owners: Vec<u16> = r
        .take(2 * n)?
        .chunks_exact(2)
        .map(|c| u16::from_le_bytes(c.try_into().expect("2 bytes")))
        .collect();
    p.set_owners(&owners);
    p.volume = r.floats(n)?;
    p.mass = r.floats(n)?;
    p.wall_normal = r.vectors(n)?;
    p.asleep = vec![false; n];
    p.quiet_for = vec![0.0; n];
    p.average_v = vec![Vector::<D>::zeros(); n];
    let mut fields = FieldReader {
        n,
        read: &mut |count| r.floats(count),
        result: Ok(()),
    };
    p.state.visit_mut(&mut fields);
    fields.result?;
    Ok(p)
}

/// The Verlet scheme's memory of the previous step for `n` particles, after its flag (0: none).
fn read_verlet<const D: usize>(
    r: &mut Reader,
    n: usize,
) -> std::io::Result<Option<VerletMemory<D>>> {
    match r.u64()? {
        0 => Ok(None),
        1 => {
            let steps = r.u64()?;
            let v = r.vectors(n)?;
            let rho = r.floats(n)?;
            let sigma = r
                .floats(9 * n)?
                .chunks_exact(9)
                .map(Tensor::from_column_slice)
                .collect();
            Ok(Some(VerletMemory {
                steps,
                v,
                rho,
                sigma,
            }))
        }
        f => Err(invalid(format!("unknown integrator memory flag {f}"))),
    }
}

/// The states of the rigid bodies, after their count.
fn read_bodies<const D: usize>(r: &mut Reader) -> std::io::Result<Vec<BodyState<D>>> {
    let count = r.u64()? as usize;
    let mut bodies = Vec::with_capacity(count.min(1 << 16));
    for _ in 0..count {
        let v = r.floats(4 * D + 10)?;
        let vector = |at: usize| Vector::<D>::from_column_slice(&v[at..at + D]);
        let three = |at: usize| Vector3::new(v[at], v[at + 1], v[at + 2]);
        bodies.push(BodyState {
            position: vector(0),
            orientation: UnitQuaternion::from_quaternion(Quaternion::new(
                v[D],
                v[D + 1],
                v[D + 2],
                v[D + 3],
            )),
            velocity: vector(D + 4),
            angular_velocity: three(2 * D + 4),
            acceleration: vector(2 * D + 7),
            force: vector(3 * D + 7),
            moment: three(4 * D + 7),
        });
    }
    Ok(bodies)
}
