// The pair terms of the discrete equations (dynamics/equations.rs), one function per Rust
// function, of the same name (a method as type_method), its arguments in the same order and its
// arithmetic the same operations in the same order, so that the device computes what the host
// does to the rounding. Each is the contribution of neighbour j to particle i: `grad_w` is
// grad_i W_ij, `r_ij = x_i - x_j`, `v_ij = v_i - v_j`. Vectors are array<real, 3> and tensors
// array<real, 9> (column-major: entry (a, b) at 3b + a), of which the leading DIM components
// (DIM x DIM block) are read and written; the others of a result are zero. DIM is set by the
// host.

// The leading DIM x DIM block of t times v (math.rs, `block_mul`).
fn block_mul(t: array<real, 9>, v: array<real, 3>) -> array<real, 3> {
    var out: array<real, 3>;
    for (var a = 0u; a < DIM; a++) {
        var s: real = 0.0;
        for (var b = 0u; b < DIM; b++) {
            s += t[3u * b + a] * v[b];
        }
        out[a] = s;
    }
    return out;
}

// u . v over DIM components, summed from zero (nalgebra's `dot` of a `Vector<D>`).
fn dot_dim(u: array<real, 3>, v: array<real, 3>) -> real {
    var s: real = 0.0;
    for (var a = 0u; a < DIM; a++) {
        s += u[a] * v[a];
    }
    return s;
}

// Velocity gradient, paper eq. (4): (grad v)_i += V_j (v_j - v_i) (x) grad_i W_ij, the
// contribution -(v_ij (x) grad_w) V_j.
fn velocity_gradient(vol_j: real, v_ij: array<real, 3>, grad_w: array<real, 3>) -> array<real, 9> {
    var l: array<real, 9>;
    for (var b = 0u; b < DIM; b++) {
        for (var a = 0u; a < DIM; a++) {
            l[3u * b + a] = -(v_ij[a] * grad_w[b]) * vol_j;
        }
    }
    return l;
}

// Continuity, paper eq. (5): d rho_i/dt = -rho_i tr(grad v)_i with the velocity gradient of
// eq. (4).
fn continuity(rho_i: real, grad_v: array<real, 9>) -> real {
    var trace: real = 0.0;
    for (var a = 0u; a < DIM; a++) {
        trace += grad_v[4u * a];
    }
    return -rho_i * trace;
}

// Momentum, paper eq. (6) with Monaghan's viscosity Pi_ij:
// dv_i/dt = sum_j m_j (sigma_i/rho_i^2 + sigma_j/rho_j^2 - Pi_ij I) . grad_i W_ij, the sigma_i
// part factored out of the sum: the pair loop accumulates the sums (momentum_sums_add) and
// momentum_sums_acceleration closes them.
struct MomentumSums {
    // sum_j m_j grad_i W_ij.
    mass_gradient: array<real, 3>,
    // sum_j m_j (sigma_j/rho_j^2 - Pi_ij I) . grad_i W_ij.
    neighbour_terms: array<real, 3>,
}

// Empty sums (`MomentumSums::zero`).
fn momentum_sums_zero() -> MomentumSums {
    var sums: MomentumSums;
    for (var a = 0u; a < 3u; a++) {
        sums.mass_gradient[a] = 0.0;
        sums.neighbour_terms[a] = 0.0;
    }
    return sums;
}

// Adds neighbour j with scaled stress sigma_j/rho_j^2 (`MomentumSums::add`).
fn momentum_sums_add(sums: ptr<function, MomentumSums>, m_j: real,
                     scaled_stress_j: array<real, 9>, pi_ij: real, grad_w: array<real, 3>) {
    var mg: array<real, 3>;
    for (var a = 0u; a < DIM; a++) {
        mg[a] = grad_w[a] * m_j;
        (*sums).mass_gradient[a] += mg[a];
    }
    let stress_term = block_mul(scaled_stress_j, mg);
    for (var a = 0u; a < DIM; a++) {
        (*sums).neighbour_terms[a] += stress_term[a] - mg[a] * pi_ij;
    }
}

// The acceleration dv_i/dt of eq. (6) (without body forces) for scaled stress sigma_i/rho_i^2
// (`MomentumSums::acceleration`).
fn momentum_sums_acceleration(sums: MomentumSums, scaled_stress_i: array<real, 9>) -> array<real, 3> {
    var acc = block_mul(scaled_stress_i, sums.mass_gradient);
    for (var a = 0u; a < DIM; a++) {
        acc[a] = acc[a] + sums.neighbour_terms[a];
    }
    return acc;
}

