//! The pair terms of the discrete equations on the device (`src/gpu/shaders/equations.wgsl`)
//! against the host's (`src/dynamics/equations.rs`), term by term: a small kernel calls each
//! WGSL function on a few hundred random inputs, in 2D and 3D, and the Rust function computes
//! from the same inputs (rounded to the device's `real`).
//!
//! Tolerances, relative to each output's scale (the term computed on the inputs' magnitudes, so
//! that cancellation does not shrink it): in f64, 1e-14 (the functions make the same operations
//! in the same order, so most agree exactly); in f32, 1e-6 (a handful of f32 roundings, 6e-8
//! each, of the host's computation in f64 from the same rounded inputs). The components of a
//! result beyond the dimension must be zero.
//!
//! They run where the build expects an adapter (the cfg `tisphi_gpu` of `build.rs`), and fail
//! there if none is found; elsewhere `cargo test` reports them as ignored, with the reason.

mod common;

use common::gpu;
use rand::{RngExt, SeedableRng};
use tisphi::dynamics::equations::{
    ArtificialViscosity, MomentumSums, approach_rate, continuity, density_diffusion,
    laminar_viscosity, pressure_momentum, regularised_inverse_square, velocity_gradient,
    viscous_damping, xsph,
};
use tisphi::gpu::equations::run_kernel;
use tisphi::gpu::{Gpu, Precision};
use tisphi::math::{Matrix, Tensor, Vector};

/// Random cases per term and dimension.
const CASES: usize = 300;

/// The values of a term's outputs and their scales, from one case's inputs.
type Host = Box<dyn Fn(&[f64]) -> (Vec<f64>, Vec<f64>)>;

/// One term: its inputs, the WGSL that computes its outputs for case `i`, and the host's.
struct Term {
    name: &'static str,
    /// The inputs of a case, in order: `p` a positive real, `s` a real of either sign, `v` a
    /// vector (3 slots), `t` a tensor (9 slots, column-major).
    inputs: &'static str,
    /// Reals out per case.
    outputs: usize,
    /// WGSL statements for case `i`, reading with `arg(i, k)`, `vector(i, k)` and `tensor(i, k)`
    /// at slot `k` and writing with `put`, `put_vector` and `put_tensor`.
    body: &'static str,
    /// The host's outputs and scales.
    host: Host,
}

/// Slots of an input spec.
fn slots(spec: &str) -> usize {
    spec.chars()
        .map(|c| match c {
            'v' => 3,
            't' => 9,
            _ => 1,
        })
        .sum()
}

/// The kernel of `term` over `cases` cases.
fn kernel(term: &Term, cases: usize) -> String {
    format!(
        "const IN: u32 = {inputs}u;
const OUT: u32 = {outputs}u;
const CASES: u32 = {cases}u;
fn arg(i: u32, k: u32) -> real {{ return input[i * IN + k]; }}
fn vector(i: u32, k: u32) -> array<real, 3> {{
    var v: array<real, 3>;
    for (var a = 0u; a < DIM; a++) {{ v[a] = input[i * IN + k + a]; }}
    return v;
}}
fn tensor(i: u32, k: u32) -> array<real, 9> {{
    var t: array<real, 9>;
    for (var b = 0u; b < DIM; b++) {{
        for (var a = 0u; a < DIM; a++) {{ t[3u * b + a] = input[i * IN + k + 3u * b + a]; }}
    }}
    return t;
}}
fn put(i: u32, k: u32, v: real) {{ output[i * OUT + k] = v; }}
fn put_vector(i: u32, k: u32, v: array<real, 3>) {{
    for (var a = 0u; a < 3u; a++) {{ output[i * OUT + k + a] = v[a]; }}
}}
fn put_tensor(i: u32, k: u32, t: array<real, 9>) {{
    for (var a = 0u; a < 9u; a++) {{ output[i * OUT + k + a] = t[a]; }}
}}
@compute @workgroup_size(64)
fn term(@builtin(workgroup_id) wid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>,
        @builtin(local_invocation_index) lid: u32) {{
    let i = linear_index(wid, nwg, lid);
    if (i >= CASES) {{
        return;
    }}
    {body}
}}
",
        inputs = slots(term.inputs),
        outputs = term.outputs,
        body = term.body,
    )
}

