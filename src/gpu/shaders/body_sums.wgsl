// The force of the material on each rigid body and its moment about the body's centre
// (rigid/body.rs, `RigidBody::resultant`): F = sum_b m_b a_b, M = sum_b (x_b - c) x m_b a_b over
// the body's particles, with a_b from the rates the integrator hands the bodies. One workgroup
// per body: each invocation sums a stride of the body's particles, then a tree reduction.

const BODY_STRIDE: u32 = 21u;

// the body count
@group(0) @binding(0) var<storage, read> sizes: Count;
// per body, the first slot of its particles in `members`; one more entry closes the last body
@group(0) @binding(1) var<storage, read> ranges: array<u32>;
@group(0) @binding(2) var<storage, read> members: array<u32>;
// per body: centre (3), rotation (9), velocity (3), angular velocity (3), acceleration (3)
@group(0) @binding(3) var<storage, read> bodies: array<real>;
@group(0) @binding(4) var<storage, read> state: array<real>;
@group(0) @binding(5) var<storage, read> mass: array<real>;
@group(0) @binding(6) var<storage, read> rates: array<real>;
// per body: force (3), moment (3)
@group(0) @binding(7) var<storage, read_write> sums: array<real>;

var<workgroup> partial: array<array<real, 6>, 64>;

@compute @workgroup_size(64)
fn body_sums(@builtin(workgroup_id) wid: vec3<u32>, @builtin(local_invocation_index) lid: u32) {
    let body = wid.x;
    if (body >= sizes.n) {
        return;
    }
    var total: array<real, 6>;
    for (var k = 0u; k < 6u; k++) {
        total[k] = 0.0;
    }
    for (var s = ranges[body] + lid; s < ranges[body + 1u]; s += 64u) {
        let i = members[s];
        var r: array<real, 3>;
        var f: array<real, 3>;
        for (var a = 0u; a < 3u; a++) {
            r[a] = 0.0;
            f[a] = 0.0;
        }
        for (var a = 0u; a < DIM; a++) {
            r[a] = state[i * STATE_STRIDE + X + a] - bodies[body * BODY_STRIDE + a];
            f[a] = rates[i * RATE_STRIDE + V + a] * mass[i];
            total[a] += f[a];
        }
        total[3] += r[1] * f[2] - r[2] * f[1];
        total[4] += r[2] * f[0] - r[0] * f[2];
        total[5] += r[0] * f[1] - r[1] * f[0];
    }
    partial[lid] = total;
    workgroupBarrier();
    for (var half = 32u; half > 0u; half >>= 1u) {
        if (lid < half) {
            for (var k = 0u; k < 6u; k++) {
                partial[lid][k] += partial[lid + half][k];
            }
        }
        workgroupBarrier();
    }
    if (lid == 0u) {
        for (var k = 0u; k < 6u; k++) {
            sums[6u * body + k] = partial[0][k];
        }
    }
}
