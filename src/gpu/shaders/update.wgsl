// The updates of the integrators' stage tables (integrators/), for the material particles, each
// followed by the constraint P: the Drucker-Prager return mapping and the soil density
// (drucker_prager.wgsl) for soil, the equation of state (water.wgsl) for water. dt is the
// device's, in `clock`; the operation is set per pipeline by sizes.operation:
//   0 advance   phi <- base + c dt k, then P
//   1 kick      v <- v + dt k_v
//   2 drift     x, rho, sigma, eps_eq, eps_p <- + dt k, then P
//   3 verlet    the two-step rule of integrators/verlet.rs: x <- x + dt k_x + dt^2/2 k_v,
//               v, sigma <- previous + 2 dt k, rho <- previous + 2 dt (k_rho - k_diffusion),
//               the strains <- + dt k, then P; `base` keeps the state before the update (its
//               density plus 2 dt k_diffusion, the lagged diffusion)
//   4 verlet, Euler step: as 3, with v, rho, sigma <- + dt k
// The material table's rows (MATERIAL_STRIDE, soil_row, water_row) are set by the host.

const SOIL: u32 = 0u;
const WATER: u32 = 1u;

@group(0) @binding(0) var<storage, read> sizes: UpdateSizes;
@group(0) @binding(1) var<storage, read> params: UpdateParams;
@group(0) @binding(2) var<storage, read> clock: Clock;
@group(0) @binding(3) var<storage, read> kind_material: array<u32>;
@group(0) @binding(4) var<storage, read> materials: array<real>;
@group(0) @binding(5) var<storage, read_write> base: array<real>;
@group(0) @binding(6) var<storage, read> rates: array<real>;
@group(0) @binding(7) var<storage, read_write> state: array<real>;
// 1 where a material particle sleeps (simulation/sleep): the update leaves it as it is
@group(0) @binding(8) var<storage, read> asleep: array<u32>;

// P for particle i (record at o) of kind k.
fn constrain(i: u32, o: u32, k: u32) {
    let m = kind_material[i] >> 8u;
    if (k == WATER) {
        let water = water_row(m);
        var rho = state[o + RHO];
        let tension = water.tension == 1.0;
        if (!tension) {
            rho = max(rho, water.density);
            state[o + RHO] = rho;
        }
        var p = tait_pressure(rho, water.density, water.stiffness, water.exponent);
        if (!tension) {
            p = max(p, 0.0);
        }
        for (var c = 0u; c < 9u; c++) {
            state[o + SIGMA + c] = 0.0;
        }
        for (var a = 0u; a < 3u; a++) {
            state[o + SIGMA + 4u * a] = -p;
        }
        return;
    }
    let soil = soil_row(m);
    var s: array<real, 9>;
    for (var c = 0u; c < 9u; c++) {
        s[c] = state[o + SIGMA + c];
    }
    let e = state[o + EPS_P] + return_mapping(&s, soil.alpha_phi, soil.k_c, soil.shear_modulus);
    for (var c = 0u; c < 9u; c++) {
        state[o + SIGMA + c] = s[c];
    }
    state[o + EPS_P] = e;
    if (sizes.density_from_stress == 1u) {
        state[o + RHO] = soil_density(&s, e, soil.alpha_psi, soil.bulk_modulus, soil.density);
    }
}

@compute @workgroup_size(64)
fn update(@builtin(workgroup_id) wid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>,
          @builtin(local_invocation_index) lid: u32) {
    let i = linear_index(wid, nwg, lid);
    if (i >= sizes.n) {
        return;
    }
    let k = kind_material[i] & 0xffu;
    if ((k != SOIL && k != WATER) || asleep[i] != 0u) {
        return;
    }
    let dt = clock.dt;
    let o = i * STATE_STRIDE;
    let r = i * RATE_STRIDE;
    switch sizes.operation {
        case 0u: {
            let a = params.coefficient * dt;
            for (var c = 0u; c < STATE_STRIDE; c++) {
                state[o + c] = base[o + c] + rates[r + c] * a;
            }
        }
        case 1u: {
            for (var a = 0u; a < DIM; a++) {
                state[o + V + a] += rates[r + V + a] * dt;
            }
            return;
        }
        case 2u: {
            for (var c = 0u; c < STATE_STRIDE; c++) {
                if (c < V || c >= V + DIM) {
                    state[o + c] += rates[r + c] * dt;
                }
            }
        }
        default: {
            let half_dt2 = 0.5 * dt * dt;
            for (var a = 0u; a < DIM; a++) {
                state[o + X + a] += rates[r + X + a] * dt + rates[r + V + a] * half_dt2;
            }
            let diffusion = rates[r + RHO_DIFFUSION];
            let euler = sizes.operation == 4u;
            for (var a = 0u; a < DIM; a++) {
                let now = state[o + V + a];
                if (euler) {
                    state[o + V + a] = now + rates[r + V + a] * dt;
                } else {
                    state[o + V + a] = base[o + V + a] + rates[r + V + a] * (2.0 * dt);
                }
                base[o + V + a] = now;
            }
            let rho_now = state[o + RHO];
            if (euler) {
                state[o + RHO] = rho_now + rates[r + RHO] * dt;
            } else {
                state[o + RHO] = base[o + RHO] + (rates[r + RHO] - diffusion) * (2.0 * dt);
            }
            base[o + RHO] = rho_now + diffusion * (2.0 * dt);
            for (var c = 0u; c < 9u; c++) {
                let now = state[o + SIGMA + c];
                if (euler) {
                    state[o + SIGMA + c] = now + rates[r + SIGMA + c] * dt;
                } else {
                    state[o + SIGMA + c] = base[o + SIGMA + c] + rates[r + SIGMA + c] * (2.0 * dt);
                }
                base[o + SIGMA + c] = now;
            }
            state[o + EPS_EQ] += rates[r + EPS_EQ] * dt;
            state[o + EPS_P] += rates[r + EPS_P] * dt;
        }
    }
    constrain(i, o, k);
}
