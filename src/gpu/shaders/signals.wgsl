// End of a step, per particle (see simulation/passes.rs): the wall backstop (a material particle
// beyond a walled face of the domain is put back onto it without its outward velocity), the
// removal of one beyond a face without a wall (its kind becomes REMOVED: every pass skips it,
// and it stays where it is, inside the grid's margin; counted in flags[FLAG_REMOVED]), the check
// that every material particle is finite with a positive density (the lowest index of one that is
// not), and the largest acceleration^2 and pair approach rate of the step's rates, reduced per
// workgroup into `partials` for `finish` (finish.wgsl). DIM, the state layout and the names of
// the flags' slots (FLAG_*, gpu/params.rs) are set by the host.

const SOIL: u32 = 0u;
const WATER: u32 = 1u;
const REMOVED: u32 = 255u;

@group(0) @binding(0) var<storage, read> sizes: SignalSizes;
@group(0) @binding(1) var<storage, read> params: SignalParams;
@group(0) @binding(2) var<storage, read_write> kind_material: array<u32>;
@group(0) @binding(3) var<storage, read_write> state: array<real>;
@group(0) @binding(4) var<storage, read> rates: array<real>;
// [FLAG_NON_PHYSICAL]: lowest index of a particle in a non-physical state (0xffffffff if none),
// [FLAG_WALL_COLLISIONS]: wall collisions, [FLAG_NON_POSITIVE_DENSITY]: lowest index of a
// particle whose density is not positive, [FLAG_REMOVED]: particles removed
@group(0) @binding(5) var<storage, read_write> flags: array<atomic<u32>>;
@group(0) @binding(6) var<storage, read_write> partials: array<real>;


fn finite(v: real) -> bool {
    return abs(v) <= params.largest;
}

@compute @workgroup_size(64)
fn signals(@builtin(workgroup_id) wid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>,
           @builtin(local_invocation_index) lid: u32) {
    let i = linear_index(wid, nwg, lid);
    var a2: real = 0.0;
    var mu: real = 0.0;
    if (i < sizes.n) {
        let k = kind_material[i] & 0xffu;
        if (k == SOIL || k == WATER) {
            let o = i * STATE_STRIDE;
            var hit = false;
            for (var a = 0u; a < DIM; a++) {
                if ((sizes.walled_faces & (1u << (2u * a))) != 0u && state[o + X + a] < params.lower[a]) {
                    state[o + X + a] = params.lower[a];
                    state[o + V + a] = max(state[o + V + a], 0.0);
                    hit = true;
                }
                if ((sizes.walled_faces & (1u << (2u * a + 1u))) != 0u
                    && state[o + X + a] > params.upper[a]) {
                    state[o + X + a] = params.upper[a];
                    state[o + V + a] = min(state[o + V + a], 0.0);
                    hit = true;
                }
            }
            if (hit) {
                atomicAdd(&flags[FLAG_WALL_COLLISIONS], 1u);
            }
            var beyond = false;
            for (var a = 0u; a < DIM; a++) {
                let x = state[o + X + a];
                beyond = beyond || ((sizes.walled_faces & (1u << (2u * a))) == 0u && x < params.lower[a]);
                beyond = beyond
                    || ((sizes.walled_faces & (1u << (2u * a + 1u))) == 0u && x > params.upper[a]);
            }
            if (beyond) {
                kind_material[i] = (kind_material[i] & 0xffffff00u) | REMOVED;
                atomicAdd(&flags[FLAG_REMOVED], 1u);
            }
            var ok = finite(state[o + RHO]);
            for (var a = 0u; a < DIM; a++) {
                ok = ok && finite(state[o + X + a]) && finite(state[o + V + a]);
            }
            for (var c = 0u; c < 9u; c++) {
                ok = ok && finite(state[o + SIGMA + c]);
            }
            if (!ok) {
                atomicMin(&flags[FLAG_NON_PHYSICAL], i);
            } else if (!(state[o + RHO] > 0.0)) {
                atomicMin(&flags[FLAG_NON_POSITIVE_DENSITY], i);
            }
            let r = i * RATE_STRIDE;
            for (var a = 0u; a < DIM; a++) {
                a2 += rates[r + V + a] * rates[r + V + a];
            }
            mu = rates[r + APPROACH];
        }
    }
    acceleration[lid] = a2;
    approach[lid] = mu;
    reduce_maxima(lid);
    if (lid == 0u) {
        let g = wid.y * nwg.x + wid.x;
        partials[2u * g] = acceleration[0];
        partials[2u * g + 1u] = approach[0];
    }
}
