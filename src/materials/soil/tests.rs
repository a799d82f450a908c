use super::*;
use crate::materials::invariants::second_deviatoric_invariant;
use rand::{RngExt, SeedableRng};

fn sand(cohesion: f64, dilatancy_angle: f64) -> DruckerPrager {
    DruckerPrager::new(&DruckerPragerParameters {
        density: 2040.0,
        youngs_modulus: 5.84e6,
        poisson_ratio: 0.3,
        friction_angle: 21.9,
        cohesion,
        dilatancy_angle,
    })
}

fn random_symmetric(rng: &mut rand::rngs::StdRng, scale: f64) -> Tensor {
    let mut t = Tensor::zeros();
    for a in 0..3 {
        for b in a..3 {
            let v = (rng.random::<f64>() - 0.5) * 2.0 * scale;
            t[(a, b)] = v;
            t[(b, a)] = v;
        }
    }
    t
}

#[test]
fn derived_constants_match_hand_values() {
    let m = sand(0.0, 0.0);
    let t = 21.9f64.to_radians().tan();
    assert!((m.alpha_phi - t / (9.0 + 12.0 * t * t).sqrt()).abs() < 1e-15);
    assert!((m.alpha_phi - 0.12148).abs() < 1e-4);
    assert!((m.shear_modulus - 5.84e6 / 2.6).abs() < 1e-6);
    assert!((m.bulk_modulus - 5.84e6 / 1.2).abs() < 1e-6);
    assert_eq!(m.k_c, 0.0);
    let with_c = sand(1000.0, 0.0);
    assert!((with_c.k_c - 3000.0 / (9.0 + 12.0 * t * t).sqrt()).abs() < 1e-9);
    // P-wave speed sqrt((K + 4G/3)/rho) = sqrt(E (1-nu) / ((1+nu)(1-2nu) rho)).
    let c = (5.84e6 * 0.7 / (1.3 * 0.4 * 2040.0f64)).sqrt();
    assert!((m.wave_speed() - c).abs() < 1e-9);
}

#[test]
fn return_mapping_puts_any_stress_on_or_inside_the_yield_surface() {
    let mut rng = rand::rngs::StdRng::seed_from_u64(11);
    for m in [sand(0.0, 0.0), sand(500.0, 5.0)] {
        let mut mapped = 0;
        for _ in 0..20_000 {
            let mut sigma = random_symmetric(&mut rng, 5000.0);
            let before = sigma;
            let was_admissible = m.yield_function(&sigma) <= 0.0;
            let plastic = m.return_mapping(&mut sigma);
            let f = m.yield_function(&sigma);
            assert!(f <= 1e-9 * 5000.0, "f = {f} after return of {before}");
            assert!((sigma - sigma.transpose()).abs().max() < 1e-12);
            if was_admissible {
                assert_eq!(sigma, before, "admissible stress changed");
                assert_eq!(plastic, 0.0);
            } else {
                mapped += 1;
                // Inadmissible states end exactly on the surface (or at its apex).
                let on_surface = f.abs() < 1e-9 * 5000.0;
                let at_apex = second_deviatoric_invariant(&sigma) < 1e-18;
                assert!(on_surface || at_apex, "f = {f}");
                assert!(plastic >= 0.0);
            }
        }
        assert!(mapped > 1000, "the test must exercise plastic states");
    }
}

#[test]
fn elastic_states_are_left_untouched_and_follow_hooke() {
    let m = sand(0.0, 0.0);
    // Isotropic compression well inside the cone.
    let mut sigma = Tensor::identity() * -1000.0;
    let copy = sigma;
    assert_eq!(m.return_mapping(&mut sigma), 0.0);
    assert_eq!(sigma, copy);
    // Small uniaxial strain rate from an isotropic state: elastic Hooke rate.
    let mut d = Tensor::zeros();
    d[(1, 1)] = -1e-3;
    let r = m.stress_rate::<3>(&sigma, &d, &Tensor::zeros());
    assert_eq!(r.plastic_multiplier, 0.0);
    let (g, k) = (m.shear_modulus, m.bulk_modulus);
    // Constrained modulus along y, lateral K - 2G/3 along x and z.
    assert!((r.rate[(1, 1)] - (k + 4.0 * g / 3.0) * -1e-3).abs() < 1e-6);
    assert!((r.rate[(0, 0)] - (k - 2.0 * g / 3.0) * -1e-3).abs() < 1e-6);
    assert!((r.rate[(2, 2)] - r.rate[(0, 0)]).abs() < 1e-9);
}

#[test]
fn plastic_rate_keeps_the_stress_on_the_yield_surface() {
    let mut rng = rand::rngs::StdRng::seed_from_u64(12);
    let mut plastic_cases = 0;
    for m in [sand(0.0, 0.0), sand(300.0, 10.0)] {
        for _ in 0..500 {
            let mut sigma = random_symmetric(&mut rng, 1e4) - Tensor::identity() * 4000.0;
            m.return_mapping(&mut sigma);
            if second_deviatoric_invariant(&sigma) < 1.0 {
                continue;
            }
            let d = random_symmetric(&mut rng, 1e-3);
            let r = m.stress_rate::<3>(&sigma, &d, &Tensor::zeros());
            // Consistency: df = df/dsigma : sigma_dot = 0 while loading plastically.
            let dt = 1e-7;
            let f1 = m.yield_function(&(sigma + r.rate * dt));
            if r.plastic_multiplier > 0.0 {
                plastic_cases += 1;
                assert!(f1.abs() < 1e-6, "drift {f1}");
            } else {
                assert!(f1 <= 1e-6, "unloading must go inside, f = {f1}");
            }
        }
    }
    assert!(plastic_cases > 100);
}

