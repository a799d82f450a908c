use super::*;

/// Midpoint-rule integral of `f` over the kernel's support on a fine lattice.
fn integrate<const D: usize>(k: &Kernel, f: impl Fn(&Vector<D>) -> f64) -> f64 {
    let n = 200usize;
    let r = k.support_radius();
    let d = 2.0 * r / n as f64;
    let mut sum = 0.0;
    let total = n.pow(D as u32);
    for idx in 0..total {
        let mut p = Vector::<D>::zeros();
        let mut rest = idx;
        for a in 0..D {
            p[a] = -r + (rest % n) as f64 * d + 0.5 * d;
            rest /= n;
        }
        sum += f(&p);
    }
    sum * d.powi(D as i32)
}

fn check_normalisation<const D: usize>(kind: KernelKind) {
    let k = Kernel::new(kind, 0.013, D);
    let integral = integrate::<D>(&k, |p| k.value(p.norm()));
    assert!(
        (integral - 1.0).abs() < 2e-3,
        "{kind:?} in {D}D integrates to {integral}"
    );
}

#[test]
fn kernels_are_normalised_in_2d_and_3d() {
    for kind in [KernelKind::WendlandC2, KernelKind::CubicSpline] {
        check_normalisation::<2>(kind);
        check_normalisation::<3>(kind);
    }
}

#[test]
fn derivative_matches_finite_difference() {
    for kind in [KernelKind::WendlandC2, KernelKind::CubicSpline] {
        for dim in [2, 3] {
            let k = Kernel::new(kind, 0.5, dim);
            for i in 1..200 {
                let r = i as f64 * 0.005;
                let e = 1e-6;
                let fd = (k.value(r + e) - k.value(r - e)) / (2.0 * e);
                let scale = k.value(0.0) / k.smoothing_length();
                assert!(
                    (fd - k.derivative(r)).abs() < 1e-6 * scale,
                    "{kind:?} {dim}D r={r}: fd {fd} analytic {}",
                    k.derivative(r)
                );
            }
            for i in 1..250 {
                let r = i as f64 * 0.005;
                let (w, factor) = k.value_and_gradient_factor(r);
                assert!((w - k.value(r)).abs() <= 1e-12 * k.value(0.0));
                assert!((factor * r - k.derivative(r)).abs() <= 1e-12 * k.value(0.0));
            }
            assert_eq!(k.value(k.support_radius()), 0.0);
            assert_eq!(k.derivative(k.support_radius()), 0.0);
        }
    }
}

/// The kernels in [`Lanes`] give each lane the scalar kernel's value and factor bit for bit
/// (and [`Kernel::value_of`] the value of [`Kernel::value`]): at zero, inside both pieces of the
/// cubic spline, at the breaks and beyond the support.
#[test]
fn kernels_in_lanes_equal_the_scalar_kernels() {
    use crate::math::Lanes;
    for kind in [KernelKind::WendlandC2, KernelKind::CubicSpline] {
        for dim in [2, 3] {
            let k = Kernel::new(kind, 0.0135, dim);
            let h = k.smoothing_length();
            let mut radii: Vec<f64> = (0..=60).map(|i| i as f64 * 0.04 * h).collect();
            radii.extend([h, 2.0 * h, 1e-12 * h, 2.0 * h * (1.0 - 1e-15)]);
            for r in radii.chunks(8) {
                let mut lanes = [0.0; 8];
                lanes[..r.len()].copy_from_slice(r);
                let (w, factor) = k.value_and_gradient_factor(Lanes::new(lanes));
                for l in 0..8 {
                    let (w1, factor1) = k.value_and_gradient_factor(lanes[l]);
                    assert_eq!(
                        w.as_array()[l].to_bits(),
                        w1.to_bits(),
                        "{kind:?} {lanes:?}"
                    );
                    assert_eq!(factor.as_array()[l].to_bits(), factor1.to_bits());
                    assert!((w1 - k.value(lanes[l])).abs() <= 1e-12 * k.value(0.0));
                    let value = k.value_of(Lanes::new(lanes)).as_array()[l];
                    assert_eq!(value.to_bits(), k.value(lanes[l]).to_bits(), "{kind:?}");
                }
            }
        }
    }
}

/// Gradient consistency: on a regular lattice, `sum_j V_j (x_j - x_i) (x) grad_i W_ij = I`
/// and `sum_j V_j grad_i W_ij = 0` (first-order completeness of the SPH gradient, eq. 4).
fn check_gradient_consistency<const D: usize>(kind: KernelKind) {
    let dx = 0.01;
    let k = Kernel::new(kind, 1.5 * dx, D);
    let n = 6i64;
    let total = (2 * n + 1).pow(D as u32);
    let mut sum_grad = Vector::<D>::zeros();
    let mut moment = nalgebra::SMatrix::<f64, D, D>::zeros();
    for idx in 0..total {
        let mut rest = idx;
        let mut xj = Vector::<D>::zeros();
        for a in 0..D {
            xj[a] = ((rest % (2 * n + 1)) - n) as f64 * dx;
            rest /= 2 * n + 1;
        }
        let r_ij = -xj;
        let g = k.gradient(&r_ij, r_ij.norm());
        let vol = dx.powi(D as i32);
        sum_grad += g * vol;
        moment += (xj * g.transpose()) * vol;
    }
    assert!(sum_grad.norm() < 1e-9, "{kind:?} {D}D: sum grad {sum_grad}");
    let err = (moment - nalgebra::SMatrix::<f64, D, D>::identity())
        .abs()
        .max();
    assert!(err < 0.012, "{kind:?} {D}D: moment {moment}");
}

#[test]
fn gradients_are_first_order_consistent_in_2d_and_3d() {
    for kind in [KernelKind::WendlandC2, KernelKind::CubicSpline] {
        check_gradient_consistency::<2>(kind);
        check_gradient_consistency::<3>(kind);
    }
}
