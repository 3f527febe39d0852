//! The fluid node: the steady potential flow around the hull at the run's speed, sampled once
//! on a ship-frame grid and published on `flow_field` (the coupler interpolates it at every ice
//! piece). The speed is constant within a run — each sub-condition of speed is its own run — so
//! the grid is built once, after start.
//!
//! Ports: out `flow_field` (`FlowFieldNode`, one message: the whole grid, x fastest).
//!
//! Parameters (`[nodes.NAME.params]`, all optional):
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

use std::time::Instant;

use brash_hull::{HullParams, ShipScene};
use brash_runtime::{NodeContext, RuntimeError};
use brash_schemas::messages::FlowFieldNode;
use serde::{Deserialize, Serialize};

use crate::body::HullPanelling;
use crate::grid::GridBox;
use crate::ship::{GridAccuracy, ShipFlow, ShipFlowError, WaveSettings};

pub use brash_hull::KNOT_M_S;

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

/// When and how the wave pattern is added.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct WaveParams {
    /// Waves on above this Froude number U/√(gL).
    pub above_froude: f64,
    /// Shortest wave kept, m (default: half the transverse wavelength 2πU²/g, or 6 grid
    /// spacings if that is longer).
    pub shortest_wavelength_m: Option<f64>,
    /// Which sources make waves: `"forebody"` (the bow wave system) or `"hull"` (all).
    pub sources: String,
}

impl Default for WaveParams {
    fn default() -> Self {
        WaveParams {
            above_froude: 0.1,
            shortest_wavelength_m: None,
            sources: "forebody".into(),
        }
    }
}

/// Parameters of the fluid node.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct FluidParams {
    /// The model.
    pub model: String,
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
            model: "potential".into(),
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
    pub fn check(&self) -> Result<(), String> {
        if self.model != "potential" {
            return Err(format!(
                "model = {:?} is not a fluid-node model (allowed: \"potential\"; still water needs no fluid node — give the coupler fluid = \"still\")",
                self.model
            ));
        }
        if !matches!(self.waves.sources.as_str(), "forebody" | "hull") {
            return Err(format!(
                "waves.sources = {:?} (allowed: \"forebody\", \"hull\")",
                self.waves.sources
            ));
        }
        if let Some(l) = self.waves.shortest_wavelength_m
            && !(l.is_finite() && l > 0.0)
        {
            return Err(format!("waves.shortest_wavelength_m = {l} must be > 0"));
        }
        if self.waves.above_froude.is_nan() || self.waves.above_froude < 0.0 {
            return Err(format!(
                "waves.above_froude = {} must be >= 0",
                self.waves.above_froude
            ));
        }
        let p = &self.panels;
        if p.stations < 4 || p.levels < 1 || p.across < 1 {
            return Err(format!(
                "panels = {{ stations = {}, levels = {}, across = {} }}: needs stations >= 4, levels >= 1, across >= 1",
                p.stations, p.levels, p.across
            ));
        }
        if !(self.gravity_m_s2.is_finite() && self.gravity_m_s2 > 0.0) {
            return Err(format!("gravity_m_s2 = {} must be > 0", self.gravity_m_s2));
        }
        Ok(())
    }
}

