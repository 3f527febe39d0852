//! The DEM node as a process: the small dry channel scene run by `brash run`, its recorded hull
//! loads, and a re-run that reproduces them bit for bit.

mod common;

use std::path::Path;

use common::*;

fn repo() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

#[test]
fn the_dry_channel_scene_records_hull_loads_and_reruns_bit_exactly() {
    let dir = scratch();
    let out = dir.path().join("dry.mcap");
    let scene = repo().join("launch/dem-dry-small.toml");
    let run = run_brash(
        dir.path(),
        &[
            "run",
            scene.to_str().unwrap(),
            "--output",
            out.to_str().unwrap(),
        ],
    );
    assert_ok(&run);
    // 2 s at a 5 ms load interval: 400 messages of panel loads, exactly.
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
    let rerun = run_brash(
        dir.path(),
        &["replay", out.to_str().unwrap(), "--into", "dem", "--check"],
    );
    assert_ok(&rerun);
    assert!(
        String::from_utf8_lossy(&rerun.stdout).contains("identical: 400 messages on 1 channels"),
        "{}",
        String::from_utf8_lossy(&rerun.stdout)
    );
}
