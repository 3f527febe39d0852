//! The FEM node: the ship structure's hot-spot stresses under the ice load (paper §5.2).
//!
//! Ports:
//!
//! | port | type | what |
//! |---|---|---|
//! | in `hull_mesh` | `HullTriangle` | once: the hull panels' centroids (where each panel's load acts) |
//! | in `ice_load_panels` | `PanelIceLoad` | every bow panel's force and moment, every load step |
//! | out `hot_spot_stress` | `HotSpotStress` | every hot spot's stress (HS1 = 1 …), one message per load step |
//!
//! Parameters (`[nodes.NAME.params]`, all optional):
//!
//! | key | meaning | default |
//! |---|---|---|
//! | `hull`, `hull_params` | preset name or full hull parameters (must match the DEM's; needed to replay this node alone) | the DEM node's scene (the producer of `hull_mesh`) |
//! | `structure` | keys of [`ShipStructureParams`] to change | its defaults scaled to the hull ([`ShipStructureParams::for_hull`]) |
//! | `model` | a user's model instead: Nastran bulk data (GRID, CQUAD4, CTRIA3, CBAR, PSHELL, PBAR, MAT1, SPC1; see [`crate::nastran`]) in the hull frame, SI units | — |
//! | `hot_spots` | with `model`: `[{ name, toe_m, direction, surface = "top" \| "bottom" }, …]` | — |
//! | `method` | `"quasi_static"`, `"modal"` or `"direct"` | `"modal"` |
//! | `modes` | modes kept by the modal method (and bounding the damping band) | 100 |
//! | `damping_ratio` | Rayleigh damping ratio at the first and the last kept mode | 0.02 |
//! | `lumped_mass` | lumped (true) or consistent mass | true |
//! | `dt_s` | load step, s | the DEM node's `load_interval_s` (0.005) |
//! | `validation_s` | direct Newmark runs alongside for the first … s and the report gives the method's error against it | 1.0 |
//! | `max_panel_distance_m` | how far a panel centroid may lie from the shell | 5 % of the depth |
//! | `report` | report path (relative to the launch file) | beside the recording, `NAME.fem.json` |
//!
//! The model is built, assembled and factored (and its modes found) before the run starts; each
//! bow panel's six load patterns are mapped onto the shell the first time the panel appears.

use std::collections::BTreeMap;
use std::time::Instant;

use brash_hull::HullParams;
use brash_runtime::{CloseOutput, Input, NodeContext, RuntimeError, Wake, close_all};
use brash_schemas::messages::{HotSpotStress, HullTriangle, PanelIceLoad};
use serde::{Deserialize, Serialize};

use crate::dynamics::lanczos::{Modes, ModesError, lowest_modes};
use crate::dynamics::stream::{Method, StreamingResponse};
use crate::dynamics::{LinearSystem, OutputMap, Rayleigh, SparseVector};
use crate::hotspot::HotSpot;
use crate::ship::ShipStructureParams;
use crate::structure::{Model, StructureError};

/// Parameters of the FEM node.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct FemParams {
    /// Hull preset.
    pub hull: Option<String>,
    /// Full hull parameters.
    pub hull_params: Option<HullParams>,
    /// Changes to the structure's parameters.
    pub structure: Option<serde_json::Value>,
    /// A user's model instead of the generated one: a Nastran bulk data file (relative to the
    /// launch file), in the hull frame and SI units.
    pub model: Option<std::path::PathBuf>,
    /// The hot spots of a user's model (required with `model`).
    pub hot_spots: Option<Vec<HotSpot>>,
    /// The method.
    pub method: Method,
    /// Modes kept.
    pub modes: usize,
    /// Rayleigh damping ratio.
    pub damping_ratio: f64,
    /// Lumped or consistent mass.
    pub lumped_mass: bool,
    /// Load step, s.
    pub dt_s: Option<f64>,
    /// Validation window, s.
    pub validation_s: f64,
    /// Largest distance of a panel centroid from the shell, m.
    pub max_panel_distance_m: Option<f64>,
    /// Report path.
    pub report: Option<std::path::PathBuf>,
}

impl Default for FemParams {
    fn default() -> Self {
        FemParams {
            hull: None,
            hull_params: None,
            structure: None,
            model: None,
            hot_spots: None,
            method: Method::Modal,
            modes: 100,
            damping_ratio: 0.02,
            lumped_mass: true,
            dt_s: None,
            validation_s: 1.0,
            max_panel_distance_m: None,
            report: None,
        }
    }
}

