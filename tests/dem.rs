//! The DEM node as a process: the small dry channel scene run by `brash run`, its recorded hull
//! loads, and a re-run that reproduces them bit for bit.

mod common;

use common::*;

#[test]
fn the_dry_channel_scene_records_hull_loads_and_reruns_bit_exactly() {
    let (dir, out, _) = run_launch("launch/dem-dry-small.toml", "dry.mcap");
    // 2 s at a 5 ms load interval: 400 messages of panel loads, exactly (and 200 of energy, one
    // per coupling interval).
    let loads = payloads(&out, "/hull_panel_loads");
    assert_eq!(loads.len(), 400);
    // The bow meets the ice (it starts 0.5 m short of it at 3.1 m/s): loads appear, pushing aft.
    let fx: Vec<f64> = loads
        .iter()
        .map(|m| {
            let v: serde_json::Value = serde_json::from_slice(m).unwrap();
            v["items"]
                .as_array()
                .unwrap()
                .iter()
                .map(|p| p["force_n"][0].as_f64().unwrap())
                .sum()
        })
        .collect();
    let first = fx
        .iter()
        .position(|&f| f != 0.0)
        .expect("no hull load at all");
    assert!(
        first > 10 && first < 200,
        "first contact at message {first}"
    );
    let mean: f64 = fx[first..].iter().sum::<f64>() / (fx.len() - first) as f64;
    assert!(
        mean < 0.0,
        "mean ice force along x on the hull {mean} N: should push aft"
    );
    assert_eq!(payloads(&out, "/view/hull_mesh").len(), 1);
    assert_eq!(payloads(&out, "/view/ice").len(), 20);
    // Each stage of the step timed, once per coupling interval: running sums that never fall,
    // the steps counted.
    let times: Vec<serde_json::Value> = payloads(&out, "/dem_stage_times")
        .iter()
        .map(|m| serde_json::from_slice::<serde_json::Value>(m).unwrap()["items"][0].clone())
        .collect();
    assert_eq!(times.len(), 200);
    let stages = [
        "clumps_s",
        "integration_s",
        "neighbour_search_s",
        "walls_s",
        "bonds_s",
        "hull_s",
        "contact_forces_s",
        "energy_s",
        "outside_step_s",
    ];
    for pair in times.windows(2) {
        for key in stages {
            let (a, b) = (
                pair[0][key].as_f64().unwrap(),
                pair[1][key].as_f64().unwrap(),
            );
            assert!(a >= 0.0 && b >= a, "{key}: {a} then {b}");
        }
        assert!(pair[1]["steps"].as_u64() > pair[0]["steps"].as_u64());
    }
    let last = times.last().unwrap();
    let energy = payloads(&out, "/dem_energy");
    assert_eq!(energy.len(), 200);
    let spent: f64 = stages.iter().map(|k| last[k].as_f64().unwrap()).sum();
    assert!(
        spent > 0.0 && last["contact_forces_s"].as_f64().unwrap() > 0.0,
        "{last}"
    );
    let rerun = run_brash(
        dir.path(),
        &["replay", out.to_str().unwrap(), "--into", "dem", "--check"],
    );
    assert_ok(&rerun);
    assert!(
        // The panel loads and the energy, and the hull mesh (recorded exactly too now, the
        // catalogue's exact+view); the particle states and the pose are views only.
        String::from_utf8_lossy(&rerun.stdout).contains("identical: 601 messages on 3 channels"),
        "{}",
        String::from_utf8_lossy(&rerun.stdout)
    );
    // The timings are recorded but differ from run to run: the check says it leaves them out.
    assert!(
        String::from_utf8_lossy(&rerun.stderr).contains(
            "'dem_stage_times' holds wall-clock timings, which differ from run to run; not compared"
        ),
        "{}",
        String::from_utf8_lossy(&rerun.stderr)
    );
}

