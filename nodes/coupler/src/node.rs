//! The coupler node: water on the ice, ice on the hull.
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
//! Parameters (`[nodes.NAME.params]`, all optional):
//!
//! | key | meaning | default |
//! |---|---|---|
//! | `fluid` | `"still"` (calm water, z = 0) or `"potential"` (the fluid node's flow around the hull, on `flow_field`) | `"potential"` if `flow_field` is wired, else `"still"` |
//! | `water` | `{ density_kg_m3, gravity_m_s2, drag_coefficient, rotation_damping, added_mass_coefficient, lift, lift_coefficient, viscosity_pa_s }` | 1025, 9.81, 1.0, 1.0, 0.5, false, 1.615, 1.88e-3 |
//! | `ice_thickness_m` | thickness of the plate pieces (default: the DEM node's `scene.ice.thickness_m`) | — |
//! | `bow` | `{ panels = [...] }` or `{ x_from_m, z_range_m }` (hull frame: x from midship, z from the keel) | the forward quarter of the hull, from the keel to the deck |
//! | `report` | JSON report path (relative to the launch file) | beside the recording, `NAME.coupler.json` |

use brash_dem::scene::ChannelSceneConfig;
use brash_fluid::grid::FlowGrid;
use brash_runtime::{CloseOutput, Input, NodeContext, RuntimeError, Wake, close_all};
use brash_schemas::messages::{
    FlowFieldNode, HullPanelLoad, HullTriangle, HydroForce, IceLoad, PanelIceLoad, ParticleState,
};
use serde::{Deserialize, Serialize};

use crate::ice_load::{BowArea, IceLoadSummer, panel_geometry};
use crate::piece_forces::{PieceForces, WaterModel};

/// Parameters of the coupler node.
#[derive(Debug, Clone, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields, default)]
pub struct CouplerParams {
    /// Fluid model.
    pub fluid: Option<String>,
    /// Water and coefficients.
    pub water: WaterModel,
    /// Ice thickness, m.
    pub ice_thickness_m: Option<f64>,
    /// The bow high-pressure area.
    pub bow: Option<BowArea>,
    /// The jam check ([`crate::jam`]): the fraction of the ship's speed whose loss to resistance
    /// above the mean flags the loads (0.1), and the ship's mass, kg (its displacement in water).
    pub jam: JamParams,
    /// Report path.
    pub report: Option<std::path::PathBuf>,
}

/// The jam check's parameters.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct JamParams {
    /// The fraction of the ship's speed whose loss flags a jam.
    pub speed_loss: f64,
    /// The ship's mass, kg (default: ρ_w × its displacement).
    pub ship_mass_kg: Option<f64>,
}

impl Default for JamParams {
    fn default() -> Self {
        JamParams {
            speed_loss: 0.1,
            ship_mass_kg: None,
        }
    }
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
}

/// The run's summary, written as the report.
#[derive(Debug, Serialize)]
pub struct CouplerReport {
    /// Parameters.
    pub params: CouplerParams,
    /// The water model used: `still` or `potential`.
    pub fluid: String,
    /// Nodes of the flow grid received (0 in still water).
    pub flow_grid_nodes: usize,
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
    /// The jam check: the ship's momentum lost to resistance above the mean, at worst, as a
    /// fraction of M U; and when it passed `jam.speed_loss` (null: never; the check is off
    /// without a DEM scene, e.g. in a replay).
    pub worst_speed_loss: Option<f64>,
    /// When the loads were first flagged as a jam, s.
    pub jammed_at_s: Option<f64>,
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

/// Where the ship is: its waterline origin (midship, centreline) in the world at a time, and
/// its speed — from the DEM node's scene (the producer of `particle_states`).
struct ShipTrack {
    scene: ChannelSceneConfig,
    hull: brash_hull::HullParams,
}

impl ShipTrack {
    fn of(ctx: &NodeContext) -> Result<ShipTrack, CouplerError> {
        let scene = ctx
            .plan()
            .channel("particle_states")
            .and_then(|c| ctx.plan().nodes.iter().find(|n| n.name == c.producer))
            .map(|n| n.params.get("scene").cloned().unwrap_or_default())
            .ok_or_else(|| {
                CouplerError::Params(
                    "fluid = \"potential\" needs the DEM node's scene (particle_states wired from a DEM node) to place the flow around the ship".into(),
                )
            })?;
        let scene: ChannelSceneConfig = if scene.is_null() {
            ChannelSceneConfig::default()
        } else {
            serde_json::from_value(scene)
                .map_err(|e| CouplerError::Params(format!("the DEM node's scene: {e}")))?
        };
        let hull = scene
            .hull_params()
            .map_err(|e| CouplerError::Params(format!("the DEM node's scene: {e}")))?;
        Ok(ShipTrack { scene, hull })
    }

    fn waterline_origin_m(&self, time_s: f64) -> [f64; 3] {
        let o = self.scene.hull_origin_m(&self.hull, time_s);
        [o[0], o[1], o[2] + self.hull.draught_m]
    }

