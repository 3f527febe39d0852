//! The coupler's physics without transport: the water's answer to the DEM's pieces and the ice
//! load of its panel loads, fed message by message. The node ([`crate::node`]) connects it to its
//! ports; tests and replays feed it recorded inputs in memory.

use brash_fluid::grid::FlowGrid;
use brash_hull::ShipScene;
use brash_schemas::ParamError;
use brash_schemas::messages::{
    FlowFieldNode, HullPanelLoad, HullTriangle, HydroForce, IceLoad, PanelIceLoad, ParticleState,
};
use serde::Serialize;

use crate::ice_load::{BowArea, IceLoadSummer, panel_geometry};
use crate::jam::JamCheck;
use crate::params::{CouplerParams, FluidModel};
use crate::piece_forces::PieceForces;

/// Errors of the coupler stage.
#[derive(Debug, thiserror::Error)]
pub enum CouplerError {
    /// A parameter, or a parameter against the wiring or the scene.
    #[error("params: {0}")]
    Params(#[from] ParamError),
    /// The flow grid received is not a grid.
    #[error("flow_field: {0}")]
    FlowField(String),
    /// Particle states arrived, but the pieces' thickness is unknown.
    #[error(
        "particle_states: the pieces' thickness is unknown: give ice_thickness_m (the run has no scene)"
    )]
    NoThickness,
}

/// The run's summary, written as the report.
#[derive(Debug, Serialize)]
pub struct CouplerReport {
    /// Parameters.
    pub params: CouplerParams,
    /// The water model used: `still` or `potential`.
    pub fluid: FluidModel,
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
    /// fraction of M U (null: the check is off, the run has no scene).
    pub worst_speed_loss: Option<f64>,
    /// When the loads were first flagged as a jam, s (null: never).
    pub jammed_at_s: Option<f64>,
}

/// The coupler stage: its state between messages.
pub struct CouplerStage {
    params: CouplerParams,
    fluid: FluidModel,
    scene: Option<ShipScene>,
    pieces: Option<PieceForces>,
    jam: Option<JamCheck>,
    flow_nodes: Vec<FlowFieldNode>,
    flow: Option<FlowGrid>,
    triangles: Vec<HullTriangle>,
    summer: Option<IceLoadSummer>,
    /// Panel loads that came before the hull mesh was complete (copied until it is).
    pending: Vec<(u64, f64, Vec<HullPanelLoad>)>,
    panel_buffer: Vec<PanelIceLoad>,
    exchanges: u64,
    load_samples: u64,
}

impl CouplerStage {
    /// A stage with the water model `fluid` in the run's `scene` (the ship's track and speed,
    /// the ice's thickness; `None` in a run without one: still water only, no jam check).
    pub fn new(
        params: CouplerParams,
        fluid: FluidModel,
        scene: Option<ShipScene>,
    ) -> Result<CouplerStage, CouplerError> {
        params.check()?;
        if fluid == FluidModel::Potential && scene.is_none() {
            return Err(CouplerError::Params(ParamError::value(
                "fluid",
                "\"potential\"",
                "needs the run's scene (a DEM node) to place the flow around the ship",
            )));
        }
        let thickness = params
            .ice_thickness_m
            .or(scene.as_ref().map(|s| s.ice_thickness_m));
        let pieces = thickness.map(|h| PieceForces::new(params.water, h));
        let jam = scene.as_ref().map(|s| {
            let mass = params.jam.ship_mass_kg.unwrap_or_else(|| {
                params.water.density_kg_m3 * crate::jam::displacement_m3(&s.hull)
            });
            JamCheck::new(mass, s.speed_m_s(), params.jam.speed_loss)
        });
        Ok(CouplerStage {
            params,
            fluid,
            scene,
            pieces,
            jam,
            flow_nodes: Vec::new(),
            flow: None,
            triangles: Vec::new(),
            summer: None,
            pending: Vec::new(),
            panel_buffer: Vec::new(),
            exchanges: 0,
            load_samples: 0,
        })
    }

    /// Part of the flow grid (`flow_field`).
    pub fn on_flow_field(&mut self, nodes: &[FlowFieldNode]) {
        self.flow_nodes.extend_from_slice(nodes);
    }

    /// The flow grid is complete.
    pub fn flow_field_done(&mut self) -> Result<(), CouplerError> {
        if self.flow.is_none() {
            let grid = FlowGrid::from_nodes(std::mem::take(&mut self.flow_nodes))
                .map_err(|e| CouplerError::FlowField(e.to_string()))?;
            self.flow = Some(grid);
        }
        Ok(())
    }