#[test]
fn the_coupled_channel_scene_floats_the_ice_and_sums_the_ice_load() {
    let (dir, out, _) = run_launch("launch/channel-small.toml", "coupled.mcap");
    // One ice-load message per panel-load message, and every bow panel in each panel message.
    let loads = payloads(&out, "/ice_load");
    assert_eq!(loads.len(), 400);
    assert_eq!(payloads(&out, "/hull_panel_loads").len(), 400);
    let report: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.path().join("coupled.coupler.json")).unwrap())
            .unwrap();
    assert_eq!(
        report["exchanges"], 200,
        "one exchange per 10 ms coupling step"
    );
    assert!(
        report["mean_ice_resistance_n"].as_f64().unwrap() > 0.0,
        "{report}"
    );
    let bow = report["bow_panels"].as_array().unwrap().len();
    let panels: serde_json::Value =
        serde_json::from_slice(&payloads(&out, "/ice_load_panels")[0]).unwrap();
    assert_eq!(panels["items"].as_array().unwrap().len(), bow);
    // The bow resultant is the norm of the bow force, message by message.
    for m in &loads {
        let v: serde_json::Value = serde_json::from_slice(m).unwrap();
        let l = &v["items"][0];
        let f: Vec<f64> = (0..3)
            .map(|k| l["bow_force_n"][k].as_f64().unwrap())
            .collect();
        let norm = (f[0] * f[0] + f[1] * f[1] + f[2] * f[2]).sqrt();
        assert!((l["bow_resultant_n"].as_f64().unwrap() - norm).abs() <= 1e-9 * norm.max(1.0));
    }
    // The official MCAP reader validates every message of every channel against its schema.
    let v = independent_read(&out, "/dem_energy", 1);
    assert_eq!(v["counts"]["/dem_energy"], 200, "{v}");
    assert_eq!(v["counts"]["/ice_load"], 400, "{v}");
    // With gravity and buoyancy, the pieces float: in the last view most sphere centres sit at
    // the floating height of a 0.4 m plate, h/2 − ρ_i h / ρ_w = −0.155 m (within 3 cm).
    let median = median_sphere_height(&out);
    let floating = 0.2 - 0.4 * 910.0 / 1025.0;
    assert!(
        (median - floating).abs() < 0.03,
        "median height {median} m, floating {floating} m"
    );
}

/// The median height of the sphere centres in a recording's last 3D view of the ice, m.
fn median_sphere_height(recording: &std::path::Path) -> f64 {
    let views = payloads(recording, "/view/ice");
    let last: serde_json::Value = serde_json::from_slice(views.last().unwrap()).unwrap();
    let mut z: Vec<f64> = last["entities"][0]["spheres"]
        .as_array()
        .unwrap()
        .iter()
        .map(|s| s["pose"]["position"]["z"].as_f64().unwrap())
        .collect();
    z.sort_by(f64::total_cmp);
    z[z.len() / 2]
}

/// The coupled small scene with `extra` settings: (the bow's ice load messages' payloads, the
/// coupler's report, the median sphere height of the last 3D view, m).
fn coupled_small(
    dir: &std::path::Path,
    name: &str,
    extra: &[&str],
) -> (Vec<Vec<u8>>, serde_json::Value, f64) {
    let out = dir.join(format!("{name}.mcap"));
    let scene = repo().join("launch/channel-small.toml");
    let mut args = vec![
        "run",
        scene.to_str().unwrap(),
        "--output",
        out.to_str().unwrap(),
    ];
    for e in extra {
        args.extend(["--set", e]);
    }
    assert_ok(&run_brash(dir, &args));
    let report: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.join(format!("{name}.coupler.json"))).unwrap())
            .unwrap();
    (
        payloads(&out, "/ice_load"),
        report,
        median_sphere_height(&out),
    )
}

