//! Assembly: each element's matrices added onto the pattern of the free degrees of freedom
//! (stiffness, consistent or lumped mass, nodal loads), the pattern itself, and a beam's
//! matrices with its offsets as rigid links.

use nalgebra::{SMatrix, Vector3};

use super::{Beam, Element, FIXED, Model, Structure};
use crate::beam::{self, Matrix12};
use crate::sparse::Pattern;

impl Model {
    /// Adds an element matrix into `values` on the pattern.
    fn scatter<const D: usize>(
        &self,
        nodes: &[usize],
        ke: &SMatrix<f64, D, D>,
        values: &mut [f64],
    ) {
        for i in 0..D {
            let gi = self.dof_index[6 * nodes[i / 6] + i % 6];
            if gi == FIXED {
                continue;
            }
            for j in 0..D {
                let gj = self.dof_index[6 * nodes[j / 6] + j % 6];
                if gj == FIXED {
                    continue;
                }
                let k = self.pattern.position(gi, gj).expect("in the pattern");
                values[k] += ke[(i, j)];
            }
        }
    }

    /// The stiffness on the free degrees of freedom (values on [`Model::pattern`]).
    pub fn stiffness(&self) -> Vec<f64> {
        let mut values = vec![0.0; self.pattern.nnz()];
        for e in &self.elements {
            match e {
                Element::Quad(q, n) => self.scatter(n, &q.stiffness(), &mut values),
                Element::Tri(t, n) => self.scatter(n, &t.stiffness(), &mut values),
                Element::Beam(m, n) => self.scatter(n, &m[0], &mut values),
            }
        }
        values
    }

    /// The mass on the free degrees of freedom, consistent or lumped.
    pub fn mass(&self, lumped: bool) -> Vec<f64> {
        let mut values = vec![0.0; self.pattern.nnz()];
        for e in &self.elements {
            match e {
                Element::Quad(q, n) => self.scatter(n, &q.mass(lumped), &mut values),
                Element::Tri(t, n) => self.scatter(n, &t.mass(lumped), &mut values),
                Element::Beam(m, n) => self.scatter(n, &m[if lumped { 2 } else { 1 }], &mut values),
            }
        }
        for m in &self.structure.point_masses {
            let block =
                SMatrix::<f64, 6, 6>::from_fn(
                    |r, c| {
                        if r < 3 && c < 3 { m.mass_kg[r][c] } else { 0.0 }
                    },
                );
            self.scatter(&[m.node], &block, &mut values);
        }
        values
    }

    /// Nodal loads (force N and moment N·m in global axes, per node) as a vector on the free
    /// degrees of freedom; loads on fixed ones go to the support.
    pub fn load_vector(&self, nodal: &[(usize, [f64; 6])]) -> Vec<f64> {
        let mut f = vec![0.0; self.free_dofs];
        for (node, load) in nodal {
            for (d, v) in load.iter().enumerate() {
                let g = self.dof_index[6 * node + d];
                if g != FIXED {
                    f[g] += v;
                }
            }
        }
        f
    }
}

/// Global stiffness, consistent mass and lumped mass of a beam, with its offset as rigid links:
/// u_axis = u_node + θ × e.
pub(super) fn beam_matrices(s: &Structure, b: &Beam) -> Option<[Matrix12; 3]> {
    let section = &s.beam_sections[b.section];
    let off = Vector3::from(b.offset_m);
    let ends = b.nodes.map(|i| (Vector3::from(s.nodes[i]) + off).into());
    let (r, l) = beam::local_axes(ends[0], ends[1], b.up)?;
    let mut link = Matrix12::identity();
    let skew = -off.cross_matrix();
    link.fixed_view_mut::<3, 3>(0, 3).copy_from(&skew);
    link.fixed_view_mut::<3, 3>(6, 9).copy_from(&skew);
    let global = |m: &Matrix12| {
        let g = beam::to_global(m, &r);
        link.transpose() * g * link
    };
    Some([
        global(&beam::local_stiffness(section, l)),
        global(&beam::local_mass(section, l, false)),
        global(&beam::local_mass(section, l, true)),
    ])
}

/// The pattern of node-to-node coupling through elements, on the free degrees of freedom.
pub(super) fn pattern(n: usize, elements: &[Element], dof_index: &[usize], free: usize) -> Pattern {
    let mut neighbours: Vec<Vec<usize>> = vec![Vec::new(); n];
    for e in elements {
        let nodes = e.nodes();
        for &a in nodes {
            neighbours[a].extend_from_slice(nodes);
        }
    }
    let mut columns = vec![Vec::new(); free];
    for (a, list) in neighbours.iter_mut().enumerate() {
        list.sort_unstable();
        list.dedup();
        let rows: Vec<usize> = list
            .iter()
            .flat_map(|&b| (0..6).map(move |d| 6 * b + d))
            .filter_map(|d| (dof_index[d] != FIXED).then_some(dof_index[d]))
            .collect();
        for d in 0..6 {
            let g = dof_index[6 * a + d];
            if g != FIXED {
                columns[g] = rows.clone();
            }
        }
    }
    Pattern::from_columns(&columns)
}
