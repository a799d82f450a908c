//! Classical fourth-order Runge-Kutta:
//! `k1 = f(phi^n)`, `k2 = f(phi^n + dt/2 k1)`, `k3 = f(phi^n + dt/2 k2)`, `k4 = f(phi^n + dt k3)`,
//! `phi^{n+1} = phi^n + dt/6 (k1 + 2 k2 + 2 k3 + k4)`, the return mapping applied to every
//! stage state and to the result. Four force evaluations per step.

use super::{RateSlot, Stage};
use crate::dynamics::Terms;

/// The stage table.
pub const STAGES: &[Stage] = &[
    Stage::SaveBase,
    Stage::Rates(Terms::All),
    Stage::Accumulate {
        w: 1.0 / 6.0,
        first: true,
    },
    Stage::Advance {
        c: 0.5,
        from: RateSlot::Latest,
    },
    Stage::Rates(Terms::All),
    Stage::Accumulate {
        w: 1.0 / 3.0,
        first: false,
    },
    Stage::Advance {
        c: 0.5,
        from: RateSlot::Latest,
    },
    Stage::Rates(Terms::All),
    Stage::Accumulate {
        w: 1.0 / 3.0,
        first: false,
    },
    Stage::Advance {
        c: 1.0,
        from: RateSlot::Latest,
    },
    Stage::Rates(Terms::All),
    Stage::Accumulate {
        w: 1.0 / 6.0,
        first: false,
    },
    Stage::Advance {
        c: 1.0,
        from: RateSlot::Sum,
    },
];