#[test]
fn pipelined_coupling_floats_the_ice_as_lock_step_does_and_repeats_bit_for_bit() {
    // The DEM steps each interval with the water's answer to the last interval's states while
    // the coupler works on these: the same exchanges, the forces one interval later.
    let dir = scratch();
    let pipelined = "dem.coupling=\"pipelined\"";
    let floating = 0.2 - 0.4 * 910.0 / 1025.0;
    let resistance = |v: &serde_json::Value| v["mean_ice_resistance_n"].as_f64().unwrap();
    let (mut lock_sum, mut pipelined_sum) = (0.0, 0.0);
    for seed in [7, 8, 9] {
        let seed_key = format!("run.seed={seed}");
        let (lock_loads, lock, lock_z) =
            coupled_small(dir.path(), &format!("lock{seed}"), &[&seed_key]);
        let (loads, report, z) = coupled_small(
            dir.path(),
            &format!("pipelined{seed}"),
            &[&seed_key, pipelined],
        );
        assert_eq!(report["exchanges"], 200, "every interval's states answered");
        assert_eq!(loads.len(), lock_loads.len());
        assert!(
            loads != lock_loads,
            "the lag is another scheme, not the same bits"
        );
        if seed == 7 {
            let (again, _, _) = coupled_small(dir.path(), "again", &[&seed_key, pipelined]);
            assert!(
                loads == again,
                "the same settings and seed give the same bits"
            );
        }
        // The ice floats at a 0.4 m plate's height (h/2 − ρ_i h / ρ_w = −0.155 m), as in
        // lock-step to 5 mm.
        assert!(
            (z - floating).abs() < 0.03,
            "seed {seed}: median height {z} m, floating {floating} m"
        );
        assert!(
            (z - lock_z).abs() < 0.005,
            "seed {seed}: median height {z} m, lock-step {lock_z} m"
        );
        lock_sum += resistance(&lock);
        pipelined_sum += resistance(&report);
    }
    // A 2 s window's mean ice resistance moves by a factor of two from seed to seed (7 to 17
    // kN here); over the three seeds pipelined's mean is lock-step's within 10 % (2.5 % when
    // written).
    let ratio = pipelined_sum / lock_sum;
    assert!(
        (ratio - 1.0).abs() < 0.10,
        "mean ice resistance over the seeds: pipelined {pipelined_sum} N against lock-step {lock_sum} N"
    );
}

#[test]
fn the_channel_scene_in_the_potential_flow_runs_fluid_dem_and_coupler_together() {
    let (dir, out, run) = run_launch("launch/channel-small-potential.toml", "potential.mcap");
    let summary = String::from_utf8_lossy(&run.stderr);
    assert!(summary.contains("CPU s per node: coupler"), "{summary}");
    let fluid: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.path().join("potential.fluid.json")).unwrap())
            .unwrap();
    // Fr 0.28 at 6 kn on the 12 m hull: the waves are on.
    assert!(fluid["froude"].as_f64().unwrap() > 0.25, "{fluid}");
    assert!(
        fluid["wave_quadrature_nodes"].as_u64().unwrap() > 0,
        "{fluid}"
    );
    // The grid is published once, recorded exactly, every node in one message.
    let nodes = fluid["grid_nodes"].as_u64().unwrap() as usize;
    let flow = payloads(&out, "/flow_field");
    assert_eq!(flow.len(), 1);
    let message: serde_json::Value = serde_json::from_slice(&flow[0]).unwrap();
    assert_eq!(message["items"].as_array().unwrap().len(), nodes);
    // Away from the hull the grid holds the direct evaluation to about 1 % of U.
    let away = &fluid["interpolation"]["away"];
    assert!(
        away["rms_velocity_over_speed"].as_f64().unwrap() < 0.01,
        "{away}"
    );
    // The coupler answered every exchange in the flow, and the ice still loads the bow.
    let coupler: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.path().join("potential.coupler.json")).unwrap())
            .unwrap();
    assert_eq!(coupler["exchanges"], 200, "{coupler}");
    assert!(
        coupler["mean_ice_resistance_n"].as_f64().unwrap() > 0.0,
        "{coupler}"
    );
    println!(
        "mean ice resistance in the potential flow {:.4e} N",
        coupler["mean_ice_resistance_n"].as_f64().unwrap()
    );
    // The fluid stage re-run from the recorded parameters and scene: the same grid, bit for bit.
    assert_replays_identically(dir.path(), &out, "fluid", "1 messages on 1 channel");
}

#[test]
fn a_coupler_told_still_water_with_a_flow_wired_is_refused_naming_the_key() {
    let dir = scratch();
    let text = std::fs::read_to_string(repo().join("launch/channel-small-potential.toml")).unwrap();
    let edited = text.replacen("fluid = \"potential\"", "fluid = \"still\"", 1);
    assert_ne!(text, edited);
    let scene = dir.path().join("scene.toml");
    std::fs::write(&scene, edited).unwrap();
    let out = run_brash(
        dir.path(),
        &[
            "run",
            scene.to_str().unwrap(),
            "--output",
            dir.path().join("x.mcap").to_str().unwrap(),
        ],
    );
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success());
    assert!(
        err.contains("fluid = \"still\" but flow_field is wired to this node"),
        "{err}"
    );
}
