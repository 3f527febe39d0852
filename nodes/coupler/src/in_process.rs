//! The DEM and the coupler (still water, or a flow grid of the fluid node) stepped together in
//! one process, lock-step exactly as the nodes do it over channels: for benchmarks (the cost of
//! separate processes) and for tests that need the coupled physics without the dataflow.

use std::time::Instant;

use brash_dem::node::{DemParams, align_time_step, apply_hydro_forces, particle_states};
use brash_dem::scene::{ChannelScene, SceneError};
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
    let mut scene = ChannelScene::new(params.scene.clone(), seed, true)?;
    let (dt, per_coupling, _) = align_time_step(
        scene.settings.dt_s,
        params.coupling_interval_s,
        params.load_interval_s,
    )
    .map_err(SceneError)?;
    scene.settings.dt_s = dt;
    scene.stepper.energy_interval = per_coupling;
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
    let mut interval = |scene: &mut ChannelScene, count: bool| -> Result<(f64, f64), SceneError> {
        particle_states(scene, &mut states);
        water
            .on_particle_states(scene.time_s, &states, &mut forces)
            .map_err(|e| SceneError(e.to_string()))?;
        apply_hydro_forces(scene, &forces);
        let (mut sphere_steps, mut fx) = (0.0, 0.0);
        // As the node does it: the steps of the interval on the thread pool in one go.
        let spheres = scene.sphere_count() as f64;
        rayon::scope(|_| {
            scene.steps(per_coupling as usize, |stepper| {
                if count {
                    sphere_steps += spheres;
                    fx += stepper
                        .panel_loads
                        .iter()
                        .map(|p| p.force_n[0])
                        .sum::<f64>();
                }
            })
        });
        scene.maintain_window()?;
        Ok((sphere_steps, fx))
    };
    let coupling = dt * per_coupling as f64;
    for _ in 0..(skip_s / coupling).round() as usize {
        interval(&mut scene, false)?;
    }
    let t0 = Instant::now();
    let (mut sphere_steps, mut fx, mut steps) = (0.0, 0.0, 0.0);
    let n = (sim_s / coupling).round() as usize;
    for _ in 0..n {
        let (s, f) = interval(&mut scene, true)?;
        sphere_steps += s;
        fx += f;
        steps += per_coupling as f64;
    }
    Ok(CoupledRun {
        wall_s: t0.elapsed().as_secs_f64(),
        sim_s: n as f64 * coupling,
        sphere_steps,
        spheres_end: scene.sphere_count(),
        mean_resistance_n: -fx / steps.max(1.0),
    })
}
