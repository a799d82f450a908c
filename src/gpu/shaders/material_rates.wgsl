// What the rate passes of the materials share (soil_rates.wgsl, water_rates.wgsl,
// boundary_rates.wgsl): their bindings and the accessors of the state. DIM and the state layout
// (X, V, RHO, SIGMA, EPS_EQ, EPS_P, STATE_STRIDE, APPROACH, RHO_DIFFUSION, RATE_STRIDE), the
// rows of the material table (MATERIAL_STRIDE, soil_row, water_row, material_wave_speed) and
// the pair terms of equations.wgsl are set by the host.
//
// Output per particle, RATE_STRIDE reals: the rate of each field at the field's offset, the
// largest pair approach rate and the density-diffusion part of the density rate. With
// sizes.kinematics_only (the kinematic half of symplectic Euler) the acceleration and the
// approach rate are left as they are.

const SOIL: u32 = 0u;
const WATER: u32 = 1u;
const RIGID: u32 = 3u;
const REMOVED: u32 = 255u;

@group(0) @binding(0) var<storage, read> sizes: RateSizes;
@group(0) @binding(1) var<storage, read> params: RateParams;
// MATERIAL_STRIDE reals per material: its SoilRow or WaterRow (materials/soil/mod.rs,
// materials/water/mod.rs), read by soil_row(m) and water_row(m)
@group(0) @binding(2) var<storage, read> materials: array<real>;
// kind | material << 8
@group(0) @binding(3) var<storage, read> kind_material: array<u32>;
@group(0) @binding(4) var<storage, read> state: array<real>;
@group(0) @binding(5) var<storage, read> mass: array<real>;
@group(0) @binding(6) var<storage, read> cell_start: array<u32>;
@group(0) @binding(7) var<storage, read> sorted: array<u32>;
@group(0) @binding(8) var<storage, read_write> rates: array<real>;
// 1 where a material particle sleeps (simulation/sleep; bound for the soil and water passes)
@group(0) @binding(9) var<storage, read> asleep: array<u32>;

fn kind(i: u32) -> u32 {
    return kind_material[i] & 0xffu;
}

// The index of particle i's material in the table.
fn material(i: u32) -> u32 {
    return kind_material[i] >> 8u;
}

fn momentum_written() -> bool {
    return sizes.kinematics_only == 0u;
}

// A sleeping material particle (simulation/sleep) has zero rates: those of the variant's terms
// are written as zero, and the pass returns.
fn rests(i: u32) -> bool {
    if (asleep[i] == 0u) {
        return false;
    }
    let o = i * RATE_STRIDE;
    for (var k = 0u; k < RATE_STRIDE; k++) {
        let momentum = (k >= V && k < V + DIM) || k == APPROACH;
        if (!momentum || momentum_written()) {
            rates[o + k] = 0.0;
        }
    }
    return true;
}

fn coord(i: u32, a: u32) -> real {
    return state[i * STATE_STRIDE + X + a];
}

fn vel(i: u32, a: u32) -> real {
    return state[i * STATE_STRIDE + V + a];
}

fn density(i: u32) -> real {
    return state[i * STATE_STRIDE + RHO];
}

// Stress entry (a, b) (column-major).
fn stress(j: u32, a: u32, b: u32) -> real {
    return state[j * STATE_STRIDE + SIGMA + 3u * b + a];
}

// sigma_j / rho_j^2, the scaled stress of the momentum equation (its leading DIM x DIM block).
fn scaled_stress(j: u32) -> array<real, 9> {
    let inv_rho = 1.0 / density(j);
    let inv_rho2 = inv_rho * inv_rho;
    var s: array<real, 9>;
    for (var b = 0u; b < DIM; b++) {
        for (var a = 0u; a < DIM; a++) {
            s[3u * b + a] = stress(j, a, b) * inv_rho2;
        }
    }
    return s;
}

// p / rho^2 with p = -tr(sigma) / 3.
fn pressure_over_rho2(j: u32) -> real {
    let inv_rho = 1.0 / density(j);
    return -(stress(j, 0u, 0u) + stress(j, 1u, 1u) + stress(j, 2u, 2u)) / 3.0 * (inv_rho * inv_rho);
}
