// The constraint of the integrators' updates for soil, alone (drucker_prager.wgsl): return
// mapping, plastic strain and, optionally, the density from the returned stress.

// per material, MATERIAL_STRIDE reals: alpha_phi, alpha_psi, k_c, G, K, rho_0, 0, 0
const MATERIAL_STRIDE: u32 = 8u;
const SOIL: u32 = 0u;

// [0]: particle count, [1]: 1 if the soil density follows the stress
@group(0) @binding(0) var<storage, read> sizes: array<u32>;
@group(0) @binding(1) var<storage, read> kind: array<u32>;
@group(0) @binding(2) var<storage, read> material: array<u32>;
@group(0) @binding(3) var<storage, read> materials: array<real>;
@group(0) @binding(4) var<storage, read_write> sigma: array<real>;
@group(0) @binding(5) var<storage, read_write> eps_p: array<real>;
@group(0) @binding(6) var<storage, read_write> rho: array<real>;

@compute @workgroup_size(64)
fn return_mapping_pass(@builtin(workgroup_id) wid: vec3<u32>,
                       @builtin(num_workgroups) nwg: vec3<u32>,
                       @builtin(local_invocation_index) lid: u32) {
    let i = linear_index(wid, nwg, lid);
    if (i >= sizes[0] || kind[i] != SOIL) {
        return;
    }
    let m = material[i] * MATERIAL_STRIDE;
    var s: array<real, 9>;
    for (var k = 0u; k < 9u; k++) {
        s[k] = sigma[9u * i + k];
    }
    let e = eps_p[i] + return_mapping(&s, materials[m], materials[m + 2u], materials[m + 3u]);
    for (var k = 0u; k < 9u; k++) {
        sigma[9u * i + k] = s[k];
    }
    eps_p[i] = e;
    if (sizes[1] == 1u) {
        rho[i] = soil_density(&s, e, materials[m + 1u], materials[m + 4u], materials[m + 5u]);
    }
}
