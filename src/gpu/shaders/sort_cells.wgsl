// Orders the particle indices of each cell (a handful per cell): insertion sort, one cell per
// invocation.

@group(0) @binding(0) var<storage, read> sizes: CellCounts;
@group(0) @binding(1) var<storage, read> cell_start: array<u32>;
@group(0) @binding(2) var<storage, read_write> sorted: array<u32>;

@compute @workgroup_size(64)
fn sort_cells(@builtin(workgroup_id) wid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>,
              @builtin(local_invocation_index) lid: u32) {
    let c = linear_index(wid, nwg, lid);
    if (c >= sizes.cells) {
        return;
    }
    let start = cell_start[c];
    let end = cell_start[c + 1u];
    for (var k = start + 1u; k < end; k++) {
        let v = sorted[k];
        var j = k;
        while (j > start && sorted[j - 1u] > v) {
            sorted[j] = sorted[j - 1u];
            j -= 1u;
        }
        sorted[j] = v;
    }
}
