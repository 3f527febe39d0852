//! Where the DEM's time goes on a launch file's channel scene, as the ship enters the ice:
//! the DEM stage and the still-water coupler's stage in one process (as `benches/channel.rs`),
//! each stage's wall time per window of simulated time, and the spheres in the window.
//!
//! `cargo run --release --example dem_profile -- [LAUNCH] [SIM_SECONDS] [WINDOW_S]`
//! (default `launch/channel-6kn-90.toml`, 20 s, windows of 5 s). `BRASH_SET=dem.KEY=VALUE,...`
//! is not read: edit a copy of the launch file for variants.

use std::time::Instant;

use brash_coupler::params::{CouplerParams, FluidModel};
use brash_coupler::stage::CouplerStage;
use brash_dem::params::DemParams;
use brash_dem::stage::{DemError, DemStage};

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let launch = args
        .first()
        .cloned()
        .unwrap_or_else(|| "launch/channel-6kn-90.toml".into());
    let sim_s: f64 = args.get(1).and_then(|a| a.parse().ok()).unwrap_or(20.0);
    let window_s: f64 = args.get(2).and_then(|a| a.parse().ok()).unwrap_or(5.0);
    let plan = brash_launch::load(std::path::Path::new(&launch)).expect("launch file loads");
    let node = plan
        .nodes
        .iter()
        .find(|n| n.name == "dem")
        .expect("a dem node");
    let params: DemParams = serde_json::from_value(node.params.clone()).expect("dem params");
    let ship = params
        .scene
        .ship_scene("dem", params.load_interval_s, params.coupling_interval_s)
        .expect("ship scene");
    let mut dem = DemStage::new(&params, plan.seed, true, sim_s).expect("scene");
    let mut water = CouplerStage::new(CouplerParams::default(), FluidModel::Still, Some(ship))
        .expect("coupler");
    println!(
        "dt {:.3e} s ({}), {} steps per coupling interval",
        dem.dt_s(),
        dem.scene.time_step_bound.1,
        dem.steps_per_coupling()
    );
    println!(
        "| simulated s | spheres | wall s | coupler s | clumps | integration | neighbours | walls | bonds | hull | contacts | energy | resistance N | pieces < 1 cm/s | < 5 cm/s | near hull | edge load across kN | flags |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|");
    let (mut states, mut forces) = (Vec::new(), Vec::new());
    let mut last = dem.stage_times();
    let mut t0 = Instant::now();
    let mut coupler_s = 0.0;
    let mut next = window_s;
    let (mut fx, mut steps) = (0.0, 0u64);
    // The largest load across a level-ice edge sphere (along the edge and vertical) in the
    // window, N: what a rigid edge is checked by.
    let mut edge_n = 0.0f64;
    while !dem.is_finished() {
        let c0 = Instant::now();
        dem.particle_states(&mut states);
        water
            .on_particle_states(dem.time_s(), &states, &mut forces)
            .expect("coupler");
        dem.apply_hydro_forces(&forces);
        coupler_s += c0.elapsed().as_secs_f64();
        dem.advance(
            |stepper| {
                fx += stepper
                    .panel_loads
                    .iter()
                    .map(|p| p.force_n[0])
                    .sum::<f64>();
                steps += 1;
                let l = stepper.energy.max_kinematic_load_n;
                edge_n = edge_n.max(l[0].hypot(l[2]));
            },
            |_, _, _, _| Ok::<(), DemError>(()),
        )
        .expect("dem");
        if dem.time_s() + 1e-9 >= next || dem.is_finished() {
            let now = dem.stage_times();
            let d = |f: fn(&brash_schemas::messages::DemStageTimes) -> f64| f(&now) - f(&last);
            // Pieces (clumps) whose centre and fastest point move slower than 1 and 5 cm/s:
            // what sleeping at rest could leave out.
            let clumps = &dem.scene.ice.clumps;
            let slow = |limit: f64| {
                let n = clumps
                    .iter()
                    .filter(|c| {
                        let v = c.velocity_m_s;
                        let w = c.angular_velocity_rad_s();
                        let speed = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt()
                            + (w[0] * w[0] + w[1] * w[1] + w[2] * w[2]).sqrt()
                                * c.equivalent_radius_m
                                * 2.0;
                        speed < limit
                    })
                    .count();
                100.0 * n as f64 / clumps.len().max(1) as f64
            };
            println!(
                "| {:.1} | {} | {:.1} | {:.1} | {:.1} | {:.1} | {:.1} | {:.1} | {:.1} | {:.1} | {:.1} | {:.1} | {:.3e} | {:.0} % | {:.0} % | {} | {:.1} | {} |",
                dem.time_s(),
                dem.scene.sphere_count(),
                t0.elapsed().as_secs_f64(),
                coupler_s,
                d(|t| t.clumps_s),
                d(|t| t.integration_s),
                d(|t| t.neighbour_search_s),
                d(|t| t.walls_s),
                d(|t| t.bonds_s),
                d(|t| t.hull_s),
                d(|t| t.contact_forces_s),
                d(|t| t.energy_s),
                -fx / steps.max(1) as f64,
                slow(0.01),
                slow(0.05),
                dem.scene.stepper.hull_near_list().1,
                edge_n / 1e3,
                brash_schemas::validity::describe(dem.flags()),
            );
            edge_n = 0.0;
            last = now;
            t0 = Instant::now();
            coupler_s = 0.0;
            fx = 0.0;
            steps = 0;
            next += window_s;
        }
    }
    // A digest of the ice's state, to compare builds bit for bit.
    use std::hash::{Hash, Hasher};
    let mut h = std::collections::hash_map::DefaultHasher::new();
    for p in &dem.scene.ice.spheres.position_m {
        p.map(f64::to_bits).hash(&mut h);
    }
    for v in &dem.scene.ice.spheres.velocity_m_s {
        v.map(f64::to_bits).hash(&mut h);
    }
    println!(
        "state digest {:016x} ({} spheres)",
        h.finish(),
        dem.scene.sphere_count()
    );
    if let Some(limit) = dem.scene.rigid_edge_limit_n() {
        println!(
            "rigid edges: limit across an edge sphere {:.1} kN",
            limit / 1e3
        );
    }
}
