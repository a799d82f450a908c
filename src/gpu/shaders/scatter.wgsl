// Scatter of the counting sort and the per-cell ordering of the slots (see grid.wgsl).

@group(0) @binding(0) var<storage, read> sizes: CellCounts;
@group(0) @binding(1) var<storage, read> cell_of: array<u32>;
@group(0) @binding(2) var<storage, read_write> cursor: array<atomic<u32>>;
@group(0) @binding(3) var<storage, read_write> sorted: array<u32>;

@compute @workgroup_size(64)
fn scatter(@builtin(workgroup_id) wid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>,
           @builtin(local_invocation_index) lid: u32) {
    let i = linear_index(wid, nwg, lid);
    if (i >= sizes.n || cell_of[i] == 0xffffffffu) {
        return;
    }
    let slot = atomicAdd(&cursor[cell_of[i]], 1u);
    sorted[slot] = i;
}
