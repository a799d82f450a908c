// Dummy-wall values by extrapolation from the material (Adami et al. 2012; see
// boundaries/extrapolation.rs), for fixed walls: each wall particle takes the kernel-weighted
// average of its material neighbours' velocity (mirrored: no-slip 2 v_wall - v, free-slip the
// normal components reversed), stress (plus the body-force term rho g . r) and density, and its
// mass follows its density. Soil only (water walls take the water pressure; not yet on the
// device). DIM and the state layout are set by the host.

const WALL: u32 = 2u;
const SOIL: u32 = 0u;

// n, dims (3), cell count, cell reach, condition (0 no-slip, 1 free-slip)
@group(0) @binding(0) var<storage, read> sizes: array<u32>;
// origin (3), inverse cell size, h, support radius^2, kernel normalisation, gravity (3),
// rest density
@group(0) @binding(1) var<storage, read> params: array<real>;
@group(0) @binding(2) var<storage, read> kind_material: array<u32>;
@group(0) @binding(3) var<storage, read_write> state: array<real>;
@group(0) @binding(4) var<storage, read_write> mass: array<real>;
@group(0) @binding(5) var<storage, read> volume: array<real>;
@group(0) @binding(6) var<storage, read> wall_normal: array<real>;
@group(0) @binding(7) var<storage, read> cell_start: array<u32>;
@group(0) @binding(8) var<storage, read> sorted: array<u32>;

@compute @workgroup_size(64)
fn walls(@builtin(workgroup_id) wid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>,
         @builtin(local_invocation_index) lid: u32) {
    let w = linear_index(wid, nwg, lid);
    if (w >= sizes[0] || (kind_material[w] & 0xffu) != WALL) {
        return;
    }
    let support2 = params[5];
    var xw: array<real, 3>;
    for (var a = 0u; a < DIM; a++) {
        xw[a] = state[w * STATE_STRIDE + X + a];
    }
    let cell = cell_of_point(xw);
    var sum_w: real = 0.0;
    var sum_v: array<real, 3>;
    var sum_sigma: array<real, 9>;
    var sum_rho: real = 0.0;
    var sum_rho_r: array<real, 3>;
    for (var a = 0u; a < 3u; a++) {
        sum_v[a] = 0.0;
        sum_rho_r[a] = 0.0;
    }
    for (var k = 0u; k < 9u; k++) {
        sum_sigma[k] = 0.0;
    }
    for (var row = 0; row < search_rows(); row++) {
        let slots = row_slots(cell, row);
        for (var s = slots.x; s < slots.y; s++) {
            let f = sorted[s];
            if ((kind_material[f] & 0xffu) != SOIL) {
                continue;
            }
            var r_wf: array<real, 3>;
            var r2: real = 0.0;
            for (var a = 0u; a < DIM; a++) {
                r_wf[a] = xw[a] - state[f * STATE_STRIDE + X + a];
                r2 += r_wf[a] * r_wf[a];
            }
            if (!(r2 < support2)) {
                continue;
            }
            let wk = kernel_value(sqrt(r2));
            let o = f * STATE_STRIDE;
            sum_w += wk;
            for (var a = 0u; a < DIM; a++) {
                sum_v[a] += state[o + V + a] * wk;
            }
            for (var k = 0u; k < 9u; k++) {
                sum_sigma[k] += state[o + SIGMA + k] * wk;
            }
            let rho_f = state[o + RHO];
            sum_rho += rho_f * wk;
            for (var a = 0u; a < DIM; a++) {
                sum_rho_r[a] += r_wf[a] * (rho_f * wk);
            }
        }
    }
    let o = w * STATE_STRIDE;
    if (sum_w <= 0.0) {
        for (var a = 0u; a < DIM; a++) {
            state[o + V + a] = 0.0;
        }
        for (var k = 0u; k < 9u; k++) {
            state[o + SIGMA + k] = 0.0;
        }
        state[o + RHO] = params[10];
        mass[w] = params[10] * volume[w];
        return;
    }
    let inv = 1.0 / sum_w;
    var body: real = 0.0;
    for (var a = 0u; a < DIM; a++) {
        body += params[7u + a] * sum_rho_r[a];
    }
    var sign: array<real, 3>;
    for (var a = 0u; a < 3u; a++) {
        sign[a] = 1.0;
        if (sizes[6] == 1u && a < DIM && wall_normal[w * DIM + a] != 0.0) {
            sign[a] = -1.0;
        }
    }
    for (var b = 0u; b < 3u; b++) {
        for (var a = 0u; a < 3u; a++) {
            var value = sum_sigma[3u * b + a];
            if (a == b) {
                value -= body;
            }
            state[o + SIGMA + 3u * b + a] = value * inv * (sign[a] * sign[b]);
        }
    }
    for (var a = 0u; a < DIM; a++) {
        let v_smooth = sum_v[a] * inv;
        if (sizes[6] == 1u) {
            state[o + V + a] = v_smooth * sign[a];
        } else {
            state[o + V + a] = -v_smooth;
        }
    }
    let rho = sum_rho * inv;
    state[o + RHO] = rho;
    mass[w] = rho * volume[w];
}
