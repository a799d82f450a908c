// The stress gradient of each material particle beside a boundary, for the linear wall
// extrapolation (boundaries/stress_gradient.rs): the gradient of the weighted least-squares
// plane (kernel/shaders/linear_fit.wgsl) through the particle and its neighbours of the same
// kind and material, weights V_j W_ij. Written to `gradients`, GRADIENT_STRIDE reals per
// particle: 3 k + a the derivative of stress component k (column-major) along axis a, then 1
// where the gradient holds and 0 where the particle has no boundary neighbour or the fit has
// no plane. A particle first looks for a wall or body particle within the support, reading
// only its neighbours' kinds until it finds one, so that the particles inside the material
// (most of them) take no fit. DIM and the state layout are set by the host.

const SOIL: u32 = 0u;
const WATER: u32 = 1u;
const GRADIENT_STRIDE: u32 = 28u;

@group(0) @binding(0) var<storage, read> sizes: GradientSizes;
@group(0) @binding(1) var<storage, read> params: GradientParams;
@group(0) @binding(2) var<storage, read> kind_material: array<u32>;
@group(0) @binding(3) var<storage, read> state: array<real>;
@group(0) @binding(4) var<storage, read> mass: array<real>;
@group(0) @binding(5) var<storage, read> cell_start: array<u32>;
@group(0) @binding(6) var<storage, read> sorted: array<u32>;
@group(0) @binding(7) var<storage, read_write> gradients: array<real>;

// Whether a wall or body particle lies within the kernel's support of the point xi.
fn beside_boundary(xi: array<real, 3>) -> bool {
    let cell = cell_of_point(xi);
    for (var row = 0; row < search_rows(); row++) {
        let slots = row_slots(cell, row);
        for (var s = slots.x; s < slots.y; s++) {
            let j = sorted[s];
            let kj = kind_material[j] & 0xffu;
            if (kj == SOIL || kj == WATER) {
                continue;
            }
            var r_ij: array<real, 3>;
            if (separation(xi, j, &r_ij) < params.search.support2) {
                return true;
            }
        }
    }
    return false;
}

@compute @workgroup_size(64)
fn stress_gradient(@builtin(workgroup_id) wid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>,
                   @builtin(local_invocation_index) lid: u32) {
    let i = linear_index(wid, nwg, lid);
    if (i >= sizes.search.n) {
        return;
    }
    let out = i * GRADIENT_STRIDE;
    gradients[out + 27u] = 0.0;
    let kind = kind_material[i] & 0xffu;
    if (kind != SOIL && kind != WATER) {
        return;
    }
    let oi = i * STATE_STRIDE;
    var xi: array<real, 3>;
    for (var a = 0u; a < DIM; a++) {
        xi[a] = state[oi + X + a];
    }
    if (!beside_boundary(xi)) {
        return;
    }
    var q: array<real, 9>;
    for (var k = 0u; k < 9u; k++) {
        q[k] = state[oi + SIGMA + k];
    }
    var fit = fit_start(mass[i] / state[oi + RHO] * params.search.kernel_norm, q);
    let cell = cell_of_point(xi);
    for (var row = 0; row < search_rows(); row++) {
        let slots = row_slots(cell, row);
        for (var s = slots.x; s < slots.y; s++) {
            let j = sorted[s];
            if (j == i) {
                continue;
            }
            var r_ij: array<real, 3>;
            let r2 = separation(xi, j, &r_ij);
            if (!(r2 < params.search.support2)) {
                continue;
            }
            if (kind_material[j] != kind_material[i]) {
                continue;
            }
            let oj = j * STATE_STRIDE;
            for (var k = 0u; k < 9u; k++) {
                q[k] = state[oj + SIGMA + k];
            }
            fit_add(&fit, mass[j] / state[oj + RHO] * kernel_value(sqrt(r2)), r_ij, q);
        }
    }
    var holds = false;
    var plane = fit_plane(&fit, params.smallest_determinant, &holds);
    if (!holds) {
        return;
    }
    for (var k = 0u; k < 9u; k++) {
        let g = fit_gradient(&fit, &plane, k);
        for (var a = 0u; a < 3u; a++) {
            gradients[out + 3u * k + a] = g[a];
        }
    }
    gradients[out + 27u] = 1.0;
}
