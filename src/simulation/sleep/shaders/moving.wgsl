// The first sweep of the sleep pass (simulation/sleep/mod.rs, `update_sleep`, step 1): each
// particle's level of motion, 2 (waking) for an awake material particle at |v| >= wake_speed and
// for a particle of a body whose flag the host set (its speed bound, `RigidBody::speed_bound`,
// at least `speed`), 1 (moving) for an awake material particle whose velocity (averaged over
// `average` when that is set, the moving average updated here) is at least `speed`, 0 for the
// rest: walls and removed particles do not move.

const SOIL: u32 = 0u;
const WATER: u32 = 1u;
const RIGID: u32 = 3u;

@group(0) @binding(0) var<storage, read> sizes: Count;
@group(0) @binding(1) var<storage, read> params: SleepParams;
@group(0) @binding(2) var<storage, read> kind_material: array<u32>;
@group(0) @binding(3) var<storage, read> state: array<real>;
@group(0) @binding(4) var<storage, read> body_moves: array<u32>;
@group(0) @binding(5) var<storage, read> asleep: array<u32>;
@group(0) @binding(6) var<storage, read_write> level: array<u32>;
@group(0) @binding(7) var<storage, read> clock: Clock;
@group(0) @binding(8) var<storage, read_write> average_v: array<real>;

@compute @workgroup_size(64)
fn moving(@builtin(workgroup_id) wid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>,
          @builtin(local_invocation_index) lid: u32) {
    let i = linear_index(wid, nwg, lid);
    if (i >= sizes.n) {
        return;
    }
    let k = kind_material[i] & 0xffu;
    var moves = 0u;
    if ((k == SOIL || k == WATER) && asleep[i] == 0u) {
        var v2: real = 0.0;
        var rest2: real = 0.0;
        let weight = clock.last_dt / (params.average + clock.last_dt);
        for (var a = 0u; a < DIM; a++) {
            let v = state[i * STATE_STRIDE + V + a];
            v2 += v * v;
            if (params.average > 0.0) {
                let mean = average_v[i * DIM + a] + (v - average_v[i * DIM + a]) * weight;
                average_v[i * DIM + a] = mean;
                rest2 += mean * mean;
            }
        }
        if (params.average <= 0.0) {
            rest2 = v2;
        }
        moves = select(select(0u, 1u, rest2 >= params.speed2), 2u, v2 >= params.wake_speed2);
    } else if (k == RIGID) {
        moves = 2u * body_moves[kind_material[i] >> 8u];
    }
    level[i] = moves;
}
