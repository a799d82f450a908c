//! Why a step fails, and the check after every step that finds the first particle in a
//! non-physical state (non-finite field, non-positive density) and names it.

use crate::integrators::time_step::StepSignals;
use crate::particles::{Kind, Particles, Rates};
use rayon::prelude::*;
use std::fmt;

/// Why a step could not be completed.
#[derive(Clone, Debug, PartialEq)]
pub enum StepError {
    /// The device failed (lost, out of memory, a read-back error).
    Device(String),
    /// A particle left the region covered by the neighbour grid.
    LeftDomain {
        /// Particle identity.
        id: u32,
        /// Its kind.
        kind: Kind,
        /// Its position.
        position: Vec<f64>,
    },
    /// A field became NaN or infinite.
    NonFinite {
        /// Particle identity.
        id: u32,
        /// Its kind.
        kind: Kind,
        /// Its position (may itself be non-finite).
        position: Vec<f64>,
        /// Which field.
        field: &'static str,
    },
    /// A density fell to zero or below (finite, but no physical state).
    NonPositiveDensity {
        /// Particle identity.
        id: u32,
        /// Its kind.
        kind: Kind,
        /// Its position.
        position: Vec<f64>,
        /// The density, kg/m^3.
        density: f64,
    },
}

impl fmt::Display for StepError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            StepError::Device(e) => write!(f, "the GPU failed: {e}"),
            StepError::LeftDomain { id, kind, position } => write!(
                f,
                "{} particle {id} left the domain at position {position:?}",
                kind.name()
            ),
            StepError::NonFinite {
                id,
                kind,
                position,
                field,
            } => write!(
                f,
                "field `{field}` of {} particle {id} became non-finite at position {position:?}",
                kind.name()
            ),
            StepError::NonPositiveDensity {
                id,
                kind,
                position,
                density,
            } => write!(
                f,
                "the density of {} particle {id} fell to {density:e} kg/m^3 at position {position:?}",
                kind.name()
            ),
        }
    }
}

pub(crate) fn left_domain<const D: usize>(p: &Particles<D>, index: usize) -> StepError {
    StepError::LeftDomain {
        id: p.id[index],
        kind: p.kind[index],
        position: p.state.x[index].iter().copied().collect(),
    }
}

