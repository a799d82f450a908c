// The right-hand side of the soil (see dynamics/solid.rs, materials/soil/mod.rs and
// dynamics/equations.rs): one invocation per particle sums over its neighbours, found in the
// cells of the counting-sort grid, the velocity gradient, the momentum terms with Monaghan's
// artificial viscosity, the XSPH correction and the largest pair approach rate; the
// Drucker-Prager model of Bui et al. (2008) then turns the strain rate and spin into the stress
// rate. The bindings and accessors are those of material_rates.wgsl, the pair terms those of
// equations.wgsl.

const SQRT3: real = 1.7320508075688772;

@compute @workgroup_size(64)
fn soil_rates(@builtin(workgroup_id) wid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>,
              @builtin(local_invocation_index) lid: u32) {
    let i = linear_index(wid, nwg, lid);
    if (i >= sizes.search.n || (kind_material[i] & 0xffu) != SOIL || rests(i)) {
        return;
    }
    let soil = soil_row(material(i));
    let c = soil.wave_speed;
    let av = ArtificialViscosity(params.alpha, params.beta);
    let h = params.search.h;
    let support2 = params.search.support2;
    let rho_i = density(i);
    var xi: array<real, 3>;
    var vi: array<real, 3>;
    for (var a = 0u; a < DIM; a++) {
        xi[a] = coord(i, a);
        vi[a] = vel(i, a);
    }
    let cell = cell_of_point(xi);
    var grad_v: array<real, 9>;
    var momentum = momentum_sums_zero();
    var xsph_sum: array<real, 3>;
    var max_approach: real = 0.0;
    for (var k = 0u; k < 9u; k++) {
        grad_v[k] = 0.0;
    }
    for (var a = 0u; a < 3u; a++) {
        xsph_sum[a] = 0.0;
    }
    for (var row = 0; row < search_rows(); row++) {
        let slots = row_slots(cell, row);
        for (var s = slots.x; s < slots.y; s++) {
            let j = sorted[s];
            var r_ij: array<real, 3>;
            let r2 = separation(xi, j, &r_ij);
            if (j == i || !(r2 < support2) || (kind_material[j] & 0xffu) == REMOVED) {
                continue;
            }
            let r = sqrt(r2);
            let wf = kernel_value_and_factor(r);
            let rho_j = density(j);
            let m_j = mass[j];
            let vol_j = m_j * (1.0 / rho_j);
            let inv_rho_ij = 2.0 / (rho_i + rho_j);
            var grad_w: array<real, 3>;
            var v_ij: array<real, 3>;
            for (var a = 0u; a < DIM; a++) {
                grad_w[a] = r_ij[a] * wf.y;
                v_ij[a] = vi[a] - vel(j, a);
            }
            // Velocity gradient, eq. (4).
            let l = velocity_gradient(vol_j, v_ij, grad_w);
            for (var b = 0u; b < DIM; b++) {
                for (var a = 0u; a < DIM; a++) {
                    grad_v[3u * b + a] += l[3u * b + a];
                }
            }
            if (sizes.xsph == 1u && (kind_material[j] & 0xffu) == SOIL) {
                let correction = xsph(params.xsph_epsilon, m_j, inv_rho_ij, v_ij, wf.x);
                for (var a = 0u; a < DIM; a++) {
                    xsph_sum[a] += correction[a];
                }
            }
            // Approach rate mu_ij and viscosity Pi_ij.
            let approach = approach_rate(v_ij, r_ij, h, regularised_inverse_square(r2, h));
            max_approach = max(max_approach, abs(approach));
            var pi_ij: real = 0.0;
            if (sizes.artificial_viscosity == 1u) {
                pi_ij = artificial_viscosity_pi(av, approach, c, inv_rho_ij);
            }
            // Momentum, eq. (6): sum m_j (sigma_i / rho_i^2 + sigma_j / rho_j^2 - Pi_ij) grad W.
            momentum_sums_add(&momentum, m_j, scaled_stress(j), pi_ij, grad_w);
        }
    }
    let o = i * RATE_STRIDE;
    // Acceleration, eq. (6), with the body force and the damping.
    let acceleration = momentum_sums_acceleration(momentum, scaled_stress(i));
    let damping = viscous_damping(soil.damping_rate, vi);
    for (var a = 0u; a < DIM; a++) {
        var acc = acceleration[a] + params.gravity[a];
        if (sizes.damping == 1u) {
            acc += damping[a];
        }
        if (momentum_written()) {
            rates[o + V + a] = acc;
        }
        rates[o + X + a] = vi[a] + xsph_sum[a];
    }
    // Continuity, eq. (5).
    rates[o + RHO] = continuity(rho_i, grad_v);
    // Strain rate d and spin w (3x3, plane strain in 2D: the out-of-plane row and column zero).
    var d: array<real, 9>;
    var w: array<real, 9>;
    for (var b = 0u; b < 3u; b++) {
        for (var a = 0u; a < 3u; a++) {
            d[3u * b + a] = (grad_v[3u * b + a] + grad_v[3u * a + b]) * 0.5;
            w[3u * b + a] = (grad_v[3u * b + a] - grad_v[3u * a + b]) * 0.5;
        }
    }
    // Stress rate: Jaumann term + elastic rate - plastic correction.
    let g = soil.shear_modulus;
    let bulk = soil.bulk_modulus;
    let alpha_phi = soil.alpha_phi;
    let alpha_psi = soil.alpha_psi;
    let k_c = soil.k_c;
    var s: array<real, 9>;
    for (var k = 0u; k < 9u; k++) {
        s[k] = state[i * STATE_STRIDE + SIGMA + k];
    }
    let eps_v = d[0] + d[4] + d[8];
    var rate: array<real, 9>;
    for (var b = 0u; b < 3u; b++) {
        for (var a = 0u; a < 3u; a++) {
            var jaumann: real = 0.0;
            for (var k = 0u; k < DIM; k++) {
                if (a < DIM) {
                    jaumann += w[3u * k + a] * s[3u * b + k];
                }
                if (b < DIM) {
                    jaumann -= s[3u * k + a] * w[3u * b + k];
                }
            }
            var e_dev = d[3u * b + a];
            var iso: real = 0.0;
            if (a == b) {
                e_dev -= eps_v / 3.0;
                iso = bulk * eps_v;
            }
            rate[3u * b + a] = jaumann + e_dev * (2.0 * g) + iso;
        }
    }
    let i1 = s[0] + s[4] + s[8];
    var dev: array<real, 9>;
    var j2: real = 0.0;
    var s_dot_d: real = 0.0;
    for (var k = 0u; k < 9u; k++) {
        dev[k] = s[k];
        if (k % 4u == 0u) {
            dev[k] -= i1 / 3.0;
        }
        j2 += dev[k] * dev[k];
        s_dot_d += dev[k] * d[k];
    }
    let sqrt_j2 = sqrt(0.5 * j2);
    let strength = k_c - alpha_phi * i1;
    var lambda: real = 0.0;
    if (sqrt_j2 > 1e-12 * max(abs(strength), 1.0) && sqrt_j2 - strength >= -YIELD_TOLERANCE * abs(strength)) {
        let numerator = 3.0 * alpha_phi * bulk * eps_v + (g / sqrt_j2) * s_dot_d;
        let denominator = 9.0 * bulk * alpha_phi * alpha_psi + g;
        lambda = max(numerator / denominator, 0.0);
        if (lambda > 0.0) {
            for (var k = 0u; k < 9u; k++) {
                var iso: real = 0.0;
                if (k % 4u == 0u) {
                    iso = 3.0 * bulk * alpha_psi;
                }
                rate[k] -= (iso + dev[k] * (g / sqrt_j2)) * lambda;
            }
        }
    }
    for (var k = 0u; k < 9u; k++) {
        rates[o + SIGMA + k] = rate[k];
    }
    // Equivalent strain rate sqrt(2/3 e:e) of the deviatoric strain rate.
    var e2: real = 0.0;
    for (var k = 0u; k < 9u; k++) {
        var e = d[k];
        if (k % 4u == 0u) {
            e -= eps_v / 3.0;
        }
        e2 += e * e;
    }
    rates[o + EPS_EQ] = sqrt(2.0 / 3.0 * e2);
    rates[o + EPS_P] = lambda / SQRT3;
    if (momentum_written()) {
        rates[o + APPROACH] = max_approach;
    }
    rates[o + RHO_DIFFUSION] = 0.0;
}
