// The Drucker-Prager constraint (see materials/soil/mod.rs), shared by the passes that
// update the soil stress: the return mapping of Bui et al. (2008) (tension cap to the apex of the
// cone, then radial scaling of the deviatoric stress onto the yield surface), and the density of
// the grain skeleton under the returned stress, rho = rho_0 exp(-(I1 / 3K + 3 sqrt(3) alpha_psi
// eps_p)). Stress is 9 reals, column-major.

const SQRT_3: real = 1.7320508075688772;

fn stress_trace(s: ptr<function, array<real, 9>>) -> real {
    return (*s)[0] + (*s)[4] + (*s)[8];
}

// sqrt(J2) = sqrt(s:s / 2) of the deviator of s, given I1.
fn sqrt_j2_of(s: ptr<function, array<real, 9>>, i1: real) -> real {
    var sum: real = 0.0;
    for (var k = 0u; k < 9u; k++) {
        var d = (*s)[k];
        if (k % 4u == 0u) {
            d -= i1 / 3.0;
        }
        sum += d * d;
    }
    return sqrt(0.5 * sum);
}

// Returns s to the admissible set; the equivalent plastic strain the return implies.
fn return_mapping(s: ptr<function, array<real, 9>>, alpha_phi: real, k_c: real, g: real) -> real {
    var i1 = stress_trace(s);
    if (-alpha_phi * i1 + k_c < 0.0) {
        var apex: real = 0.0;
        if (alpha_phi > 0.0) {
            apex = k_c / alpha_phi;
        }
        let shift = (i1 - apex) / 3.0;
        (*s)[0] -= shift;
        (*s)[4] -= shift;
        (*s)[8] -= shift;
        i1 = stress_trace(s);
    }
    let j = sqrt_j2_of(s, i1);
    let strength = -alpha_phi * i1 + k_c;
    if (strength < j) {
        let r = max(strength / j, 0.0);
        for (var k = 0u; k < 9u; k++) {
            var mean: real = 0.0;
            if (k % 4u == 0u) {
                mean = i1 / 3.0;
            }
            (*s)[k] = ((*s)[k] - mean) * r + mean;
        }
        return (1.0 - r) * j / (SQRT_3 * g);
    }
    return 0.0;
}

fn soil_density(s: ptr<function, array<real, 9>>, eps_p: real, alpha_psi: real, bulk: real,
                rho0: real) -> real {
    let elastic = stress_trace(s) / (3.0 * bulk);
    let dilatant = 3.0 * SQRT_3 * alpha_psi * eps_p;
    return rho0 * exp_real(-(elastic + dilatant));
}
