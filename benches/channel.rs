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
//! 3. The small scene in the potential flow (`launch/channel-small-potential.toml`), the same
//!    two ways, with each process's CPU time (how the wall time splits across the processes).
//!
//! 4. `-- flow [SIM_SECONDS]`: the water model as a knob — the small scene at 3, 6 and 9 kn in
//!    still water and in the potential flow: mean ice resistance and cost.
//!
//! 5. `-- resistance [SIM_SECONDS]`: the 120 m ship at 5 kn through 0.7 m ice at 90 %, its mean
//!    ice resistance once the whole hull is in the ice (from 50 s), beside R_CH and Dubrovin.
//!
//! Prints Markdown tables for BENCHMARKS.md.

use std::path::Path;
use std::process::Command;
use std::time::Instant;

use brash_coupler::in_process::run_coupled;
use brash_dem::node::DemParams;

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

/// The fluid node's parameters of a launch file.
fn fluid_params(launch: &str) -> brash_fluid::node::FluidParams {
    let plan = brash_launch::load(&repo().join(launch)).expect("launch file loads");
    let node = plan
        .nodes
        .iter()
        .find(|n| n.name == "fluid")
        .expect("a fluid node");
    serde_json::from_value(node.params.clone()).expect("fluid params")
}

/// The 120 m ship at 5 kn: mean ice resistance with the whole hull in the ice (after 50 s),
/// over `sim_s`, beside R_CH and Dubrovin.
fn resistance(sim_s: f64) {
    use brash_coupler::resistance::{
        dubrovin_for_hull, fsicr_channel_resistance_n, fsicr_ship_from_hull,
    };
    let (mut params, _, seed) = dem_params("launch/channel-6kn-90.toml");
    params.scene.speed_kn = 5.0;
    let m = run_coupled(&params, seed, 50.0, sim_s).expect("scene");
    let hull = params.scene.hull_params().expect("hull");
    let ice = &params.scene.ice;
    let fsicr = fsicr_ship_from_hull(&hull, ice.thickness_m);
    let dubrovin = dubrovin_for_hull(
        &hull,
        ice.thickness_m,
        ice.density_kg_m3 / 1000.0,
        ice.friction,
        5.0 * brash_dem::scene::KNOT_M_S,
    );
    println!(
        "| ship | DEM mean ice resistance, N | FSICR R_CH, N | Dubrovin Eq. 17 (paper units) | wall s |"
    );
    println!("|---|---|---|---|---|");
    println!(
        "| {} m, {} m ice at {} %, 5 kn, {:.0}–{:.0} s | {:.4e} | {:.4e} | {:.4e} | {:.0} |",
        hull.length_m,
        ice.thickness_m,
        ice.concentration * 100.0,
        50.0,
        50.0 + m.sim_s,
        m.mean_resistance_n,
        fsicr_channel_resistance_n(&fsicr),
        dubrovin,
        m.wall_s
    );
    println!(
        "(FSICR inputs from the hull: L_PAR {} m, A_wf {:.1} m², α {:.1}°, φ₂ {:.1}°, H_M = h; {} spheres)",
        fsicr.parallel_length_m,
        fsicr.foreship_waterplane_m2,
        fsicr.waterline_angle_deg,
        fsicr.bow_angle_deg,
        m.spheres_end
    );
}

/// The water model as a knob: the small scene at three speeds in still water and in the
/// potential flow (waves on above Fr 0.1), `sim_s` simulated each after 2 s: the mean ice
/// resistance, and the wall time of the fluid's set-up and of the coupled steps.
fn flow_knob(sim_s: f64) {
    use brash_coupler::in_process::run_coupled_in;
    use brash_fluid::node::{grid_box, ship_flow};
    let launch = "launch/channel-small-potential.toml";
    let (base, _, seed) = dem_params(launch);
    let fluid = fluid_params(launch);
    let hull = base.scene.hull_params().expect("hull");
    println!(
        "| speed kn | Fr | water | mean ice resistance N | fluid set-up s | coupled steps s |"
    );
    println!("|---|---|---|---|---|---|");
    for knots in [3.0, 6.0, 9.0] {
        let mut params = base.clone();
        params.scene.speed_kn = knots;
        let speed = knots * brash_dem::scene::KNOT_M_S;
        let froude = speed / (9.81 * hull.length_m).sqrt();
        let still = run_coupled_in(&params, seed, 2.0, sim_s, None).expect("scene");
        println!(
            "| {knots} | {froude:.3} | still | {:.4e} | — | {:.2} |",
            still.mean_resistance_n, still.wall_s
        );
        // The double body alone (waves off), then with the waves where the Froude number
        // switches them on.
        let mut double_body = fluid.clone();
        double_body.waves.above_froude = f64::INFINITY;
        for model in [&double_body, &fluid] {
            let t0 = Instant::now();
            let grid = grid_box(&hull, &model.grid).expect("grid");
            let flow = ship_flow(model, &hull, speed, &grid).expect("flow");
            if std::ptr::eq(model, &fluid) && flow.waves().is_none() {
                continue;
            }
            let sampled = flow.sample_grid(grid);
            let setup = t0.elapsed().as_secs_f64();
            let m = run_coupled_in(&params, seed, 2.0, sim_s, Some(&sampled)).expect("scene");
            println!(
                "| {knots} | {froude:.3} | potential{} | {:.4e} | {setup:.2} | {:.2} |",
                if flow.waves().is_some() {
                    " + waves"
                } else {
                    ", double body only"
                },
                m.mean_resistance_n,
                m.wall_s
            );
        }
    }
}