/// Errors of the fluid node.
#[derive(Debug, thiserror::Error)]
pub enum FluidNodeError {
    /// Transport.
    #[error(transparent)]
    Runtime(#[from] RuntimeError),
    /// A parameter.
    #[error("params: {0}")]
    Params(String),
    /// The flow.
    #[error(transparent)]
    Flow(#[from] ShipFlowError),
}

/// What the node computed, written as the report.
#[derive(Debug, Serialize)]
pub struct FluidReport {
    /// Parameters.
    pub params: FluidParams,
    /// Ship speed, m/s.
    pub speed_m_s: f64,
    /// Froude number.
    pub froude: f64,
    /// Hull panels (below the waterline; each with its image).
    pub panels: usize,
    /// Panel solve (assembly + LU), s.
    pub solve_s: f64,
    /// Wave θ nodes (0: waves off).
    pub wave_quadrature_nodes: usize,
    /// Grid nodes.
    pub grid_nodes: usize,
    /// Grid box.
    pub grid_min_m: [f64; 3],
    /// Grid counts.
    pub grid_counts: [usize; 3],
    /// Grid spacing, m.
    pub grid_spacing_m: [f64; 3],
    /// Building the grid, s.
    pub grid_s: f64,
    /// Largest water speed on the grid over U.
    pub max_speed_over_ship_speed: f64,
    /// Lowest and highest surface elevation on the grid, m.
    pub elevation_range_m: [f64; 2],
    /// Interpolation error of the grid.
    pub interpolation: GridAccuracy,
}

fn hull_of(params: &FluidParams, scene: Option<&ShipScene>) -> Result<HullParams, String> {
    if let Some(p) = params.hull_params {
        p.validate().map_err(|e| format!("hull_params: {e}"))?;
        return Ok(p);
    }
    if let Some(name) = &params.hull {
        return HullParams::preset(name).map_err(|e| e.0);
    }
    scene.map(|s| s.hull).ok_or_else(|| {
        "no hull: give hull or hull_params (the run has no scene: no DEM node)".into()
    })
}

/// The grid box of the parameters around `hull`.
pub fn grid_box(hull: &HullParams, g: &GridParams) -> Result<GridBox, String> {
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
            return Err(format!("{k} = {v} must be >= 0"));
        }
    }
    if spacing.iter().any(|s| !(s.is_finite() && *s > 0.0)) {
        return Err(format!("grid.spacing_m = {spacing:?}: each must be > 0"));
    }
    let min = [-0.5 * l - lengths[1].1, -lengths[2].1, -lengths[3].1];
    let max = [stem + lengths[0].1, lengths[2].1, lengths[4].1];
    let counts = [0, 1, 2].map(|d| ((max[d] - min[d]) / spacing[d]).ceil() as usize + 1);
    let nodes: usize = counts.iter().product();
    if counts.iter().any(|&c| c < 2) || nodes > 20_000_000 {
        return Err(format!(
            "grid of {counts:?} nodes: each direction needs 2 or more and at most 2e7 in all (change grid.spacing_m)"
        ));
    }
    Ok(GridBox {
        min_m: min,
        counts,
        spacing_m: spacing,
    })
}

/// The flow the parameters ask for around `hull` at `speed_m_s`, for the grid `grid` (whose
/// extent sets the wave model's reach): the double body solved, the waves on above the Froude
/// number of `params.waves`.
pub fn ship_flow(
    params: &FluidParams,
    hull: &HullParams,
    speed_m_s: f64,
    grid: &GridBox,
) -> Result<ShipFlow, FluidNodeError> {
    params.check().map_err(FluidNodeError::Params)?;
    let (g, speed) = (params.gravity_m_s2, speed_m_s);
    let froude = speed / (g * hull.length_m).sqrt();
    let forebody_only = params.waves.sources == "forebody";
    let transverse = 2.0 * std::f64::consts::PI * speed * speed / g;
    let waves = (froude > params.waves.above_froude).then(|| {
        let shortest = params
            .waves
            .shortest_wavelength_m
            .unwrap_or((0.5 * transverse).max(6.0 * grid.spacing_m[0].max(grid.spacing_m[1])));
        let extent = [0, 1].map(|d| grid.spacing_m[d] * (grid.counts[d] - 1) as f64);
        WaveSettings {
            shortest_wavelength_m: shortest,
            reach_m: (extent[0].powi(2) + extent[1].powi(2)).sqrt(),
            forebody_only,
        }
    });
    Ok(ShipFlow::new(hull, speed, g, params.panels, waves)?)
}

