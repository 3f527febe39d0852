//! A structural model: nodes, shell and beam elements, sections, supports. [`Model::new`] checks
//! it (every problem named by element or node), builds the elements once, numbers the free
//! degrees of freedom and lays out the sparse pattern; stiffness and mass are then assembled
//! on that pattern.

use nalgebra::{SMatrix, SymmetricEigen, Vector3};

use crate::beam::{self, BeamSection, Matrix12};
use crate::dynamics::{LinearSystem, Rayleigh, SparseVector};
use crate::shell::quad::Mitc4;
use crate::shell::tri::Mitc3;
use crate::shell::{ElementGeometryError, ShellSection};
use crate::sparse::{Cholesky, Pattern};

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

fn check_nodes(
    s: &Structure,
    e: usize,
    nodes: &[usize],
    used: &mut [bool],
) -> Result<(), StructureError> {
    for (k, &i) in nodes.iter().enumerate() {
        if i >= s.nodes.len() {
            return Err(StructureError::NoSuchNode {
                element: s.element_name(e),
                node: i,
                count: s.nodes.len(),
            });
        }
        if nodes[..k].contains(&i) {
            return Err(StructureError::RepeatedNode {
                element: s.element_name(e),
                node: s.node_name(i),
            });
        }
        used[i] = true;
    }
    Ok(())
}

/// Global stiffness, consistent mass and lumped mass of a beam, with its offset as rigid links:
/// u_axis = u_node + θ × e.
fn beam_matrices(s: &Structure, b: &Beam) -> Option<[Matrix12; 3]> {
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

/// Nodes closer than 1e-9 of the model's size are the same place.
fn check_coincident(s: &Structure) -> Result<(), StructureError> {
    let n = s.nodes.len();
    if n < 2 {
        return Ok(());
    }
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    for p in &s.nodes {
        for d in 0..3 {
            lo[d] = lo[d].min(p[d]);
            hi[d] = hi[d].max(p[d]);
        }
    }
    let size = (0..3).map(|d| (hi[d] - lo[d]).powi(2)).sum::<f64>().sqrt();
    let tol = 1e-9 * size.max(f64::MIN_POSITIVE);
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by(|&a, &b| s.nodes[a][0].total_cmp(&s.nodes[b][0]));
    for (k, &a) in order.iter().enumerate() {
        for &b in &order[k + 1..] {
            if s.nodes[b][0] - s.nodes[a][0] > tol {
                break;
            }
            let d2: f64 = (0..3)
                .map(|d| (s.nodes[a][d] - s.nodes[b][d]).powi(2))
                .sum();
            if d2.sqrt() <= tol {
                let (a, b) = (a.min(b), a.max(b));
                return Err(StructureError::CoincidentNodes {
                    a: s.node_name(a),
                    b: s.node_name(b),
                    at: s.nodes[a],
                });
            }
        }
    }
    Ok(())
}

/// Every connected part must be held against all six rigid-body motions: the supports of a part
/// must not all vanish on some rigid motion (translation t, rotation ω about its centroid c:
/// u = t + ω × (x − c), θ = ω).
fn check_held(s: &Structure, elements: &[Element], fixed: &[bool]) -> Result<(), StructureError> {
    let n = s.nodes.len();
    let mut parent: Vec<usize> = (0..n).collect();
    fn root(p: &mut [usize], mut i: usize) -> usize {
        while p[i] != i {
            p[i] = p[p[i]];
            i = p[i];
        }
        i
    }
    for e in elements {
        let nodes = e.nodes();
        for w in nodes.windows(2) {
            let (a, b) = (root(&mut parent, w[0]), root(&mut parent, w[1]));
            if a != b {
                parent[a.max(b)] = a.min(b);
            }
        }
    }
    let mut parts: std::collections::BTreeMap<usize, Vec<usize>> = Default::default();
    for i in 0..n {
        let r = root(&mut parent, i);
        parts.entry(r).or_default().push(i);
    }
    for nodes in parts.values() {
        let centre = nodes
            .iter()
            .map(|&i| Vector3::from(s.nodes[i]))
            .sum::<Vector3<f64>>()
            / nodes.len() as f64;
        let size = nodes
            .iter()
            .map(|&i| (Vector3::from(s.nodes[i]) - centre).norm())
            .fold(0.0, f64::max)
            .max(1e-12);
        // Rows of the rigid motions (t = eₖ; ω = eₖ scaled by the part's size) at the fixed dofs.
        let mut g = SMatrix::<f64, 6, 6>::zeros();
        for &i in nodes {
            let r = (Vector3::from(s.nodes[i]) - centre) / size;
            for d in 0..6 {
                if !fixed[6 * i + d] {
                    continue;
                }
                let mut row = [0.0; 6];
                for k in 0..3 {
                    let mut axis = Vector3::zeros();
                    axis[k] = 1.0;
                    row[k] = if d < 3 { axis[d] } else { 0.0 };
                    row[3 + k] = if d < 3 {
                        axis.cross(&r)[d]
                    } else {
                        axis[d - 3]
                    };
                }
                for a in 0..6 {
                    for b in 0..6 {
                        g[(a, b)] += row[a] * row[b];
                    }
                }
            }
        }
        let eig = SymmetricEigen::new(g);
        let (k, &min) = eig
            .eigenvalues
            .iter()
            .enumerate()
            .min_by(|a, b| a.1.total_cmp(b.1))
            .expect("six eigenvalues");
        if min < 1e-9 {
            let v = eig.eigenvectors.column(k);
            let translation = Vector3::new(v[0], v[1], v[2]);
            let rotation = Vector3::new(v[3], v[4], v[5]);
            let axis = |w: &Vector3<f64>| {
                let names = ["x", "y", "z"];
                let m = (0..3)
                    .max_by(|&a, &b| w[a].abs().total_cmp(&w[b].abs()))
                    .unwrap();
                names[m]
            };
            let motion = if translation.norm() >= rotation.norm() {
                format!("translate along {}", axis(&translation))
            } else {
                let c = centre;
                format!(
                    "rotate about an axis along {} through ({:.3}, {:.3}, {:.3}) m",
                    axis(&rotation),
                    c[0],
                    c[1],
                    c[2]
                )
            };
            return Err(StructureError::Unconstrained {
                node: s.node_name(nodes[0]),
                nodes: nodes.len(),
                motion,
            });
        }
    }
    Ok(())
}

/// The pattern of node-to-node coupling through elements, on the free degrees of freedom.
fn pattern(n: usize, elements: &[Element], dof_index: &[usize], free: usize) -> Pattern {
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
