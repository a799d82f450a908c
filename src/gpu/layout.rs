//! The device layout of the integrated fields, derived from their declaration
//! ([`State::FIELDS`]): one buffer of `stride` reals per particle holding the fields in
//! declaration order, each at its offset, which the shaders receive as constants
//! (`X`, `V`, `RHO`, `SIGMA`, `EPS_EQ`, `EPS_P`, `STATE_STRIDE`). The rates of the fields follow the
//! same layout, followed by the two quantities a rate evaluation produces besides the rates: the
//! largest pair approach rate (`APPROACH`, for the time step) and the density-diffusion part of
//! the density rate (`RHO_DIFFUSION`, which the Verlet scheme lags), `RATE_STRIDE` reals in all.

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
            "const STATE_STRIDE: u32 = {}u;\nconst APPROACH: u32 = {}u;\n\
             const RHO_DIFFUSION: u32 = {}u;\nconst RATE_STRIDE: u32 = {}u;\n",
            self.stride,
            self.stride,
            self.stride + 1,
            self.rate_stride()
        );
        s
    }

    /// Reals per particle in a rate buffer: the fields' rates, the approach rate and the
    /// density-diffusion rate.
    pub fn rate_stride(&self) -> usize {
        self.stride + 2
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::{Tensor, Vector};
    use crate::particles::{Kind, Particles};

    /// The layout follows the declaration (offsets in order, stride their sum) and packing is
    /// undone by unpacking.
    #[test]
    fn layout_follows_the_declaration_and_round_trips() {
        let layout = StateLayout::new::<3>();
        let names: Vec<&str> = layout.offsets.iter().map(|(n, _)| *n).collect();
        assert_eq!(names, ["x", "v", "rho", "sigma", "eps_eq", "eps_p"]);
        let offsets: Vec<usize> = layout.offsets.iter().map(|(_, o)| *o).collect();
        assert_eq!(offsets, [0, 3, 6, 7, 16, 17]);
        assert_eq!(layout.stride, 18);
        assert!(layout.wgsl().contains("const SIGMA: u32 = 7u;"));
        let mut p = Particles::<3>::default();
        for k in 0..5 {
            let f = k as f64;
            p.push(
                Kind::Soil,
                0,
                Vector::<3>::new(f, f + 0.1, f + 0.2),
                Vector::<3>::new(-f, 1.0, 2.0),
                1000.0 + f,
                1e-6,
                Tensor::from_fn(|a, b| f * 10.0 + (3 * b + a) as f64),
                Vector::<3>::zeros(),
            );
            p.state.eps_eq[k] = 0.5 * f;
            p.state.eps_p[k] = 0.25 * f;
        }
        let packed = layout.pack(&p.state);
        assert_eq!(
            packed[18 + 7 + 3],
            10.0 + 3.0,
            "sigma(0, 1) of particle 1, column-major"
        );
        let mut back = p.clone();
        back.state
            .sigma
            .iter_mut()
            .for_each(|s| *s = Tensor::zeros());
        back.state
            .x
            .iter_mut()
            .for_each(|x| *x = Vector::<3>::zeros());
        layout.unpack(&packed, &mut back.state);
        assert_eq!(back.state.x, p.state.x);
        assert_eq!(back.state.sigma, p.state.sigma);
        assert_eq!(back.state.eps_p, p.state.eps_p);
    }
}
