//! Solving: the factorisation with failures named, the linear system handed to the dynamics,
//! static solutions with and without prescribed displacements.

use nalgebra::SMatrix;

use super::{DOF_NAMES, Element, FIXED, Model, StructureError};
use crate::dynamics::{LinearSystem, Rayleigh};
use crate::sparse::Cholesky;

impl Model {
    /// Factors a matrix on the pattern, turning a failure into a named [`StructureError`].
    pub fn factor(&self, values: &[f64]) -> Result<Cholesky, StructureError> {
        Cholesky::new(&self.pattern, values).map_err(|e| self.singular(e.row))
    }

    /// The error for a failed pivot at equation `row`.
    pub fn singular(&self, row: usize) -> StructureError {
        let (node, dof) = self.equation_dof(row);
        StructureError::Singular {
            node: self.structure.node_name(node),
            dof: DOF_NAMES[dof],
        }
    }

    /// The linear system for dynamics: stiffness, mass (lumped or consistent), damping.
    pub fn linear_system(&self, lumped: bool, damping: Rayleigh) -> LinearSystem {
        LinearSystem {
            pattern: self.pattern.clone(),
            stiffness: self.stiffness(),
            mass: self.mass(lumped),
            damping,
        }
    }

    /// Static displacements per node under nodal loads and prescribed values of fixed degrees
    /// of freedom `(node, dof, value)` (m or rad; a fixed degree of freedom not listed stays 0).
    pub fn solve_static_prescribed(
        &self,
        nodal: &[(usize, [f64; 6])],
        prescribed: &[(usize, usize, f64)],
    ) -> Result<Vec<[f64; 6]>, StructureError> {
        let mut u_fixed = vec![0.0; self.dof_index.len()];
        for &(node, dof, value) in prescribed {
            if self.dof_index.get(6 * node + dof) != Some(&FIXED) {
                return Err(StructureError::BadSupport { node, dof });
            }
            u_fixed[6 * node + dof] = value;
        }
        let mut f = self.load_vector(nodal);
        // f_free −= K_free,fixed u_fixed, element by element.
        fn lift<const D: usize>(
            model: &Model,
            nodes: &[usize],
            ke: &SMatrix<f64, D, D>,
            u_fixed: &[f64],
            f: &mut [f64],
        ) {
            let ue = SMatrix::<f64, D, 1>::from_fn(|i, _| u_fixed[6 * nodes[i / 6] + i % 6]);
            if ue.iter().all(|&v| v == 0.0) {
                return;
            }
            let fe = ke * ue;
            for i in 0..D {
                let g = model.dof_index[6 * nodes[i / 6] + i % 6];
                if g != FIXED {
                    f[g] -= fe[i];
                }
            }
        }
        for e in &self.elements {
            match e {
                Element::Quad(q, n) => lift(self, n, &q.stiffness(), &u_fixed, &mut f),
                Element::Tri(t, n) => lift(self, n, &t.stiffness(), &u_fixed, &mut f),
                Element::Beam(m, n) => lift(self, n, &m[0], &u_fixed, &mut f),
            }
        }
        let mut chol = self.factor(&self.stiffness())?;
        chol.solve_in_place(&mut f);
        let mut u = self.expand(&f);
        for &(node, dof, value) in prescribed {
            u[node][dof] = value;
        }
        Ok(u)
    }

    /// Static displacements per node under nodal loads.
    pub fn solve_static(
        &self,
        nodal: &[(usize, [f64; 6])],
    ) -> Result<Vec<[f64; 6]>, StructureError> {
        let k = self.stiffness();
        let mut chol = self.factor(&k)?;
        let mut u = self.load_vector(nodal);
        chol.solve_in_place(&mut u);
        Ok(self.expand(&u))
    }
}