#[test]
fn jaumann_rate_of_a_rigid_rotation_rotates_the_stress() {
    // Under pure spin the stress co-rotates: sigma_dot = w sigma - sigma w.
    let m = sand(0.0, 0.0);
    let sigma = Tensor::new(-2000.0, 0.0, 0.0, 0.0, -1000.0, 0.0, 0.0, 0.0, -1500.0);
    let omega = 0.3;
    let mut w = Tensor::zeros();
    w[(0, 1)] = -omega;
    w[(1, 0)] = omega;
    let r = m.stress_rate::<2>(&sigma, &Tensor::zeros(), &w);
    // d/dt (R sigma R^T) at t = 0 for R = exp(w t): shear sxy = omega (sxx - syy).
    assert!((r.rate[(0, 1)] - omega * (-2000.0 + 1000.0)).abs() < 1e-9);
    assert!((r.rate[(1, 0)] - r.rate[(0, 1)]).abs() < 1e-12);
    assert!(r.rate[(0, 0)].abs() < 1e-12 && r.rate[(2, 2)].abs() < 1e-12);
}

#[test]
fn the_reduced_jaumann_term_equals_the_full_product() {
    let mut rng = rand::rngs::StdRng::seed_from_u64(13);
    for _ in 0..100 {
        let sigma = random_symmetric(&mut rng, 1000.0);
        let mut w3 = Tensor::zeros();
        let mut w2 = Tensor::zeros();
        for (a, b) in [(0, 1), (0, 2), (1, 2)] {
            let v = rng.random::<f64>() - 0.5;
            w3[(a, b)] = v;
            w3[(b, a)] = -v;
            if b < 2 {
                w2[(a, b)] = v;
                w2[(b, a)] = -v;
            }
        }
        assert!(
            (jaumann_term::<3>(&sigma, &w3) - (w3 * sigma - sigma * w3))
                .abs()
                .max()
                < 1e-9
        );
        assert!(
            (jaumann_term::<2>(&sigma, &w2) - (w2 * sigma - sigma * w2))
                .abs()
                .max()
                < 1e-9
        );
    }
}

/// Integrates the stress rate and the continuity equation `rho_dot = -rho tr(d)` side by side
/// for a constant strain rate `d`, from `sigma0`, with the return mapping after each step, and
/// returns the final stress, plastic strain and continuity density.
fn drive(
    m: &DruckerPrager,
    sigma0: Tensor,
    d: Tensor,
    steps: usize,
    dt: f64,
) -> (Tensor, f64, f64) {
    let (mut sigma, mut eps_p) = (sigma0, 0.0);
    let mut rho = m.density_at(&sigma0, 0.0);
    for _ in 0..steps {
        let r = m.stress_rate::<3>(&sigma, &d, &Tensor::zeros());
        sigma += r.rate * dt;
        eps_p += r.equivalent_plastic_strain_rate * dt;
        eps_p += m.return_mapping(&mut sigma);
        rho *= (-d.trace() * dt).exp();
    }
    (sigma, eps_p, rho)
}

#[test]
fn the_density_of_the_stress_is_that_of_the_continuity_equation() {
    // Elastic: isotropic compression by 0.2% from a geostatic-like state.
    let m = sand(0.0, 0.0);
    let start = Tensor::from_diagonal(&nalgebra::Vector3::new(-600.0, -1000.0, -600.0));
    let (sigma, eps_p, rho) = drive(&m, start, Tensor::identity() * -1e-3, 2000, 1e-3);
    assert_eq!(eps_p, 0.0, "stayed elastic");
    let by_stress = m.density_at(&sigma, eps_p);
    assert!((by_stress / rho - 1.0).abs() < 1e-5, "{by_stress} vs {rho}");
    assert!(by_stress > m.density * 1.0019, "{by_stress}");
    // Plastic, dilatant (psi = 10 deg): shear at constant volume on the yield surface. The
    // continuity density stays the same; the stress grows more compressive (the dilatancy is
    // held back), and the dilatant strain brings the density of the stress back to it.
    let m = sand(0.0, 10.0);
    let mut shear = Tensor::zeros();
    shear[(0, 1)] = 1e-2;
    shear[(1, 0)] = 1e-2;
    let (sigma, eps_p, rho) = drive(&m, start, shear, 4000, 1e-4);
    assert!(eps_p > 1e-3, "flowed: {eps_p}");
    assert!((rho / m.density_at(&start, 0.0) - 1.0).abs() < 1e-12);
    assert!(
        first_invariant(&sigma) < 1.5 * first_invariant(&start),
        "{sigma}"
    );
    let by_stress = m.density_at(&sigma, eps_p);
    println!(
        "dilatant shear: eps_p {eps_p:.3e}, I1 {:.1} -> {:.1} Pa, density of the stress {by_stress:.4}, without dilatancy {:.4}, continuity {rho:.4}",
        first_invariant(&start),
        first_invariant(&sigma),
        m.density_at(&sigma, 0.0)
    );
    assert!((by_stress / rho - 1.0).abs() < 1e-5, "{by_stress} vs {rho}");
    // Without the dilatant part it would have compacted the particle.
    assert!(m.density_at(&sigma, 0.0) / rho - 1.0 > 1e-3);
    // A stress-free (separated) grain has its rest density, whatever its history.
    assert_eq!(sand(0.0, 0.0).density_at(&Tensor::zeros(), 0.3), 2040.0);
}