    /// Whether the stage can answer particle states (in the potential flow: once its grid is in).
    pub fn ready_for_states(&self) -> bool {
        self.fluid == FluidModel::Still || self.flow.is_some()
    }

    /// The water's force on each piece of one `particle_states` message at `time_s`, into
    /// `answer` (cleared first): the `hydro_forces` message of the same step.
    pub fn on_particle_states(
        &mut self,
        time_s: f64,
        states: &[ParticleState],
        answer: &mut Vec<HydroForce>,
    ) -> Result<(), CouplerError> {
        let pieces = self.pieces.as_mut().ok_or(CouplerError::NoThickness)?;
        answer.clear();
        match (&self.flow, &self.scene) {
            (Some(grid), Some(scene)) => {
                let o = scene.waterline_origin_m(time_s);
                let u = scene.speed_m_s();
                answer.extend(states.iter().map(|p| pieces.force_in_grid(p, grid, o, u)));
            }
            _ => answer.extend(states.iter().map(|p| pieces.force(p))),
        }
        self.exchanges += 1;
        Ok(())
    }

    /// Part of the hull mesh (`hull_mesh`).
    pub fn on_hull_mesh(&mut self, triangles: &[HullTriangle]) {
        self.triangles.extend_from_slice(triangles);
    }

    /// The hull mesh is complete: the panel geometry and the bow area are fixed.
    pub fn hull_mesh_done(&mut self) {
        if self.summer.is_some() {
            return;
        }
        let geometry = panel_geometry(&self.triangles);
        let bow = self.params.bow.clone().unwrap_or_else(|| {
            // Default: the forward quarter of the hull.
            let (lo, hi) = self
                .triangles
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
        let mut summer = IceLoadSummer::new(bow.select(&geometry), geometry);
        if let Some(check) = self.jam.clone() {
            summer = summer.with_jam_check(check);
        }
        self.summer = Some(summer);
    }

    /// One `hull_panel_loads` message: its ice load and the bow panels' loads, handed to `emit`
    /// (step, time, total, panels) — with those held back until the hull mesh was complete,
    /// first. Before the mesh is complete the message is held.
    pub fn on_panel_loads<E>(
        &mut self,
        step: u64,
        time_s: f64,
        loads: &[HullPanelLoad],
        mut emit: impl FnMut(u64, f64, &IceLoad, &[PanelIceLoad]) -> Result<(), E>,
    ) -> Result<(), E> {
        if self.summer.is_none() {
            self.pending.push((step, time_s, loads.to_vec()));
            return Ok(());
        }
        self.flush_pending(&mut emit)?;
        self.sum_one(step, time_s, loads, &mut emit)
    }

    /// Emits the panel loads held back until the hull mesh was complete (none before it is).
    pub fn flush_pending<E>(
        &mut self,
        mut emit: impl FnMut(u64, f64, &IceLoad, &[PanelIceLoad]) -> Result<(), E>,
    ) -> Result<(), E> {
        if self.summer.is_none() {
            return Ok(());
        }
        for (step, t, loads) in std::mem::take(&mut self.pending) {
            self.sum_one(step, t, &loads, &mut emit)?;
        }
        Ok(())
    }

    fn sum_one<E>(
        &mut self,
        step: u64,
        time_s: f64,
        loads: &[HullPanelLoad],
        emit: &mut impl FnMut(u64, f64, &IceLoad, &[PanelIceLoad]) -> Result<(), E>,
    ) -> Result<(), E> {
        let summer = self.summer.as_mut().expect("the caller checked");
        let total = summer.sum(time_s, loads, &mut self.panel_buffer);
        self.load_samples += 1;
        emit(step, time_s, &total, &self.panel_buffer)
    }

    /// When the loads were first flagged as a jam, s.
    pub fn jammed_at_s(&self) -> Option<f64> {
        self.summer
            .as_ref()
            .and_then(|s| s.jam_check())
            .and_then(|j| j.jammed_at_s)
    }

    /// The run's summary (`None` before the hull mesh came: no ice load was summed).
    pub fn report(&self) -> Option<CouplerReport> {
        let s = self.summer.as_ref()?;
        Some(CouplerReport {
            params: self.params.clone(),
            fluid: self.fluid,
            flow_grid_nodes: self.flow.as_ref().map_or(0, |g| g.nodes().len()),
            bow_panels: s.bow_panels().to_vec(),
            mean_ice_resistance_n: s.mean_resistance_n(),
            peak_bow_load_n: s.peak_bow_n,
            load_samples: self.load_samples,
            exchanges: self.exchanges,
            worst_speed_loss: s.jam_check().map(|j| j.worst_speed_loss),
            jammed_at_s: self.jammed_at_s(),
        })
    }
}
