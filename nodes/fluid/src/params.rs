//! The fluid node's parameters (`[nodes.NAME.params]`, all optional), checked by the launcher
//! before any process starts.
//!
//! | key | meaning | default |
//! |---|---|---|
//! | `model` | `"potential"` (still water needs no fluid node: give the coupler `fluid = "still"`) | `"potential"` |
//! | `hull`, `hull_params` | preset name or full hull parameters | the DEM node's scene |
//! | `speed_kn` | ship speed, kn | the DEM node's scene |
//! | `panels` | `{ stations, levels, across }`: panels along the wetted hull, over its draught, across its bottom | 60, 6, 8 |
//! | `grid` | `{ ahead_m, behind_m, beside_m, depth_m, above_m, spacing_m = [dx, dy, dz] }` (ship frame: origin midship at the waterline) | 0.15 L ahead of the stem, 0.1 L behind the stern, ±B, T deep, 0.1 T above; spacing L/120, B/20, T/8 |
//! | `waves` | `{ above_froude, shortest_wavelength_m, sources }`: the Kelvin waves are on above that Froude number; shorter waves are left out; `"forebody"` or `"hull"` sources make them | 0.1; half of 2πU²/g (at least 6 horizontal spacings); `"forebody"` |
//! | `gravity_m_s2` | gravity | 9.81 |
//! | `validation_points` | cell centres at which the grid is compared with direct evaluation (report) | 300 |
//! | `report` | JSON report path (relative to the launch file) | beside the recording, `NAME.fluid.json` |

use brash_hull::{HullParams, ShipScene};
use brash_schemas::ParamError;
use serde::{Deserialize, Serialize};

use crate::body::HullPanelling;
use crate::grid::GridBox;

/// The grid's extent and spacing (ship frame), m; `None` for the defaults.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct GridParams {
    /// Beyond the stem at the waterline, m.
    pub ahead_m: Option<f64>,
    /// Behind the stern, m.
    pub behind_m: Option<f64>,
    /// Out to each side of the centreline, m.
    pub beside_m: Option<f64>,
    /// Below the waterline, m.
    pub depth_m: Option<f64>,
    /// Above the waterline, m.
    pub above_m: Option<f64>,
    /// Spacing [dx, dy, dz], m.
    pub spacing_m: Option<[f64; 3]>,
}

/// Which of the hull's sources make the Kelvin waves.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum WaveSources {
    /// The forebody's (the bow wave system).
    Forebody,
    /// Every source of the hull.
    Hull,
}

/// When and how the wave pattern is added.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct WaveParams {
    /// Waves on above this Froude number U/√(gL).
    pub above_froude: f64,
    /// Shortest wave kept, m (default: half the transverse wavelength 2πU²/g, or 6 grid
    /// spacings if that is longer).
    pub shortest_wavelength_m: Option<f64>,
    /// Which sources make waves.
    pub sources: WaveSources,
}

impl Default for WaveParams {
    fn default() -> Self {
        WaveParams {
            above_froude: 0.1,
            shortest_wavelength_m: None,
            sources: WaveSources::Forebody,
        }
    }
}

/// The fluid node's model. Only the potential flow is a fluid node's job; `still` is named so
/// that a launch file giving it gets the pointer to the coupler's still water.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FluidNodeModel {
    /// The potential flow around the hull with its Kelvin waves (in place of the paper's
    /// viscous CFD, Eq. 1–2 of §2.1: the flow the pieces float in, without its viscosity).
    Potential,
    /// Still water: not a fluid node's model (refused by [`FluidParams::check`]).
    Still,
}

/// Parameters of the fluid node.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct FluidParams {
    /// The model.
    pub model: FluidNodeModel,
    /// Hull preset.
    pub hull: Option<String>,
    /// Hull parameters.
    pub hull_params: Option<HullParams>,
    /// Ship speed, kn.
    pub speed_kn: Option<f64>,
    /// Panelling of the wetted hull.
    pub panels: HullPanelling,
    /// The grid.
    pub grid: GridParams,
    /// The waves.
    pub waves: WaveParams,
    /// Gravity, m/s².
    pub gravity_m_s2: f64,
    /// Validation points.
    pub validation_points: usize,
    /// Report path.
    pub report: Option<std::path::PathBuf>,
}

impl Default for FluidParams {
    fn default() -> Self {
        FluidParams {
            model: FluidNodeModel::Potential,
            hull: None,
            hull_params: None,
            speed_kn: None,
            panels: HullPanelling::default(),
            grid: GridParams::default(),
            waves: WaveParams::default(),
            gravity_m_s2: 9.81,
            validation_points: 300,
            report: None,
        }
    }
}

