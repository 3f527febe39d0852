//! The coupler node: water on the ice, ice on the hull.
//!
//! Ports (each only where the launch file wires it):
//!
//! | port | type | what |
//! |---|---|---|
//! | in `particle_states` | `ParticleState` | the DEM's pieces, every coupling step |
//! | out `hydro_forces` | `HydroForce` | the answer to each `particle_states` message, same step |
//! | in `hull_mesh` | `HullTriangle` | once: the panel geometry (areas, centroids, normals) |
//! | in `hull_panel_loads` | `HullPanelLoad` | the DEM's contact loads per panel |
//! | out `ice_load` | `IceLoad` | bow and hull totals and resultants, one per panel-load message |
//! | out `ice_load_panels` | `PanelIceLoad` | every bow panel's load and pressure, same rate |
//!
//! Parameters (`[nodes.NAME.params]`, all optional):
//!
//! | key | meaning | default |
//! |---|---|---|
//! | `fluid` | `"still"` (calm water, z = 0): the only model so far | `"still"` |
//! | `water` | `{ density_kg_m3, gravity_m_s2, drag_coefficient, rotation_damping }` | 1025, 9.81, 1.0, 1.0 |
//! | `ice_thickness_m` | thickness of the plate pieces (default: the DEM node's `scene.ice.thickness_m`) | — |
//! | `bow` | `{ panels = [...] }` or `{ x_from_m, z_range_m }` (hull frame: x from midship, z from the keel) | the forward quarter of the hull, from the keel to the deck |
//! | `report` | JSON report path (relative to the launch file) | beside the recording, `NAME.coupler.json` |

use brash_runtime::{CloseOutput, Input, NodeContext, RuntimeError, Wake, close_all};
use brash_schemas::messages::{
    HullPanelLoad, HullTriangle, HydroForce, IceLoad, PanelIceLoad, ParticleState,
};
use serde::{Deserialize, Serialize};

use crate::ice_load::{BowArea, IceLoadSummer, panel_geometry};
use crate::piece_forces::{PieceForces, StillWaterModel};

/// Parameters of the coupler node.
#[derive(Debug, Clone, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields, default)]
pub struct CouplerParams {
    /// Fluid model.
    pub fluid: Option<String>,
    /// Water and coefficients.
    pub water: StillWaterModel,
    /// Ice thickness, m.
    pub ice_thickness_m: Option<f64>,
    /// The bow high-pressure area.
    pub bow: Option<BowArea>,
    /// Report path.
    pub report: Option<std::path::PathBuf>,
}

