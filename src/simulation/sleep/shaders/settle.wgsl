// The last sweep of the sleep pass (simulation/sleep/mod.rs, `update_sleep`, step 3): an awake
// material particle at level 1 or more, a sleeping one at level 2, and any material inside a
// moving body's zone (centre and squared radius per body in `zones`, the radius 0 where there is
// none) is awake and its settling time restarts; any other adds the last step to its settling
// time and sleeps once that reaches `settle_time`.

const SOIL: u32 = 0u;
const WATER: u32 = 1u;

@group(0) @binding(0) var<storage, read> sizes: Count;
@group(0) @binding(1) var<storage, read> params: SleepParams;
@group(0) @binding(2) var<storage, read> kind_material: array<u32>;
@group(0) @binding(3) var<storage, read> clock: Clock;
@group(0) @binding(4) var<storage, read> level: array<u32>;
@group(0) @binding(5) var<storage, read_write> asleep: array<u32>;
@group(0) @binding(6) var<storage, read_write> quiet_for: array<real>;
@group(0) @binding(7) var<storage, read> state: array<real>;
@group(0) @binding(8) var<storage, read> zones: array<real>;

const ZONE_STRIDE: u32 = 4u;

// Whether particle `i` lies inside a moving body's zone.
fn in_a_zone(i: u32) -> bool {
    for (var b = 0u; b < arrayLength(&zones) / ZONE_STRIDE; b++) {
        var r2: real = 0.0;
        for (var a = 0u; a < DIM; a++) {
            let d = state[i * STATE_STRIDE + X + a] - zones[b * ZONE_STRIDE + a];
            r2 += d * d;
        }
        if (r2 < zones[b * ZONE_STRIDE + 3u]) {
            return true;
        }
    }
    return false;
}

@compute @workgroup_size(64)
fn settle(@builtin(workgroup_id) wid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>,
          @builtin(local_invocation_index) lid: u32) {
    let i = linear_index(wid, nwg, lid);
    if (i >= sizes.n) {
        return;
    }
    let k = kind_material[i] & 0xffu;
    let wakes = select(1u, 2u, asleep[i] == 1u);
    if ((k != SOIL && k != WATER) || level[i] >= wakes || in_a_zone(i)) {
        quiet_for[i] = 0.0;
        asleep[i] = 0u;
        return;
    }
    let quiet = quiet_for[i] + clock.last_dt;
    quiet_for[i] = quiet;
    asleep[i] = select(0u, 1u, quiet >= params.settle_time);
}
