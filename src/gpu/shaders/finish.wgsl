// The clock at the end of a step, on the device so that no step waits for the host: the time
// advances by the step's dt (compensated summation, so that f32 keeps the time to its
// resolution), and the next dt is the adaptive one of integrators/time_step.rs from the maxima
// in `partials` (signals.wgsl): min(cfl h / (c + mu_max), 0.25 sqrt(h / a_max), 0.125 h^2 / nu),
// or the fixed one; the step taken is kept as `last_dt`. With a target time set, the step that
// would pass it is shortened to land on it (integrators/time_step.rs, `landing_step`, with the
// precision's LANDING_TOLERANCE). One workgroup.

@group(0) @binding(0) var<storage, read> sizes: FinishSizes;
@group(0) @binding(1) var<storage, read> params: FinishParams;
@group(0) @binding(2) var<storage, read> partials: array<real>;
@group(0) @binding(3) var<storage, read_write> clock: Clock;


@compute @workgroup_size(64)
fn finish(@builtin(local_invocation_index) lid: u32) {
    var a2: real = 0.0;
    var mu: real = 0.0;
    for (var g = lid; g < sizes.partials; g += 64u) {
        a2 = max(a2, partials[2u * g]);
        mu = max(mu, partials[2u * g + 1u]);
    }
    acceleration[lid] = a2;
    approach[lid] = mu;
    reduce_maxima(lid);
    if (lid != 0u) {
        return;
    }
    let dt = clock.dt;
    clock.last_dt = dt;
    let y = dt - clock.compensation;
    let t = clock.time + y;
    clock.compensation = (t - clock.time) - y;
    clock.time = t;
    let acc = sqrt(acceleration[0]);
    clock.acceleration = acc;
    clock.approach = approach[0];
    let h = params.h;
    var next = params.fixed_dt;
    if (sizes.fixed == 0u) {
        next = params.cfl * h / (params.wave_speed + approach[0]);
        if (acc > 0.0) {
            next = min(next, 0.25 * sqrt(h / acc));
        }
        if (params.viscosity > 0.0) {
            next = min(next, 0.125 * h * h / params.viscosity);
        }
    }
    if (clock.landing == 1.0) {
        let left = clock.until - t;
        if (left > LANDING_TOLERANCE * next) {
            if (left <= next * (1.0 + LANDING_TOLERANCE)) {
                if (abs(left - next) > LANDING_TOLERANCE * next) {
                    next = left;
                }
            } else if (left < 2.0 * next * (1.0 - LANDING_TOLERANCE)) {
                next = 0.5 * left;
            }
        }
    }
    clock.dt = next;
}
