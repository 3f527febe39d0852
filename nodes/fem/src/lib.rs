//! # brash-fem — hull structure, dynamic response, hot-spot stress (paper §5.2)
//!
//! Work in progress (issue 5). What exists:
//!
//! * [`shell`] — flat shells with six degrees of freedom per node: the 4-node MITC4 + QM6 quad
//!   and the 3-node MITC3 triangle, a drilling penalty, warping correction, surface stresses;
//! * [`beam`] — the 2-node Timoshenko beam (axial, torsion, bending with shear), consistent and
//!   lumped mass;
//! * [`structure`] — a model of shells and beams (with offsets) checked element by element and
//!   node by node, its free degrees of freedom and sparse pattern, assembled stiffness and mass,
//!   static solutions;
//! * [`sparse`] — the sparse pattern and faer's supernodal Cholesky with the symbolic analysis
//!   reused;
//! * [`frame`] — beams assembled densely: static response and natural frequencies;
//! * [`dynamics`] — the response to a load history: direct Newmark (average acceleration),
//!   shift-invert Lanczos modes, modal superposition with static correction, quasi-static
//!   influence coefficients; Rayleigh damping;
//! * [`problems`] — the shell problems of `verification.md` (Scordelis–Lo, pinched cylinder,
//!   pinched hemisphere, twisted beam, Navier plate) as structures;
//! * [`reference`] — closed-form solutions the element and solver tests check against: the
//!   undamped and damped single-degree-of-freedom response to a step and a ramp, and the Navier
//!   series of a simply supported plate.

#![warn(missing_docs)]

pub mod beam;
pub mod dynamics;
pub mod frame;
pub mod hotspot;
pub mod mapping;
pub mod node;
pub mod problems;
pub mod reference;
pub mod shell;
pub mod ship;
pub mod sparse;
pub mod structure;
