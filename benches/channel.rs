//! Channel-scene benchmark (issues 4 and 6), a bench binary:
//! `cargo bench --bench channel [-- SIM_SECONDS]`.
//!
//! 1. The paper's scene — the 120 m ship at 6 kn through 0.7 m brash ice at 90 % — as
//!    `launch/channel-6kn-90.toml` configures it, DEM and still-water coupler in one process:
//!    particle-steps per second and simulated seconds per wall second (default 2 s simulated,
//!    after the bow has entered the ice).
//! 2. The small coupled scene `launch/channel-small.toml` two ways: the same physics in one
//!    process, and `brash run` with DEM, coupler and recorder as separate processes over
//!    iceoryx2; the ratio is the cost of the processes (and the recording).
//!
//! Prints a Markdown table for BENCHMARKS.md.

use std::path::Path;
use std::process::Command;
use std::time::Instant;

use brash_coupler::piece_forces::{PieceForces, StillWaterModel};
use brash_dem::node::{DemParams, align_time_step, apply_hydro_forces, particle_states};
use brash_dem::scene::ChannelScene;

fn repo() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// DEM parameters of a launch file's `dem` node.
fn dem_params(launch: &str) -> (DemParams, f64, u64) {
    let plan = brash_launch::load(&repo().join(launch)).expect("launch file loads");
    let node = plan
        .nodes
        .iter()
        .find(|n| n.name == "dem")
        .expect("a dem node");
    let params: DemParams = serde_json::from_value(node.params.clone()).expect("dem params");
    (params, plan.duration_s, plan.seed)
}

struct Measured {
    wall_s: f64,
    sim_s: f64,
    sphere_steps: f64,
    spheres_end: usize,
    resistance_n: f64,
}

/// The DEM and still water in one process, lock-step as the nodes do it, for `sim_s` seconds
/// after `skip_s` (not timed).
fn in_process(params: &DemParams, seed: u64, skip_s: f64, sim_s: f64) -> Measured {
    let mut scene = ChannelScene::new(params.scene.clone(), seed, true).expect("scene");
    let (dt, per_coupling, _) = align_time_step(
        scene.settings.dt_s,
        params.coupling_interval_s,
        params.load_interval_s,
    )
    .expect("intervals");
    scene.settings.dt_s = dt;
    let mut water = PieceForces::new(StillWaterModel::default(), params.scene.ice.thickness_m);
    let mut states = Vec::new();
    let mut forces = Vec::new();
    let mut interval = |scene: &mut ChannelScene, count: bool| -> (f64, f64) {
        particle_states(scene, &mut states);
        forces.clear();
        forces.extend(states.iter().map(|p| water.force(p)));
        apply_hydro_forces(scene, &forces);
        let (mut sphere_steps, mut fx) = (0.0, 0.0);
        // As the node does it: the steps of the interval on the thread pool in one go.
        rayon::scope(|_| {
            for _ in 0..per_coupling {
                scene.step();
                if count {
                    sphere_steps += scene.sphere_count() as f64;
                    fx += scene
                        .stepper
                        .panel_loads
                        .iter()
                        .map(|p| p.force_n[0])
                        .sum::<f64>();
                }
            }
        });
        scene.maintain_window().expect("window");
        (sphere_steps, fx)
    };
    let coupling = dt * per_coupling as f64;
    for _ in 0..(skip_s / coupling).round() as usize {
        interval(&mut scene, false);
    }
    let t0 = Instant::now();
    let (mut sphere_steps, mut fx, mut steps) = (0.0, 0.0, 0.0);
    let n = (sim_s / coupling).round() as usize;
    for _ in 0..n {
        let (s, f) = interval(&mut scene, true);
        sphere_steps += s;
        fx += f;
        steps += per_coupling as f64;
    }
    Measured {
        wall_s: t0.elapsed().as_secs_f64(),
        sim_s: n as f64 * coupling,
        sphere_steps,
        spheres_end: scene.sphere_count(),
        resistance_n: -fx / steps,
    }
}

fn main() {
    let sim_s: f64 = std::env::args()
        .skip(1)
        .find_map(|a| a.parse().ok())
        .unwrap_or(2.0);
    println!(
        "| scene | run | simulated s | wall s | sim s / wall s | particle-steps/s | spheres | mean ice resistance N |"
    );
    println!("|---|---|---|---|---|---|---|---|");
    let (paper, _, seed) = dem_params("launch/channel-6kn-90.toml");
    let m = in_process(&paper, seed, 3.0, sim_s);
    println!(
        "| 120 m ship, 6 kn, 0.7 m at 90 % | one process (after 3 s) | {:.2} | {:.1} | {:.4} | {:.3e} | {} | {:.3e} |",
        m.sim_s,
        m.wall_s,
        m.sim_s / m.wall_s,
        m.sphere_steps / m.wall_s,
        m.spheres_end,
        m.resistance_n
    );
    let (small, duration, seed) = dem_params("launch/channel-small.toml");
    let m = in_process(&small, seed, 0.0, duration);
    println!(
        "| small (12 m, 0.4 m ice) | one process | {:.2} | {:.2} | {:.3} | {:.3e} | {} | {:.3e} |",
        m.sim_s,
        m.wall_s,
        m.sim_s / m.wall_s,
        m.sphere_steps / m.wall_s,
        m.spheres_end,
        m.resistance_n
    );
    let exe = repo().join("target/release/brash");
    if exe.is_file() {
        let out =
            std::env::temp_dir().join(format!("brash-channel-bench-{}.mcap", std::process::id()));
        let t0 = Instant::now();
        let status = Command::new(&exe)
            .args(["run", "launch/channel-small.toml", "--output"])
            .arg(&out)
            .current_dir(repo())
            .output()
            .expect("brash runs");
        let wall = t0.elapsed().as_secs_f64();
        assert!(
            status.status.success(),
            "{}",
            String::from_utf8_lossy(&status.stderr)
        );
        println!(
            "| small (12 m, 0.4 m ice) | brash run: dem + coupler + recorder processes | {duration:.2} | {wall:.2} | {:.3} | — | — | — |",
            duration / wall
        );
        println!(
            "\nprocesses over one process (wall, start-up included): {:.2}x",
            wall / m.wall_s
        );
        let _ = std::fs::remove_file(&out);
        let _ = std::fs::remove_file(out.with_extension("coupler.json"));
    } else {
        println!("\n(build `cargo build --release` for the multi-process comparison)");
    }
}