// 1 / (r_ij^2 + 0.01 h^2): the inverse square distance, kept finite for coincident particles,
// that the approach rate and the laminar viscosity share.
fn regularised_inverse_square(r2: real, h: real) -> real {
    return 1.0 / (r2 + 0.01 * h * h);
}

// The pair's rate of approach mu_ij = h v_ij . r_ij / (r_ij^2 + 0.01 h^2) (negative while the
// pair closes); inv_r2 is regularised_inverse_square.
fn approach_rate(v_ij: array<real, 3>, r_ij: array<real, 3>, h: real, inv_r2: real) -> real {
    return h * dot_dim(v_ij, r_ij) * inv_r2;
}

// Monaghan's artificial viscosity (Monaghan 1992): linear and quadratic coefficients.
struct ArtificialViscosity {
    alpha: real,
    beta: real,
}

// Pi_ij = (-alpha c mu_ij + beta mu_ij^2) / rho_ij with mu_ij the approach rate when negative,
// else 0, for sound speed c and inv_rho_ij = 1/rho_ij (`ArtificialViscosity::pi`).
fn artificial_viscosity_pi(av: ArtificialViscosity, approach: real, c: real, inv_rho_ij: real) -> real {
    let mu = min(approach, 0.0);
    return (-av.alpha * c * mu + av.beta * mu * mu) * inv_rho_ij;
}

// XSPH position correction (Monaghan 1989): dx_i/dt = v_i + eps sum_j (m_j / rho_ij) (v_j - v_i) W_ij,
// the contribution of one neighbour given inv_rho_ij = 1/rho_ij.
fn xsph(epsilon: real, m_j: real, inv_rho_ij: real, v_ij: array<real, 3>, w: real) -> array<real, 3> {
    let weight = epsilon * m_j * inv_rho_ij * w;
    var out: array<real, 3>;
    for (var a = 0u; a < DIM; a++) {
        out[a] = -v_ij[a] * weight;
    }
    return out;
}

// Linear viscous damping (Nguyen et al. 2017): a_i += -mu v_i.
fn viscous_damping(mu: real, v_i: array<real, 3>) -> array<real, 3> {
    var out: array<real, 3>;
    for (var a = 0u; a < DIM; a++) {
        out[a] = -v_i[a] * mu;
    }
    return out;
}

// Pressure part of the momentum equation for water (paper eq. 6 with sigma = -p I): the
// contribution -m_j (p_j/rho_j^2 + Pi_ij) grad_i W_ij of neighbour j, given mg = m_j grad_i W_ij.
fn pressure_momentum(pressure_over_rho2_j: real, pi_ij: real, mg: array<real, 3>) -> array<real, 3> {
    var out: array<real, 3>;
    for (var a = 0u; a < DIM; a++) {
        out[a] = -mg[a] * (pressure_over_rho2_j + pi_ij);
    }
    return out;
}

// Density diffusion of delta-SPH (Molteni & Colagrossi 2009), the summand
// V_j (rho_i - rho_j - rho^H_ij) F_ij of 2 delta h c_0 sum_j ..., with grad_i W_ij = r_ij F_ij and
// `hydrostatic` the hydrostatic density difference rho^H_ij = rho_0 g . r_ij / c_0^2 (Fourtakas
// et al. 2019; 0 without the correction).
fn density_diffusion(vol_j: real, rho_i: real, rho_j: real, hydrostatic: real, f_ij: real) -> real {
    return vol_j * (rho_i - rho_j - hydrostatic) * f_ij;
}

// Laminar viscosity of Morris et al. (1997), nu lap(v) as
// nu sum_j m_j (1/rho_i + 1/rho_j) v_ij F_ij r^2 / (r^2 + 0.01 h^2) with m_j / rho_j = V_j and
// inv_r2 the regularised_inverse_square: the summand without nu.
fn laminar_viscosity(m_j: real, inv_rho_i: real, vol_j: real, v_ij: array<real, 3>, f_ij: real,
                     r2: real, inv_r2: real) -> array<real, 3> {
    let factor = (m_j * inv_rho_i + vol_j) * f_ij * r2 * inv_r2;
    var out: array<real, 3>;
    for (var a = 0u; a < DIM; a++) {
        out[a] = v_ij[a] * factor;
    }
    return out;
}
