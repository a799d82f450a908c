//! The time step. Adaptive (the default), recomputed every step from the current state as the
//! smallest of
//! - the CFL condition `dt = C h / (c_0 + max |mu_ij|)` with the pairs' approach rates
//!   `mu_ij = h v_ij . r_ij / (r_ij^2 + 0.01 h^2)` (Monaghan 1992; the form of DualSPHysics),
//!   `c_0` the fastest rest wave speed of the materials (the P-wave speed of soil, the sound speed
//!   of water) and `C` the scene's safety factor. The relative velocity of neighbours, not the
//!   speed of the flow, limits a Lagrangian step: a body of water sliding as a whole takes the
//!   step of water at rest;
//! - the force condition `dt = 0.25 sqrt(h / |a|_max)` (Monaghan 1992);
//! - the viscous condition `dt = 0.125 h^2 / nu_max` (Morris et al. 1997).
//!
//! The fixed step is the CFL step for the rest wave speed with the largest flow speed that the
//! weakly compressible design allows, one tenth of it: `dt = C h / (1.1 c_0)`. It is what a
//! constant-step code must choose to stay stable for the whole run.
//!
//! A run that must land on a given time (a frame, a control step of a co-simulation) shortens
//! the steps before it by the rule of [`landing_step`].

use crate::math::Vector;
use crate::particles::Particles;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// How close to a target time, relative to the step, counts as on it (f64).
pub const LANDING_TOLERANCE: f64 = 1e-9;

/// The step towards a time `left` ahead when the stable step is `stable`: `None` if `left` is
/// within `tolerance` of a step of zero (on the target already); else the step and whether it
/// lands. A step that would pass the target is shortened to `left`, except that one within
/// `tolerance` (relative) of the stable one is taken at the stable length, so that an interval of
/// a whole number of fixed steps takes exactly those steps; and where between one and two stable
/// steps are left, half of what is left is taken, so that the landing leaves no sliver of a step.
pub fn landing_step(left: f64, stable: f64, tolerance: f64) -> Option<(f64, bool)> {
    if left <= tolerance * stable {
        return None;
    }
    if left > stable * (1.0 + tolerance) {
        let step = if left < 2.0 * stable * (1.0 - tolerance) {
            0.5 * left
        } else {
            stable
        };
        return Some((step, false));
    }
    if (left - stable).abs() <= tolerance * stable {
        Some((stable, true))
    } else {
        Some((left, true))
    }
}

/// How the time step is chosen.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum TimeStepKind {
    /// Recomputed every step from the current state.
    #[default]
    Adaptive,
    /// Constant: the CFL step for the rest wave speed plus a tenth of it.
    Fixed,
}

/// The maxima over the material particles that limit the adaptive step.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct StepSignals {
    /// Largest pair approach rate `|mu_ij|`, m/s.
    pub approach: f64,
    /// Largest acceleration magnitude, m/s^2.
    pub acceleration: f64,
}

/// Largest speed among material particles.
pub fn max_speed<const D: usize>(particles: &Particles<D>) -> f64 {
    particles
        .state
        .v
        .par_iter()
        .zip(particles.kind.par_iter())
        .with_min_len(crate::parallel::STREAM_CHUNK)
        .filter(|(_, k)| k.is_material())
        .map(|(v, _): (&Vector<D>, _)| v.norm())
        .reduce(|| 0.0, f64::max)
}

/// CFL time step.
pub fn cfl_time_step(safety: f64, h: f64, wave_speed: f64, approach: f64) -> f64 {
    safety * h / (wave_speed + approach)
}

/// Adaptive time step: the smallest of the CFL, force and viscous conditions for rest wave speed
/// `wave_speed`. `viscosity` is the largest kinematic viscosity of the materials (0 if none).
pub fn adaptive_time_step(
    safety: f64,
    h: f64,
    wave_speed: f64,
    signals: &StepSignals,
    viscosity: f64,
) -> f64 {
    let cfl = cfl_time_step(safety, h, wave_speed, signals.approach);
    let force = if signals.acceleration > 0.0 {
        0.25 * (h / signals.acceleration).sqrt()
    } else {
        f64::INFINITY
    };
    let viscous = if viscosity > 0.0 {
        0.125 * h * h / viscosity
    } else {
        f64::INFINITY
    };
    cfl.min(force).min(viscous)
}

/// Fixed time step `C h / (1.1 c_0)` for the rest wave speed `c_0`.
pub fn fixed_time_step(safety: f64, h: f64, rest_wave_speed: f64) -> f64 {
    safety * h / (1.1 * rest_wave_speed)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn adaptive_step_takes_the_tightest_condition() {
        let h = 0.03;
        let calm = StepSignals {
            approach: 0.0,
            acceleration: 9.81,
        };
        // At rest the CFL condition binds: 0.2 * 0.03 / 60 = 1e-4 s.
        assert!((adaptive_time_step(0.2, h, 60.0, &calm, 1e-6) - 1e-4).abs() < 1e-15);
        // Neighbours closing on each other add their approach rate to the sound speed.
        let closing = StepSignals {
            approach: 6.0,
            ..calm
        };
        let dt = adaptive_time_step(0.2, h, 60.0, &closing, 1e-6);
        assert!((dt - 0.006 / 66.0).abs() < 1e-15);
        // A violent acceleration binds the force condition: 0.25 sqrt(0.03 / 3e6) = 2.5e-5.
        let impact = StepSignals {
            acceleration: 3e6,
            ..calm
        };
        assert!((adaptive_time_step(0.2, h, 60.0, &impact, 0.0) - 2.5e-5).abs() < 1e-12);
        // A very viscous fluid binds the viscous condition: 0.125 * 9e-4 / 100.
        let dt = adaptive_time_step(0.2, h, 60.0, &calm, 100.0);
        assert!((dt - 1.125e-6).abs() < 1e-15);
        // The fixed step allows for a flow a tenth as fast as the sound.
        assert!((fixed_time_step(0.2, h, 60.0) - 0.006 / 66.0).abs() < 1e-15);
    }
}
