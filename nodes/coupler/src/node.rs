//! The coupler node: water on the ice, ice on the hull — a short loop around the
//! transport-free [`CouplerStage`].
//!
//! Ports (each only where the launch file wires it):
//!
//! | port | type | what |
//! |---|---|---|
//! | in `particle_states` | `ParticleState` | the DEM's pieces, every coupling step |
//! | in `flow_field` | `FlowFieldNode` | once: the fluid node's grid (`fluid = "potential"`) |
//! | out `hydro_forces` | `HydroForce` | the answer to each `particle_states` message, same step |
//! | in `hull_mesh` | `HullTriangle` | once: the panel geometry (areas, centroids, normals) |
//! | in `hull_panel_loads` | `HullPanelLoad` | the DEM's contact loads per panel |
//! | out `ice_load` | `IceLoad` | bow and hull totals and resultants, one per panel-load message |
//! | out `ice_load_panels` | `PanelIceLoad` | every bow panel's load and pressure, same rate |
//!
//! Parameters: [`crate::params`]. The ship's track and speed and the ice's thickness come from
//! the run's scene (the plan's, resolved from the DEM node by the launcher). The water's answer
//! to each `particle_states` message is computed on every core while the DEM waits for it
//! (lock-step), on one beside a DEM that steps on without it (`coupling = "pipelined"` on the
//! DEM node feeding the states, read from the plan).

use brash_runtime::{CloseOutput, Input, NodeContext, RuntimeError, Wake, close_all};
use brash_schemas::messages::{
    FlowFieldNode, HullPanelLoad, HullTriangle, HydroForce, IceLoad, PanelIceLoad, ParticleState,
};

pub use crate::params::{CouplerParams, FluidModel, JamParams};
pub use crate::stage::{CouplerError, CouplerReport, CouplerStage};

