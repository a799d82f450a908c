//! Smoothing kernels `W(r, h)` with compact support `2h` and their radial derivatives.
//!
//! Both kernels are normalised so that their integral over the plane (2D) or space (3D) is one.
//! The default is the Wendland C2 kernel (Wendland 1995), whose non-negative Fourier transform
//! suppresses the pairing instability (Bui & Nguyen 2021, as adopted in the tiSPHi paper, section 2.2).

pub mod linear_fit;

/// The device shaders of the kernel's approximations.
pub mod shaders {
    /// The least-squares plane of [`super::linear_fit`].
    pub const LINEAR_FIT: &str = include_str!("shaders/linear_fit.wgsl");
}

use crate::math::{Real, Vector};
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// Which kernel function to use.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum KernelKind {
    /// Wendland C2: `W = a (1 - q/2)^4 (1 + 2q)` for `q = r/h < 2`.
    WendlandC2,
    /// Monaghan's cubic B-spline, support `2h`.
    CubicSpline,
}

/// A kernel of fixed smoothing length in a given dimension.
#[derive(Clone, Copy, Debug)]
pub struct Kernel {
    kind: KernelKind,
    h: f64,
    inv_h: f64,
    /// Normalisation constant `alpha_D`.
    norm: f64,
}

impl Kernel {
    /// A kernel of smoothing length `h` in `dimension` (2 or 3) dimensions.
    pub fn new(kind: KernelKind, h: f64, dimension: usize) -> Self {
        let hd = h.powi(dimension as i32);
        let norm = match (kind, dimension) {
            (KernelKind::WendlandC2, 2) => 7.0 / (4.0 * PI * hd),
            (KernelKind::WendlandC2, 3) => 21.0 / (16.0 * PI * hd),
            (KernelKind::CubicSpline, 2) => 10.0 / (7.0 * PI * hd),
            (KernelKind::CubicSpline, 3) => 1.0 / (PI * hd),
            _ => panic!("kernels are defined in 2 and 3 dimensions only"),
        };
        Kernel {
            kind,
            h,
            inv_h: 1.0 / h,
            norm,
        }
    }

    /// The normalisation constant `alpha_D` (the kernel's value at `r = 0`).
    pub fn normalisation(&self) -> f64 {
        self.norm
    }

    /// Smoothing length `h`.
    pub fn smoothing_length(&self) -> f64 {
        self.h
    }

    /// Radius beyond which the kernel vanishes: `2h` for both kernels.
    pub fn support_radius(&self) -> f64 {
        2.0 * self.h
    }

    /// `W(r)`: [`Kernel::value_of`], and zero beyond the support however far (an infinite `r`
    /// included).
    #[inline(always)]
    pub fn value(&self, r: f64) -> f64 {
        if r * self.inv_h >= 2.0 {
            0.0
        } else {
            self.value_of(r)
        }
    }

    /// `W(r)` in lanes (or for one `f64`), without a branch: [`Kernel::value`] wherever `r` is
    /// finite.
    #[inline(always)]
    pub fn value_of<T: Real>(&self, r: T) -> T {
        match self.kind {
            KernelKind::WendlandC2 => {
                let q = r * T::splat(self.inv_h);
                let t = (T::splat(1.0) - T::splat(0.5) * q).max(T::splat(0.0));
                let t2 = t * t;
                T::splat(self.norm) * t2 * t2 * (T::splat(1.0) + T::splat(2.0) * q)
            }
            KernelKind::CubicSpline => self.cubic_value_and_derivative(r).0,
        }
    }

    /// `dW/dr`, non-positive everywhere.
    #[inline(always)]
    pub fn derivative(&self, r: f64) -> f64 {
        let q = r * self.inv_h;
        match self.kind {
            KernelKind::WendlandC2 => {
                if q >= 2.0 {
                    0.0
                } else {
                    let t = 1.0 - 0.5 * q;
                    -5.0 * self.norm * self.inv_h * q * t * t * t
                }
            }
            KernelKind::CubicSpline => self.cubic_value_and_derivative(r).1,
        }
    }

    /// Which kernel this is.
    pub fn kind(&self) -> KernelKind {
        self.kind
    }

