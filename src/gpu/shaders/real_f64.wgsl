// Double precision (SHADER_F64). Vulkan's GLSL.std.450 has exp only for 16- and 32-bit floats,
// so exp is computed here: x = k ln 2 + r with |r| <= ln 2 / 2, exp(r) by its Taylor series to
// r^13 / 13! (truncation below 5e-18 relative), and exp(x) = 2^k exp(r). So are log (Newton's
// iteration on exp from the single-precision logarithm) and pow (through both).
alias real = f64;

// A stress within this relative distance of the yield surface is on it (as on the CPU).
const YIELD_TOLERANCE: real = 1e-9;

// How close to a target time, relative to the step, counts as on it (world.rs,
// `LANDING_TOLERANCE`; in f32, a few roundings of the time).
const LANDING_TOLERANCE: real = 1e-9;

fn exp_real(x: real) -> real {
    let k = round(x * 1.4426950408889634);
    let r = (x - k * 0.6931471803691238) - k * 1.9082149292705877e-10;
    var p: real = 1.0 / 6227020800.0;
    p = p * r + 1.0 / 479001600.0;
    p = p * r + 1.0 / 39916800.0;
    p = p * r + 1.0 / 3628800.0;
    p = p * r + 1.0 / 362880.0;
    p = p * r + 1.0 / 40320.0;
    p = p * r + 1.0 / 5040.0;
    p = p * r + 1.0 / 720.0;
    p = p * r + 1.0 / 120.0;
    p = p * r + 1.0 / 24.0;
    p = p * r + 1.0 / 6.0;
    p = p * r + 0.5;
    p = p * r + 1.0;
    p = p * r + 1.0;
    return ldexp(p, i32(k));
}

// ln x for x > 0 within the range of f32: y <- y - 1 + x exp(-y) from the f32 logarithm, whose
// relative error of 1e-7 two iterations take below the f64 resolution (the error squares).
fn log_real(x: real) -> real {
    var y = real(log(f32(x)));
    y = y - 1.0 + x * exp_real(-y);
    y = y - 1.0 + x * exp_real(-y);
    return y;
}

fn pow_real(x: real, y: real) -> real {
    return exp_real(y * log_real(x));
}