/// Errors of the coupler node.
#[derive(Debug, thiserror::Error)]
pub enum CouplerNodeError {
    /// Transport.
    #[error(transparent)]
    Runtime(#[from] RuntimeError),
    /// The stage.
    #[error(transparent)]
    Stage(#[from] CouplerError),
}

/// Whether this node's `particle_states` come from a DEM node stepping pipelined
/// ([`brash_dem::params::Coupling::Pipelined`]): it then does not wait for the answer.
fn states_from_a_pipelined_dem(ctx: &NodeContext) -> bool {
    let plan = ctx.plan();
    let me = &ctx.node_plan().name;
    plan.channels
        .iter()
        .filter(|c| c.name == "particle_states" && c.consumers.contains(me))
        .filter_map(|c| plan.nodes.iter().find(|n| n.name == c.producer))
        .filter_map(|n| {
            serde_json::from_value::<brash_dem::params::DemParams>(n.params.clone()).ok()
        })
        .any(|p| p.coupling == brash_dem::params::Coupling::Pipelined)
}

/// Runs the coupler node.
pub fn run(ctx: &mut NodeContext) -> Result<(), CouplerNodeError> {
    let params: CouplerParams = ctx.params()?;
    let mut flow_in: Option<Input<FlowFieldNode>> = ctx.input_if_wired("flow_field")?;
    let fluid = params
        .fluid_model(flow_in.is_some())
        .map_err(CouplerError::Params)?;
    let mut states: Option<Input<ParticleState>> = ctx.input_if_wired("particle_states")?;
    let mut mesh: Option<Input<HullTriangle>> = ctx.input_if_wired("hull_mesh")?;
    let mut loads: Option<Input<HullPanelLoad>> = ctx.input_if_wired("hull_panel_loads")?;
    if loads.is_some() && mesh.is_none() {
        return Err(CouplerError::Params(brash_schemas::ParamError::new(
            "hull_panel_loads",
            "needs hull_mesh wired to this node too (for the panel geometry)",
        ))
        .into());
    }
    let mut forces_out = ctx.output_if_wired::<HydroForce>("hydro_forces")?;
    let mut load_out = ctx.output_if_wired::<IceLoad>("ice_load")?;
    let mut panels_out = ctx.output_if_wired::<PanelIceLoad>("ice_load_panels")?;
    let report_path = ctx.report_path(params.report.as_deref(), "coupler.json");
    let mut stage = CouplerStage::new(params, fluid, ctx.plan().scene.clone())?;
    if states_from_a_pipelined_dem(ctx) {
        // The answer is computed beside the DEM's steps, not between them: one thread leaves
        // the DEM's team the other core (two here held its joins up and cost 8 % of the wall).
        stage.set_threads(1);
    }
    if ctx.start()? == Wake::Stop {
        return Ok(());
    }
    let mut answer = Vec::new();
    let mut emit = |step: u64, t: f64, total: &IceLoad, panels: &[PanelIceLoad]| {
        if let Some(out) = load_out.as_mut() {
            out.send(step, t, std::slice::from_ref(total))?;
        }
        if let Some(out) = panels_out.as_mut() {
            out.send(step, t, panels)?;
        }
        Ok::<(), RuntimeError>(())
    };
    loop {
        let done = states.as_ref().is_none_or(|i| i.is_finished())
            && loads.as_ref().is_none_or(|i| i.is_finished());
        if done {
            break;
        }
        if ctx.wait()? == Wake::Stop {
            return Ok(());
        }
        if let Some(input) = mesh.as_mut() {
            while let Some(msg) = input.try_recv()? {
                if !msg.is_end_of_stream() {
                    stage.on_hull_mesh(msg.items());
                }
            }
            if input.is_finished() {
                stage.hull_mesh_done();
            }
        }
        if let Some(input) = flow_in.as_mut() {
            while let Some(msg) = input.try_recv()? {
                if !msg.is_end_of_stream() {
                    stage.on_flow_field(msg.items());
                }
            }
            if input.is_finished() {
                stage.flow_field_done()?;
            }
        }
        if let Some(input) = states.as_mut().filter(|_| stage.ready_for_states()) {
            while let Some(msg) = input.try_recv()? {
                if msg.is_end_of_stream() {
                    break;
                }
                let (step, t) = (msg.header().step, msg.header().sim_time_s);
                stage.on_particle_states(t, msg.items(), &mut answer)?;
                if let Some(out) = forces_out.as_mut() {
                    out.send(step, t, &answer)?;
                }
                ctx.progress(step, t)?;
            }
        }
        stage.flush_pending(&mut emit)?;
        if let Some(input) = loads.as_mut() {
            while let Some(msg) = input.try_recv()? {
                if msg.is_end_of_stream() {
                    break;
                }
                let (step, t) = (msg.header().step, msg.header().sim_time_s);
                stage.on_panel_loads(step, t, msg.items(), &mut emit)?;
                ctx.progress(step, t)?;
            }
        }
    }
    close_all(&mut [
        forces_out.as_mut().map(|o| o as &mut dyn CloseOutput),
        load_out.as_mut().map(|o| o as &mut dyn CloseOutput),
        panels_out.as_mut().map(|o| o as &mut dyn CloseOutput),
    ])?;
    if let Some(report) = stage.report() {
        eprintln!(
            "coupler: {} bow panels; mean ice resistance {:.4e} N over {} load samples; peak bow load {:.4e} N; {} exchanges with the DEM",
            report.bow_panels.len(),
            report.mean_ice_resistance_n,
            report.load_samples,
            report.peak_bow_load_n,
            report.exchanges
        );
        if let Some(t) = report.jammed_at_s {
            eprintln!(
                "coupler: t = {t:.3} s: JAM — the ice resistance above its mean has taken more than {:.0} % of the ship's momentum (a ship at its thrust would have slowed; this hull keeps its prescribed speed): the loads from here on are flagged",
                100.0 * report.params.jam.speed_loss
            );
        }
        if let Some(path) = report_path {
            brash_runtime::write_report(&path, &report)?;
        }
    }
    Ok(())
}