/// The vector at slot `k`.
fn vector<const D: usize>(x: &[f64], k: usize) -> Vector<D> {
    Vector::<D>::from_fn(|a, _| x[k + a])
}

/// The tensor at slot `k`, its leading `D x D` block (the rest zero, as the device reads it).
fn tensor<const D: usize>(x: &[f64], k: usize) -> Tensor {
    Tensor::from_fn(|a, b| {
        if a < D && b < D {
            x[k + 3 * b + a]
        } else {
            0.0
        }
    })
}

/// A vector's three slots (zero beyond `D`).
fn slots3<const D: usize>(v: &Vector<D>) -> Vec<f64> {
    (0..3).map(|a| if a < D { v[a] } else { 0.0 }).collect()
}

/// A `D x D` matrix's nine slots, column-major (zero beyond `D`).
fn slots9<const D: usize>(m: &Matrix<D>) -> Vec<f64> {
    (0..9)
        .map(|k| {
            let (a, b) = (k % 3, k / 3);
            if a < D && b < D { m[(a, b)] } else { 0.0 }
        })
        .collect()
}

/// `x` with every value's magnitude.
fn magnitudes(x: &[f64]) -> Vec<f64> {
    x.iter().map(|v| v.abs()).collect()
}

/// The magnitudes of a term's outputs computed on the inputs' magnitudes: its scale where it
/// has no subtraction.
fn abs_of(f: impl Fn(&[f64]) -> Vec<f64>, x: &[f64]) -> Vec<f64> {
    magnitudes(&f(&magnitudes(x)))
}