/// Errors of the FEM node.
#[derive(Debug, thiserror::Error)]
pub enum FemNodeError {
    /// Transport.
    #[error(transparent)]
    Runtime(#[from] RuntimeError),
    /// A parameter.
    #[error("params: {0}")]
    Params(String),
    /// The structure.
    #[error("structure: {0}")]
    Structure(#[from] StructureError),
    /// The modes.
    #[error("modes: {0}")]
    Modes(#[from] ModesError),
    /// A panel's load cannot be put on the structure.
    #[error("ice_load_panels: panel {panel}: {why}")]
    Panel {
        /// Panel id.
        panel: u32,
        /// Why.
        why: String,
    },
    /// The load steps do not match the time step.
    #[error(
        "ice_load_panels: samples {got} s apart at t = {t} s, but the FEM integrates with dt_s = {dt} s: set dt_s to the load interval"
    )]
    Step {
        /// Spacing found, s.
        got: f64,
        /// At, s.
        t: f64,
        /// The time step, s.
        dt: f64,
    },
}

/// What the node writes to `NAME.fem.json`.
#[derive(Debug, Clone, Serialize)]
pub struct FemReport {
    /// The parameters as given.
    pub params: FemParams,
    /// The structure's parameters used.
    pub structure: ShipStructureParams,
    /// Nodes, shells, beams, free degrees of freedom.
    pub nodes: usize,
    /// Shell elements.
    pub shells: usize,
    /// Beam elements.
    pub beams: usize,
    /// Free degrees of freedom.
    pub free_dofs: usize,
    /// The hot spots and their plate thickness, m.
    pub hot_spots: Vec<(HotSpot, f64)>,
    /// Frequencies of the kept modes, Hz (first and last).
    pub mode_range_hz: Option<[f64; 2]>,
    /// The Rayleigh coefficients used.
    pub damping: [f64; 2],
    /// Seconds to build, assemble, factor and find the modes.
    pub setup_s: f64,
    /// Load samples processed.
    pub samples: u64,
    /// Mean wall time per sample, s.
    pub seconds_per_sample: f64,
    /// Bow panels that carried load.
    pub panels: usize,
    /// Peak |stress| per hot spot, Pa.
    pub peak_stress_pa: Vec<f64>,
    /// Worst |method − direct Newmark| over the validation window, relative to the direct peak,
    /// per hot spot (absent when the method is direct or the window is empty).
    pub error_against_direct: Option<Vec<f64>>,
    /// Samples in the validation window.
    pub validation_samples: usize,
    /// Peak |stress| of direct Newmark over the validation window, per hot spot, Pa.
    pub validation_direct_peak_pa: Option<Vec<f64>>,
}

/// The DEM node's hull (the producer of `hull_mesh`, when it is a DEM node in this run).
fn dem_hull(ctx: &NodeContext) -> Result<Option<HullParams>, FemNodeError> {
    let Some(scene) = ctx
        .plan()
        .channel("hull_mesh")
        .and_then(|c| ctx.plan().nodes.iter().find(|n| n.name == c.producer))
        .filter(|n| matches!(&n.launch, brash_launch::NodeLaunch::Builtin(k) if k == "dem"))
        .map(|n| {
            n.params
                .get("scene")
                .cloned()
                .unwrap_or(serde_json::Value::Null)
        })
    else {
        return Ok(None);
    };
    if let Some(p) = scene.get("hull_params").filter(|v| !v.is_null()) {
        let p: HullParams = serde_json::from_value(p.clone())
            .map_err(|e| FemNodeError::Params(format!("the DEM scene's hull_params: {e}")))?;
        return Ok(Some(p));
    }
    let name = scene
        .get("hull")
        .and_then(|v| v.as_str())
        .unwrap_or("cargo-120m");
    HullParams::preset(name)
        .map(Some)
        .map_err(|e| FemNodeError::Params(e.0))
}

/// The hull: the node's own `hull_params` or `hull`, which must then match the DEM's; else the
/// DEM's. A replay of this node alone has no DEM node, so the launch file should give the hull
/// to the FEM node too.
fn hull_of(ctx: &NodeContext, params: &FemParams) -> Result<HullParams, FemNodeError> {
    let own = match (&params.hull_params, &params.hull) {
        (Some(p), _) => {
            p.validate()
                .map_err(|e| FemNodeError::Params(format!("hull_params: {e}")))?;
            Some(*p)
        }
        (None, Some(name)) => {
            Some(HullParams::preset(name).map_err(|e| FemNodeError::Params(e.0))?)
        }
        (None, None) => None,
    };
    let dem = dem_hull(ctx)?;
    match (own, dem) {
        (Some(own), Some(dem)) if own != dem => Err(FemNodeError::Params(format!(
            "hull: the FEM node's hull {own:?} differs from the DEM scene's {dem:?}: give the same hull to both"
        ))),
        (Some(own), _) => Ok(own),
        (None, Some(dem)) => Ok(dem),
        (None, None) => Err(FemNodeError::Params(
            "no hull: give hull or hull_params (no DEM node in this run produces hull_mesh, e.g. in a replay)".into(),
        )),
    }
}

fn merge(base: &mut serde_json::Value, changes: &serde_json::Value) {
    match (base, changes) {
        (serde_json::Value::Object(b), serde_json::Value::Object(c)) => {
            for (k, v) in c {
                match b.get_mut(k) {
                    Some(slot) if slot.is_object() && v.is_object() => merge(slot, v),
                    _ => {
                        b.insert(k.clone(), v.clone());
                    }
                }
            }
        }
        (b, c) => *b = c.clone(),
    }
}

/// Runs the FEM node.
pub fn run(ctx: &mut NodeContext) -> Result<(), FemNodeError> {
    let params: FemParams = ctx.params()?;
    let setup = Instant::now();
    let hull = hull_of(ctx, &params)?;
    let mut structure_value =
        serde_json::to_value(ShipStructureParams::for_hull(&hull)).expect("serializes");
    if let Some(changes) = &params.structure {
        merge(&mut structure_value, changes);
    }
    let structure: ShipStructureParams = serde_json::from_value(structure_value)
        .map_err(|e| FemNodeError::Params(format!("structure: {e}")))?;
    if !(params.damping_ratio >= 0.0 && params.damping_ratio < 1.0) {
        return Err(FemNodeError::Params(format!(
            "damping_ratio = {} must lie in [0, 1)",
            params.damping_ratio
        )));
    }
    if params.modes == 0 {
        return Err(FemNodeError::Params("modes must be at least 1".into()));
    }
    let dt = match params.dt_s {
        Some(dt) => dt,
        // The DEM's load interval (the producer of the panel loads the coupler sums); in a
        // replay of this node alone there is none, and a mismatch is refused at the second sample.
        None => ctx
            .plan()
            .channel("hull_panel_loads")
            .and_then(|c| ctx.plan().nodes.iter().find(|n| n.name == c.producer))
            .and_then(|dem| dem.params["load_interval_s"].as_f64())
            .unwrap_or(0.005),
    };
    if !(dt > 0.0 && dt.is_finite()) {
        return Err(FemNodeError::Params(format!("dt_s = {dt} must be > 0")));
    }
    let ship = match &params.model {
        None => structure
            .build(&hull)
            .map_err(|e| FemNodeError::Params(e.to_string()))?,
        Some(file) => {
            let path = ctx
                .plan()
                .launch_path
                .parent()
                .unwrap_or(std::path::Path::new("."))
                .join(file);
            let text = std::fs::read_to_string(&path)
                .map_err(|e| FemNodeError::Params(format!("model {}: {e}", path.display())))?;
            let (structure, _) = crate::nastran::read(&path.display().to_string(), &text)
                .map_err(|e| FemNodeError::Params(e.to_string()))?;
            let hot_spots = params
                .hot_spots
                .clone()
                .filter(|h| !h.is_empty())
                .ok_or_else(|| {
                    FemNodeError::Params("model is given: list its hot_spots too".into())
                })?;
            crate::ship::ShipStructure {
                structure,
                hot_spots,
            }
        }
    };
    let model = Model::new(ship.structure.clone())?;
    let mut hot_spot_rows = Vec::new();
    let mut hot_spots = Vec::new();
    for hs in &ship.hot_spots {
        let (row, t) = model
            .hot_spot_row(hs)
            .map_err(|e| FemNodeError::Params(e.to_string()))?;
        hot_spot_rows.push(row);
        hot_spots.push((hs.clone(), t));
    }
    let outputs = OutputMap {
        rows: hot_spot_rows,
    };
    let mut mesh: Input<HullTriangle> = ctx.input("hull_mesh")?;
    let mut loads: Input<PanelIceLoad> = ctx.input("ice_load_panels")?;
    let mut out = ctx.output::<HotSpotStress>("hot_spot_stress")?;
    let max_distance = params.max_panel_distance_m.unwrap_or(0.05 * hull.depth_m);
    if ctx.start()? == Wake::Stop {
        return Ok(());
    }
    // The heavy part after the start: the launcher waits a limited time for every node to be
    // ready, while the coupler simply blocks on this node's input until it reads.
    let mut system: LinearSystem = model.linear_system(params.lumped_mass, Rayleigh::NONE);
    let modes: Option<Modes> = if params.method == Method::QuasiStatic {
        None
    } else {
        let count = params.modes.min(model.free_dofs);
        Some(lowest_modes(&system, count, 0.0, 1e-8)?)
    };
    if let Some(m) = &modes {
        let (w1, w2) = (m.omega_rad_s[0], *m.omega_rad_s.last().expect("modes"));
        system.damping = if w2 > w1 {
            Rayleigh::from_two_frequencies(params.damping_ratio, w1, w2)
        } else {
            Rayleigh {
                mass_per_s: 2.0 * params.damping_ratio * w1,
                stiffness_s: 0.0,
            }
        };
    }
    let mut response =
        StreamingResponse::new(&system, &outputs, params.method, dt, modes.as_ref(), true)
            .map_err(|e| model.singular(e.row))?;
    let validate = params.method != Method::Direct && params.validation_s > 0.0;
    let mut reference = if validate {
        Some(
            StreamingResponse::new(&system, &outputs, Method::Direct, dt, None, false)
                .map_err(|e| model.singular(e.row))?,
        )
    } else {
        None
    };
    let setup_s = setup.elapsed().as_secs_f64();
    eprintln!(
        "fem: {} free dofs, {} hot spots, method {:?}{}; set up in {setup_s:.2} s",
        model.free_dofs,
        hot_spots.len(),
        params.method,
        modes
            .as_ref()
            .map(|m| format!(
                " ({} modes, {:.2}–{:.2} Hz)",
                m.omega_rad_s.len(),
                m.omega_rad_s[0] / std::f64::consts::TAU,
                m.omega_rad_s.last().unwrap() / std::f64::consts::TAU
            ))
            .unwrap_or_default()
    );

    let mut triangles: Vec<HullTriangle> = Vec::new();
    let mut centroids: Option<BTreeMap<u32, [f64; 3]>> = None;
    let mut pending: Vec<(u64, f64, Vec<PanelIceLoad>)> = Vec::new();
    let mut column_of: BTreeMap<u32, usize> = BTreeMap::new();
    let mut amplitudes: Vec<f64> = Vec::new();
    let mut message = vec![HotSpotStress::default(); outputs.len()];
    let mut peak = vec![0.0f64; outputs.len()];
    let mut worst = vec![0.0f64; outputs.len()];
    let mut reference_peak = vec![0.0f64; outputs.len()];
    let (mut samples, mut validation_samples) = (0u64, 0usize);
    let mut first_t: Option<f64> = None;
    let mut last_t: Option<f64> = None;
    let mut step_time = 0.0;
    loop {
        if loads.is_finished() && pending.is_empty() {
            break;
        }
        if ctx.wait()? == Wake::Stop {
            return Ok(());
        }
        while let Some(msg) = mesh.try_recv()? {
            if !msg.is_end_of_stream() {
                triangles.extend_from_slice(msg.items());
            }
        }
        if mesh.is_finished() && centroids.is_none() {
            centroids = Some(
                brash_hull::panel_geometry(&triangles)
                    .into_iter()
                    .map(|(id, g)| (id, g.centroid_m))
                    .collect::<BTreeMap<u32, [f64; 3]>>(),
            );
        }
        while let Some(msg) = loads.try_recv()? {
            if msg.is_end_of_stream() {
                break;
            }
            pending.push((
                msg.header().step,
                msg.header().sim_time_s,
                msg.items().to_vec(),
            ));
        }
        let Some(centroids) = centroids.as_ref() else {
            continue;
        };
        for (step, t, items) in pending.drain(..) {
            if let Some(prev) = last_t
                && ((t - prev) - dt).abs() > 1e-6 * dt.max(1e-9) + 1e-9
            {
                return Err(FemNodeError::Step {
                    got: t - prev,
                    t,
                    dt,
                });
            }
            last_t = Some(t);
            let t0 = *first_t.get_or_insert(t);
            let clock = Instant::now();
            for p in &items {
                if let std::collections::btree_map::Entry::Vacant(slot) =
                    column_of.entry(p.panel_id)
                {
                    let centre =
                        *centroids
                            .get(&p.panel_id)
                            .ok_or_else(|| FemNodeError::Panel {
                                panel: p.panel_id,
                                why: "not in the hull mesh".into(),
                            })?;
                    let base = response.loads();
                    for c in 0..6 {
                        let mut unit = [0.0; 3];
                        unit[c % 3] = 1.0;
                        let nodal = if c < 3 {
                            model.point_force(centre, unit, max_distance)
                        } else {
                            model.point_moment(centre, unit, max_distance)
                        }
                        .map_err(|e| FemNodeError::Panel {
                            panel: p.panel_id,
                            why: e.to_string(),
                        })?;
                        let f = model.load_vector(&nodal);
                        let column: SparseVector = f
                            .iter()
                            .enumerate()
                            .filter(|(_, v)| **v != 0.0)
                            .map(|(i, v)| (i, *v))
                            .collect();
                        response.add_load(column.clone());
                        if let Some(r) = reference.as_mut() {
                            r.add_load(column);
                        }
                    }
                    slot.insert(base);
                }
            }
            amplitudes.clear();
            amplitudes.resize(response.loads(), 0.0);
            for p in &items {
                let base = column_of[&p.panel_id];
                amplitudes[base..base + 3].copy_from_slice(&p.force_n);
                amplitudes[base + 3..base + 6].copy_from_slice(&p.moment_nm);
            }
            let y = response
                .step(&amplitudes)
                .map_err(|e| model.singular(e.row))?;
            for (k, m) in message.iter_mut().enumerate() {
                *m = HotSpotStress {
                    hot_spot_id: k as u32 + 1,
                    reserved: 0,
                    stress_pa: y[k],
                };
                peak[k] = peak[k].max(y[k].abs());
            }
            if let Some(r) = reference.as_mut()
                && t - t0 <= params.validation_s + 1e-9
            {
                let yr = r.step(&amplitudes).map_err(|e| model.singular(e.row))?;
                for k in 0..outputs.len() {
                    worst[k] = worst[k].max((message[k].stress_pa - yr[k]).abs());
                    reference_peak[k] = reference_peak[k].max(yr[k].abs());
                }
                validation_samples += 1;
            }
            step_time += clock.elapsed().as_secs_f64();
            out.send(step, t, &message)?;
            samples += 1;
            ctx.progress(step, t)?;
        }
    }
    close_all(&mut [Some(&mut out as &mut dyn CloseOutput)])?;
    let error_against_direct = (validate && validation_samples > 0).then(|| {
        worst
            .iter()
            .zip(&reference_peak)
            .map(|(w, p)| if *p > 0.0 { w / p } else { 0.0 })
            .collect::<Vec<f64>>()
    });
    eprintln!(
        "fem: {samples} samples, {:.3} ms each; peak hot-spot stress {} MPa{}",
        1e3 * step_time / samples.max(1) as f64,
        peak.iter().map(|p| format!("{:.2}", p / 1e6)).collect::<Vec<_>>().join(", "),
        error_against_direct
            .as_ref()
            .map(|e| format!(
                "; against direct Newmark over the first {validation_samples} samples: {} % of the peak",
                e.iter().map(|v| format!("{:.3}", 100.0 * v)).collect::<Vec<_>>().join(", ")
            ))
            .unwrap_or_default()
    );
    if let Some(path) = ctx.report_path(params.report.as_deref(), "fem.json") {
        let report = FemReport {
            params: params.clone(),
            structure,
            nodes: ship.structure.nodes.len(),
            shells: ship.structure.shells.len(),
            beams: ship.structure.beams.len(),
            free_dofs: model.free_dofs,
            hot_spots,
            mode_range_hz: modes.as_ref().map(|m| {
                [
                    m.omega_rad_s[0] / std::f64::consts::TAU,
                    m.omega_rad_s.last().unwrap() / std::f64::consts::TAU,
                ]
            }),
            damping: [system.damping.mass_per_s, system.damping.stiffness_s],
            setup_s,
            samples,
            seconds_per_sample: step_time / samples.max(1) as f64,
            panels: column_of.len(),
            peak_stress_pa: peak,
            error_against_direct,
            validation_samples,
            validation_direct_peak_pa: (validation_samples > 0).then_some(reference_peak),
        };
        brash_runtime::write_report(&path, &report)?;
    }
    Ok(())
}
