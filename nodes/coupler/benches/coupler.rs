//! Coupler benchmark (issue 6), a bench binary: `cargo bench -p brash-coupler --bench coupler`.
//!
//! The cost of one exchange per ice piece: the hydrodynamic force, torque and added mass of
//! every piece of the small channel scene (`launch/channel-small-potential.toml`, after 1 s),
//! in still water and in the fluid node's flow grid (the grid sample included). Medians of 15
//! passes over all pieces. Prints a Markdown table for BENCHMARKS.md.

use std::path::Path;
use std::time::Instant;

use brash_coupler::piece_forces::{PieceForces, WaterModel};
use brash_dem::params::{DemParams, align_time_step};
use brash_dem::scene::{ChannelScene, KNOT_M_S};
use brash_dem::stage::particle_states;
use brash_fluid::params::{FluidParams, grid_box};
use brash_fluid::stage::ship_flow;
use brash_schemas::messages::ParticleState;

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn main() {
    let launch =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../launch/channel-small-potential.toml");
    let plan = brash_launch::load(&launch).expect("launch file");
    let node = |name: &str| {
        plan.nodes
            .iter()
            .find(|n| n.name == name)
            .expect("node")
            .params
            .clone()
    };
    let dem: DemParams = serde_json::from_value(node("dem")).expect("dem params");
    let fluid: FluidParams = serde_json::from_value(node("fluid")).expect("fluid params");
    let hull = dem.scene.hull_params().expect("hull");
    let speed = dem.scene.speed_kn * KNOT_M_S;
    let grid = grid_box(&hull, &fluid.grid).expect("grid");
    let flow = ship_flow(&fluid, &hull, speed, &grid).expect("flow");
    let sampled = flow.sample_grid(grid);
    let mut scene = ChannelScene::new(dem.scene.clone(), plan.seed, true).expect("scene");
    let (dt, _, _) = align_time_step(
        scene.settings.dt_s,
        dem.coupling_interval_s,
        dem.load_interval_s,
    )
    .expect("time step");
    scene.settings.dt_s = dt;
    for _ in 0..(1.0 / dt) as usize {
        scene.step();
    }
    let mut states = Vec::new();
    particle_states(&scene, &mut states);
    let mut water = PieceForces::new(WaterModel::default(), dem.scene.ice.thickness_m);
    let mut o = dem.scene.hull_origin_m(&hull, scene.time_s);
    o[2] += hull.draught_m;
    // Seconds per piece of one pass of `per_piece` over every piece, median of 15 passes.
    let mut timed = |per_piece: &mut dyn FnMut(&mut PieceForces, &ParticleState) -> f64| {
        median(
            (0..15)
                .map(|_| {
                    let t0 = Instant::now();
                    let s: f64 = states.iter().map(|p| per_piece(&mut water, p)).sum();
                    std::hint::black_box(s);
                    t0.elapsed().as_secs_f64() / states.len() as f64
                })
                .collect(),
        )
    };
    let at = |p: &ParticleState| {
        let x = p.position_m;
        sampled.sample([x[0] - o[0], x[1] - o[1], x[2] - o[2]])
    };
    let still = timed(&mut |w, p| w.force(p).force_n[2]);
    let in_flow = timed(&mut |w, p| w.force_in(p, &at(p), speed).force_n[2]);
    let sample = timed(&mut |_, p| at(p).elevation_m);
    println!("| pieces | water | µs per piece per exchange | of which the grid sample |");
    println!("|---|---|---|---|");
    println!("| {} | still | {:.2} | — |", states.len(), still * 1e6);
    println!(
        "| {} | potential flow grid ({} nodes) | {:.2} | {:.3} |",
        states.len(),
        sampled.nodes().len(),
        in_flow * 1e6,
        sample * 1e6
    );
}
