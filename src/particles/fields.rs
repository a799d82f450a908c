//! The integrated particle fields, declared once.
//!
//! [`integrated_fields!`] takes the list of fields a time integrator advances (name, value type,
//! unit, meaning) and derives from it everything that has to follow each field: the state
//! arrays ([`State`](super::State)), their rates ([`Rates`](super::Rates)), the parallel copy and
//! the reordering by cell, a visitor over the fields in declaration order (which the checkpoint
//! writes and reads, and which gives a GPU backend its buffer layout), and the table
//! [`State::FIELDS`](super::State::FIELDS) of names, shapes, units and output columns (which
//! `final.csv` and the ParaView frames write). Adding a field is one line of the declaration in
//! `particles/mod.rs` plus the physics that sets it.

use crate::math::{Tensor, Vector};

/// The shape of a field's value per particle, and how it is written to the output files.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Shape {
    /// One number; one column.
    Scalar,
    /// One component per dimension; three columns (x, y, z; z zero in 2D).
    Vector,
    /// A 3x3 tensor (also in 2D, for the out-of-plane stress of plane strain); seven columns:
    /// the mean pressure `-tr/3`, then the independent components of the symmetric tensor
    /// `xx, yy, zz, xy, xz, yz`.
    Tensor,
}

impl Shape {
    /// Numbers per particle in `d` dimensions.
    pub fn components(self, d: usize) -> usize {
        match self {
            Shape::Scalar => 1,
            Shape::Vector => d,
            Shape::Tensor => 9,
        }
    }

    /// Columns in the output files.
    pub fn output_columns(self) -> usize {
        match self {
            Shape::Scalar => 1,
            Shape::Vector => 3,
            Shape::Tensor => 7,
        }
    }

    /// The values of the output columns of one value given by its `components` (column-major
    /// for a tensor), into `out`; returns how many.
    pub fn output_values(self, components: &[f64], out: &mut [f64; 7]) -> usize {
        match self {
            Shape::Scalar => out[0] = components[0],
            Shape::Vector => {
                *out = [0.0; 7];
                out[..components.len()].copy_from_slice(components);
            }
            Shape::Tensor => {
                let c = components;
                // The trace summed from zero, as `Tensor::trace` and so `mean_pressure` sum it
                // (a zero stress keeps the sign of its zero).
                let trace = 0.0 + c[0] + c[4] + c[8];
                *out = [-trace / 3.0, c[0], c[4], c[8], c[3], c[6], c[7]];
            }
        }
        self.output_columns()
    }
}

/// What the declaration says of one field.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct FieldInfo {
    /// Name, as in the code and in files.
    pub name: &'static str,
    /// Shape of the value.
    pub shape: Shape,
    /// SI unit (`1` for a pure number).
    pub unit: &'static str,
    /// Meaning.
    pub doc: &'static str,
    /// Names of its columns in `final.csv` and of its arrays in ParaView files
    /// ([`Shape::output_columns`] of them).
    pub columns: &'static [&'static str],
    /// For a vector field, the name of its three-component ParaView array (`Points`: the
    /// points themselves); else `None`, the columns being written as scalar arrays.
    pub array: Option<&'static str>,
}

/// A value a field holds per particle: its numbers are contiguous `f64`s (column-major for a
/// tensor), which is how checkpoints store them and how a GPU buffer lays them out.
pub trait FieldValue: Copy + Send + Sync + 'static {
    /// The shape.
    const SHAPE: Shape;
    /// The zero value.
    fn zero() -> Self;
    /// The numbers.
    fn components(&self) -> &[f64];
    /// The numbers, to write.
    fn components_mut(&mut self) -> &mut [f64];
}

impl FieldValue for f64 {
    const SHAPE: Shape = Shape::Scalar;
    fn zero() -> Self {
        0.0
    }
    fn components(&self) -> &[f64] {
        std::slice::from_ref(self)
    }
    fn components_mut(&mut self) -> &mut [f64] {
        std::slice::from_mut(self)
    }
}

impl<const D: usize> FieldValue for Vector<D> {
    const SHAPE: Shape = Shape::Vector;
    fn zero() -> Self {
        Vector::<D>::zeros()
    }
    fn components(&self) -> &[f64] {
        self.as_slice()
    }
    fn components_mut(&mut self) -> &mut [f64] {
        self.as_mut_slice()
    }
}

impl FieldValue for Tensor {
    const SHAPE: Shape = Shape::Tensor;
    fn zero() -> Self {
        Tensor::zeros()
    }
    fn components(&self) -> &[f64] {
        self.as_slice()
    }
    fn components_mut(&mut self) -> &mut [f64] {
        self.as_mut_slice()
    }
}

/// Visits the fields of a state in declaration order.
pub trait FieldVisitor {
    /// Called once per field.
    fn visit<T: FieldValue>(&mut self, info: &FieldInfo, values: &[T]);
}

