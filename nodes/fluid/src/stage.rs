//! The fluid stage without transport: the steady potential flow around the hull at the ship's
//! speed solved once (Hess–Smith panels, double body; the Kelvin waves above a Froude number),
//! sampled on the ship-frame grid the coupler interpolates, with its accuracy reported.

use std::time::Instant;

use brash_hull::HullParams;
use serde::Serialize;

use crate::grid::{FlowGrid, GridBox};
use crate::params::{FluidParams, WaveSources, grid_box};
use crate::ship::{GridAccuracy, ShipFlow, ShipFlowError, WaveSettings};
use brash_schemas::ParamError;

/// Errors of the fluid stage.
#[derive(Debug, thiserror::Error)]
pub enum FluidError {
    /// A parameter.
    #[error("params: {0}")]
    Params(#[from] ParamError),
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

/// The flow the parameters ask for around `hull` at `speed_m_s`, for the grid `grid` (whose
/// extent sets the wave model's reach): the double body solved, the waves on above the Froude
/// number of `params.waves`.
pub fn ship_flow(
    params: &FluidParams,
    hull: &HullParams,
    speed_m_s: f64,
    grid: &GridBox,
) -> Result<ShipFlow, FluidError> {
    params.check()?;
    let (g, speed) = (params.gravity_m_s2, speed_m_s);
    let froude = speed / (g * hull.length_m).sqrt();
    let forebody_only = params.waves.sources == WaveSources::Forebody;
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

/// The flow of `params` around `hull` at `speed_kn`, sampled on its grid, and the report of how
/// it was made and how well the grid holds it.
pub fn flow_field(
    params: &FluidParams,
    hull: &HullParams,
    speed_kn: f64,
) -> Result<(FlowGrid, FluidReport), FluidError> {
    let grid = grid_box(hull, &params.grid)?;
    let speed = speed_kn * brash_hull::KNOT_M_S;
    let froude = speed / (params.gravity_m_s2 * hull.length_m).sqrt();
    let t0 = Instant::now();
    let flow = ship_flow(params, hull, speed, &grid)?;
    let solve_s = t0.elapsed().as_secs_f64();
    let t0 = Instant::now();
    let sampled = flow.sample_grid(grid);
    let grid_s = t0.elapsed().as_secs_f64();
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
    Ok((sampled, report))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::GridParams;

    #[test]
    fn bad_grid_and_wave_parameters_are_named() {
        let hull = HullParams::ice_class_cargo_120m();
        let bad = |g: GridParams| grid_box(&hull, &g).unwrap_err().to_string();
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
        let e = serde_json::from_value::<FluidParams>(
            serde_json::json!({ "waves": { "sources": "stern" } }),
        )
        .unwrap_err()
        .to_string();
        assert!(
            e.contains("unknown variant `stern`, expected `forebody` or `hull`"),
            "{e}"
        );
        let mut params = FluidParams::default();
        params.waves.shortest_wavelength_m = Some(0.0);
        assert!(
            params
                .check()
                .unwrap_err()
                .to_string()
                .contains("waves.shortest_wavelength_m = 0")
        );
        let mut params = FluidParams::default();
        params.panels.stations = 2;
        assert!(
            params
                .check()
                .unwrap_err()
                .to_string()
                .contains("stations >= 4")
        );
        let params = FluidParams {
            model: crate::params::FluidNodeModel::Still,
            ..FluidParams::default()
        };
        assert!(
            params
                .check()
                .unwrap_err()
                .to_string()
                .contains("give the coupler fluid = \"still\"")
        );
    }
}
