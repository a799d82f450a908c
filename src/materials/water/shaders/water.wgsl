// The Tait equation of state of weakly compressible water (materials/water/mod.rs), from a material
// entry of the table: rho_0, B = rho_0 c_0^2 / gamma, gamma, 1 if tension is allowed.

// p(rho) = B ((rho / rho_0)^gamma - 1), by multiplication for gamma = 7 (as on the CPU).
fn tait_pressure(rho: real, rho0: real, stiffness: real, gamma: real) -> real {
    let ratio = rho / rho0;
    var power: real;
    if (gamma == 7.0) {
        let r2 = ratio * ratio;
        power = r2 * r2 * r2 * ratio;
    } else {
        power = pow_real(ratio, gamma);
    }
    return stiffness * (power - 1.0);
}

// The density at pressure p, pressures below -B clamped to a density of 1e-3 rho_0.
fn tait_density(p: real, rho0: real, stiffness: real, gamma: real) -> real {
    let ratio = max(p / stiffness + 1.0, pow_real(1e-3, gamma));
    return rho0 * pow_real(ratio, 1.0 / gamma);
}
