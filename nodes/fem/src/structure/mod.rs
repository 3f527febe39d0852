//! A structural model: nodes, shell and beam elements, sections, supports. [`Model::new`] checks
//! it (every problem named by element or node), builds the elements once, numbers the free
//! degrees of freedom and lays out the sparse pattern; stiffness and mass are then assembled
//! on that pattern.
//!
//! This file holds the model's types, [`Model::new`] and the degree-of-freedom maps; the rest is
//! one job per file: `checks` (what `new` refuses), `assembly` (element matrices onto the
//! pattern), `solve` (factorisation, static solutions) and `stress` (recovery at a point).

mod assembly;
mod checks;
mod solve;
mod stress;

use assembly::{beam_matrices, pattern};
use checks::{check_coincident, check_held, check_nodes};

use nalgebra::SymmetricEigen;

use crate::beam::{BeamSection, Matrix12};
use crate::shell::quad::Mitc4;
use crate::shell::tri::Mitc3;
use crate::shell::{ElementGeometryError, ShellSection};
use crate::sparse::Pattern;

/// Names of the six degrees of freedom of a node.
pub const DOF_NAMES: [&str; 6] = ["ux", "uy", "uz", "θx", "θy", "θz"];

/// The nodes of a shell element, counter-clockwise about its outward normal.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ShellNodes {
    /// A 4-node quad.
    Quad([usize; 4]),
    /// A 3-node triangle.
    Tri([usize; 3]),
}

impl ShellNodes {
    /// The node indices.
    pub fn as_slice(&self) -> &[usize] {
        match self {
            ShellNodes::Quad(n) => n,
            ShellNodes::Tri(n) => n,
        }
    }
}

/// A shell element.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Shell {
    /// Its nodes.
    pub nodes: ShellNodes,
    /// Index into [`Structure::shell_sections`].
    pub section: usize,
}

/// A beam element (a stiffener or a frame), possibly offset from its nodes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Beam {
    /// Its two nodes.
    pub nodes: [usize; 2],
    /// Index into [`Structure::beam_sections`].
    pub section: usize,
    /// A vector not along the beam that fixes the section's local y axis.
    pub up: [f64; 3],
    /// The beam's axis lies at node + offset (the same at both ends, global axes, m): a
    /// stiffener's eccentricity from the plate mid-plane, joined to the plate by rigid links.
    pub offset_m: [f64; 3],
}

/// A translational mass at a node: a symmetric 3 × 3 block in global axes, kg — e.g. the
/// hydrodynamic added mass of wetted plating, m n nᵀ along the plate's normal n only (potential
/// flow adds no mass to a plate's in-plane motion).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PointMass {
    /// The node.
    pub node: usize,
    /// The mass block, kg.
    pub mass_kg: [[f64; 3]; 3],
}

/// A structure as given: what [`Model::new`] checks and builds.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Structure {
    /// Node positions, m.
    pub nodes: Vec<[f64; 3]>,
    /// Shell elements.
    pub shells: Vec<Shell>,
    /// Beam elements.
    pub beams: Vec<Beam>,
    /// Shell sections.
    pub shell_sections: Vec<ShellSection>,
    /// Beam sections.
    pub beam_sections: Vec<BeamSection>,
    /// Fixed degrees of freedom: (node, 0..6 as in [`DOF_NAMES`]).
    pub fixed: Vec<(usize, usize)>,
    /// Masses at nodes besides the elements' own (added mass of wetted plating).
    pub point_masses: Vec<PointMass>,
    /// The user's node numbers (e.g. Nastran GRID ids), used in messages; empty: the index.
    pub node_labels: Vec<u64>,
    /// The user's element numbers, shells first then beams; empty: the index.
    pub element_labels: Vec<u64>,
}