/// The kinematic and water terms.
fn pair_terms<const D: usize>() -> Vec<Term> {
    vec![
        Term {
            name: "velocity_gradient",
            inputs: "pvv",
            outputs: 9,
            body: "put_tensor(i, 0u, velocity_gradient(arg(i, 0u), vector(i, 1u), vector(i, 4u)));",
            host: Box::new(|x| {
                let f =
                    |x: &[f64]| slots9(&velocity_gradient::<D>(x[0], &vector(x, 1), &vector(x, 4)));
                (f(x), abs_of(f, x))
            }),
        },
        Term {
            name: "continuity",
            inputs: "pt",
            outputs: 1,
            body: "put(i, 0u, continuity(arg(i, 0u), tensor(i, 1u)));",
            host: Box::new(|x| {
                let f = |x: &[f64]| {
                    let grad_v = Matrix::<D>::from_fn(|a, b| x[1 + 3 * b + a]);
                    vec![continuity::<D>(x[0], &grad_v)]
                };
                (f(x), abs_of(f, x))
            }),
        },
        Term {
            name: "regularised_inverse_square",
            inputs: "pp",
            outputs: 1,
            body: "put(i, 0u, regularised_inverse_square(arg(i, 0u), arg(i, 1u)));",
            host: Box::new(|x| {
                let v = vec![regularised_inverse_square(x[0], x[1])];
                (v.clone(), v)
            }),
        },
        Term {
            name: "approach_rate",
            inputs: "vvpp",
            outputs: 1,
            body: "put(i, 0u, approach_rate(vector(i, 0u), vector(i, 3u), arg(i, 6u), arg(i, 7u)));",
            host: Box::new(|x| {
                let f =
                    |x: &[f64]| vec![approach_rate::<D>(&vector(x, 0), &vector(x, 3), x[6], x[7])];
                (f(x), abs_of(f, x))
            }),
        },
        Term {
            name: "ArtificialViscosity::pi",
            inputs: "ppspp",
            outputs: 1,
            body: "put(i, 0u, artificial_viscosity_pi(ArtificialViscosity(arg(i, 0u), arg(i, 1u)), \
                   arg(i, 2u), arg(i, 3u), arg(i, 4u)));",
            host: Box::new(|x| {
                let av = ArtificialViscosity {
                    alpha: x[0],
                    beta: x[1],
                };
                // Both parts are positive for an approaching pair: the value is its scale.
                let v = vec![av.pi(x[2], x[3], x[4])];
                (v.clone(), magnitudes(&v))
            }),
        },
        Term {
            name: "xsph",
            inputs: "pppvp",
            outputs: 3,
            body: "put_vector(i, 0u, xsph(arg(i, 0u), arg(i, 1u), arg(i, 2u), vector(i, 3u), arg(i, 6u)));",
            host: Box::new(|x| {
                let f = |x: &[f64]| slots3(&xsph::<D>(x[0], x[1], x[2], &vector(x, 3), x[6]));
                (f(x), abs_of(f, x))
            }),
        },
        Term {
            name: "viscous_damping",
            inputs: "pv",
            outputs: 3,
            body: "put_vector(i, 0u, viscous_damping(arg(i, 0u), vector(i, 1u)));",
            host: Box::new(|x| {
                let f = |x: &[f64]| slots3(&viscous_damping::<D>(x[0], &vector(x, 1)));
                (f(x), abs_of(f, x))
            }),
        },
        Term {
            name: "pressure_momentum",
            inputs: "ssv",
            outputs: 3,
            body: "put_vector(i, 0u, pressure_momentum(arg(i, 0u), arg(i, 1u), vector(i, 2u)));",
            host: Box::new(|x| {
                let f = |x: &[f64]| slots3(&pressure_momentum::<D>(x[0], x[1], &vector(x, 2)));
                (f(x), abs_of(f, x))
            }),
        },
        Term {
            name: "density_diffusion",
            inputs: "pppss",
            outputs: 1,
            body: "put(i, 0u, density_diffusion(arg(i, 0u), arg(i, 1u), arg(i, 2u), arg(i, 3u), arg(i, 4u)));",
            host: Box::new(|x| {
                let v = vec![density_diffusion(x[0], x[1], x[2], x[3], x[4])];
                let scale = x[0] * (x[1] + x[2] + x[3].abs()) * x[4].abs();
                (v, vec![scale])
            }),
        },
        Term {
            name: "laminar_viscosity",
            inputs: "pppvspp",
            outputs: 3,
            body: "put_vector(i, 0u, laminar_viscosity(arg(i, 0u), arg(i, 1u), arg(i, 2u), vector(i, 3u), \
                   arg(i, 6u), arg(i, 7u), arg(i, 8u)));",
            host: Box::new(|x| {
                let f = |x: &[f64]| {
                    slots3(&laminar_viscosity::<D>(
                        x[0],
                        x[1],
                        x[2],
                        &vector(x, 3),
                        x[6],
                        x[7],
                        x[8],
                    ))
                };
                (f(x), abs_of(f, x))
            }),
        },
    ]
}

/// The momentum sums of eq. (6): two neighbours added, then the acceleration closed; out the
/// mass gradient, the neighbour terms and the acceleration.
fn momentum_term<const D: usize>() -> Term {
    Term {
        name: "MomentumSums (zero, add, acceleration)",
        inputs: "tptsvptsv",
        outputs: 9,
        body: "var sums = momentum_sums_zero();
    for (var n = 0u; n < 2u; n++) {
        let k = 9u + 14u * n;
        momentum_sums_add(&sums, arg(i, k), tensor(i, k + 1u), arg(i, k + 10u), vector(i, k + 11u));
    }
    put_vector(i, 0u, sums.mass_gradient);
    put_vector(i, 3u, sums.neighbour_terms);
    put_vector(i, 6u, momentum_sums_acceleration(sums, tensor(i, 0u)));",
        host: Box::new(|x| {
            // `sign` -1 makes every part of the sums add (with the inputs' magnitudes): the scale.
            let f = |x: &[f64], sign: f64| {
                let mut sums = MomentumSums::<D>::zero();
                for n in 0..2 {
                    let k = 9 + 14 * n;
                    sums.add(
                        x[k],
                        &tensor::<D>(x, k + 1),
                        sign * x[k + 10],
                        &vector(x, k + 11),
                    );
                }
                let mut out = slots3(&sums.mass_gradient);
                out.extend(slots3(&sums.neighbour_terms));
                out.extend(slots3(&sums.acceleration(&tensor::<D>(x, 0))));
                out
            };
            (f(x, 1.0), magnitudes(&f(&magnitudes(x), -1.0)))
        }),
    }
}