    fn speed_m_s(&self) -> f64 {
        self.scene.speed_kn * brash_dem::scene::KNOT_M_S
    }
}

/// Runs the coupler node.
pub fn run(ctx: &mut NodeContext) -> Result<(), CouplerError> {
    let params: CouplerParams = ctx.params()?;
    let mut flow_in: Option<Input<FlowFieldNode>> = ctx.input_if_wired("flow_field")?;
    let fluid = params.fluid.clone().unwrap_or_else(|| {
        if flow_in.is_some() {
            "potential"
        } else {
            "still"
        }
        .into()
    });
    match (fluid.as_str(), flow_in.is_some()) {
        ("still", false) | ("potential", true) => {}
        ("still", true) => {
            return Err(CouplerError::Params(
                "fluid = \"still\" but flow_field is wired to this node: give fluid = \"potential\" or unwire it".into(),
            ));
        }
        ("potential", false) => {
            return Err(CouplerError::Params(
                "fluid = \"potential\" needs the flow_field channel from a fluid node wired to this node".into(),
            ));
        }
        (other, _) => {
            return Err(CouplerError::Params(format!(
                "fluid = {other:?} is not a model (allowed: \"still\", \"potential\")"
            )));
        }
    }
    let track = if flow_in.is_some() {
        Some(ShipTrack::of(ctx)?)
    } else {
        None
    };
    // The jam check needs the ship: the DEM node's scene (absent in a replay of this node).
    if !(params.jam.speed_loss > 0.0 && params.jam.speed_loss.is_finite()) {
        return Err(CouplerError::Params(format!(
            "jam.speed_loss = {} must be > 0",
            params.jam.speed_loss
        )));
    }
    let jam_check = ctx
        .plan()
        .channel("particle_states")
        .and_then(|c| ctx.plan().nodes.iter().find(|n| n.name == c.producer))
        .filter(|n| n.params.get("scene").is_some())
        .map(|_| ShipTrack::of(ctx))
        .transpose()?
        .map(|t| {
            let mass = params.jam.ship_mass_kg.unwrap_or_else(|| {
                params.water.density_kg_m3 * crate::jam::displacement_m3(&t.hull)
            });
            crate::jam::JamCheck::new(mass, t.speed_m_s(), params.jam.speed_loss)
        });
    let mut flow: Option<FlowGrid> = None;
    let mut flow_nodes: Vec<FlowFieldNode> = Vec::new();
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
                let mut s = IceLoadSummer::new(bow.select(&geometry), geometry);
                if let Some(check) = jam_check.clone() {
                    s = s.with_jam_check(check);
                }
                summer = Some(s);
            }
        }
        if let Some(input) = flow_in.as_mut() {
            while let Some(msg) = input.try_recv()? {
                if !msg.is_end_of_stream() {
                    flow_nodes.extend_from_slice(msg.items());
                }
            }
            if input.is_finished() && flow.is_none() {
                flow = Some(
                    FlowGrid::from_nodes(std::mem::take(&mut flow_nodes))
                        .map_err(|e| CouplerError::Params(e.to_string()))?,
                );
            }
        }
        // With the potential flow, the pieces are answered once its grid is in.
        let ready = flow_in.is_none() || flow.is_some();
        if let Some(input) = states.as_mut().filter(|_| ready) {
            while let Some(msg) = input.try_recv()? {
                if msg.is_end_of_stream() {
                    break;
                }
                answer.clear();
                match (&flow, &track) {
                    (Some(grid), Some(track)) => {
                        let o = track.waterline_origin_m(msg.header().sim_time_s);
                        let u = track.speed_m_s();
                        answer.extend(
                            msg.items()
                                .iter()
                                .map(|p| pieces.force_in_grid(p, grid, o, u)),
                        );
                    }
                    _ => answer.extend(msg.items().iter().map(|p| pieces.force(p))),
                }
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
                let total = s.sum(t, &l, &mut panel_msg);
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
                        let total = s.sum(t, msg.items(), &mut panel_msg);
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
        if let Some(t) = s.jam_check().and_then(|j| j.jammed_at_s) {
            eprintln!(
                "coupler: t = {t:.3} s: JAM — the ice resistance above its mean has taken more than {:.0} % of the ship's momentum (a ship at its thrust would have slowed; this hull keeps its prescribed speed): the loads from here on are flagged",
                100.0 * params.jam.speed_loss
            );
        }
        let path = ctx.report_path(params.report.as_deref(), "coupler.json");
        if let Some(path) = path {
            let report = CouplerReport {
                params: params.clone(),
                fluid: fluid.clone(),
                flow_grid_nodes: flow.as_ref().map_or(0, |g| g.nodes().len()),
                bow_panels: s.bow_panels().to_vec(),
                mean_ice_resistance_n: s.mean_resistance_n(),
                peak_bow_load_n: s.peak_bow_n,
                load_samples,
                exchanges,
                worst_speed_loss: s.jam_check().map(|j| j.worst_speed_loss),
                jammed_at_s: s.jam_check().and_then(|j| j.jammed_at_s),
            };
            brash_runtime::write_report(&path, &report)?;
        }
    }
    Ok(())
}
