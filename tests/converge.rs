//! `brash converge` (issue 15): the ice once, FEM and fatigue in memory on its loads and their
//! coarser interval means; and the claim that makes it sound — the mean of k consecutive interval
//! means is what the DEM publishes at k times the interval with the same motion.

mod common;

use brash::assess::RecordedLoads;
use common::*;

#[test]
fn coarsened_loads_are_what_the_dem_publishes_at_the_longer_interval() {
    // The small channel scene for 0.2 s with the DEM step fixed at 0.25 ms, loads at 0.5 ms and
    // at 1 ms: the 0.5 ms loads averaged in pairs equal the 1 ms ones (to rounding).
    let dir = scratch();
    let text = std::fs::read_to_string(repo().join("launch/channel-small.toml")).unwrap();
    let mut loads = Vec::new();
    for (name, interval) in [("fine", "0.0005"), ("coarse", "0.001")] {
        let t = text
            .replace("duration_s = 2.0", "duration_s = 0.3")
            .replace(
                "load_interval_s = 0.005",
                &format!("load_interval_s = {interval}"),
            )
            .replace("start_gap_m = 0.5", "start_gap_m = 0.5\ndt_s = 0.00025")
            .replace(
                "to = [\"coupler\"]\nmax_items = 1024",
                "to = [\"coupler\"]\nmax_items = 1024\nrecord = \"exact\"",
            )
            .replace(
                "output = \"../recordings/out/channel-small.mcap\"",
                &format!("output = \"{name}.mcap\""),
            );
        let path = dir.path().join(format!("{name}.toml"));
        std::fs::write(&path, t).unwrap();
        assert_ok(&run_brash(dir.path(), &["run", path.to_str().unwrap()]));
        loads.push(RecordedLoads::read(&dir.path().join(format!("{name}.mcap"))).unwrap());
    }
    let (fine, coarse) = (loads[0].coarsened(2), &loads[1]);
    assert_eq!(fine.samples.len(), coarse.samples.len());
    let mut loaded = 0;
    for ((tf, a), (tc, b)) in fine.samples.iter().zip(&coarse.samples) {
        assert!((tf - tc).abs() < 1e-12, "{tf} vs {tc}");
        let by_id = |v: &Vec<brash_schemas::messages::PanelIceLoad>, id: u32| {
            v.iter()
                .find(|p| p.panel_id == id)
                .map_or([0.0; 3], |p| p.force_n)
        };
        for p in b {
            let (x, y) = (by_id(a, p.panel_id), p.force_n);
            let scale = y.iter().chain(&x).fold(1.0f64, |m, v| m.max(v.abs()));
            for k in 0..3 {
                assert!(
                    (x[k] - y[k]).abs() <= 1e-12 * scale,
                    "t = {tc}: {x:?} vs {y:?}"
                );
            }
            loaded += (scale > 1.0) as usize;
        }
    }
    assert!(
        loaded > 10,
        "the ice reaches the bow: {loaded} loaded panel samples"
    );
}

#[test]
fn converge_tabulates_the_damage_against_the_interval_and_draws_it() {
    let dir = scratch();
    let text = std::fs::read_to_string(repo().join("launch/chain-small.toml"))
        .unwrap()
        .replace("duration_s = 2.0", "duration_s = 0.6");
    let launch = dir.path().join("small.toml");
    std::fs::write(&launch, text).unwrap();
    let study = dir.path().join("study");
    let out = run_brash(
        dir.path(),
        &[
            "converge",
            launch.to_str().unwrap(),
            "--intervals",
            "0.004,0.002,0.001",
            "--blocks",
            "3",
            "--dir",
            study.to_str().unwrap(),
            "--json",
        ],
    );
    assert_ok(&out);
    let json: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(json["rows"].as_array().unwrap().len(), 3);
    let conv = json["convergence"].as_array().unwrap();
    assert_eq!(conv.len(), 4, "one per hot spot");
    for c in conv {
        let d = c["life_damage"].as_array().unwrap();
        assert_eq!(d.len(), 3);
        assert!(d.iter().all(|v| v.as_f64().unwrap() > 0.0), "{c}");
        assert!(c["change_to_finer"][0].is_null() && c["change_to_finer"][1].is_number());
    }
    // The same ice for every interval: one ice run, its derived launch file kept.
    assert!(study.join("ice-seed7.toml").is_file() && study.join("ice-seed7.mcap").is_file());
    let svg = std::fs::read_to_string(study.join("converge.svg")).unwrap();
    assert!(svg.starts_with("<svg") && svg.contains("load interval") && svg.contains("HS4"));
    // A bad interval set is refused before anything runs.
    let bad = run_brash(
        dir.path(),
        &[
            "converge",
            launch.to_str().unwrap(),
            "--intervals",
            "0.001,0.0015",
            "--dir",
            "x",
        ],
    );
    assert_eq!(bad.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&bad.stderr).contains("not a whole multiple"));
}
