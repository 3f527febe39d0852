//! A frame of beams assembled densely (nalgebra): static response and natural modes. For the
//! element tests and small structures; the hull model will use faer's sparse solvers.
//!
//! Six degrees of freedom per node (u, v, w, θx, θy, θz in global axes); a fixed degree of
//! freedom is removed before solving.

use nalgebra::{DMatrix, DVector, SymmetricEigen};

use crate::beam::{BeamSection, local_axes, local_mass, local_stiffness, to_global};

/// One beam of a frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FrameBeam {
    /// First node.
    pub a: usize,
    /// Second node.
    pub b: usize,
    /// Section and material.
    pub section: BeamSection,
    /// A vector not along the beam that fixes its local y axis.
    pub up: [f64; 3],
}

/// A frame: nodes, beams and fixed degrees of freedom.
#[derive(Debug, Clone, Default)]
pub struct Frame {
    /// Node positions, m.
    pub nodes: Vec<[f64; 3]>,
    /// Beams.
    pub beams: Vec<FrameBeam>,
    /// Fixed degrees of freedom, (node, 0..6).
    pub fixed: Vec<(usize, usize)>,
}

/// A frame that cannot be solved; names the beam or node.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FrameError {
    /// A beam of zero length or with `up` along it.
    #[error("beam {0}: its ends coincide or its 'up' vector lies along it")]
    BadBeam(usize),
    /// A beam or a fixed degree of freedom names a node that does not exist.
    #[error("{0}: no such node (the frame has {1})")]
    NoSuchNode(String, usize),
    /// The stiffness of the free degrees of freedom is singular.
    #[error(
        "the structure is not constrained enough (a mechanism or a rigid-body motion is free): fix more degrees of freedom"
    )]
    Unconstrained,
}

impl Frame {
    fn check(&self) -> Result<(), FrameError> {
        let n = self.nodes.len();
        for (k, b) in self.beams.iter().enumerate() {
            for end in [b.a, b.b] {
                if end >= n {
                    return Err(FrameError::NoSuchNode(format!("beam {k}: node {end}"), n));
                }
            }
        }
        for &(node, dof) in &self.fixed {
            if node >= n || dof >= 6 {
                return Err(FrameError::NoSuchNode(format!("fixed ({node}, {dof})"), n));
            }
        }
        Ok(())
    }

    /// Global stiffness and mass (all 6 n degrees of freedom).
    pub fn assemble(&self, lumped: bool) -> Result<(DMatrix<f64>, DMatrix<f64>), FrameError> {
        self.check()?;
        let dofs = 6 * self.nodes.len();
        let mut k = DMatrix::zeros(dofs, dofs);
        let mut m = DMatrix::zeros(dofs, dofs);
        for (e, b) in self.beams.iter().enumerate() {
            let (r, l) =
                local_axes(self.nodes[b.a], self.nodes[b.b], b.up).ok_or(FrameError::BadBeam(e))?;
            let ke = to_global(&local_stiffness(&b.section, l), &r);
            let me = to_global(&local_mass(&b.section, l, lumped), &r);
            let map = |i: usize| if i < 6 { 6 * b.a + i } else { 6 * b.b + i - 6 };
            for i in 0..12 {
                for j in 0..12 {
                    k[(map(i), map(j))] += ke[(i, j)];
                    m[(map(i), map(j))] += me[(i, j)];
                }
            }
        }
        Ok((k, m))
    }

    /// The free degrees of freedom, in order.
    pub fn free_dofs(&self) -> Vec<usize> {
        (0..6 * self.nodes.len())
            .filter(|d| !self.fixed.contains(&(d / 6, d % 6)))
            .collect()
    }

    /// Static displacements under nodal loads `f` (6 per node: forces N, moments N·m).
    pub fn solve_static(&self, f: &DVector<f64>) -> Result<DVector<f64>, FrameError> {
        let (k, _) = self.assemble(true)?;
        let free = self.free_dofs();
        let kf = k.select_rows(&free).select_columns(&free);
        let ff = f.select_rows(&free);
        let chol = kf.cholesky().ok_or(FrameError::Unconstrained)?;
        let uf = chol.solve(&ff);
        let mut u = DVector::zeros(f.len());
        for (i, &d) in free.iter().enumerate() {
            u[d] = uf[i];
        }
        Ok(u)
    }

    /// Natural angular frequencies (rad/s, ascending) of the constrained frame: K φ = ω² M φ,
    /// solved as the symmetric problem L⁻¹ K L⁻ᵀ with M = L Lᵀ.
    pub fn natural_frequencies(&self, lumped: bool) -> Result<Vec<f64>, FrameError> {
        let (k, m) = self.assemble(lumped)?;
        let free = self.free_dofs();
        let kf = k.select_rows(&free).select_columns(&free);
        let mf = m.select_rows(&free).select_columns(&free);
        let chol = mf.cholesky().ok_or(FrameError::Unconstrained)?;
        let l = chol.l();
        let linv = l.clone().try_inverse().ok_or(FrameError::Unconstrained)?;
        let a = &linv * kf * linv.transpose();
        let a = 0.5 * (&a + a.transpose());
        let mut w: Vec<f64> = SymmetricEigen::new(a)
            .eigenvalues
            .iter()
            .map(|&l| l.max(0.0).sqrt())
            .collect();
        w.sort_by(f64::total_cmp);
        Ok(w)
    }
}
