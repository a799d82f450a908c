// The largest acceleration^2 and approach rate over a workgroup of 64 (signals.wgsl,
// finish.wgsl): each invocation writes its own into `acceleration[lid]`, `approach[lid]`, then
// after `reduce_maxima` entry 0 holds the maxima.

var<workgroup> acceleration: array<real, 64>;
var<workgroup> approach: array<real, 64>;

fn reduce_maxima(lid: u32) {
    workgroupBarrier();
    for (var half = 32u; half > 0u; half /= 2u) {
        if (lid < half) {
            acceleration[lid] = max(acceleration[lid], acceleration[lid + half]);
            approach[lid] = max(approach[lid], approach[lid + half]);
        }
        workgroupBarrier();
    }
}
