//! The output of the integrated fields, derived from their declaration
//! ([`State::FIELDS`](crate::particles::State::FIELDS)): each field's
//! [`FieldInfo::columns`](crate::particles::FieldInfo::columns), with the values of
//! [`Shape::output_values`], as the columns of `final.csv` and the arrays of a ParaView frame.

use crate::particles::{FieldInfo, FieldValue, FieldVisitor, Shape, State};

/// The column names of the integrated fields, in declaration order.
pub fn field_columns<const D: usize>() -> impl Iterator<Item = &'static str> {
    State::<D>::FIELDS
        .iter()
        .flat_map(|f| f.columns.iter().copied())
}

/// Appends the output values of particle `i`'s fields to `out`, in the order of
/// [`field_columns`].
pub fn particle_values<const D: usize>(state: &State<D>, i: usize, out: &mut Vec<f64>) {
    struct Row<'a> {
        i: usize,
        out: &'a mut Vec<f64>,
    }
    impl FieldVisitor for Row<'_> {
        fn visit<T: FieldValue>(&mut self, info: &FieldInfo, values: &[T]) {
            let mut buffer = [0.0; 7];
            let k = info
                .shape
                .output_values(values[self.i].components(), &mut buffer);
            self.out.extend_from_slice(&buffer[..k]);
        }
    }
    state.visit(&mut Row { i, out });
}

/// One array of a ParaView frame.
#[derive(Clone, Debug, PartialEq)]
pub enum FieldArray {
    /// The positions (three per particle).
    Points(Vec<f64>),
    /// A three-component array.
    Vector(&'static str, Vec<f64>),
    /// A scalar array.
    Scalar(&'static str, Vec<f64>),
}

/// The arrays of the integrated fields, in declaration order: a vector field with an
/// [`FieldInfo::array`] name as one three-component array (`Points`: the points), every other
/// field as one scalar array per column.
pub fn field_arrays<const D: usize>(state: &State<D>) -> Vec<FieldArray> {
    struct Arrays(Vec<FieldArray>);
    impl FieldVisitor for Arrays {
        fn visit<T: FieldValue>(&mut self, info: &FieldInfo, values: &[T]) {
            let columns = info.shape.output_columns();
            let mut table = vec![Vec::with_capacity(values.len()); columns];
            let mut buffer = [0.0; 7];
            for v in values {
                info.shape.output_values(v.components(), &mut buffer);
                for (column, value) in table.iter_mut().zip(buffer) {
                    column.push(value);
                }
            }
            match (info.shape, info.array) {
                (Shape::Vector, Some(name)) => {
                    let xyz = (0..values.len())
                        .flat_map(|i| table.iter().map(move |c| c[i]))
                        .collect();
                    self.0.push(match name {
                        "Points" => FieldArray::Points(xyz),
                        _ => FieldArray::Vector(name, xyz),
                    });
                }
                _ => {
                    for (name, column) in info.columns.iter().zip(table) {
                        self.0.push(FieldArray::Scalar(name, column));
                    }
                }
            }
        }
    }
    let mut arrays = Arrays(Vec::new());
    state.visit(&mut arrays);
    arrays.0
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::{Tensor, Vector};
    use crate::particles::{Kind, Particles};

    /// Every field names as many columns as its shape writes, the names are unique, and a
    /// particle's values come out in the order of the names (a 2D vector padded with z = 0, a
    /// tensor as its mean pressure and six components).
    #[test]
    fn columns_follow_the_declaration() {
        for f in State::<2>::FIELDS {
            assert_eq!(f.columns.len(), f.shape.output_columns(), "{}", f.name);
            assert_eq!(f.array.is_some(), f.shape == Shape::Vector, "{}", f.name);
        }
        let names: Vec<&str> = field_columns::<2>().collect();
        let unique: std::collections::BTreeSet<&str> = names.iter().copied().collect();
        assert_eq!(unique.len(), names.len());
        let mut p = Particles::<2>::default();
        let sigma = Tensor::new(-1.0, 2.0, 3.0, 2.0, -5.0, 6.0, 3.0, 6.0, -9.0);
        p.push(
            Kind::Soil,
            0,
            Vector::<2>::new(0.5, 0.25),
            Vector::<2>::new(-1.0, 2.0),
            1800.0,
            1e-4,
            sigma,
            Vector::<2>::zeros(),
        );
        p.state.eps_eq[0] = 0.125;
        p.state.eps_p[0] = 0.0625;
        let mut row = Vec::new();
        particle_values(&p.state, 0, &mut row);
        let expect = [
            0.5, 0.25, 0.0, -1.0, 2.0, 0.0, 1800.0, 5.0, -1.0, -5.0, -9.0, 2.0, 3.0, 6.0, 0.125,
            0.0625,
        ];
        assert_eq!(row, expect);
        let arrays = field_arrays(&p.state);
        assert_eq!(arrays[0], FieldArray::Points(vec![0.5, 0.25, 0.0]));
        assert_eq!(
            arrays[1],
            FieldArray::Vector("velocity", vec![-1.0, 2.0, 0.0])
        );
        assert_eq!(arrays[3], FieldArray::Scalar("p", vec![5.0]));
    }
}
