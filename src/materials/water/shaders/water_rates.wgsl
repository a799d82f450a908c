// The weakly compressible rates of the water (materials/water/rates.rs): one invocation per particle
// sums over its neighbours the continuity equation with delta-SPH density diffusion among the
// water particles (with the hydrostatic correction if enabled), the momentum equation in
// pressure form with Monaghan's artificial viscosity and the laminar viscosity of Morris et al.
// (1997), XSPH among the water particles and the largest pair approach rate. The stress is not
// integrated (the update sets it from the density), so its rate is zero. The bindings and
// accessors are those of material_rates.wgsl.

@compute @workgroup_size(64)
fn water_rates(@builtin(workgroup_id) wid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>,
               @builtin(local_invocation_index) lid: u32) {
    let i = linear_index(wid, nwg, lid);
    if (i >= sizes.search.n || kind(i) != WATER) {
        return;
    }
    let water = water_row(material(i));
    let rho0 = water.density;
    let nu = water.viscosity;
    let c0 = water.sound_speed;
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
            var v_dot_grad: real = 0.0;
            var v_dot_r: real = 0.0;
            var hydro_r: real = 0.0;
            for (var a = 0u; a < DIM; a++) {
                grad_w[a] = r_ij[a] * wf.y;
                v_ij[a] = vi[a] - vel(j, a);
                v_dot_grad += v_ij[a] * grad_w[a];
                v_dot_r += v_ij[a] * r_ij[a];
                hydro_r += hydrostatic[a] * r_ij[a];
            }
            // Continuity, and the diffusion D_ij = V_j (rho_i - rho_j - rho^H_ij) F_ij.
            divergence += vol_j * v_dot_grad;
            if (water_j) {
                diffusion += vol_j * (rho_i - rho_j - hydro_r) * wf.y;
            }
            if (sizes.xsph == 1u && water_j) {
                let weight = params.xsph_epsilon * m_j * (2.0 / (rho_i + rho_j)) * wf.x;
                for (var a = 0u; a < DIM; a++) {
                    xsph_sum[a] += -v_ij[a] * weight;
                }
            }
            // Approach rate mu_ij, viscosity Pi_ij, pressure and laminar viscosity terms.
            let inv_r2 = 1.0 / (r2 + 0.01 * h * h);
            let approach = h * v_dot_r * inv_r2;
            max_approach = max(max_approach, abs(approach));
            var pi_ij: real = 0.0;
            if (sizes.artificial_viscosity == 1u) {
                let mu = min(approach, 0.0);
                pi_ij = (-params.alpha * c0 * mu + params.beta * mu * mu) * (2.0 / (rho_i + rho_j));
            }
            let p_j = pressure_over_rho2(j);
            let laminar = (m_j * inv_rho_i + vol_j) * wf.y * r2 * inv_r2;
            for (var a = 0u; a < DIM; a++) {
                let mg = grad_w[a] * m_j;
                mass_gradient[a] += mg;
                neighbour_terms[a] += -mg * (p_j + pi_ij);
                if (nu > 0.0) {
                    viscous[a] += v_ij[a] * laminar;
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