/// Errors of the coupler node.
#[derive(Debug, thiserror::Error)]
pub enum CouplerError {
    /// Transport.
    #[error(transparent)]
    Runtime(#[from] RuntimeError),
    /// A parameter.
    #[error("params: {0}")]
    Params(String),
    /// Report.
    #[error("report {path}: {message}")]
    Report {
        /// Path.
        path: String,
        /// Why.
        message: String,
    },
}

/// The run's summary, written as the report.
#[derive(Debug, Serialize)]
pub struct CouplerReport {
    /// Parameters.
    pub params: CouplerParams,
    /// Bow panel ids.
    pub bow_panels: Vec<u32>,
    /// Mean ice resistance −F_x on the hull over the run, N.
    pub mean_ice_resistance_n: f64,
    /// Largest bow resultant, N.
    pub peak_bow_load_n: f64,
    /// Panel-load messages summed.
    pub load_samples: u64,
    /// Particle-state messages answered.
    pub exchanges: u64,
}

/// The ice thickness: the parameter, or the DEM node's (the producer of `particle_states`).
fn ice_thickness(ctx: &NodeContext, params: &CouplerParams) -> Option<f64> {
    params.ice_thickness_m.or_else(|| {
        let producer = &ctx.plan().channel("particle_states")?.producer;
        let node = ctx.plan().nodes.iter().find(|n| &n.name == producer)?;
        node.params["scene"]["ice"]["thickness_m"]
            .as_f64()
            .or(Some(0.7))
    })
}

/// Publishes one ice-load message and the bow panels' loads of the same step.
fn send_load(
    load_out: &mut Option<brash_runtime::Output<IceLoad>>,
    panels_out: &mut Option<brash_runtime::Output<PanelIceLoad>>,
    step: u64,
    t: f64,
    total: IceLoad,
    panels: &[PanelIceLoad],
) -> Result<(), RuntimeError> {
    if let Some(out) = load_out.as_mut() {
        out.send(step, t, &[total])?;
    }
    if let Some(out) = panels_out.as_mut() {
        out.send(step, t, panels)?;
    }
    Ok(())
}

/// Runs the coupler node.
pub fn run(ctx: &mut NodeContext) -> Result<(), CouplerError> {
    let params: CouplerParams = ctx.params()?;
    if let Some(f) = &params.fluid
        && f != "still"
    {
        return Err(CouplerError::Params(format!(
            "fluid = {f:?} is not available (allowed: \"still\"; the potential-flow model is not built yet)"
        )));
    }
    let mut states: Option<Input<ParticleState>> = ctx.input_if_wired("particle_states")?;
    let mut mesh: Option<Input<HullTriangle>> = ctx.input_if_wired("hull_mesh")?;
    let mut loads: Option<Input<HullPanelLoad>> = ctx.input_if_wired("hull_panel_loads")?;
    if loads.is_some() && mesh.is_none() {
        return Err(CouplerError::Params(
            "hull_panel_loads needs hull_mesh wired to this node too (for the panel geometry)"
                .into(),
        ));
    }
    let mut forces_out = ctx.output_if_wired::<HydroForce>("hydro_forces")?;
    let mut load_out = ctx.output_if_wired::<IceLoad>("ice_load")?;
    let mut panels_out = ctx.output_if_wired::<PanelIceLoad>("ice_load_panels")?;
    let thickness = ice_thickness(ctx, &params).unwrap_or(0.7);
    if thickness.is_nan() || thickness <= 0.0 {
        return Err(CouplerError::Params(format!(
            "ice_thickness_m = {thickness} must be > 0"
        )));
    }
    let mut pieces = PieceForces::new(params.water, thickness);
    if ctx.start()? == Wake::Stop {
        return Ok(());
    }
    let mut summer: Option<IceLoadSummer> = None;
    let mut triangles: Vec<HullTriangle> = Vec::new();
    let mut pending: Vec<(u64, f64, Vec<HullPanelLoad>)> = Vec::new();
    let mut answer = Vec::new();
    let mut panel_msg = Vec::new();
    let mut exchanges = 0u64;
    let mut load_samples = 0u64;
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
                    triangles.extend_from_slice(msg.items());
                }
            }
            if input.is_finished() && summer.is_none() {
                let geometry = panel_geometry(&triangles);
                let bow = params.bow.clone().unwrap_or_else(|| {
                    // Default: the forward quarter of the hull.
                    let (lo, hi) = triangles
                        .iter()
                        .flat_map(|t| t.vertices_m)
                        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
                            (lo.min(v[0]), hi.max(v[0]))
                        });
                    BowArea {
                        x_from_m: Some(hi - 0.25 * (hi - lo)),
                        ..Default::default()
                    }
                });
                summer = Some(IceLoadSummer::new(bow.select(&geometry), geometry));
            }
        }
        if let Some(input) = states.as_mut() {
            while let Some(msg) = input.try_recv()? {
                if msg.is_end_of_stream() {
                    break;
                }
                answer.clear();
                answer.extend(msg.items().iter().map(|p| pieces.force(p)));
                if let Some(out) = forces_out.as_mut() {
                    out.send(msg.header().step, msg.header().sim_time_s, &answer)?;
                }
                exchanges += 1;
                ctx.progress(msg.header().step, msg.header().sim_time_s)?;
            }
        }
        // Panel loads are summed as they arrive; only those that come before the hull mesh is
        // complete are held (copied) until it is.
        if let Some(s) = summer.as_mut() {
            for (step, t, l) in pending.drain(..) {
                let total = s.sum(&l, &mut panel_msg);
                send_load(&mut load_out, &mut panels_out, step, t, total, &panel_msg)?;
                load_samples += 1;
            }
        }
        if let Some(input) = loads.as_mut() {
            while let Some(msg) = input.try_recv()? {
                if msg.is_end_of_stream() {
                    break;
                }
                let (step, t) = (msg.header().step, msg.header().sim_time_s);
                match summer.as_mut() {
                    Some(s) => {
                        let total = s.sum(msg.items(), &mut panel_msg);
                        send_load(&mut load_out, &mut panels_out, step, t, total, &panel_msg)?;
                        load_samples += 1;
                        ctx.progress(step, t)?;
                    }
                    None => pending.push((step, t, msg.items().to_vec())),
                }
            }
        }
    }

    close_all(&mut [
        forces_out.as_mut().map(|o| o as &mut dyn CloseOutput),
        load_out.as_mut().map(|o| o as &mut dyn CloseOutput),
        panels_out.as_mut().map(|o| o as &mut dyn CloseOutput),
    ])?;
    if let Some(s) = &summer {
        eprintln!(
            "coupler: {} bow panels; mean ice resistance {:.4e} N over {load_samples} load samples; peak bow load {:.4e} N; {exchanges} exchanges with the DEM",
            s.bow_panels().len(),
            s.mean_resistance_n(),
            s.peak_bow_n
        );
        let path = ctx.report_path(params.report.as_deref(), "coupler.json");
        if let Some(path) = path {
            let report = CouplerReport {
                params: params.clone(),
                bow_panels: s.bow_panels().to_vec(),
                mean_ice_resistance_n: s.mean_resistance_n(),
                peak_bow_load_n: s.peak_bow_n,
                load_samples,
                exchanges,
            };
            std::fs::write(
                &path,
                serde_json::to_string_pretty(&report).expect("report serializes"),
            )
            .map_err(|e| CouplerError::Report {
                path: path.display().to_string(),
                message: e.to_string(),
            })?;
        }
    }
    Ok(())
}