    /// [`Kernel::value_and_gradient_factor`] of the Wendland C2 kernel (whatever `kind` is),
    /// without a branch: `1 - q/2` is clamped at zero, which gives zero beyond the support.
    #[inline(always)]
    pub fn wendland_value_and_gradient_factor<T: Real>(&self, r: T) -> (T, T) {
        let q = r * T::splat(self.inv_h);
        let t = (T::splat(1.0) - T::splat(0.5) * q).max(T::splat(0.0));
        let t3 = t * t * t;
        (
            T::splat(self.norm) * t3 * t * (T::splat(1.0) + T::splat(2.0) * q),
            T::splat(-5.0 * self.norm * self.inv_h * self.inv_h) * t3,
        )
    }

    /// `(W(r), dW/dr)` of the cubic spline (whatever `kind` is): each piece computed and the
    /// one of `q = r/h` kept (`q < 1`, `1 <= q < 2`, beyond the support), so that it runs in
    /// lanes.
    #[inline(always)]
    fn cubic_value_and_derivative<T: Real>(&self, r: T) -> (T, T) {
        let (zero, one, two) = (T::splat(0.0), T::splat(1.0), T::splat(2.0));
        let q = r * T::splat(self.inv_h);
        let t = two - q;
        let outer_w = T::splat(self.norm * 0.25) * t * t * t;
        let inner_w =
            T::splat(self.norm) * (one - T::splat(1.5) * q * q + T::splat(0.75) * q * q * q);
        let outer_dw = T::splat(-0.75 * self.norm * self.inv_h) * t * t;
        let inner_dw =
            T::splat(self.norm * self.inv_h) * (T::splat(-3.0) * q + T::splat(2.25) * q * q);
        (
            T::if_less(q, one, inner_w, T::if_less(q, two, outer_w, zero)),
            T::if_less(q, one, inner_dw, T::if_less(q, two, outer_dw, zero)),
        )
    }

    /// [`Kernel::value_and_gradient_factor`] of the cubic spline (whatever `kind` is), without
    /// a branch.
    #[inline(always)]
    pub fn cubic_value_and_gradient_factor<T: Real>(&self, r: T) -> (T, T) {
        let (w, dw) = self.cubic_value_and_derivative(r);
        let zero = T::splat(0.0);
        (w, T::if_less(zero, r, dw / r, zero))
    }

    /// `(W(r), (dW/dr)/r)`: the value and the factor that turns `r_ij` into `grad_i W_ij`.
    /// For the Wendland kernel the factor needs no division, since `q/r = 1/h`.
    #[inline(always)]
    pub fn value_and_gradient_factor<T: Real>(&self, r: T) -> (T, T) {
        match self.kind {
            KernelKind::WendlandC2 => self.wendland_value_and_gradient_factor(r),
            KernelKind::CubicSpline => self.cubic_value_and_gradient_factor(r),
        }
    }

    /// `grad_i W(x_i - x_j)` given `r_ij = x_i - x_j` and its length `r`.
    #[inline(always)]
    pub fn gradient<const D: usize>(&self, r_ij: &Vector<D>, r: f64) -> Vector<D> {
        if r <= 0.0 {
            return Vector::<D>::zeros();
        }
        r_ij * (self.derivative(r) / r)
    }
}

/// Evaluates `$body` with `$f` bound to the kernel's `(W(r), (dW/dr)/r)` as a closure the
/// compiler inlines into a pair loop, of distances `f64` or those of another [`Real`] given as
/// `|f: Lanes|`. The kernel is chosen once, outside the loop.
#[macro_export]
macro_rules! with_kernel_function {
    ($kernel:expr, |$f:ident| $body:expr) => {
        $crate::with_kernel_function!($kernel, |$f: f64| $body)
    };
    ($kernel:expr, |$f:ident: $t:ty| $body:expr) => {{
        let kernel: &$crate::kernel::Kernel = $kernel;
        match kernel.kind() {
            $crate::kernel::KernelKind::WendlandC2 => {
                let $f = |r: $t| kernel.wendland_value_and_gradient_factor(r);
                $body
            }
            $crate::kernel::KernelKind::CubicSpline => {
                let $f = |r: $t| kernel.cubic_value_and_gradient_factor(r);
                $body
            }
        }
    }};
}

#[cfg(test)]
mod tests;
