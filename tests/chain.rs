//! The whole chain as processes (issues 5 and 6 joined): DEM + coupler + FEM + fatigue on the
//! small channel scene; the hot-spot stresses recorded exactly, the damage per hot spot, the FEM
//! report; and the FEM stage replayed from the recorded ice load reproducing its stresses bit for
//! bit.

mod common;

use common::*;

#[test]
fn the_small_chain_runs_to_damage_and_the_fem_stage_replays_bit_exactly() {
    let (dir, out, run) = run_launch("launch/chain-small.toml", "chain.mcap");
    // 2 s at the 5 ms load interval: 400 samples of the four hot spots.
    let stresses = payloads(&out, "/hot_spot_stress");
    assert_eq!(stresses.len(), 400);
    let last: serde_json::Value = serde_json::from_slice(stresses.last().unwrap()).unwrap();
    let items = last["items"].as_array().unwrap();
    assert_eq!(items.len(), 4);
    assert!(
        items
            .iter()
            .all(|i| i["stress_pa"].as_f64().unwrap().is_finite())
    );
    // The ice reaches the bow: every hot spot sees stress.
    let peak = |k: usize| {
        stresses
            .iter()
            .map(|m| {
                let v: serde_json::Value = serde_json::from_slice(m).unwrap();
                v["items"][k]["stress_pa"].as_f64().unwrap().abs()
            })
            .fold(0.0, f64::max)
    };
    for k in 0..4 {
        assert!(peak(k) > 1e5, "HS{}: peak {} Pa", k + 1, peak(k));
    }
    // The fatigue node's damage for each hot spot.
    let damage = payloads(&out, "/damage");
    let d: serde_json::Value = serde_json::from_slice(&damage[0]).unwrap();
    assert_eq!(d["items"].as_array().unwrap().len(), 4, "{d}");
    let stdout = String::from_utf8_lossy(&run.stdout);
    assert!(stdout.contains("HS4"), "{stdout}");
    // The FEM report: model size, method, samples, the panels that carried load.
    let report: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.path().join("chain.fem.json")).unwrap()).unwrap();
    assert_eq!(report["samples"], 400, "{report}");
    assert!(report["free_dofs"].as_u64().unwrap() > 10_000, "{report}");
    assert!(report["panels"].as_u64().unwrap() > 0, "{report}");
    // Replaying the recorded hull mesh and ice load into the FEM node reproduces its stresses.
    let rerun = run_brash(
        dir.path(),
        &["replay", out.to_str().unwrap(), "--into", "fem", "--check"],
    );
    assert_ok(&rerun);
    assert!(
        String::from_utf8_lossy(&rerun.stdout).contains("identical: 400 messages on 1 channel"),
        "{}",
        String::from_utf8_lossy(&rerun.stdout)
    );
}
