//! Leap-frog in the predictor-corrector form used by Bui et al. (2008) for soil:
//!
//! `phi^{n+1/2} = phi^n + dt/2 f(phi^n)`, then `phi^{n+1} = phi^n + dt f(phi^{n+1/2})`
//! for every integrated field `phi` (position, velocity, density, stress, strains),
//! with the return mapping applied to both the half-step and the full-step stresses.
//! Second-order accurate, two force evaluations per step.

use super::{RateSlot, Stage};
use crate::dynamics::Terms;

/// The stage table.
pub const STAGES: &[Stage] = &[
    Stage::SaveBase,
    Stage::Rates(Terms::All),
    Stage::Advance {
        c: 0.5,
        from: RateSlot::Latest,
    },
    Stage::Rates(Terms::All),
    Stage::Advance {
        c: 1.0,
        from: RateSlot::Latest,
    },
];
