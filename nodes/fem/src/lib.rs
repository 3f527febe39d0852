//! # brash-fem — hull structure, dynamic response, hot-spot stress (paper §5.2)
//!
//! * [`ship`] — the ship structure generated on the shared parametric hull: side shell, bottom,
//!   deck with hatch and coaming, offset longitudinals and frames, hot spots HS1–HS4, the mesh
//!   graded to t × t at each hot spot;
//! * [`shell`] — flat shells with six degrees of freedom per node: the 4-node MITC4 + QM6 quad
//!   and the 3-node MITC3 triangle, a drilling penalty, warping correction, surface stresses;
//! * [`beam`] — the 2-node Timoshenko beam (axial, torsion, bending with shear), consistent and
//!   lumped mass; offsets in [`structure`];
//! * [`structure`] — a model of shells and beams checked element by element and node by node,
//!   its free degrees of freedom and sparse pattern, assembled stiffness and mass, static
//!   solutions;
//! * [`sparse`] — the sparse pattern and faer's supernodal Cholesky with the symbolic analysis
//!   reused;
//! * [`dynamics`] — the response to a load history: direct Newmark (average acceleration),
//!   shift-invert Lanczos modes, modal superposition with static correction, quasi-static
//!   influence coefficients, Rayleigh damping, and all three sample by sample;
//! * [`mapping`] — points located on the shell; point forces and moments onto nodes, conserving
//!   force and moment;
//! * [`hotspot`] — hot-spot stress by IIW/DNV type "a" surface extrapolation, as a row over the
//!   degrees of freedom;
//! * [`nastran`] — a user's model from Nastran bulk data (and a writer);
//! * [`stage`] — the FEM stage without transport: the model prepared once, then panel loads in,
//!   hot-spot stresses out, with the validity checks (yield, a reduced model's error);
//! * [`params`] — the node's parameters, checked and resolved into the stage's settings;
//! * [`node`] — the `fem` node: the stage on its ports;
//! * with the `verification` feature only (the crate's tests, benches and examples turn it on):
//!   `frame` — beams assembled densely (the beam element's tests); `problems` — the shell
//!   verification problems as structures; `reference` — closed-form solutions the tests
//!   check against.

#![warn(missing_docs)]

pub mod beam;
pub mod dynamics;
#[cfg(any(test, feature = "verification"))]
pub mod frame;
pub mod gmsh;
pub mod hotspot;
pub mod mapping;
pub mod nastran;
#[cfg(feature = "node")]
pub mod node;
pub mod params;
#[cfg(any(test, feature = "verification"))]
pub mod problems;
#[cfg(any(test, feature = "verification"))]
pub mod reference;
pub mod shell;
pub mod ship;
pub mod sparse;
pub mod stage;
pub mod structure;