impl FluidParams {
    /// Checks what can be checked before the run starts; errors name the key and what is
    /// allowed.
    pub fn check(&self) -> Result<(), ParamError> {
        if self.model == FluidNodeModel::Still {
            return Err(ParamError::value(
                "model",
                "\"still\"",
                "is not a fluid-node model (allowed: \"potential\"; still water needs no fluid node — give the coupler fluid = \"still\")",
            ));
        }
        if let Some(l) = self.waves.shortest_wavelength_m
            && !(l.is_finite() && l > 0.0)
        {
            return Err(ParamError::value(
                "waves.shortest_wavelength_m",
                l,
                "must be > 0",
            ));
        }
        if self.waves.above_froude.is_nan() || self.waves.above_froude < 0.0 {
            return Err(ParamError::value(
                "waves.above_froude",
                self.waves.above_froude,
                "must be >= 0",
            ));
        }
        let p = &self.panels;
        if p.stations < 4 || p.levels < 1 || p.across < 1 {
            return Err(ParamError::value(
                "panels",
                format!(
                    "{{ stations = {}, levels = {}, across = {} }}:",
                    p.stations, p.levels, p.across
                ),
                "needs stations >= 4, levels >= 1, across >= 1",
            ));
        }
        if !(self.gravity_m_s2.is_finite() && self.gravity_m_s2 > 0.0) {
            return Err(ParamError::value(
                "gravity_m_s2",
                self.gravity_m_s2,
                "must be > 0",
            ));
        }
        Ok(())
    }
}

impl FluidParams {
    /// The hull: the node's own `hull_params` or `hull`, else the run's scene's.
    pub fn hull(&self, scene: Option<&ShipScene>) -> Result<HullParams, ParamError> {
        if let Some(p) = self.hull_params {
            p.validate()
                .map_err(|e| ParamError::new("hull_params", e.to_string()))?;
            return Ok(p);
        }
        if let Some(name) = &self.hull {
            return HullParams::preset(name).map_err(|e| ParamError::new("hull", e.0));
        }
        scene.map(|s| s.hull).ok_or_else(|| {
            ParamError::new(
                "hull",
                "none given: give hull or hull_params (the run has no scene: no DEM node)",
            )
        })
    }

    /// The ship speed, kn: the node's own `speed_kn`, else the run's scene's.
    pub fn speed_kn(&self, scene: Option<&ShipScene>) -> Result<f64, ParamError> {
        let v = self.speed_kn.or(scene.map(|s| s.speed_kn)).ok_or_else(|| {
            ParamError::new(
                "speed_kn",
                "none given: give speed_kn (the run has no scene: no DEM node)",
            )
        })?;
        if !(v.is_finite() && v > 0.0 && v <= 30.0) {
            return Err(ParamError::value(
                "speed_kn",
                v,
                "is out of range (allowed > 0 ..= 30)",
            ));
        }
        Ok(v)
    }
}

/// The grid box of the parameters around `hull`.
pub fn grid_box(hull: &HullParams, g: &GridParams) -> Result<GridBox, ParamError> {
    let (l, b, t) = (hull.length_m, hull.breadth_m, hull.draught_m);
    let stem = hull.stem_x_m(t) - 0.5 * l;
    let spacing = g.spacing_m.unwrap_or([l / 120.0, b / 20.0, t / 8.0]);
    let lengths = [
        ("grid.ahead_m", g.ahead_m.unwrap_or(0.15 * l)),
        ("grid.behind_m", g.behind_m.unwrap_or(0.1 * l)),
        ("grid.beside_m", g.beside_m.unwrap_or(b)),
        ("grid.depth_m", g.depth_m.unwrap_or(t)),
        ("grid.above_m", g.above_m.unwrap_or(0.1 * t)),
    ];
    for (k, v) in lengths {
        if !(v.is_finite() && v >= 0.0) {
            return Err(ParamError::value(k, v, "must be >= 0"));
        }
    }
    if spacing.iter().any(|s| !(s.is_finite() && *s > 0.0)) {
        return Err(ParamError::value(
            "grid.spacing_m",
            format!("{spacing:?}:"),
            "each must be > 0",
        ));
    }
    let min = [-0.5 * l - lengths[1].1, -lengths[2].1, -lengths[3].1];
    let max = [stem + lengths[0].1, lengths[2].1, lengths[4].1];
    let counts = [0, 1, 2].map(|d| ((max[d] - min[d]) / spacing[d]).ceil() as usize + 1);
    let nodes: usize = counts.iter().product();
    if counts.iter().any(|&c| c < 2) || nodes > 20_000_000 {
        return Err(ParamError::new(
            "grid.spacing_m",
            format!(
                "makes a grid of {counts:?} nodes: each direction needs 2 or more and at most 2e7 in all"
            ),
        ));
    }
    Ok(GridBox {
        min_m: min,
        counts,
        spacing_m: spacing,
    })
}