fn main() {
    if std::env::args().nth(1).as_deref() == Some("flow") {
        let sim_s = std::env::args()
            .nth(2)
            .and_then(|a| a.parse().ok())
            .unwrap_or(4.0);
        flow_knob(sim_s);
        return;
    }
    if std::env::args().nth(1).as_deref() == Some("resistance") {
        let sim_s = std::env::args()
            .nth(2)
            .and_then(|a| a.parse().ok())
            .unwrap_or(10.0);
        resistance(sim_s);
        return;
    }
    let sim_s: f64 = std::env::args()
        .skip(1)
        .find_map(|a| a.parse().ok())
        .unwrap_or(2.0);
    println!(
        "| scene | run | simulated s | wall s | sim s / wall s | particle-steps/s | spheres | mean ice resistance N |"
    );
    println!("|---|---|---|---|---|---|---|---|");
    let (paper, _, seed) = dem_params("launch/channel-6kn-90.toml");
    let m = run_coupled(&paper, seed, 3.0, sim_s).expect("scene");
    println!(
        "| 120 m ship, 6 kn, 0.7 m at 90 % | one process (after 3 s) | {:.2} | {:.1} | {:.4} | {:.3e} | {} | {:.3e} |",
        m.sim_s,
        m.wall_s,
        m.sim_s / m.wall_s,
        m.sphere_steps / m.wall_s,
        m.spheres_end,
        m.mean_resistance_n
    );
    let (small, duration, seed) = dem_params("launch/channel-small.toml");
    let m = run_coupled(&small, seed, 0.0, duration).expect("scene");
    println!(
        "| small (12 m, 0.4 m ice) | one process | {:.2} | {:.2} | {:.3} | {:.3e} | {} | {:.3e} |",
        m.sim_s,
        m.wall_s,
        m.sim_s / m.wall_s,
        m.sphere_steps / m.wall_s,
        m.spheres_end,
        m.mean_resistance_n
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
        potential(&exe);
    } else {
        println!("\n(build `cargo build --release` for the multi-process comparison)");
    }
}

/// The small scene in the potential flow (`launch/channel-small-potential.toml`): the fluid's
/// set-up and the coupled steps in one process, beside `brash run` with fluid, DEM, coupler and
/// recorder as processes — the wall time and each process's CPU time.
fn potential(exe: &Path) {
    use brash_coupler::in_process::run_coupled_in;
    use brash_fluid::node::{grid_box, ship_flow};
    let launch = "launch/channel-small-potential.toml";
    let (params, duration, seed) = dem_params(launch);
    let fluid = fluid_params(launch);
    let hull = params.scene.hull_params().expect("hull");
    let t0 = Instant::now();
    let grid = grid_box(&hull, &fluid.grid).expect("grid");
    let flow = ship_flow(
        &fluid,
        &hull,
        params.scene.speed_kn * brash_dem::scene::KNOT_M_S,
        &grid,
    )
    .expect("flow");
    let sampled = flow.sample_grid(grid);
    let fluid_s = t0.elapsed().as_secs_f64();
    let m = run_coupled_in(&params, seed, 0.0, duration, Some(&sampled)).expect("scene");
    let one = fluid_s + m.wall_s;
    let out =
        std::env::temp_dir().join(format!("brash-potential-bench-{}.mcap", std::process::id()));
    let t0 = Instant::now();
    let run = Command::new(exe)
        .args(["run", launch, "--output"])
        .arg(&out)
        .current_dir(repo())
        .output()
        .expect("brash runs");
    let wall = t0.elapsed().as_secs_f64();
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert!(run.status.success(), "{stderr}");
    let split = stderr
        .lines()
        .find_map(|l| l.trim().strip_prefix("CPU s per node: "))
        .unwrap_or("—")
        .to_string();
    println!(
        "\n| small scene in the potential flow | wall s | fluid set-up s | DEM + coupler s | CPU s per process |"
    );
    println!("|---|---|---|---|---|");
    println!(
        "| one process | {one:.2} | {fluid_s:.2} | {:.2} | — |",
        m.wall_s
    );
    println!("| `brash run`: fluid + dem + coupler + recorder | {wall:.2} | — | — | {split} |");
    println!(
        "\nprocesses over one process (wall, start-up included): {:.2}x",
        wall / one
    );
    for ext in ["mcap", "coupler.json", "fluid.json"] {
        let _ = std::fs::remove_file(out.with_extension(ext));
    }
}