/// Visits the fields of a state in declaration order, to change them.
pub trait FieldVisitorMut {
    /// Called once per field.
    fn visit<T: FieldValue>(&mut self, info: &FieldInfo, values: &mut Vec<T>);
}

/// `v[k] <- v[order[k]]`, through the reusable buffer `buf`.
pub fn gather<T: Copy + Send + Sync>(v: &mut Vec<T>, order: &[u32], buf: &mut Vec<T>) {
    buf.clear();
    buf.extend(order.iter().map(|&k| v[k as usize]));
    std::mem::swap(v, buf);
}

/// Keeps the elements `v[i]` with `keep[i]`, in order.
pub fn retain<T>(v: &mut Vec<T>, keep: &[bool]) {
    let mut i = 0;
    v.retain(|_| {
        i += 1;
        keep[i - 1]
    });
}

/// Runs the expressions as parallel tasks of nested `rayon::join`s, which keep their jobs on the
/// stack (so a step allocates nothing).
macro_rules! join_all {
    ($e:expr) => {
        $e
    };
    ($e:expr, $($rest:expr),+) => {
        rayon::join(|| $e, || join_all!($($rest),+))
    };
}

/// Declares the integrated fields: `State`, `Rates` (the same fields plus `rho_diffusion` and
/// `approach`), `StateScratch` (a reordering buffer per field) and their methods.
macro_rules! integrated_fields {
    ($first:ident : $first_ty:ty [$first_unit:literal] $first_doc:literal
        columns($($first_col:literal),+) $(array($first_array:literal))?,
     $($name:ident : $ty:ty [$unit:literal] $doc:literal
        columns($($col:literal),+) $(array($array:literal))?),* $(,)?) => {
        /// The fields a time integrator advances (declared in `particles/mod.rs`).
        #[derive(Clone, Debug, Default)]
        pub struct State<const D: usize> {
            #[doc = concat!($first_doc, ", ", $first_unit, ".")]
            pub $first: Vec<$first_ty>,
            $(#[doc = concat!($doc, ", ", $unit, ".")] pub $name: Vec<$ty>,)*
        }

        /// Time derivatives of the [`State`] fields, and two by-products of their evaluation.
        #[derive(Clone, Debug, Default)]
        pub struct Rates<const D: usize> {
            #[doc = concat!("Rate of: ", $first_doc, ".")]
            pub $first: Vec<$first_ty>,
            $(#[doc = concat!("Rate of: ", $doc, ".")] pub $name: Vec<$ty>,)*
            /// The part of `rho` that is density diffusion (already included in `rho`), which
            /// the Verlet scheme treats apart.
            pub rho_diffusion: Vec<f64>,
            /// Largest pair approach rate `|mu_ij|` of each particle, m/s, for the time step.
            pub approach: Vec<f64>,
        }

        /// One reordering buffer per field of [`State`], kept between reorderings.
        #[derive(Debug, Default)]
        pub struct StateScratch<const D: usize> {
            $first: Vec<$first_ty>,
            $($name: Vec<$ty>,)*
        }

        /// One particle's fields, to change: what the integrators' updates write
        /// ([`State::par_for_each_mut`], [`Rates::par_for_each_mut`]).
        pub struct FieldsMut<'a, const D: usize> {
            #[doc = concat!($first_doc, ".")]
            pub $first: &'a mut $first_ty,
            $(#[doc = concat!($doc, ".")] pub $name: &'a mut $ty,)*
        }

        impl<const D: usize> FieldsMut<'_, D> {
            /// Every field `phi = base + a k` of particle `i`.
            #[inline(always)]
            pub fn advance_from(&mut self, base: &State<D>, rates: &Rates<D>, i: usize, a: f64) {
                *self.$first = base.$first[i] + rates.$first[i] * a;
                $(*self.$name = base.$name[i] + rates.$name[i] * a;)*
            }

            /// Every field `phi += a k` of particle `i`, the velocity's too only if
            /// `VELOCITY` (a drift after a kick leaves it).
            #[inline(always)]
            pub fn add_scaled<const VELOCITY: bool>(&mut self, rates: &Rates<D>, i: usize, a: f64) {
                if VELOCITY || stringify!($first) != "v" {
                    *self.$first += rates.$first[i] * a;
                }
                $(if VELOCITY || stringify!($name) != "v" {
                    *self.$name += rates.$name[i] * a;
                })*
            }

            /// Every field `s = c s + w k` of particle `i` (a sum of rates).
            #[inline(always)]
            pub fn accumulate_from(&mut self, c: f64, rates: &Rates<D>, i: usize, w: f64) {
                *self.$first = *self.$first * c + rates.$first[i] * w;
                $(*self.$name = *self.$name * c + rates.$name[i] * w;)*
            }
        }

        impl<const D: usize> State<D> {
            /// Names, shapes, units and meanings of the fields, in declaration order.
            pub const FIELDS: &'static [FieldInfo] = &[
                FieldInfo {
                    name: stringify!($first),
                    shape: <$first_ty as FieldValue>::SHAPE,
                    unit: $first_unit,
                    doc: $first_doc,
                    columns: &[$($first_col),+],
                    array: optional!($($first_array)?),
                },
                $(FieldInfo {
                    name: stringify!($name),
                    shape: <$ty as FieldValue>::SHAPE,
                    unit: $unit,
                    doc: $doc,
                    columns: &[$($col),+],
                    array: optional!($($array)?),
                },)*
            ];

            /// Number of particles.
            pub fn len(&self) -> usize {
                self.$first.len()
            }

            /// Whether there are no particles.
            pub fn is_empty(&self) -> bool {
                self.$first.is_empty()
            }

            /// Copies `other` into `self` without reallocating (same length), one parallel task
            /// per field.
            pub fn copy_from(&mut self, other: &State<D>) {
                join_all!(
                    self.$first.copy_from_slice(&other.$first)
                    $(, self.$name.copy_from_slice(&other.$name))*
                );
            }

            /// Sets every field of particle `i` to those of particle `j` of `other`.
            pub fn copy_row(&mut self, i: usize, other: &State<D>, j: usize) {
                self.$first[i] = other.$first[j];
                $(self.$name[i] = other.$name[j];)*
            }

            /// Reorders every field so that particle `order[k]` moves to slot `k`, one parallel
            /// task per field, through `scratch` (no allocation once warmed up).
            pub fn gather(&mut self, order: &[u32], scratch: &mut StateScratch<D>) {
                join_all!(
                    gather(&mut self.$first, order, &mut scratch.$first)
                    $(, gather(&mut self.$name, order, &mut scratch.$name))*
                );
            }

            /// Calls `f` with each particle's index and fields, in parallel over chunks of at
            /// least `min_len` particles.
            pub fn par_for_each_mut(
                &mut self,
                min_len: usize,
                f: impl Fn(usize, FieldsMut<'_, D>) + Send + Sync,
            ) {
                use rayon::prelude::*;
                (self.$first.par_iter_mut(), $(self.$name.par_iter_mut()),*)
                    .into_par_iter()
                    .enumerate()
                    .with_min_len(min_len)
                    .for_each(|(i, ($first, $($name),*))| f(i, FieldsMut { $first, $($name),* }));
            }

            /// Calls the visitor on every field in declaration order.
            pub fn visit(&self, visitor: &mut impl FieldVisitor) {
                let mut fields = Self::FIELDS.iter();
                visitor.visit(fields.next().expect("declared"), &self.$first);
                $(visitor.visit(fields.next().expect("declared"), &self.$name);)*
            }

            /// Calls the visitor on every field in declaration order, to change it.
            pub fn visit_mut(&mut self, visitor: &mut impl FieldVisitorMut) {
                let mut fields = Self::FIELDS.iter();
                visitor.visit(fields.next().expect("declared"), &mut self.$first);
                $(visitor.visit(fields.next().expect("declared"), &mut self.$name);)*
            }

            /// Keeps the particles `i` with `keep[i]`, in order.
            pub fn retain(&mut self, keep: &[bool]) {
                retain(&mut self.$first, keep);
                $(retain(&mut self.$name, keep);)*
            }

            /// Appends one particle's values, the fields not given zero.
            fn push_zero(&mut self) {
                self.$first.push(<$first_ty as FieldValue>::zero());
                $(self.$name.push(<$ty as FieldValue>::zero());)*
            }
        }

        impl<const D: usize> Rates<D> {
            /// Calls `f` with each particle's index and the rates of its fields (not the two
            /// by-products), in parallel over chunks of at least `min_len` particles.
            pub fn par_for_each_mut(
                &mut self,
                min_len: usize,
                f: impl Fn(usize, FieldsMut<'_, D>) + Send + Sync,
            ) {
                use rayon::prelude::*;
                (self.$first.par_iter_mut(), $(self.$name.par_iter_mut()),*)
                    .into_par_iter()
                    .enumerate()
                    .with_min_len(min_len)
                    .for_each(|(i, ($first, $($name),*))| f(i, FieldsMut { $first, $($name),* }));
            }

            /// Zeroed rates for `n` particles.
            pub fn zeros(n: usize) -> Self {
                Rates {
                    $first: vec![<$first_ty as FieldValue>::zero(); n],
                    $($name: vec![<$ty as FieldValue>::zero(); n],)*
                    rho_diffusion: vec![0.0; n],
                    approach: vec![0.0; n],
                }
            }
        }
    };
}

/// `Some(value)`, or `None` without one.
macro_rules! optional {
    () => {
        None
    };
    ($value:literal) => {
        Some($value)
    };
}

pub(crate) use {integrated_fields, join_all, optional};
