//! The FEM stage without transport: the structure built and prepared once ([`FemModel`]), then
//! fed the hull mesh and the bow panels' loads sample by sample ([`FemStage`]), returning the
//! hot-spot stresses. The `fem` node connects it to its ports; tests and `brash converge` feed
//! it recorded inputs in memory.

use std::collections::BTreeMap;
use std::time::Instant;

use brash_hull::HullParams;
use brash_schemas::messages::{HotSpotStress, HullTriangle, PanelIceLoad};
use brash_schemas::validity;
use serde::{Deserialize, Serialize};

use crate::dynamics::direct::NewmarkParams;
use crate::dynamics::impulse::{KernelLength, KernelSummary};
use crate::dynamics::lanczos::{Modes, ModesError};
use crate::dynamics::mode_cache::{ModesSource, lowest_modes_cached};
use crate::dynamics::stream::{Method, StreamingResponse};
use crate::dynamics::{LinearSystem, OutputMap, Rayleigh, SparseVector};
use crate::hotspot::HotSpot;
use crate::ship::{ShipStructure, ShipStructureParams};
use crate::structure::{Model, StructureError};

/// How a bow panel's force and moment are put on the shell.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum LoadMapping {
    /// A traction over the panel's area carrying its force and moment
    /// ([`Model::panel_traction`]).
    #[default]
    Traction,
    /// A point force and a point moment at the panel's centroid (a concentrated load: the local
    /// stress near it depends on the mesh; kept to show what the traction changes).
    Point,
}

/// The direct integrator.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(tag = "scheme", rename_all = "snake_case", deny_unknown_fields)]
pub enum Integrator {
    /// Newmark's average acceleration (no numerical damping).
    #[default]
    AverageAcceleration,
    /// Generalized-α (Chung & Hulbert 1993) with the spectral radius ρ∞ ∈ [0, 1] of
    /// unresolved modes.
    GeneralizedAlpha {
        /// ρ∞.
        spectral_radius: f64,
    },
}

impl Integrator {
    /// Its Newmark-family parameters.
    pub fn params(&self) -> NewmarkParams {
        match *self {
            Integrator::AverageAcceleration => NewmarkParams::AVERAGE_ACCELERATION,
            Integrator::GeneralizedAlpha { spectral_radius } => {
                NewmarkParams::generalized_alpha(spectral_radius)
            }
        }
    }
}

/// Everything the stage is built from, resolved: the node's parameters, with the hull and the
/// load step already known.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct FemSettings {
    /// The structure's parameters (with the node's changes merged), when the ship structure is
    /// generated.
    pub structure: ShipStructureParams,
    /// The method.
    pub method: Method,
    /// The direct integrator (direct method and its validation run).
    pub integrator: Integrator,
    /// How panel loads are put on the shell.
    pub load_mapping: LoadMapping,
    /// Modes kept by the modal method (and bounding the damping band).
    pub modes: usize,
    /// Krylov blocks per load pattern of the Ritz method.
    #[serde(default = "default_ritz_blocks")]
    pub ritz_blocks: usize,
    /// The lowest eigenmodes put into the Ritz basis before the load patterns' blocks (at most
    /// `modes`; 0: none).
    #[serde(default)]
    pub ritz_modes: usize,
    /// The impulse method's kernel ends where every significant entry has fallen below this
    /// fraction of its peak.
    #[serde(default = "default_impulse_tolerance")]
    pub impulse_tolerance: f64,
    /// The impulse method's longest kernel, s.
    #[serde(default = "default_impulse_max_s")]
    pub impulse_max_s: f64,
    /// Where the impulse method keeps its kernels between runs (none: computed every run).
    #[serde(default)]
    pub kernel_cache_dir: Option<std::path::PathBuf>,
    /// Rayleigh damping ratio at the first and the last kept mode (or at `damping_band_hz`).
    pub damping_ratio: f64,
    /// The two frequencies of the damping ratio, Hz; `None`: the first and the last kept mode
    /// (then the damping, and so every stress, moves with the number of modes kept).
    #[serde(default)]
    pub damping_band_hz: Option<[f64; 2]>,
    /// Lumped or consistent mass.
    pub lumped_mass: bool,
    /// The load step, s.
    pub dt_s: f64,
    /// Direct Newmark runs alongside a reduced method for … s from the first sample that carries
    /// a load (before it both answers are at rest: comparing them would say nothing).
    pub validation_s: f64,
    /// A reduced method's error budget against direct Newmark over the validation window
    /// (relative to the direct peak); above it the run's stresses are flagged.
    pub validation_budget: f64,
    /// How far a panel may lie from the shell, m.
    pub max_panel_distance_m: f64,
    /// The material's yield stress, Pa: a hot-spot stress above it is outside the linear
    /// elastic model and flagged.
    pub yield_pa: f64,
}

