// The integrators' update phi <- base + c dt k for the material particles, then the soil
// constraint (drucker_prager.wgsl). dt is the device's, in `clock`; c is the stage's.

const MATERIAL_STRIDE: u32 = 8u;
const SOIL: u32 = 0u;

// n, 1 if the soil density follows the stress
@group(0) @binding(0) var<storage, read> sizes: array<u32>;
// c
@group(0) @binding(1) var<storage, read> coefficient: array<real>;
// dt, time
@group(0) @binding(2) var<storage, read> clock: array<real>;
@group(0) @binding(3) var<storage, read> kind_material: array<u32>;
@group(0) @binding(4) var<storage, read> materials: array<real>;
@group(0) @binding(5) var<storage, read> base: array<real>;
@group(0) @binding(6) var<storage, read> rates: array<real>;
@group(0) @binding(7) var<storage, read_write> state: array<real>;

@compute @workgroup_size(64)
fn advance(@builtin(workgroup_id) wid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>,
           @builtin(local_invocation_index) lid: u32) {
    let i = linear_index(wid, nwg, lid);
    if (i >= sizes[0] || (kind_material[i] & 0xffu) != SOIL) {
        return;
    }
    let a = coefficient[0] * clock[0];
    let o = i * STATE_STRIDE;
    let r = i * RATE_STRIDE;
    for (var k = 0u; k < STATE_STRIDE; k++) {
        state[o + k] = base[o + k] + rates[r + k] * a;
    }
    let m = (kind_material[i] >> 8u) * MATERIAL_STRIDE;
    var s: array<real, 9>;
    for (var k = 0u; k < 9u; k++) {
        s[k] = state[o + SIGMA + k];
    }
    let e = state[o + EPS_P] + return_mapping(&s, materials[m], materials[m + 2u], materials[m + 3u]);
    for (var k = 0u; k < 9u; k++) {
        state[o + SIGMA + k] = s[k];
    }
    state[o + EPS_P] = e;
    if (sizes[1] == 1u) {
        state[o + RHO] = soil_density(&s, e, materials[m + 1u], materials[m + 4u], materials[m + 5u]);
    }
}