impl Structure {
    /// The same structure without the nodes no element uses (a generator's leftovers, e.g. the
    /// grid inside an opening): elements, supports and labels renumbered.
    pub fn without_unused_nodes(mut self) -> Structure {
        let mut used = vec![false; self.nodes.len()];
        for sh in &self.shells {
            for &n in sh.nodes.as_slice() {
                used[n] = true;
            }
        }
        for b in &self.beams {
            for n in b.nodes {
                used[n] = true;
            }
        }
        let mut new_index = vec![usize::MAX; self.nodes.len()];
        let mut kept = 0;
        for (i, u) in used.iter().enumerate() {
            if *u {
                new_index[i] = kept;
                kept += 1;
            }
        }
        self.nodes = std::mem::take(&mut self.nodes)
            .into_iter()
            .zip(&used)
            .filter(|(_, u)| **u)
            .map(|(p, _)| p)
            .collect();
        if !self.node_labels.is_empty() {
            self.node_labels = self
                .node_labels
                .into_iter()
                .zip(&used)
                .filter(|(_, u)| **u)
                .map(|(l, _)| l)
                .collect();
        }
        for sh in &mut self.shells {
            sh.nodes = match sh.nodes {
                ShellNodes::Quad(q) => ShellNodes::Quad(q.map(|n| new_index[n])),
                ShellNodes::Tri(t) => ShellNodes::Tri(t.map(|n| new_index[n])),
            };
        }
        for b in &mut self.beams {
            b.nodes = b.nodes.map(|n| new_index[n]);
        }
        self.fixed = self
            .fixed
            .into_iter()
            .filter(|&(n, _)| used[n])
            .map(|(n, d)| (new_index[n], d))
            .collect();
        self.point_masses = self
            .point_masses
            .into_iter()
            .filter(|m| used[m.node])
            .map(|m| PointMass {
                node: new_index[m.node],
                ..m
            })
            .collect();
        self
    }

    /// How messages name node `i`.
    pub fn node_name(&self, i: usize) -> String {
        match self.node_labels.get(i) {
            Some(l) => format!("node {l}"),
            None => format!("node {i}"),
        }
    }

    /// How messages name shell `e` (beams: `self.shells.len() + b`).
    pub fn element_name(&self, e: usize) -> String {
        let kind = if e < self.shells.len() {
            "shell"
        } else {
            "beam"
        };
        match self.element_labels.get(e) {
            Some(l) => format!("{kind} element {l}"),
            None => format!("{kind} element {e}"),
        }
    }
}

/// A structure that cannot be analysed. Every variant names the element or node and says what to
/// change.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum StructureError {
    /// An element refers to a node that does not exist.
    #[error("{element}: node index {node} does not exist (the structure has {count} nodes)")]
    NoSuchNode {
        /// The element.
        element: String,
        /// The index.
        node: usize,
        /// Number of nodes.
        count: usize,
    },
    /// An element uses one node twice.
    #[error("{element}: {node} appears twice in it")]
    RepeatedNode {
        /// The element.
        element: String,
        /// The node.
        node: String,
    },
    /// An element's section is missing or unusable.
    #[error("{element}: {why}")]
    Section {
        /// The element.
        element: String,
        /// What is wrong.
        why: String,
    },
    /// An element's geometry is unusable.
    #[error("{element}: {why}")]
    Geometry {
        /// The element.
        element: String,
        /// What is wrong.
        why: ElementGeometryError,
    },
    /// A beam of zero length or with `up` along it.
    #[error("{element}: its ends coincide or its 'up' vector lies along it")]
    BadBeam {
        /// The element.
        element: String,
    },
    /// Two nodes at the same place (a mesh not merged): the parts would not be connected.
    #[error(
        "{a} and {b} coincide at ({:.6}, {:.6}, {:.6}) m: merge them (the elements on either side are not connected)",
        at[0], at[1], at[2]
    )]
    CoincidentNodes {
        /// One node.
        a: String,
        /// The other.
        b: String,
        /// Where, m.
        at: [f64; 3],
    },
    /// A node that no element uses.
    #[error("{node} is not attached to any element: remove it or connect it")]
    DanglingNode {
        /// The node.
        node: String,
    },
    /// A point mass that is not a mass.
    #[error(
        "point mass {index} on node {node}: {why} (a symmetric, positive semi-definite 3 × 3 block of finite kg on an existing node)"
    )]
    BadPointMass {
        /// Index in [`Structure::point_masses`].
        index: usize,
        /// Its node.
        node: usize,
        /// What is wrong.
        why: &'static str,
    },
    /// A support on a node or degree of freedom that does not exist.
    #[error("support ({node}, {dof}): no such node or degree of freedom (0..6)")]
    BadSupport {
        /// Node index.
        node: usize,
        /// Degree of freedom.
        dof: usize,
    },
    /// A part of the structure can move as a rigid body.
    #[error(
        "the part of the structure containing {node} ({nodes} nodes) is not held: it is free to {motion}; add supports"
    )]
    Unconstrained {
        /// A node of the part.
        node: String,
        /// Size of the part.
        nodes: usize,
        /// The free motion, in words.
        motion: String,
    },
    /// The stiffness is singular although every part is held (a mechanism).
    #[error(
        "the stiffness is singular at {node}, {dof}: a mechanism (e.g. a hinge line or an unconnected degree of freedom) there"
    )]
    Singular {
        /// The node.
        node: String,
        /// The degree of freedom.
        dof: &'static str,
    },
}