fn default_ritz_blocks() -> usize {
    2
}

fn default_impulse_tolerance() -> f64 {
    1e-3
}

fn default_impulse_max_s() -> f64 {
    10.0
}

/// Errors of the FEM stage.
#[derive(Debug, thiserror::Error)]
pub enum FemError {
    /// The structure.
    #[error("structure: {0}")]
    Structure(#[from] StructureError),
    /// The generated ship structure's parameters.
    #[error("{0}")]
    Ship(#[from] crate::ship::ShipStructureError),
    /// A hot spot that is not on the model.
    #[error("hot spot: {0}")]
    HotSpot(#[from] crate::hotspot::HotSpotError),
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
    /// Loads arrived before the hull mesh.
    #[error("ice_load_panels: a load arrived before the hull mesh (the panels' geometry)")]
    NoMesh,
}

/// The structure built, assembled and prepared for the response: what does not change during
/// a run.
pub struct FemModel {
    /// The settings it was built with.
    pub settings: FemSettings,
    /// The model.
    pub model: Model,
    /// Its hot spots and their plate thickness, m.
    pub hot_spots: Vec<(HotSpot, f64)>,
    /// Stiffness, mass and damping.
    pub system: LinearSystem,
    /// The hot-spot stress rows.
    pub outputs: OutputMap,
    /// The modes found (none for quasi-static).
    pub modes: Option<Modes>,
    /// Seconds to build, assemble and find the modes.
    pub setup_s: f64,
    /// Whether the modes were read from the cache (`kernel_cache_dir`) instead of solved for.
    pub modes_from_cache: bool,
    /// Nodes, shells and beams of the structure.
    pub counts: [usize; 3],
}

impl FemModel {
    /// Builds the generated ship structure on `hull` (or uses `ship`, a user's model) and
    /// prepares it: assembly, modes, damping.
    pub fn new(
        settings: FemSettings,
        hull: &HullParams,
        ship: Option<ShipStructure>,
    ) -> Result<FemModel, FemError> {
        let clock = Instant::now();
        let ship = match ship {
            Some(s) => s,
            None => settings.structure.build(hull)?,
        };
        let counts = [
            ship.structure.nodes.len(),
            ship.structure.shells.len(),
            ship.structure.beams.len(),
        ];
        let model = Model::new(ship.structure)?;
        let mut rows = Vec::new();
        let mut hot_spots = Vec::new();
        for hs in &ship.hot_spots {
            let (row, t) = model.hot_spot_row(hs)?;
            rows.push(row);
            hot_spots.push((hs.clone(), t));
        }
        let mut system = model.linear_system(settings.lumped_mass, Rayleigh::NONE);
        let modes = if settings.method == Method::QuasiStatic {
            None
        } else {
            let count = settings.modes.min(model.free_dofs);
            Some(lowest_modes_cached(
                settings.kernel_cache_dir.as_deref(),
                &system,
                count,
                0.0,
                1e-8,
            )?)
        };
        let modes_from_cache = matches!(modes, Some((_, ModesSource::Cache)));
        let modes = modes.map(|(m, _)| m);
        if let Some([f1, f2]) = settings.damping_band_hz {
            let tau = std::f64::consts::TAU;
            system.damping =
                Rayleigh::from_two_frequencies(settings.damping_ratio, tau * f1, tau * f2);
        } else if let Some(m) = &modes {
            let (w1, w2) = (m.omega_rad_s[0], *m.omega_rad_s.last().expect("modes"));
            system.damping = if w2 > w1 {
                Rayleigh::from_two_frequencies(settings.damping_ratio, w1, w2)
            } else {
                Rayleigh {
                    mass_per_s: 2.0 * settings.damping_ratio * w1,
                    stiffness_s: 0.0,
                }
            };
        }
        Ok(FemModel {
            settings,
            model,
            hot_spots,
            system,
            outputs: OutputMap { rows },
            modes,
            setup_s: clock.elapsed().as_secs_f64(),
            modes_from_cache,
            counts,
        })
    }

    /// The range of the kept modes, Hz.
    pub fn mode_range_hz(&self) -> Option<[f64; 2]> {
        self.modes.as_ref().map(|m| {
            [
                m.omega_rad_s[0] / std::f64::consts::TAU,
                m.omega_rad_s.last().expect("modes") / std::f64::consts::TAU,
            ]
        })
    }
}

/// The first sample a check failed at.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Exceedance {
    /// Simulated time, s.
    pub time_s: f64,
    /// Hot spot (1 = HS1).
    pub hot_spot_id: u32,
    /// The value found (|stress|, Pa, or the relative error).
    pub value: f64,
    /// The limit it passed.
    pub limit: f64,
}

/// What the stage writes to `NAME.fem.json`.
#[derive(Debug, Clone, Serialize)]
pub struct FemReport {
    /// The settings used.
    pub settings: FemSettings,
    /// Nodes.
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
    /// Whether the modes were read from the cache instead of solved for.
    pub modes_from_cache: bool,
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
    /// Where the validation window began: the first sample that carried a load, s (absent when
    /// no load came, or the method is direct).
    pub validation_start_s: Option<f64>,
    /// Peak |stress| of direct Newmark over the validation window, per hot spot, Pa.
    pub validation_direct_peak_pa: Option<Vec<f64>>,
    /// The validity flags raised ([`validity`]), OR-ed over the run.
    pub flags: u32,
    /// The first sample above yield, if any.
    pub first_above_yield: Option<Exceedance>,
    /// The reduced method's worst error over its budget, if it was.
    pub reduced_model_over_budget: Option<Exceedance>,
    /// The impulse method's kernel: its length, tail, cost.
    pub kernel: Option<KernelSummary>,
}

impl FemReport {
    /// Whether the run stayed within the model's validity.
    pub fn is_valid(&self) -> bool {
        self.flags == 0
    }
}

/// A hull panel as the stage keeps it: its triangles (hull frame, m) and its centroid.
type PanelShape = (Vec<[[f64; 3]; 3]>, [f64; 3]);

/// The stage's state during a run.
pub struct FemStage<'m> {
    setup: &'m FemModel,
    response: StreamingResponse<'m>,
    reference: Option<StreamingResponse<'m>>,
    panels: Option<BTreeMap<u32, PanelShape>>,
    column_of: BTreeMap<u32, usize>,
    amplitudes: Vec<f64>,
    message: Vec<HotSpotStress>,
    peak: Vec<f64>,
    worst: Vec<f64>,
    reference_peak: Vec<f64>,
    samples: u64,
    validation_samples: usize,
    /// The first sample that carried a load: the validation window's start, s.
    window_start: Option<f64>,
    last_t: Option<f64>,
    step_time_s: f64,
    flags: u32,
    first_above_yield: Option<Exceedance>,
}

impl<'m> FemStage<'m> {
    /// A stage at rest on `setup`.
    pub fn new(setup: &'m FemModel) -> Result<FemStage<'m>, FemError> {
        let s = &setup.settings;
        let response = StreamingResponse::with_ritz_blocks(
            &setup.system,
            &setup.outputs,
            s.method,
            s.dt_s,
            setup.modes.as_ref(),
            true,
            s.integrator.params(),
            s.ritz_blocks,
        )
        .map_err(|e| setup.model.singular(e.row))?;
        let mut response = response;
        if s.method == Method::Impulse {
            response.set_kernel_length(KernelLength {
                tolerance: s.impulse_tolerance,
                max_lags: (s.impulse_max_s / s.dt_s).round().max(1.0) as usize,
            });
            response.set_kernel_cache(s.kernel_cache_dir.clone());
        }
        if s.method == Method::Ritz
            && s.ritz_modes > 0
            && let Some(modes) = setup.modes.as_ref()
        {
            response.add_ritz_modes(modes, s.ritz_modes);
        }
        let reference = if s.method != Method::Direct && s.validation_s > 0.0 {
            Some(
                StreamingResponse::new(
                    &setup.system,
                    &setup.outputs,
                    Method::Direct,
                    s.dt_s,
                    None,
                    false,
                    s.integrator.params(),
                )
                .map_err(|e| setup.model.singular(e.row))?,
            )
        } else {
            None
        };
        let n = setup.outputs.len();
        Ok(FemStage {
            setup,
            response,
            reference,
            panels: None,
            column_of: BTreeMap::new(),
            amplitudes: Vec::new(),
            message: vec![HotSpotStress::default(); n],
            peak: vec![0.0; n],
            worst: vec![0.0; n],
            reference_peak: vec![0.0; n],
            samples: 0,
            validation_samples: 0,
            window_start: None,
            last_t: None,
            step_time_s: 0.0,
            flags: 0,
            first_above_yield: None,
        })
    }

    /// The hull mesh (hull frame): the panels loads are measured on.
    pub fn set_hull_mesh(&mut self, triangles: &[HullTriangle]) {
        let geometry = brash_hull::panel_geometry(triangles);
        let mut panels: BTreeMap<u32, PanelShape> = geometry
            .iter()
            .map(|(&id, g)| (id, (Vec::new(), g.centroid_m)))
            .collect();
        for t in triangles {
            if let Some(p) = panels.get_mut(&t.panel_id) {
                p.0.push(t.vertices_m);
            }
        }
        self.panels = Some(panels);
    }

    /// Whether the hull mesh has been given.
    pub fn has_hull_mesh(&self) -> bool {
        self.panels.is_some()
    }

    /// The six load patterns of a panel seen for the first time.
    fn add_panel(&mut self, id: u32) -> Result<usize, FemError> {
        let setup = self.setup;
        let panels = self.panels.as_ref().ok_or(FemError::NoMesh)?;
        let (triangles, centre) = panels.get(&id).ok_or_else(|| FemError::Panel {
            panel: id,
            why: "not in the hull mesh".into(),
        })?;
        let model = &setup.model;
        let max_distance = setup.settings.max_panel_distance_m;
        let patterns: Vec<Vec<(usize, [f64; 6])>> = match setup.settings.load_mapping {
            LoadMapping::Traction => model
                .panel_traction(triangles, *centre, max_distance)
                .map_err(|e| FemError::Panel {
                    panel: id,
                    why: e.to_string(),
                })?
                .into(),
            LoadMapping::Point => (0..6)
                .map(|c| {
                    let mut unit = [0.0; 3];
                    unit[c % 3] = 1.0;
                    if c < 3 {
                        model.point_force(*centre, unit, max_distance)
                    } else {
                        model.point_moment(*centre, unit, max_distance)
                    }
                    .map_err(|e| FemError::Panel {
                        panel: id,
                        why: e.to_string(),
                    })
                })
                .collect::<Result<_, _>>()?,
        };
        let base = self.response.loads();
        for nodal in patterns {
            let column: SparseVector = model
                .load_vector(&nodal)
                .into_iter()
                .enumerate()
                .filter(|(_, v)| *v != 0.0)
                .collect();
            if let Some(r) = self.reference.as_mut() {
                r.add_load(column.clone());
            }
            self.response.add_load(column);
        }
        Ok(base)
    }

    /// The hot-spot stresses for the panel loads `items` of the sample at `time_s` (the first
    /// sample is the state at rest under its load). Each stress carries the validity flags of
    /// its sample: the loads' own and [`validity::ABOVE_YIELD`], [`validity::REDUCED_MODEL`].
    pub fn on_loads(
        &mut self,
        time_s: f64,
        items: &[PanelIceLoad],
    ) -> Result<&[HotSpotStress], FemError> {
        let dt = self.setup.settings.dt_s;
        if let Some(prev) = self.last_t
            && ((time_s - prev) - dt).abs() > 1e-6 * dt.max(1e-9) + 1e-9
        {
            return Err(FemError::Step {
                got: time_s - prev,
                t: time_s,
                dt,
            });
        }
        let first_sample = self.last_t.is_none();
        self.last_t = Some(time_s);
        let clock = Instant::now();
        let mut input_flags = 0;
        for p in items {
            input_flags |= p.flags;
            if !self.column_of.contains_key(&p.panel_id) {
                let base = self.add_panel(p.panel_id)?;
                self.column_of.insert(p.panel_id, base);
            }
        }
        self.amplitudes.clear();
        self.amplitudes.resize(self.response.loads(), 0.0);
        for p in items {
            let base = self.column_of[&p.panel_id];
            self.amplitudes[base..base + 3].copy_from_slice(&p.force_n);
            self.amplitudes[base + 3..base + 6].copy_from_slice(&p.moment_nm);
        }
        let model = &self.setup.model;
        let y = self
            .response
            .step(&self.amplitudes)
            .map_err(|e| model.singular(e.row))?;
        let yield_pa = self.setup.settings.yield_pa;
        for (k, m) in self.message.iter_mut().enumerate() {
            let mut flags = input_flags;
            if y[k].abs() > yield_pa {
                flags |= validity::ABOVE_YIELD;
                self.first_above_yield.get_or_insert(Exceedance {
                    time_s,
                    hot_spot_id: k as u32 + 1,
                    value: y[k].abs(),
                    limit: yield_pa,
                });
            }
            *m = HotSpotStress {
                hot_spot_id: k as u32 + 1,
                flags,
                stress_pa: y[k],
            };
            self.peak[k] = self.peak[k].max(y[k].abs());
        }
        if self.window_start.is_none() && self.amplitudes.iter().any(|a| *a != 0.0) {
            self.window_start = Some(time_s);
            // Direct Newmark has stood at rest under no load since the first sample; one step
            // under no load puts it there (the first step is the state at rest under its load,
            // zero here, and every later unloaded step keeps it zero), so what follows is
            // exactly direct Newmark run from the first sample.
            if !first_sample && let Some(r) = self.reference.as_mut() {
                let at_rest = vec![0.0; self.amplitudes.len()];
                r.step(&at_rest).map_err(|e| model.singular(e.row))?;
            }
        }
        if let Some(r) = self.reference.as_mut()
            && let Some(t0) = self.window_start
            && time_s - t0 <= self.setup.settings.validation_s + 1e-9
        {
            let yr = r
                .step(&self.amplitudes)
                .map_err(|e| model.singular(e.row))?;
            for (k, (m, r)) in self.message.iter().zip(yr).enumerate() {
                self.worst[k] = self.worst[k].max((m.stress_pa - r).abs());
                self.reference_peak[k] = self.reference_peak[k].max(r.abs());
            }
            self.validation_samples += 1;
        }
        if self.over_budget().is_some() {
            for m in &mut self.message {
                m.flags |= validity::REDUCED_MODEL;
            }
        }
        for m in &self.message {
            self.flags |= m.flags;
        }
        self.step_time_s += clock.elapsed().as_secs_f64();
        self.samples += 1;
        Ok(&self.message)
    }

    /// The reduced method's error against direct Newmark so far, relative to the direct peak.
    fn errors(&self) -> Option<Vec<f64>> {
        (self.reference.is_some() && self.validation_samples > 0).then(|| {
            self.worst
                .iter()
                .zip(&self.reference_peak)
                .map(|(w, p)| if *p > 0.0 { w / p } else { 0.0 })
                .collect()
        })
    }

    /// The worst hot spot whose validation error is over budget, once the window is complete.
    fn over_budget(&self) -> Option<Exceedance> {
        let s = &self.setup.settings;
        let window_done = self
            .last_t
            .zip(self.window_start)
            .is_some_and(|(l, f)| l - f >= s.validation_s - 1e-9);
        if !window_done {
            return None;
        }
        self.over_budget_so_far()
    }

    /// The worst hot spot whose validation error so far is over budget (at the end of a run
    /// shorter than its window, the window is what was run).
    fn over_budget_so_far(&self) -> Option<Exceedance> {
        let s = &self.setup.settings;
        let errors = self.errors()?;
        let (k, e) = errors
            .iter()
            .enumerate()
            .max_by(|a, b| a.1.total_cmp(b.1))?;
        (*e > s.validation_budget).then_some(Exceedance {
            time_s: s.validation_s,
            hot_spot_id: k as u32 + 1,
            value: *e,
            limit: s.validation_budget,
        })
    }

    /// The report of the run so far.
    pub fn report(&self) -> FemReport {
        let setup = self.setup;
        // The run may end inside the validation window: what was compared counts.
        let over_budget = self.over_budget_so_far();
        let flags = self.flags
            | if over_budget.is_some() {
                validity::REDUCED_MODEL
            } else {
                0
            };
        FemReport {
            settings: setup.settings.clone(),
            nodes: setup.counts[0],
            shells: setup.counts[1],
            beams: setup.counts[2],
            free_dofs: setup.model.free_dofs,
            hot_spots: setup.hot_spots.clone(),
            mode_range_hz: setup.mode_range_hz(),
            damping: [
                setup.system.damping.mass_per_s,
                setup.system.damping.stiffness_s,
            ],
            setup_s: setup.setup_s,
            modes_from_cache: setup.modes_from_cache,
            samples: self.samples,
            seconds_per_sample: self.step_time_s / self.samples.max(1) as f64,
            panels: self.column_of.len(),
            peak_stress_pa: self.peak.clone(),
            error_against_direct: self.errors(),
            validation_samples: self.validation_samples,
            validation_start_s: self.reference.as_ref().and(self.window_start),
            validation_direct_peak_pa: (self.validation_samples > 0)
                .then(|| self.reference_peak.clone()),
            flags,
            first_above_yield: self.first_above_yield,
            reduced_model_over_budget: over_budget,
            kernel: self.response.kernel_summary(),
        }
    }
}
