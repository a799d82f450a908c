// The constraint of the integrators' updates for soil (see materials/drucker_prager.rs):
// the Drucker-Prager return mapping of Bui et al. (2008) (tension cap to the apex, then radial
// scaling of the deviatoric stress onto the yield surface), adding the equivalent plastic strain
// it implies, and optionally the density of the grain skeleton under the returned stress,
// rho = rho_0 exp(-(I1 / 3K + 3 sqrt(3) alpha_psi eps_p)).
// Stress is 9 reals per particle, column-major (as nalgebra stores it).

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

fn trace(s: array<real, 9>) -> real {
    return s[0] + s[4] + s[8];
}

// sqrt(J2) = sqrt(s:s / 2) of the deviator of s, given I1.
fn sqrt_j2(s: array<real, 9>, i1: real) -> real {
    var sum: real = 0.0;
    for (var k = 0u; k < 9u; k++) {
        var d = s[k];
        if (k % 4u == 0u) {
            d -= i1 / 3.0;
        }
        sum += d * d;
    }
    return sqrt(0.5 * sum);
}

@compute @workgroup_size(64)
fn return_mapping(@builtin(workgroup_id) wid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>,
                  @builtin(local_invocation_index) lid: u32) {
    let i = linear_index(wid, nwg, lid);
    if (i >= sizes[0] || kind[i] != SOIL) {
        return;
    }
    let m = material[i] * MATERIAL_STRIDE;
    let alpha_phi = materials[m];
    let alpha_psi = materials[m + 1u];
    let k_c = materials[m + 2u];
    let g = materials[m + 3u];
    let bulk = materials[m + 4u];
    let rho0 = materials[m + 5u];
    var s: array<real, 9>;
    for (var k = 0u; k < 9u; k++) {
        s[k] = sigma[9u * i + k];
    }
    var i1 = trace(s);
    // Tension cap: move the stress onto the apex of the cone.
    if (-alpha_phi * i1 + k_c < 0.0) {
        var apex: real = 0.0;
        if (alpha_phi > 0.0) {
            apex = k_c / alpha_phi;
        }
        let shift = (i1 - apex) / 3.0;
        s[0] -= shift;
        s[4] -= shift;
        s[8] -= shift;
        i1 = trace(s);
    }
    let j = sqrt_j2(s, i1);
    let strength = -alpha_phi * i1 + k_c;
    var plastic: real = 0.0;
    if (strength < j) {
        let r = max(strength / j, 0.0);
        for (var k = 0u; k < 9u; k++) {
            var mean: real = 0.0;
            if (k % 4u == 0u) {
                mean = i1 / 3.0;
            }
            s[k] = (s[k] - mean) * r + mean;
        }
        plastic = (1.0 - r) * j / (1.7320508075688772 * g);
    }
    for (var k = 0u; k < 9u; k++) {
        sigma[9u * i + k] = s[k];
    }
    let e = eps_p[i] + plastic;
    eps_p[i] = e;
    if (sizes[1] == 1u) {
        let elastic = trace(s) / (3.0 * bulk);
        let dilatant = 3.0 * 1.7320508075688772 * alpha_psi * e;
        rho[i] = rho0 * exp_real(-(elastic + dilatant));
    }
}
