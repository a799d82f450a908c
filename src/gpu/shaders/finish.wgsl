// The clock at the end of a step, on the device so that no step waits for the host: the time
// advances by the step's dt (compensated summation, so that f32 keeps the time to its
// resolution), and the next dt is the adaptive one of integrators/time_step.rs from the maxima
// in `partials` (signals.wgsl): min(cfl h / (c + mu_max), 0.25 sqrt(h / a_max), 0.125 h^2 / nu),
// or the fixed one; with a target time set, the step that would pass it is shortened to land on
// it (integrators/time_step.rs, `landing_step`, with the precision's LANDING_TOLERANCE). One workgroup.

// partial count, 1 if the step is fixed
@group(0) @binding(0) var<storage, read> sizes: array<u32>;
// cfl, h, wave speed, largest kinematic viscosity (0 if none), fixed step
@group(0) @binding(1) var<storage, read> params: array<real>;
@group(0) @binding(2) var<storage, read> partials: array<real>;
// dt, time, compensation of the time sum, largest acceleration, largest approach rate, target
// time, 1 if the steps land on it
@group(0) @binding(3) var<storage, read_write> clock: array<real>;


@compute @workgroup_size(64)
fn finish(@builtin(local_invocation_index) lid: u32) {
    var a2: real = 0.0;
    var mu: real = 0.0;
    for (var g = lid; g < sizes[0]; g += 64u) {
        a2 = max(a2, partials[2u * g]);
        mu = max(mu, partials[2u * g + 1u]);
    }
    acceleration[lid] = a2;
    approach[lid] = mu;
    reduce_maxima(lid);
    if (lid != 0u) {
        return;
    }
    let dt = clock[0];
    let y = dt - clock[2];
    let t = clock[1] + y;
    clock[2] = (t - clock[1]) - y;
    clock[1] = t;
    let acc = sqrt(acceleration[0]);
    clock[3] = acc;
    clock[4] = approach[0];
    let h = params[1];
    var next = params[4];
    if (sizes[1] == 0u) {
        next = params[0] * h / (params[2] + approach[0]);
        if (acc > 0.0) {
            next = min(next, 0.25 * sqrt(h / acc));
        }
        if (params[3] > 0.0) {
            next = min(next, 0.125 * h * h / params[3]);
        }
    }
    if (clock[6] == 1.0) {
        let left = clock[5] - t;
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
    clock[0] = next;
}
