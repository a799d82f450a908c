// The acceleration of a rigid-body particle from its material neighbours (boundaries/body_force.rs):
// the momentum equation at the boundary particle, each pair written as the material particle's
// own equation writes it (stress form with the soil's wave speed for soil; pressure form with
// c_0 and the laminar viscosity for water), so that m_b a_b is the exact reaction of what the
// body does to the material. No body force. The bindings and accessors are those of
// material_rates.wgsl, the pair terms those of equations.wgsl.

@compute @workgroup_size(64)
fn boundary_rates(@builtin(workgroup_id) wid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>,
                  @builtin(local_invocation_index) lid: u32) {
    let b = linear_index(wid, nwg, lid);
    if (b >= sizes.search.n || kind(b) != RIGID) {
        return;
    }
    let h = params.search.h;
    let support2 = params.search.support2;
    let rho_b = density(b);
    let inv_rho_b = 1.0 / rho_b;
    let av = ArtificialViscosity(params.alpha, params.beta);
    var xb: array<real, 3>;
    var vb: array<real, 3>;
    for (var a = 0u; a < 3u; a++) {
        xb[a] = 0.0;
        vb[a] = 0.0;
    }
    for (var a = 0u; a < DIM; a++) {
        xb[a] = coord(b, a);
        vb[a] = vel(b, a);
    }
    let cell = cell_of_point(xb);
    var soil = momentum_sums_zero();
    var water_mass_gradient: array<real, 3>;
    var water_terms: array<real, 3>;
    for (var a = 0u; a < 3u; a++) {
        water_mass_gradient[a] = 0.0;
        water_terms[a] = 0.0;
    }
    for (var row = 0; row < search_rows(); row++) {
        let slots = row_slots(cell, row);
        for (var s = slots.x; s < slots.y; s++) {
            let f = sorted[s];
            let k = kind(f);
            if (k != SOIL && k != WATER) {
                continue;
            }
            var r_bf: array<real, 3>;
            let r2 = separation(xb, f, &r_bf);
            if (!(r2 < support2)) {
                continue;
            }
            let wf = kernel_value_and_factor(sqrt(r2));
            let m_f = mass[f];
            let rho_f = density(f);
            var grad_w: array<real, 3>;
            var v_bf: array<real, 3>;
            for (var a = 0u; a < DIM; a++) {
                grad_w[a] = r_bf[a] * wf.y;
                v_bf[a] = vb[a] - vel(f, a);
            }
            let inv_r2 = regularised_inverse_square(r2, h);
            let approach = approach_rate(v_bf, r_bf, h, inv_r2);
            let m = material(f);
            var pi: real = 0.0;
            if (sizes.artificial_viscosity == 1u) {
                pi = artificial_viscosity_pi(av, approach, material_wave_speed(m), 2.0 / (rho_b + rho_f));
            }
            if (k == SOIL) {
                momentum_sums_add(&soil, m_f, scaled_stress(f), pi, grad_w);
            } else {
                let nu = water_row(m).viscosity;
                var mg: array<real, 3>;
                for (var a = 0u; a < DIM; a++) {
                    mg[a] = grad_w[a] * m_f;
                    water_mass_gradient[a] += mg[a];
                }
                let pressure = pressure_momentum(pressure_over_rho2(f), pi, mg);
                let laminar = laminar_viscosity(m_f, inv_rho_b, m_f * (1.0 / rho_f), v_bf, wf.y, r2,
                                                inv_r2);
                for (var a = 0u; a < DIM; a++) {
                    water_terms[a] += pressure[a];
                    if (nu > 0.0) {
                        water_terms[a] += laminar[a] * nu;
                    }
                }
            }
        }
    }
    let o = b * RATE_STRIDE;
    let p_b = pressure_over_rho2(b);
    // The soil's pairs close as the soil's eq. (6) does, the water's pressure form after them.
    let soil_acceleration = momentum_sums_acceleration(soil, scaled_stress(b));
    for (var a = 0u; a < DIM; a++) {
        if (momentum_written()) {
            rates[o + V + a] = soil_acceleration[a] + water_terms[a] - water_mass_gradient[a] * p_b;
        }
    }
}