/// One case's inputs of `spec`: magnitudes log-uniform in [1/8, 8), signs where `spec` allows,
/// rounded to the precision's `real`.
fn sample(rng: &mut rand::rngs::StdRng, spec: &str, p: Precision) -> Vec<f64> {
    let mut x = Vec::new();
    for c in spec.chars() {
        let n = slots(&c.to_string());
        for _ in 0..n {
            let mut v = 2f64.powf(rng.random::<f64>() * 6.0 - 3.0);
            if c != 'p' && rng.random::<bool>() {
                v = -v;
            }
            x.push(match p {
                Precision::F32 => v as f32 as f64,
                Precision::F64 => v,
            });
        }
    }
    x
}

/// Runs every term in `D` dimensions and checks it to `tolerance` of its scale; prints the
/// largest difference of each.
fn check_terms<const D: usize>(gpu: &Gpu, tolerance: f64) {
    let mut terms = pair_terms::<D>();
    terms.push(momentum_term::<D>());
    let mut rng = rand::rngs::StdRng::seed_from_u64(17 + D as u64);
    let mut failures = Vec::new();
    for term in &terms {
        let inputs = slots(term.inputs);
        let cases: Vec<Vec<f64>> = (0..CASES)
            .map(|_| sample(&mut rng, term.inputs, gpu.precision))
            .collect();
        let flat: Vec<f64> = cases.concat();
        assert_eq!(flat.len(), CASES * inputs);
        let device = run_kernel(
            gpu,
            D,
            &kernel(term, CASES),
            "term",
            &flat,
            CASES * term.outputs,
            CASES,
        )
        .expect("kernel ran");
        let (mut largest, mut exact, mut count, mut beyond) = (0.0f64, 0, 0, 0);
        for (c, x) in cases.iter().enumerate() {
            let (values, scales) = (term.host)(x);
            for k in 0..term.outputs {
                let d = (device[c * term.outputs + k] - values[k]).abs();
                let relative = if d == 0.0 { 0.0 } else { d / scales[k] };
                largest = largest.max(relative);
                exact += usize::from(d == 0.0);
                // A NaN counts as beyond.
                beyond += usize::from(relative.is_nan() || relative > tolerance);
                count += 1;
            }
        }
        println!(
            "{} ({D}D, {:?}): largest difference {largest:.3e} of the scale, {exact}/{count} exact",
            term.name, gpu.precision
        );
        if beyond > 0 {
            failures.push(term.name);
        }
    }
    assert!(failures.is_empty(), "beyond {tolerance:e}: {failures:?}");
}

#[test]
#[cfg_attr(
    not(tisphi_gpu),
    ignore = "no GPU adapter expected: no Vulkan driver, or TISPHI_GPU_TESTS=0 (see build.rs)"
)]
fn terms_f64() {
    let gpu = gpu(Precision::F64);
    check_terms::<2>(&gpu, 1e-14);
    check_terms::<3>(&gpu, 1e-14);
}

#[test]
#[cfg_attr(
    not(tisphi_gpu),
    ignore = "no GPU adapter expected: no Vulkan driver, or TISPHI_GPU_TESTS=0 (see build.rs)"
)]
fn terms_f32() {
    let gpu = gpu(Precision::F32);
    check_terms::<2>(&gpu, 1e-6);
    check_terms::<3>(&gpu, 1e-6);
}