/// Checks the material particles in one pass: the first (lowest index) with a non-finite field or
/// a non-positive density is an error; otherwise returns the largest acceleration and pair
/// approach rate of the latest rates, for the next time step.
pub fn check_finite<const D: usize>(
    p: &Particles<D>,
    rates: &Rates<D>,
) -> Result<StepSignals, StepError> {
    let s = &p.state;
    let finite = |i: usize| {
        s.x[i].iter().all(|c| c.is_finite())
            && s.v[i].iter().all(|c| c.is_finite())
            && s.sigma[i].iter().all(|c| c.is_finite())
            && s.rho[i].is_finite()
            && s.rho[i] > 0.0
    };
    // In blocks of particles: each block first sums `c * 0`, which is zero for every finite
    // component `c` and NaN for any other, over its material particles' fields (a loop without
    // a branch per field), and takes the largest acceleration^2 and approach rate; only a
    // block whose sum is not zero, or with a density not above zero, is searched for its first
    // bad particle.
    let n = p.len();
    let acceleration = |i: usize| rates.v.get(i).map_or(0.0, |a| a.norm_squared());
    let approach = |i: usize| rates.approach.get(i).copied().unwrap_or(0.0);
    let none = (usize::MAX, [0.0; 2]);
    let (bad, max) = (0..n.div_ceil(crate::parallel::STREAM_CHUNK))
        .into_par_iter()
        .map(|block| {
            let start = block * crate::parallel::STREAM_CHUNK;
            let range = start..(start + crate::parallel::STREAM_CHUNK).min(n);
            let mut poison = 0.0;
            let mut positive = true;
            let mut max = [0.0f64; 2];
            for i in range.clone() {
                if !p.kind[i].is_material() {
                    continue;
                }
                poison += s.x[i].iter().map(|c| c * 0.0).sum::<f64>()
                    + s.v[i].iter().map(|c| c * 0.0).sum::<f64>()
                    + s.sigma[i].iter().map(|c| c * 0.0).sum::<f64>()
                    + s.rho[i] * 0.0;
                positive &= s.rho[i] > 0.0;
                max = [max[0].max(acceleration(i)), max[1].max(approach(i))];
            }
            if poison == 0.0 && positive {
                return (usize::MAX, max);
            }
            range
                .filter(|&i| p.kind[i].is_material())
                .find(|&i| !finite(i))
                .map_or((usize::MAX, max), |i| (i, [0.0; 2]))
        })
        .reduce(
            || none,
            |a, b| (a.0.min(b.0), [a.1[0].max(b.1[0]), a.1[1].max(b.1[1])]),
        );
    if bad == usize::MAX {
        return Ok(StepSignals {
            approach: max[1],
            acceleration: max[0].sqrt(),
        });
    }
    let i = bad;
    let (id, kind, position) = (p.id[i], p.kind[i], s.x[i].iter().copied().collect());
    let field = if !s.x[i].iter().all(|c| c.is_finite()) {
        "position"
    } else if !s.v[i].iter().all(|c| c.is_finite()) {
        "velocity"
    } else if !s.rho[i].is_finite() {
        "density"
    } else if s.rho[i] <= 0.0 {
        return Err(StepError::NonPositiveDensity {
            id,
            kind,
            position,
            density: s.rho[i],
        });
    } else {
        "stress"
    };
    Err(StepError::NonFinite {
        id,
        kind,
        position,
        field,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenes::{build, parse_scene};

    /// The bundled soil box at spacing `dx`.
    fn hydrostatic(dx: f64) -> crate::simulation::Simulation<2> {
        let scene = parse_scene(
            include_str!("../../scenes/hydrostatic.toml"),
            &[format!("simulation.spacing={dx}")],
        )
        .unwrap();
        build::<2>(&scene).simulation
    }

    #[test]
    fn a_non_finite_field_is_reported_with_particle_and_field() {
        let mut sim = hydrostatic(0.01);
        sim.step().unwrap();
        let i = sim
            .particles
            .kind
            .iter()
            .position(|&k| k == Kind::Soil)
            .unwrap();
        let id = sim.particles.id[i];
        sim.particles.state.sigma[i][(0, 0)] = f64::NAN;
        let rates = Rates::zeros(sim.particles.len());
        match check_finite(&sim.particles, &rates) {
            Err(StepError::NonFinite { id: bad, field, .. }) => {
                assert_eq!(bad, id);
                assert_eq!(field, "stress");
            }
            other => panic!("expected a non-finite error, got {other:?}"),
        }
        sim.particles.state.v[i][1] = f64::INFINITY;
        let e = check_finite(&sim.particles, &rates).unwrap_err();
        assert!(e.to_string().contains("field `velocity`"), "{e}");
        // A negative density is finite but no less a failure.
        sim.particles.state.v[i][1] = 0.0;
        sim.particles.state.sigma[i][(0, 0)] = 0.0;
        sim.particles.state.rho[i] = -1.0;
        let e = check_finite(&sim.particles, &rates).unwrap_err();
        assert_eq!(
            e.to_string(),
            format!(
                "the density of soil particle {id} fell to -1e0 kg/m^3 at position {:?}",
                sim.particles.state.x[i].iter().collect::<Vec<_>>()
            )
        );
    }

    /// Over several blocks of particles: the signals are the largest acceleration and approach
    /// rate of the material particles, a wall's non-finite values are not an error, and of two
    /// bad particles in different blocks the one of lower index is named.
    #[test]
    fn the_check_in_blocks_names_the_first_bad_material_particle() {
        let mut sim = hydrostatic(0.002);
        let n = sim.particles.len();
        assert!(n > 2 * crate::parallel::STREAM_CHUNK, "{n} particles");
        let mut rates = Rates::zeros(n);
        for i in 0..n {
            let t = i as f64;
            rates.v[i] = crate::math::Vector::<2>::new((0.37 * t).sin(), (0.11 * t).cos()) * t;
            rates.approach[i] = (0.53 * t).sin().abs() * t;
        }
        let p = &sim.particles;
        let material = |i: &usize| p.kind[*i].is_material();
        let largest = |f: &dyn Fn(usize) -> f64| (0..n).filter(material).map(f).fold(0.0, f64::max);
        let signals = check_finite(p, &rates).unwrap();
        assert_eq!(
            signals.acceleration,
            largest(&|i| rates.v[i].norm_squared()).sqrt()
        );
        assert_eq!(signals.approach, largest(&|i| rates.approach[i]));
        let wall = (0..n).find(|&i| p.kind[i] == Kind::Wall).unwrap();
        sim.particles.state.x[wall][0] = f64::NAN;
        assert!(check_finite(&sim.particles, &rates).is_ok());
        let soil: Vec<usize> = (0..n)
            .filter(|&i| sim.particles.kind[i] == Kind::Soil)
            .collect();
        let (early, late) = (soil[soil.len() / 4], soil[3 * soil.len() / 4]);
        assert_ne!(
            early / crate::parallel::STREAM_CHUNK,
            late / crate::parallel::STREAM_CHUNK
        );
        sim.particles.state.v[late][0] = f64::INFINITY;
        sim.particles.state.rho[early] = 0.0;
        match check_finite(&sim.particles, &rates) {
            Err(StepError::NonPositiveDensity { id, .. }) => {
                assert_eq!(id, sim.particles.id[early])
            }
            other => panic!("expected the density of particle {early}, got {other:?}"),
        }
        sim.particles.state.rho[early] = 1800.0;
        match check_finite(&sim.particles, &rates) {
            Err(StepError::NonFinite { id, field, .. }) => {
                assert_eq!((id, field), (sim.particles.id[late], "velocity"))
            }
            other => panic!("expected the velocity of particle {late}, got {other:?}"),
        }
    }
}
