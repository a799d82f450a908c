// Single precision.
alias real = f32;

// A stress within this relative distance of the yield surface is on it (the return mapping
// leaves it there to a few roundings of the precision).
const YIELD_TOLERANCE: real = 1e-6;

// How close to a target time, relative to the step, counts as on it (world.rs,
// `LANDING_TOLERANCE`; in f32, a few roundings of the time).
const LANDING_TOLERANCE: real = 1e-3;

fn exp_real(x: real) -> real {
    return exp(x);
}

fn pow_real(x: real, y: real) -> real {
    return pow(x, y);
}
