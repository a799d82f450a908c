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
    // Per particle: acceleration^2 and approach rate, of which the largest are kept.
    let none = (usize::MAX, [0.0; 2]);
    let (bad, max) = (0..p.len())
        .into_par_iter()
        .with_min_len(crate::parallel::STREAM_CHUNK)
        .map(|i| {
            if !p.kind[i].is_material() {
                none
            } else if finite(i) {
                let a2 = rates.v.get(i).map_or(0.0, |a| a.norm_squared());
                let approach = rates.approach.get(i).copied().unwrap_or(0.0);
                (usize::MAX, [a2, approach])
            } else {
                (i, [0.0; 2])
            }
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

    #[test]
    fn a_non_finite_field_is_reported_with_particle_and_field() {
        let scene = parse_scene(
            include_str!("../../scenes/hydrostatic.toml"),
            &["simulation.spacing=0.01".into()],
        )
        .unwrap();
        let mut sim = build::<2>(&scene).simulation;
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
}
