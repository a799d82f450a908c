// One spreading of the levels of motion by a kernel support (simulation/sleep/mod.rs,
// `update_sleep`, step 2): a particle takes the highest level of itself and its neighbours
// closer than the support, counting the pairs of which one particle is material (the pairs the
// CPU's neighbour list holds). The neighbours are those of the device cell list
// (search.wgsl).

const SOIL: u32 = 0u;
const WATER: u32 = 1u;
const REMOVED: u32 = 255u;

@group(0) @binding(0) var<storage, read> sizes: SleepGrowSizes;
@group(0) @binding(1) var<storage, read> params: SleepGrowParams;
@group(0) @binding(2) var<storage, read> kind_material: array<u32>;
@group(0) @binding(3) var<storage, read> state: array<real>;
@group(0) @binding(4) var<storage, read> cell_start: array<u32>;
@group(0) @binding(5) var<storage, read> sorted: array<u32>;
@group(0) @binding(6) var<storage, read> level: array<u32>;
@group(0) @binding(7) var<storage, read_write> grown: array<u32>;

@compute @workgroup_size(64)
fn grow(@builtin(workgroup_id) wid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>,
        @builtin(local_invocation_index) lid: u32) {
    let i = linear_index(wid, nwg, lid);
    if (i >= sizes.search.n) {
        return;
    }
    let own = level[i];
    if (own == 2u) {
        grown[i] = 2u;
        return;
    }
    let ki = kind_material[i] & 0xffu;
    if (ki == REMOVED) {
        grown[i] = 0u;
        return;
    }
    let material_i = ki == SOIL || ki == WATER;
    var xi: array<real, 3>;
    for (var a = 0u; a < 3u; a++) {
        xi[a] = 0.0;
    }
    for (var a = 0u; a < DIM; a++) {
        xi[a] = state[i * STATE_STRIDE + X + a];
    }
    let cell = cell_of_point(xi);
    var found = own;
    for (var row = 0; row < search_rows() && found < 2u; row++) {
        let slots = row_slots(cell, row);
        for (var s = slots.x; s < slots.y; s++) {
            let j = sorted[s];
            if (level[j] <= found || j == i) {
                continue;
            }
            let kj = kind_material[j] & 0xffu;
            if (!material_i && kj != SOIL && kj != WATER) {
                continue;
            }
            var r_ij: array<real, 3>;
            if (separation(xi, j, &r_ij) < params.search.support2) {
                found = level[j];
                if (found == 2u) {
                    break;
                }
            }
        }
    }
    grown[i] = found;
}
