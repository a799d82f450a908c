// The weakly compressible rates of the water (materials/water/rates.rs): one invocation per particle
// sums over its neighbours the continuity equation with delta-SPH density diffusion among the
// water particles (with the hydrostatic correction if enabled), the momentum equation in
// pressure form with Monaghan's artificial viscosity and the laminar viscosity of Morris et al.
// (1997), XSPH among the water particles and the largest pair approach rate. The stress is not
// integrated (the update sets it from the density), so its rate is zero. The bindings and
// accessors are those of material_rates.wgsl, the pair terms those of equations.wgsl.

@compute @workgroup_size(64)
fn water_rates(@builtin(workgroup_id) wid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>,
               @builtin(local_invocation_index) lid: u32) {
    let i = linear_index(wid, nwg, lid);
    if (i >= sizes.search.n || kind(i) != WATER || rests(i)) {
        return;
    }
    let water = water_row(material(i));
    let rho0 = water.density;
    let nu = water.viscosity;
    let c0 = water.sound_speed;
    let av = ArtificialViscosity(params.alpha, params.beta);
    let h = params.search.h;
    let support2 = params.search.support2;
    let rho_i = density(i);
    let inv_rho_i = 1.0 / rho_i;
    let p_i = pressure_over_rho2(i);
    var xi: array<real, 3>;
    var vi: array<real, 3>;
    // Hydrostatic density difference per unit of r_ij: (rho_0 g / c_0^2).
    var hydrostatic: array<real, 3>;
    for (var a = 0u; a < 3u; a++) {
        xi[a] = 0.0;
        vi[a] = 0.0;
        hydrostatic[a] = 0.0;
    }
    for (var a = 0u; a < DIM; a++) {
        xi[a] = coord(i, a);
        vi[a] = vel(i, a);
        if (sizes.hydrostatic_correction == 1u) {
            hydrostatic[a] = params.gravity[a] * (rho0 / (c0 * c0));
        }
    }
    let cell = cell_of_point(xi);
    var divergence: real = 0.0;
    var diffusion: real = 0.0;
    var max_approach: real = 0.0;
    var mass_gradient: array<real, 3>;
    var neighbour_terms: array<real, 3>;
    var viscous: array<real, 3>;
    var xsph_sum: array<real, 3>;
    for (var a = 0u; a < 3u; a++) {
        mass_gradient[a] = 0.0;
        neighbour_terms[a] = 0.0;
        viscous[a] = 0.0;
        xsph_sum[a] = 0.0;
    }
    for (var row = 0; row < search_rows(); row++) {
        let slots = row_slots(cell, row);
        for (var s = slots.x; s < slots.y; s++) {
            let j = sorted[s];
            var r_ij: array<real, 3>;
            let r2 = separation(xi, j, &r_ij);
            if (j == i || !(r2 < support2) || kind(j) == REMOVED) {
                continue;
            }
            let wf = kernel_value_and_factor(sqrt(r2));
            let rho_j = density(j);
            let m_j = mass[j];
            let vol_j = m_j * (1.0 / rho_j);
            let water_j = kind(j) == WATER;
            var grad_w: array<real, 3>;
            var v_ij: array<real, 3>;
            for (var a = 0u; a < DIM; a++) {
                grad_w[a] = r_ij[a] * wf.y;
                v_ij[a] = vi[a] - vel(j, a);
            }
            // Continuity, and the diffusion D_ij = V_j (rho_i - rho_j - rho^H_ij) F_ij.
            divergence += vol_j * dot_dim(v_ij, grad_w);
            if (water_j) {
                diffusion += density_diffusion(vol_j, rho_i, rho_j, dot_dim(hydrostatic, r_ij), wf.y);
            }
            if (sizes.xsph == 1u && water_j) {
                let correction = xsph(params.xsph_epsilon, m_j, 2.0 / (rho_i + rho_j), v_ij, wf.x);
                for (var a = 0u; a < DIM; a++) {
                    xsph_sum[a] += correction[a];
                }
            }
            // Approach rate mu_ij, viscosity Pi_ij, pressure and laminar viscosity terms.
            let inv_r2 = regularised_inverse_square(r2, h);
            let approach = approach_rate(v_ij, r_ij, h, inv_r2);
            max_approach = max(max_approach, abs(approach));
            var pi_ij: real = 0.0;
            if (sizes.artificial_viscosity == 1u) {
                pi_ij = artificial_viscosity_pi(av, approach, c0, 2.0 / (rho_i + rho_j));
            }
            var mg: array<real, 3>;
            for (var a = 0u; a < DIM; a++) {
                mg[a] = grad_w[a] * m_j;
                mass_gradient[a] += mg[a];
            }
            let pressure = pressure_momentum(pressure_over_rho2(j), pi_ij, mg);
            let laminar = laminar_viscosity(m_j, inv_rho_i, vol_j, v_ij, wf.y, r2, inv_r2);
            for (var a = 0u; a < DIM; a++) {
                neighbour_terms[a] += pressure[a];
                if (nu > 0.0) {
                    viscous[a] += laminar[a];
                }
            }
        }
    }
    let o = i * RATE_STRIDE;
    for (var a = 0u; a < DIM; a++) {
        if (momentum_written()) {
            rates[o + V + a] = neighbour_terms[a] - mass_gradient[a] * p_i + viscous[a] * nu
                + params.gravity[a];
        }
        rates[o + X + a] = vi[a] + xsph_sum[a];
    }
    var rho_diffusion: real = 0.0;
    if (sizes.density_diffusion == 1u) {
        rho_diffusion = 2.0 * params.delta * h * c0 * diffusion;
    }
    rates[o + RHO] = rho_i * divergence + rho_diffusion;
    rates[o + RHO_DIFFUSION] = rho_diffusion;
    for (var k = 0u; k < 9u; k++) {
        rates[o + SIGMA + k] = 0.0;
    }
    rates[o + EPS_EQ] = 0.0;
    rates[o + EPS_P] = 0.0;
    if (momentum_written()) {
        rates[o + APPROACH] = max_approach;
    }
}
