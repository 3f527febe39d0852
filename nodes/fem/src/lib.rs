//! # brash-fem — hull structure, dynamic response, hot-spot stress (paper §5.2)
//!
//! Work in progress (issue 5). What exists:
//!
//! * [`beam`] — the 2-node Timoshenko beam (axial, torsion, bending with shear), consistent and
//!   lumped mass;
//! * [`frame`] — beams assembled densely: static response and natural frequencies;
//! * [`newmark`] — Newmark time integration (average acceleration, β = ¼, γ = ½) of
//!   M ü + C u̇ + K u = f(t), with the effective stiffness factored once;
//! * [`reference`] — closed-form solutions the element and solver tests check against: the
//!   undamped and damped single-degree-of-freedom response to a step and a ramp, and the Navier
//!   series of a simply supported plate.

#![warn(missing_docs)]

pub mod beam;
pub mod frame;
pub mod newmark;
pub mod reference;
