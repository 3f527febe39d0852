//! The DEM and the coupler (still water, or a flow grid of the fluid node) stepped together in
//! one process, lock-step exactly as the nodes do it over channels: for benchmarks (the cost of
//! separate processes) and for tests that need the coupled physics without the dataflow.

use std::time::Instant;

use brash_dem::params::DemParams;
use brash_dem::scene::SceneError;
use brash_dem::stage::{DemError, DemStage};
use brash_fluid::grid::FlowGrid;

use crate::params::{CouplerParams, FluidModel};
use crate::stage::CouplerStage;

/// What a coupled run measured.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CoupledRun {
    /// Wall time of the measured part, s.
    pub wall_s: f64,
    /// Simulated time measured, s.
    pub sim_s: f64,
    /// Sphere-steps in the measured part.
    pub sphere_steps: f64,
    /// Spheres at the end.
    pub spheres_end: usize,
    /// Mean ice resistance over the measured part (−F_x of the contacts on the hull), N.
    pub mean_resistance_n: f64,
}

/// Runs the DEM scene of `params` with still water, `skip_s` simulated seconds untimed, then
/// `sim_s` measured.
pub fn run_coupled(
    params: &DemParams,
    seed: u64,
    skip_s: f64,
    sim_s: f64,
) -> Result<CoupledRun, SceneError> {
    run_coupled_in(params, seed, skip_s, sim_s, None)
}

/// As [`run_coupled`], in the flow `flow` (the fluid node's grid, ship frame) when given.
pub fn run_coupled_in(
    params: &DemParams,
    seed: u64,
    skip_s: f64,
    sim_s: f64,
    flow: Option<&FlowGrid>,
) -> Result<CoupledRun, SceneError> {
    let ship =
        params
            .scene
            .ship_scene("dem", params.load_interval_s, params.coupling_interval_s)?;
    let coupling = params.coupling_interval_s;
    let (skip, n) = (
        (skip_s / coupling).round() as u64,
        (sim_s / coupling).round() as u64,
    );
    // The DEM node's own stage, run for the skipped and the measured intervals.
    let mut dem = DemStage::new(params, seed, true, (skip + n) as f64 * coupling)
        .map_err(|e| SceneError(e.to_string()))?;
    // The coupler's own stage answers the pieces, as the node does.
    let fluid = if flow.is_some() {
        FluidModel::Potential
    } else {
        FluidModel::Still
    };
    let mut water = CouplerStage::new(CouplerParams::default(), fluid, Some(ship))
        .map_err(|e| SceneError(e.to_string()))?;
    if let Some(grid) = flow {
        water.on_flow_field(grid.nodes());
        water
            .flow_field_done()
            .map_err(|e| SceneError(e.to_string()))?;
    }
    let mut states = Vec::new();
    let mut forces = Vec::new();
    let mut t0 = Instant::now();
    let (mut sphere_steps, mut fx, mut steps) = (0.0, 0.0, 0.0);
    let mut interval = 0u64;
    while !dem.is_finished() {
        if interval == skip {
            t0 = Instant::now();
        }
        let count = interval >= skip;
        dem.particle_states(&mut states);
        water
            .on_particle_states(dem.time_s(), &states, &mut forces)
            .map_err(|e| SceneError(e.to_string()))?;
        dem.apply_hydro_forces(&forces);
        let spheres = dem.scene.sphere_count() as f64;
        let step_before = dem.step();
        dem.advance(
            |stepper| {
                if count {
                    sphere_steps += spheres;
                    fx += stepper
                        .panel_loads
                        .iter()
                        .map(|p| p.force_n[0])
                        .sum::<f64>();
                }
            },
            |_, _, _, _| Ok::<(), DemError>(()),
        )
        .map_err(|e| SceneError(e.to_string()))?;
        if count {
            steps += (dem.step() - step_before) as f64;
        }
        interval += 1;
    }
    Ok(CoupledRun {
        wall_s: t0.elapsed().as_secs_f64(),
        sim_s: n as f64 * coupling,
        sphere_steps,
        spheres_end: dem.scene.sphere_count(),
        mean_resistance_n: -fx / steps.max(1.0),
    })
}
