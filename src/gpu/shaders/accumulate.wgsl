// s <- w k (first stage) or s <- s + w k, over every particle's rates.

@group(0) @binding(0) var<storage, read> sizes: AccumulateSizes;
@group(0) @binding(1) var<storage, read> params: AccumulateParams;
@group(0) @binding(2) var<storage, read> rates: array<real>;
@group(0) @binding(3) var<storage, read_write> sum: array<real>;

@compute @workgroup_size(64)
fn accumulate(@builtin(workgroup_id) wid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>,
              @builtin(local_invocation_index) lid: u32) {
    let k = linear_index(wid, nwg, lid);
    if (k >= sizes.reals) {
        return;
    }
    var c: real = 1.0;
    if (params.first == 1.0) {
        c = 0.0;
    }
    sum[k] = sum[k] * c + rates[k] * params.weight;
}
