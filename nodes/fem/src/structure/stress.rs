//! Stress recovery: the rows that turn the free displacements into a shell's surface
//! stresses at a point (the hot spots' read-out points, paper §3.2).

use super::{Element, FIXED, Model};
use crate::dynamics::SparseVector;

impl Model {
    /// The surface stresses of shell `element` at natural coordinates (ξ, η) (ignored for a
    /// triangle, whose stresses are constant) as six rows over the free degrees of freedom:
    /// σx, σy, τxy at the bottom, then the top, in the element's local axes (Pa per m or rad).
    /// `None` for a beam.
    pub fn stress_rows(&self, element: usize, xi: f64, eta: f64) -> Option<[SparseVector; 6]> {
        let (op, nodes): (Vec<[f64; 6]>, &[usize]) = match &self.elements[element] {
            Element::Quad(q, n) => {
                let m = q.stress_operator(xi, eta);
                (
                    (0..24)
                        .map(|c| std::array::from_fn(|r| m[(r, c)]))
                        .collect(),
                    n,
                )
            }
            Element::Tri(t, n) => {
                let m = t.stress_operator();
                (
                    (0..18)
                        .map(|c| std::array::from_fn(|r| m[(r, c)]))
                        .collect(),
                    n,
                )
            }
            Element::Beam(..) => return None,
        };
        Some(std::array::from_fn(|r| {
            op.iter()
                .enumerate()
                .filter_map(|(c, column)| {
                    let g = self.dof_index[6 * nodes[c / 6] + c % 6];
                    (g != FIXED && column[r] != 0.0).then_some((g, column[r]))
                })
                .collect()
        }))
    }
}
