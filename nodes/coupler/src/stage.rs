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

/// The water's answer is shared out over threads only for at least this many pieces per
/// thread: a thread's start (tens of microseconds) is then a small part of its work (the
/// paper's channel has about 4 000 pieces, a few microseconds each).
const PIECES_PER_THREAD: usize = 256;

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
    /// Threads the water's answer is computed on (the machine's cores by default).
    threads: usize,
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
            threads: std::thread::available_parallelism().map_or(1, |n| n.get()),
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

    /// Computes the water's answer on `threads` threads (at least 1) instead of one per core:
    /// the same bits either way.
    pub fn set_threads(&mut self, threads: usize) {
        self.threads = threads.max(1);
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
        for p in states {
            pieces.prepare(p.shape_id);
        }
        let pieces = &*pieces;
        let flow = match (&self.flow, &self.scene) {
            (Some(grid), Some(scene)) => {
                Some((grid, scene.waterline_origin_m(time_s), scene.speed_m_s()))
            }
            _ => None,
        };
        let force = |p: &ParticleState| match flow {
            Some((grid, o, u)) => pieces.force_in_grid_prepared(p, grid, o, u),
            None => pieces.force_prepared(p),
        };
        // Each piece's force is its own computation: the states cut into one contiguous part
        // per thread (this one and scoped helpers that end with the call — nothing is left
        // spinning beside the DEM between exchanges), each answered in order and the parts
        // put back in order: the same bits for any thread count.
        answer.clear();
        answer.resize(states.len(), HydroForce::default());
        let threads = self
            .threads
            .min(states.len().div_ceil(PIECES_PER_THREAD))
            .max(1);
        let per = states.len().div_ceil(threads);
        std::thread::scope(|scope| {
            let mut parts = states.chunks(per.max(1)).zip(answer.chunks_mut(per.max(1)));
            let first = parts.next();
            for (from, to) in parts {
                scope.spawn(move || {
                    for (p, f) in from.iter().zip(to) {
                        *f = force(p);
                    }
                });
            }
            if let Some((from, to)) = first {
                for (p, f) in from.iter().zip(to) {
                    *f = force(p);
                }
            }
        });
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::piece_forces::WaterModel;
    use brash_schemas::messages::{SPHERE_SHAPE, plate_shape_id};

    /// A thousand pieces of eight plate shapes and free spheres, at heights from dry to
    /// submerged, tilted and turning.
    fn states() -> Vec<ParticleState> {
        (0..1000)
            .map(|k| {
                let shape_id = match k % 9 {
                    8 => SPHERE_SHAPE,
                    s => plate_shape_id(1 + s as u32 % 4, 1 + s as u32 / 4),
                };
                let (a, b) = (0.003 * k as f64, 0.7 * k as f64);
                let (s, c) = (0.5 * a).sin_cos();
                let axis = [b.cos(), b.sin(), 0.3];
                let n = (axis[0] * axis[0] + axis[1] * axis[1] + axis[2] * axis[2]).sqrt();
                ParticleState {
                    particle_id: k,
                    shape_id,
                    reserved: 0,
                    position_m: [2.0 * k as f64, 0.5, -0.4 + 0.0016 * k as f64],
                    orientation_wxyz: [c, s * axis[0] / n, s * axis[1] / n, s * axis[2] / n],
                    velocity_m_s: [0.3, -0.1 * (k % 3) as f64, 0.05],
                    angular_velocity_rad_s: [0.2, 0.0, 0.01 * (k % 7) as f64],
                    equivalent_radius_m: 0.5,
                }
            })
            .collect()
    }

    #[test]
    fn the_waters_answer_is_each_pieces_own_force_on_any_number_of_threads() {
        // The pieces are answered side by side: the answer must be, bit for bit, each piece's
        // force computed alone, in the states' order, on 1, 2 and 3 threads (and on more
        // threads than the pieces fill).
        let states = states();
        let mut alone = PieceForces::new(WaterModel::default(), 0.7);
        let reference: Vec<HydroForce> = states.iter().map(|p| alone.force(p)).collect();
        assert!(
            reference.iter().any(|f| f.force_n[2] == 0.0)
                && reference.iter().any(|f| f.force_n[2] > 1e3),
            "not every piece dry or floating"
        );
        for threads in [1, 2, 3, 64] {
            let params = CouplerParams {
                ice_thickness_m: Some(0.7),
                ..CouplerParams::default()
            };
            let mut stage = CouplerStage::new(params, FluidModel::Still, None).unwrap();
            stage.set_threads(threads);
            let mut answer = vec![HydroForce::default(); 3];
            stage.on_particle_states(0.0, &states, &mut answer).unwrap();
            assert!(answer == reference, "{threads} threads: another answer");
        }
    }
}
