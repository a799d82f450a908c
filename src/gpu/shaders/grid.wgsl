// The cell list by counting sort (tiSPHi paper, section 2.2), in four passes:
// `cells` (cell of each particle, atomic count per cell), the exclusive prefix sum of the counts
// (scan.wgsl), `scatter` (each particle takes the next slot of its cell), and `sort_cells`
// (the slots of each cell ordered by particle index, which makes the result that of a stable
// counting sort, as on the CPU). Cells are numbered with x fastest. DIM is set by the host, and
// where the positions lie: particle i's at X_OFFSET + i * X_STRIDE, and the name of the outside
// flag's slot (OUTSIDE_LOWEST, gpu/params.rs).

@group(0) @binding(0) var<storage, read> x: array<real>;
@group(0) @binding(1) var<storage, read> geometry: GridParams;
@group(0) @binding(2) var<storage, read> sizes: GridSizes;
@group(0) @binding(3) var<storage, read_write> cell_of: array<u32>;
@group(0) @binding(4) var<storage, read_write> counts: array<atomic<u32>>;
// [OUTSIDE_LOWEST]: lowest index of a particle outside the grid (0xffffffff if none)
@group(0) @binding(5) var<storage, read_write> outside: array<atomic<u32>>;

@compute @workgroup_size(64)
fn cells(@builtin(workgroup_id) wid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>,
         @builtin(local_invocation_index) lid: u32) {
    let i = linear_index(wid, nwg, lid);
    if (i >= sizes.n) {
        return;
    }
    var c = 0u;
    var stride = 1u;
    for (var a = 0u; a < DIM; a++) {
        let f = (x[i * X_STRIDE + X_OFFSET + a] - geometry.origin[a]) * geometry.inverse_cell;
        // Also rejects NaN.
        if (!(f >= 0.0 && f < real(sizes.dims[a]))) {
            atomicMin(&outside[OUTSIDE_LOWEST], i);
            cell_of[i] = 0xffffffffu;
            return;
        }
        c += u32(f) * stride;
        stride *= sizes.dims[a];
    }
    cell_of[i] = c;
    atomicAdd(&counts[c], 1u);
}
