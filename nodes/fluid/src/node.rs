//! The fluid node: the steady potential flow around the hull at the run's speed, sampled once
//! on a ship-frame grid and published on `flow_field` (the coupler interpolates it at every ice
//! piece). The speed is constant within a run — each sub-condition of speed is its own run — so
//! the grid is built once, after start.
//!
//! Ports: out `flow_field` (`FlowFieldNode`, one message: the whole grid, x fastest).
//!
//! Parameters: [`crate::params`]; the hull and the speed are the run's scene's unless given.

use brash_runtime::{NodeContext, RuntimeError};
use brash_schemas::messages::FlowFieldNode;

pub use crate::params::{FluidParams, GridParams, WaveParams, WaveSources, grid_box};
pub use crate::stage::{FluidError, FluidReport, flow_field, ship_flow};
pub use brash_hull::KNOT_M_S;

/// Errors of the fluid node.
#[derive(Debug, thiserror::Error)]
pub enum FluidNodeError {
    /// Transport.
    #[error(transparent)]
    Runtime(#[from] RuntimeError),
    /// The stage.
    #[error(transparent)]
    Stage(#[from] FluidError),
}

/// Runs the fluid node.
pub fn run(ctx: &mut NodeContext) -> Result<(), FluidNodeError> {
    let params: FluidParams = ctx.params()?;
    params.check().map_err(FluidError::from)?;
    let scene = ctx.plan().scene.as_ref();
    let hull = params.hull(scene).map_err(FluidError::from)?;
    let speed_kn = params.speed_kn(scene).map_err(FluidError::from)?;
    grid_box(&hull, &params.grid).map_err(FluidError::from)?;
    let mut out = ctx.output::<FlowFieldNode>("flow_field")?;
    if ctx.start()? == brash_runtime::Wake::Stop {
        return Ok(());
    }
    let (grid, report) = flow_field(&params, &hull, speed_kn)?;
    out.send(0, 0.0, grid.nodes())?;
    out.end_of_stream()?;
    let i = &report.interpolation;
    eprintln!(
        "fluid: {} panels solved in {:.2} s; Fr = {:.3}, waves {}; grid of {} nodes in {:.2} s; interpolation error away from the hull max {:.2e} U, rms {:.2e} U; next to it max {:.2e} U, rms {:.2e} U",
        report.panels,
        report.solve_s,
        report.froude,
        if report.wave_quadrature_nodes > 0 {
            "on"
        } else {
            "off"
        },
        report.grid_nodes,
        report.grid_s,
        i.away.max_velocity_over_speed,
        i.away.rms_velocity_over_speed,
        i.near.max_velocity_over_speed,
        i.near.rms_velocity_over_speed,
    );
    if let Some(path) = ctx.report_path(params.report.as_deref(), "fluid.json") {
        brash_runtime::write_report(&path, &report)?;
    }
    Ok(())
}
