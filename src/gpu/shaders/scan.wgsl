// Exclusive prefix sum of a u32 array in blocks of SCAN_BLOCK (one workgroup each): `scan_blocks`
// scans each block in workgroup memory (Hillis-Steele) and writes the block's total to `totals`;
// the host scans `totals` the same way, recursively, and `add_offsets` adds to every element the
// scanned total of the blocks before its own.

const SCAN_BLOCK: u32 = 256u;

// n: the length of `data`
@group(0) @binding(0) var<storage, read> sizes: Count;
@group(0) @binding(1) var<storage, read_write> data: array<u32>;
@group(0) @binding(2) var<storage, read_write> totals: array<u32>;

var<workgroup> buffer: array<u32, SCAN_BLOCK>;

fn block_index(wid: vec3<u32>, nwg: vec3<u32>) -> u32 {
    return wid.y * nwg.x + wid.x;
}

@compute @workgroup_size(256)
fn scan_blocks(@builtin(workgroup_id) wid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>,
               @builtin(local_invocation_index) lid: u32) {
    let block = block_index(wid, nwg);
    let i = block * SCAN_BLOCK + lid;
    var own = 0u;
    if (i < sizes.n) {
        own = data[i];
    }
    buffer[lid] = own;
    workgroupBarrier();
    for (var offset = 1u; offset < SCAN_BLOCK; offset *= 2u) {
        var add = 0u;
        if (lid >= offset) {
            add = buffer[lid - offset];
        }
        workgroupBarrier();
        buffer[lid] += add;
        workgroupBarrier();
    }
    if (i < sizes.n) {
        data[i] = buffer[lid] - own;
    }
    if (lid == SCAN_BLOCK - 1u && block * SCAN_BLOCK < sizes.n) {
        totals[block] = buffer[lid];
    }
}

@compute @workgroup_size(256)
fn add_offsets(@builtin(workgroup_id) wid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>,
               @builtin(local_invocation_index) lid: u32) {
    let block = block_index(wid, nwg);
    let i = block * SCAN_BLOCK + lid;
    if (i < sizes.n) {
        data[i] += totals[block];
    }
}
