//! Small linear-algebra vocabulary shared by every physics module.
//!
//! Vectors live in the simulation's dimension `D` (2 or 3). The stress tensor is always
//! a symmetric 3x3 matrix: in 2D plane strain the out-of-plane components (`sigma_zz`) evolve too,
//! while the in-plane velocity gradient is embedded into 3x3 with zero third row and column.

use nalgebra::{Matrix3, SMatrix, SVector, UnitQuaternion, Vector3};

/// A position, velocity or force in `D` dimensions.
pub type Vector<const D: usize> = SVector<f64, D>;
/// A `D x D` matrix, e.g. the velocity gradient.
pub type Matrix<const D: usize> = SMatrix<f64, D, D>;
/// A 3x3 tensor: stress, strain rate, spin.
pub type Tensor = Matrix3<f64>;

/// `t . v` restricted to the leading `D x D` block of a 3x3 tensor.
#[inline(always)]
pub fn block_mul<const D: usize>(t: &Tensor, v: &Vector<D>) -> Vector<D> {
    let mut out = Vector::<D>::zeros();
    for a in 0..D {
        let mut s = 0.0;
        for b in 0..D {
            s += t[(a, b)] * v[b];
        }
        out[a] = s;
    }
    out
}

/// Embeds a `D x D` matrix into 3x3, padding with zeros (plane strain in 2D).
#[inline(always)]
pub fn embed<const D: usize>(m: &Matrix<D>) -> Tensor {
    let mut t = Tensor::zeros();
    for a in 0..D {
        for b in 0..D {
            t[(a, b)] = m[(a, b)];
        }
    }
    t
}

/// The determinant of a `D x D` matrix (through its 3x3 embedding with ones on the padded
/// diagonal).
#[inline(always)]
pub fn determinant<const D: usize>(m: &Matrix<D>) -> f64 {
    let mut t = embed(m);
    for a in D..3 {
        t[(a, a)] = 1.0;
    }
    t.determinant()
}

/// Builds a `D`-vector from a slice, or `None` if the length is wrong.
pub fn vector_from_slice<const D: usize>(s: &[f64]) -> Option<Vector<D>> {
    (s.len() == D).then(|| Vector::<D>::from_column_slice(s))
}

/// The components of a `D`-vector padded to three (z = 0 in 2D), for output.
pub fn to_xyz<const D: usize>(v: &Vector<D>) -> [f64; 3] {
    let mut out = [0.0; 3];
    for a in 0..D {
        out[a] = v[a];
    }
    out
}

/// A `D`-vector embedded in 3D (zero third component in 2D), as a vector for cross products
/// and rotations.
#[inline(always)]
pub fn to_3d<const D: usize>(v: &Vector<D>) -> Vector3<f64> {
    Vector3::from(to_xyz(v))
}

/// The first `D` components of a 3-vector.
#[inline(always)]
pub fn from_3d<const D: usize>(v: &Vector3<f64>) -> Vector<D> {
    Vector::<D>::from_fn(|a, _| v[a])
}

/// `q` applied to a `D`-vector (in 2D `q` is a rotation about z).
#[inline(always)]
pub fn rotate<const D: usize>(q: &UnitQuaternion<f64>, v: &Vector<D>) -> Vector<D> {
    from_3d(&(q * to_3d(v)))
}

/// The integer lattice indices `first[a] .. first[a] + count[a]` of a block, x fastest.
pub fn lattice_block<const D: usize>(
    first: [i64; D],
    count: [i64; D],
) -> impl Iterator<Item = [i64; D]> {
    let total: i64 = count.iter().product();
    (0..total.max(0)).map(move |flat| {
        let mut rest = flat;
        let mut idx = [0i64; D];
        for a in 0..D {
            idx[a] = first[a] + rest % count[a];
            rest /= count[a];
        }
        idx
    })
}

/// A number the pair loops compute with: `f64`, or eight of them side by side in the lanes of
/// a SIMD register ([`Lanes`]), each lane rounded as the `f64` operations would round it. The
/// pair terms written for a `Real` give a cluster's eight particles the sums of their own rows.
pub trait Real:
    Copy
    + std::ops::Add<Output = Self>
    + std::ops::Sub<Output = Self>
    + std::ops::Mul<Output = Self>
    + std::ops::Div<Output = Self>
    + std::ops::Neg<Output = Self>
    + std::ops::AddAssign
{
    /// `x` in every lane.
    fn splat(x: f64) -> Self;
    /// The larger of the two (`other` where `self` is not a number).
    fn max(self, other: Self) -> Self;
    /// The smaller of the two (`other` where `self` is not a number).
    fn min(self, other: Self) -> Self;
    /// `|self|`.
    fn abs(self) -> Self;
    /// The square root.
    fn sqrt(self) -> Self;
    /// `then` where `a < b`, else `otherwise`, lane by lane.
    fn if_less(a: Self, b: Self, then: Self, otherwise: Self) -> Self;
}

impl Real for f64 {
    #[inline(always)]
    fn splat(x: f64) -> Self {
        x
    }
    #[inline(always)]
    fn max(self, other: Self) -> Self {
        f64::max(self, other)
    }
    #[inline(always)]
    fn min(self, other: Self) -> Self {
        f64::min(self, other)
    }
    #[inline(always)]
    fn abs(self) -> Self {
        f64::abs(self)
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        f64::sqrt(self)
    }
    #[inline(always)]
    fn if_less(a: Self, b: Self, then: Self, otherwise: Self) -> Self {
        if a < b { then } else { otherwise }
    }
}

/// Eight `f64` side by side: one 512-bit register where the build targets AVX-512.
pub type Lanes = wide::f64x8;

impl Real for Lanes {
    #[inline(always)]
    fn splat(x: f64) -> Self {
        Lanes::splat(x)
    }
    #[inline(always)]
    fn max(self, other: Self) -> Self {
        self.fast_max(other)
    }
    #[inline(always)]
    fn min(self, other: Self) -> Self {
        self.fast_min(other)
    }
    #[inline(always)]
    fn abs(self) -> Self {
        Lanes::abs(self)
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        Lanes::sqrt(self)
    }
    #[inline(always)]
    fn if_less(a: Self, b: Self, then: Self, otherwise: Self) -> Self {
        a.simd_lt(b).select(then, otherwise)
    }
}
