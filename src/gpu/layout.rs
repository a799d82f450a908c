//! The device layout of the integrated fields, derived from their declaration
//! ([`State::FIELDS`]): one buffer of `stride` reals per particle holding the fields in
//! declaration order, each at its offset, which the shaders receive as constants
//! (`X`, `V`, `RHO`, `SIGMA`, `EPS_EQ`, `EPS_P`, `STATE_STRIDE`). The rates of the fields follow the
//! same layout, with the approach rate after them (`RATE_STRIDE = STATE_STRIDE + 1`).

use crate::particles::{FieldInfo, FieldValue, FieldVisitor, FieldVisitorMut, State};

/// Offsets of the fields in a particle's record, and the record's length, in reals.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct StateLayout {
    /// Name and offset of each field, in declaration order.
    pub offsets: Vec<(&'static str, usize)>,
    /// Reals per particle.
    pub stride: usize,
}

impl StateLayout {
    /// The layout of the declared fields in `D` dimensions.
    pub fn new<const D: usize>() -> StateLayout {
        let mut offsets = Vec::new();
        let mut at = 0;
        for f in State::<D>::FIELDS {
            offsets.push((f.name, at));
            at += f.shape.components(D);
        }
        StateLayout {
            offsets,
            stride: at,
        }
    }

    /// The WGSL constants of the layout.
    pub fn wgsl(&self) -> String {
        let mut s = String::new();
        for (name, at) in &self.offsets {
            s += &format!("const {}: u32 = {at}u;\n", name.to_uppercase());
        }
        s += &format!(
            "const STATE_STRIDE: u32 = {}u;\nconst RATE_STRIDE: u32 = {}u;\n",
            self.stride,
            self.stride + 1
        );
        s
    }

    /// The fields of `state` as one array of records.
    pub fn pack<const D: usize>(&self, state: &State<D>) -> Vec<f64> {
        let mut out = vec![0.0; self.stride * state.len()];
        let mut packer = Packer {
            out: &mut out,
            stride: self.stride,
            at: 0,
        };
        state.visit(&mut packer);
        out
    }

    /// Writes the records of `packed` into the fields of `state` (of the same length).
    pub fn unpack<const D: usize>(&self, packed: &[f64], state: &mut State<D>) {
        let mut unpacker = Unpacker {
            packed,
            stride: self.stride,
            at: 0,
        };
        state.visit_mut(&mut unpacker);
    }
}

struct Packer<'a> {
    out: &'a mut [f64],
    stride: usize,
    at: usize,
}

impl FieldVisitor for Packer<'_> {
    fn visit<T: FieldValue>(&mut self, _: &FieldInfo, values: &[T]) {
        let k = T::zero().components().len();
        for (i, v) in values.iter().enumerate() {
            self.out[i * self.stride + self.at..][..k].copy_from_slice(v.components());
        }
        self.at += k;
    }
}

struct Unpacker<'a> {
    packed: &'a [f64],
    stride: usize,
    at: usize,
}

impl FieldVisitorMut for Unpacker<'_> {
    fn visit<T: FieldValue>(&mut self, _: &FieldInfo, values: &mut Vec<T>) {
        let k = T::zero().components().len();
        for (i, v) in values.iter_mut().enumerate() {
            v.components_mut()
                .copy_from_slice(&self.packed[i * self.stride + self.at..][..k]);
        }
        self.at += k;
    }
}