/// An element built once: its global matrices and the degrees of freedom it touches.
#[derive(Debug, Clone)]
pub enum Element {
    /// A 4-node shell.
    Quad(Box<Mitc4>, [usize; 4]),
    /// A 3-node shell.
    Tri(Box<Mitc3>, [usize; 3]),
    /// A beam: global stiffness and consistent and lumped mass (offsets included).
    Beam(Box<[Matrix12; 3]>, [usize; 2]),
}

impl Element {
    /// The element's nodes.
    pub fn nodes(&self) -> &[usize] {
        match self {
            Element::Quad(_, n) => n,
            Element::Tri(_, n) => n,
            Element::Beam(_, n) => n,
        }
    }
}

/// Marks a fixed degree of freedom in [`Model::dof_index`].
pub const FIXED: usize = usize::MAX;

/// A checked structure, ready to assemble.
#[derive(Debug, Clone)]
pub struct Model {
    /// The structure it was built from.
    pub structure: Structure,
    /// The elements, shells first (in order), then beams.
    pub elements: Vec<Element>,
    /// Equation number of each node's six degrees of freedom (6 × node + dof), or [`FIXED`].
    pub dof_index: Vec<usize>,
    /// Number of free degrees of freedom.
    pub free_dofs: usize,
    /// The pattern of the stiffness and mass on the free degrees of freedom.
    pub pattern: Pattern,
    /// For each equation, its degree of freedom 6 × node + dof (the inverse of `dof_index`).
    pub equations: Vec<usize>,
}

