// Copies the filtered soil stress and density (regularise.wgsl) into the state.

const SOIL: u32 = 0u;

@group(0) @binding(0) var<storage, read> sizes: Count;
@group(0) @binding(1) var<storage, read> kind_material: array<u32>;
@group(0) @binding(2) var<storage, read> filtered: array<real>;
@group(0) @binding(3) var<storage, read_write> state: array<real>;

@compute @workgroup_size(64)
fn apply(@builtin(workgroup_id) wid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>,
         @builtin(local_invocation_index) lid: u32) {
    let i = linear_index(wid, nwg, lid);
    if (i >= sizes.n || (kind_material[i] & 0xffu) != SOIL) {
        return;
    }
    for (var k = 0u; k < 9u; k++) {
        state[i * STATE_STRIDE + SIGMA + k] = filtered[10u * i + k];
    }
    state[i * STATE_STRIDE + RHO] = filtered[10u * i + 9u];
}
