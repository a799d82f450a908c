// Places every rigid-body particle at its body's pose and gives it the body's rigid velocity
// (rigid/body.rs, `RigidBody::place`): x = c + R q, v = V + omega x (x - c), q its rest offset
// from the body's rest centre of mass.

const RIGID: u32 = 3u;
const BODY_STRIDE: u32 = 21u;

@group(0) @binding(0) var<storage, read> sizes: Count;
@group(0) @binding(1) var<storage, read> kind_material: array<u32>;
// per particle, 3 reals
@group(0) @binding(2) var<storage, read> rest: array<real>;
// per body: centre (3), rotation (9, row-major), velocity (3), angular velocity (3), acceleration (3)
@group(0) @binding(3) var<storage, read> bodies: array<real>;
@group(0) @binding(4) var<storage, read_write> state: array<real>;

@compute @workgroup_size(64)
fn place(@builtin(workgroup_id) wid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>,
         @builtin(local_invocation_index) lid: u32) {
    let i = linear_index(wid, nwg, lid);
    if (i >= sizes.n || (kind_material[i] & 0xffu) != RIGID) {
        return;
    }
    let b = (kind_material[i] >> 8u) * BODY_STRIDE;
    var r: array<real, 3>;
    for (var a = 0u; a < 3u; a++) {
        r[a] = 0.0;
        for (var k = 0u; k < 3u; k++) {
            r[a] += bodies[b + 3u + 3u * a + k] * rest[3u * i + k];
        }
    }
    if (DIM == 2u) {
        r[2] = 0.0;
    }
    let w = array<real, 3>(bodies[b + 15u], bodies[b + 16u], bodies[b + 17u]);
    let spin = array<real, 3>(w[1] * r[2] - w[2] * r[1], w[2] * r[0] - w[0] * r[2],
                              w[0] * r[1] - w[1] * r[0]);
    let o = i * STATE_STRIDE;
    for (var a = 0u; a < DIM; a++) {
        state[o + X + a] = bodies[b + a] + r[a];
        state[o + V + a] = bodies[b + 12u + a] + spin[a];
    }
}