impl Model {
    /// Checks the structure and builds its elements, numbering and pattern.
    pub fn new(structure: Structure) -> Result<Model, StructureError> {
        let s = &structure;
        let n = s.nodes.len();
        let mut used = vec![false; n];
        let mut elements = Vec::with_capacity(s.shells.len() + s.beams.len());
        for (e, shell) in s.shells.iter().enumerate() {
            let nodes = shell.nodes.as_slice();
            check_nodes(s, e, nodes, &mut used)?;
            let section =
                s.shell_sections
                    .get(shell.section)
                    .ok_or_else(|| StructureError::Section {
                        element: s.element_name(e),
                        why: format!("shell section {} does not exist", shell.section),
                    })?;
            if let Some(why) = section.invalid() {
                return Err(StructureError::Section {
                    element: s.element_name(e),
                    why: format!("shell section {}: {why}", shell.section),
                });
            }
            let geometry = |why| StructureError::Geometry {
                element: s.element_name(e),
                why,
            };
            elements.push(match shell.nodes {
                ShellNodes::Quad(q) => Element::Quad(
                    Box::new(Mitc4::new(&q.map(|i| s.nodes[i]), *section).map_err(geometry)?),
                    q,
                ),
                ShellNodes::Tri(t) => Element::Tri(
                    Box::new(Mitc3::new(&t.map(|i| s.nodes[i]), *section).map_err(geometry)?),
                    t,
                ),
            });
        }
        for (b, bm) in s.beams.iter().enumerate() {
            let e = s.shells.len() + b;
            check_nodes(s, e, &bm.nodes, &mut used)?;
            let section =
                s.beam_sections
                    .get(bm.section)
                    .ok_or_else(|| StructureError::Section {
                        element: s.element_name(e),
                        why: format!("beam section {} does not exist", bm.section),
                    })?;
            if !(section.area_m2 > 0.0 && section.iy_m4 > 0.0 && section.iz_m4 > 0.0) {
                return Err(StructureError::Section {
                    element: s.element_name(e),
                    why: format!(
                        "beam section {}: area and second moments must be positive",
                        bm.section
                    ),
                });
            }
            elements.push(Element::Beam(
                Box::new(beam_matrices(s, bm).ok_or_else(|| StructureError::BadBeam {
                    element: s.element_name(e),
                })?),
                bm.nodes,
            ));
        }
        if let Some(i) = used.iter().position(|u| !u) {
            return Err(StructureError::DanglingNode {
                node: s.node_name(i),
            });
        }
        check_coincident(s)?;
        let mut fixed = vec![false; 6 * n];
        for &(node, dof) in &s.fixed {
            if node >= n || dof >= 6 {
                return Err(StructureError::BadSupport { node, dof });
            }
            fixed[6 * node + dof] = true;
        }
        for (index, m) in s.point_masses.iter().enumerate() {
            let bad = |why| StructureError::BadPointMass {
                index,
                node: m.node,
                why,
            };
            if m.node >= n {
                return Err(bad("no such node"));
            }
            let b = nalgebra::Matrix3::from_fn(|r, c| m.mass_kg[r][c]);
            if b.iter().any(|v| !v.is_finite()) {
                return Err(bad("not finite"));
            }
            if (b - b.transpose()).abs().max() > 1e-12 * b.abs().max() {
                return Err(bad("not symmetric"));
            }
            if SymmetricEigen::new(b).eigenvalues.min() < -1e-12 * b.abs().max() {
                return Err(bad("a negative mass"));
            }
        }
        check_held(s, &elements, &fixed)?;
        let mut dof_index = vec![FIXED; 6 * n];
        let mut free_dofs = 0;
        for (d, f) in fixed.iter().enumerate() {
            if !f {
                dof_index[d] = free_dofs;
                free_dofs += 1;
            }
        }
        let pattern = pattern(n, &elements, &dof_index, free_dofs);
        let equations = (0..dof_index.len())
            .filter(|&d| dof_index[d] != FIXED)
            .collect();
        Ok(Model {
            structure,
            elements,
            dof_index,
            free_dofs,
            pattern,
            equations,
        })
    }

    /// Displacements per node (u, v, w, θx, θy, θz; fixed ones zero) from a free vector.
    pub fn expand(&self, free: &[f64]) -> Vec<[f64; 6]> {
        (0..self.structure.nodes.len())
            .map(|node| {
                std::array::from_fn(|d| match self.dof_index[6 * node + d] {
                    FIXED => 0.0,
                    g => free[g],
                })
            })
            .collect()
    }

    /// The node and degree of freedom of equation `g`.
    pub fn equation_dof(&self, g: usize) -> (usize, usize) {
        let d = self.equations[g];
        (d / 6, d % 6)
    }

    /// The free vector (one value per equation) of per-node displacements.
    pub fn restrict(&self, per_node: &[[f64; 6]]) -> Vec<f64> {
        self.equations
            .iter()
            .map(|&d| per_node[d / 6][d % 6])
            .collect()
    }

    /// The mass a rigid translation along global axis `axis` (0, 1, 2) of the free degrees of
    /// freedom carries, uᵀ M u (kg): the structure's mass less what sits on the supports.
    pub fn free_mass_along(&self, mass: &[f64], axis: usize) -> f64 {
        let u: Vec<f64> = self
            .equations
            .iter()
            .map(|&d| if d % 6 == axis { 1.0 } else { 0.0 })
            .collect();
        let mut mu = vec![0.0; self.free_dofs];
        self.pattern.mul_vec(mass, &u, &mut mu);
        u.iter().zip(&mu).map(|(a, b)| a * b).sum()
    }
}
