//! The whole-history drivers: direct integration, modal superposition with static correction,
//! and quasi-static influence coefficients over a whole load history, from rest — each runs the
//! sample-by-sample [`StreamingResponse`] (the methods themselves live in [`super::direct`],
//! [`super::stream`] and [`super::lanczos`]; nothing there imports this file).

use super::lanczos::Modes;
use super::stream::{Method, StreamingResponse};
use super::{LinearSystem, LoadBasis, LoadHistory, OutputMap};
use crate::sparse::NotPositiveDefinite;

/// The quasi-static response y = H K⁻¹ B F: influence coefficients, one solve per load pattern.
#[derive(Debug, Clone, Copy)]
pub struct QuasiStatic;

impl QuasiStatic {
    /// Outputs at every sample.
    pub fn respond(
        system: &LinearSystem,
        loads: &LoadBasis,
        outputs: &OutputMap,
        history: &LoadHistory,
    ) -> Result<Vec<Vec<f64>>, NotPositiveDefinite> {
        run(
            system,
            loads,
            outputs,
            history,
            Method::QuasiStatic,
            None,
            true,
        )
    }
}

/// Modal superposition on a set of modes: each modal equation q̈ + 2ζω q̇ + ω² q = Γ F by the
/// average-acceleration Newmark rule (the same as the direct integration, so the two differ only
/// by the modes left out), plus optionally the static correction of those modes.
///
/// The correction keeps the stiffness-proportional damping of the modes left out: far above
/// the load's frequencies their inertia is negligible and K(u + b u̇) = f, so their share of each
/// output follows r + b ṙ = R F(t) (a first-order lag of time constant b, by the trapezoidal
/// rule like the rest), with R = H K⁻¹ B − Σ ψᵢ Γᵢ / ωᵢ², not R F(t) itself. Measured on the
/// ship model (tests/ship.rs), the plain correction stalls at about 1 % at a locally loaded hot
/// spot with b = 0.5 ms.
#[derive(Debug, Clone, Copy)]
pub struct ModalResponse;

impl ModalResponse {
    /// Outputs at every sample of the history, from rest.
    pub fn respond(
        system: &LinearSystem,
        modes: &Modes,
        loads: &LoadBasis,
        outputs: &OutputMap,
        history: &LoadHistory,
        static_correction: bool,
    ) -> Result<Vec<Vec<f64>>, NotPositiveDefinite> {
        run(
            system,
            loads,
            outputs,
            history,
            Method::Modal,
            Some(modes),
            static_correction,
        )
    }
}

/// Direct integration (average acceleration) from rest through a whole load history: the outputs
/// at every sample (`outputs[n][k]`, n = 0 at rest under the first sample).
#[derive(Debug, Clone, Copy)]
pub struct DirectResponse;

impl DirectResponse {
    /// Outputs at every sample of the history, from rest.
    pub fn respond(
        system: &LinearSystem,
        loads: &LoadBasis,
        history: &LoadHistory,
        outputs: &OutputMap,
    ) -> Result<Vec<Vec<f64>>, NotPositiveDefinite> {
        run(system, loads, outputs, history, Method::Direct, None, false)
    }
}

/// The load-dependent Ritz reduction ([`super::ritz`]) from rest through a whole load history,
/// integrated by average acceleration like [`DirectResponse`]: the outputs at every sample.
#[derive(Debug, Clone, Copy)]
pub struct RitzResponse;

impl RitzResponse {
    /// Outputs at every sample of the history, from rest, with `blocks` Krylov blocks per load
    /// pattern (1: each pattern's static response only).
    pub fn respond(
        system: &LinearSystem,
        loads: &LoadBasis,
        outputs: &OutputMap,
        history: &LoadHistory,
        blocks: usize,
    ) -> Result<Vec<Vec<f64>>, NotPositiveDefinite> {
        run_with(
            system,
            loads,
            outputs,
            history,
            Method::Ritz,
            None,
            false,
            blocks,
        )
    }
}

/// Runs a method over a whole history.
pub(crate) fn run(
    system: &LinearSystem,
    loads: &LoadBasis,
    outputs: &OutputMap,
    history: &LoadHistory,
    method: Method,
    modes: Option<&Modes>,
    static_correction: bool,
) -> Result<Vec<Vec<f64>>, NotPositiveDefinite> {
    run_with(
        system,
        loads,
        outputs,
        history,
        method,
        modes,
        static_correction,
        2,
    )
}

/// [`run`] with `ritz_blocks` Krylov blocks per pattern for [`Method::Ritz`].
#[allow(clippy::too_many_arguments)]
fn run_with(
    system: &LinearSystem,
    loads: &LoadBasis,
    outputs: &OutputMap,
    history: &LoadHistory,
    method: Method,
    modes: Option<&Modes>,
    static_correction: bool,
    ritz_blocks: usize,
) -> Result<Vec<Vec<f64>>, NotPositiveDefinite> {
    let mut s = StreamingResponse::with_ritz_blocks(
        system,
        outputs,
        method,
        history.dt_s,
        modes,
        static_correction,
        super::direct::NewmarkParams::AVERAGE_ACCELERATION,
        ritz_blocks,
    )?;
    for col in &loads.columns {
        s.add_load(col.clone());
    }
    history
        .values
        .iter()
        .map(|f| s.step(f).map(<[f64]>::to_vec))
        .collect()
}