/// Runs the fluid node.
pub fn run(ctx: &mut NodeContext) -> Result<(), FluidNodeError> {
    let params: FluidParams = ctx.params()?;
    params.check().map_err(FluidNodeError::Params)?;
    let scene = ctx.plan().scene.as_ref();
    let hull = hull_of(&params, scene).map_err(FluidNodeError::Params)?;
    let speed_kn = params
        .speed_kn
        .or(scene.map(|s| s.speed_kn))
        .ok_or_else(|| {
            FluidNodeError::Params(
                "no speed: give speed_kn (the run has no scene: no DEM node)".into(),
            )
        })?;
    if !(speed_kn.is_finite() && speed_kn > 0.0 && speed_kn <= 30.0) {
        return Err(FluidNodeError::Params(format!(
            "speed_kn = {speed_kn} is out of range (allowed > 0 ..= 30)"
        )));
    }
    let grid = grid_box(&hull, &params.grid).map_err(FluidNodeError::Params)?;
    let mut out = ctx.output::<FlowFieldNode>("flow_field")?;
    if ctx.start()? == brash_runtime::Wake::Stop {
        return Ok(());
    }
    let speed = speed_kn * KNOT_M_S;
    let froude = speed / (params.gravity_m_s2 * hull.length_m).sqrt();
    let t0 = Instant::now();
    let flow = ship_flow(&params, &hull, speed, &grid)?;
    let solve_s = t0.elapsed().as_secs_f64();
    let t0 = Instant::now();
    let sampled = flow.sample_grid(grid);
    let grid_s = t0.elapsed().as_secs_f64();
    out.send(0, 0.0, sampled.nodes())?;
    out.end_of_stream()?;
    let interpolation = flow.interpolation_error(&sampled, params.validation_points);
    let nodes = sampled.nodes();
    let max_speed = nodes
        .iter()
        .map(|n| {
            let v = n.velocity_m_s;
            ((v[0] - speed).powi(2) + v[1].powi(2) + v[2].powi(2)).sqrt()
        })
        .fold(0.0, f64::max);
    let elevation = nodes
        .iter()
        .fold([f64::INFINITY, f64::NEG_INFINITY], |r, n| {
            [
                r[0].min(n.surface_elevation_m),
                r[1].max(n.surface_elevation_m),
            ]
        });
    eprintln!(
        "fluid: {} panels solved in {solve_s:.2} s; Fr = {froude:.3}, waves {}; grid of {} nodes in {grid_s:.2} s; interpolation error away from the hull max {:.2e} U, rms {:.2e} U; next to it max {:.2e} U, rms {:.2e} U",
        flow.potential().body().panels.len(),
        if flow.waves().is_some() { "on" } else { "off" },
        nodes.len(),
        interpolation.away.max_velocity_over_speed,
        interpolation.away.rms_velocity_over_speed,
        interpolation.near.max_velocity_over_speed,
        interpolation.near.rms_velocity_over_speed,
    );
    if let Some(path) = ctx.report_path(params.report.as_deref(), "fluid.json") {
        let report = FluidReport {
            params: params.clone(),
            speed_m_s: speed,
            froude,
            panels: flow.potential().body().panels.len(),
            solve_s,
            wave_quadrature_nodes: flow.waves().map_or(0, |w| w.quadrature_nodes()),
            grid_nodes: nodes.len(),
            grid_min_m: grid.min_m,
            grid_counts: grid.counts,
            grid_spacing_m: grid.spacing_m,
            grid_s,
            max_speed_over_ship_speed: max_speed / speed,
            elevation_range_m: elevation,
            interpolation,
        };
        brash_runtime::write_report(&path, &report)?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bad_grid_and_wave_parameters_are_named() {
        let hull = HullParams::ice_class_cargo_120m();
        let bad = |g: GridParams| grid_box(&hull, &g).unwrap_err();
        let e = bad(GridParams {
            depth_m: Some(-1.0),
            ..Default::default()
        });
        assert!(e.contains("grid.depth_m = -1 must be >= 0"), "{e}");
        let e = bad(GridParams {
            spacing_m: Some([1.0, 0.0, 1.0]),
            ..Default::default()
        });
        assert!(e.contains("grid.spacing_m"), "{e}");
        let e = bad(GridParams {
            spacing_m: Some([0.01, 0.01, 0.01]),
            ..Default::default()
        });
        assert!(e.contains("at most 2e7"), "{e}");
        let mut params = FluidParams::default();
        params.waves.sources = "stern".into();
        let grid = grid_box(&hull, &GridParams::default()).unwrap();
        let e = ship_flow(&params, &hull, 5.0, &grid)
            .unwrap_err()
            .to_string();
        assert!(e.contains("waves.sources = \"stern\""), "{e}");
        let mut params = FluidParams::default();
        params.waves.shortest_wavelength_m = Some(0.0);
        assert!(
            params
                .check()
                .unwrap_err()
                .contains("waves.shortest_wavelength_m = 0")
        );
        let mut params = FluidParams::default();
        params.panels.stations = 2;
        assert!(params.check().unwrap_err().contains("stations >= 4"));
        let params = FluidParams {
            model: "still".into(),
            ..FluidParams::default()
        };
        assert!(
            params
                .check()
                .unwrap_err()
                .contains("give the coupler fluid = \"still\"")
        );
    }
}
