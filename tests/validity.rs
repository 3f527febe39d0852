//! Hard cases caught, not printed as results (issue 15): a DEM overlap beyond the contact law's
//! validity and a jam against the prescribed-speed hull are flagged on the loads, carried
//! through the FEM's stresses to the damage, and the damage table says INVALID; the small chain
//! stays within every check (tests/chain.rs).

mod common;

use common::*;

/// A repository launch file with text replacements, written into `dir`.
fn variant(
    dir: &std::path::Path,
    launch: &str,
    name: &str,
    edits: &[(&str, &str)],
) -> std::path::PathBuf {
    let mut text = std::fs::read_to_string(repo().join(launch)).unwrap();
    for (from, to) in edits {
        assert!(text.contains(from), "{launch} has no {from:?}");
        text = text.replace(from, to);
    }
    let path = dir.join(format!("{name}.toml"));
    std::fs::write(&path, text).unwrap();
    path
}

/// The flags of every message of `topic` that has items (an interval with no load carries none).
fn flags_of(recording: &std::path::Path, topic: &str) -> Vec<u64> {
    payloads(recording, topic)
        .iter()
        .filter_map(|m| {
            let v: serde_json::Value = serde_json::from_slice(m).unwrap();
            let items = v["items"].as_array().unwrap();
            (!items.is_empty()).then(|| {
                items
                    .iter()
                    .fold(0, |f, i| f | i["flags"].as_u64().unwrap_or(0))
            })
        })
        .collect()
}

#[test]
fn an_overlap_beyond_the_contact_laws_validity_flags_the_loads_from_then_on() {
    // The dry small scene with ice ten times softer (5 MPa): pieces struck by the bow sink far
    // into it. With the validity at 10 % of a radius the loads are flagged once it is passed; with
    // it at the blow-up limit (50 %) nothing is.
    let dir = scratch();
    let soft = "ice = { young_pa = 5e6, thickness_m = 0.4,";
    let base = [
        ("duration_s = 2.0", "duration_s = 1.0"),
        ("ice = { thickness_m = 0.4,", soft),
        (
            "output = \"../recordings/out/dem-dry-small.mcap\"",
            "output = \"soft.mcap\"",
        ),
    ];
    let launch = variant(dir.path(), "launch/dem-dry-small.toml", "soft", &base);
    assert_ok(&run_brash(dir.path(), &["run", launch.to_str().unwrap()]));
    let flags = flags_of(&dir.path().join("soft.mcap"), "/hull_panel_loads");
    let first = flags
        .iter()
        .position(|f| f & 2 != 0)
        .expect("the overlap is flagged");
    assert!(first > 0, "the first loads, before any contact, are clean");
    assert!(
        flags[first..].iter().all(|f| f & 2 != 0),
        "flagged from then on"
    );
    let mut lenient = base.to_vec();
    lenient[2].1 = "output = \"lenient.mcap\"";
    lenient.push((
        "load_interval_s = 0.005",
        "load_interval_s = 0.005\noverlap_validity_ratio = 0.5",
    ));
    let launch = variant(dir.path(), "launch/dem-dry-small.toml", "lenient", &lenient);
    assert_ok(&run_brash(dir.path(), &["run", launch.to_str().unwrap()]));
    let lenient = flags_of(&dir.path().join("lenient.mcap"), "/hull_panel_loads");
    assert_eq!(lenient.len(), flags.len());
    assert!(lenient.iter().all(|f| *f == 0));
}

#[test]
fn a_jam_marks_the_damage_invalid() {
    // The small chain at 90 % with seed 1 and the old, soft ice: the pack between the bow and the
    // fixed level-ice edges builds to ~0.7 MN, more than 10 % of the boat's momentum lost to
    // resistance above its mean — a jam the prescribed speed hides. The coupler flags it, the
    // stresses carry it, the damage table says INVALID and why.
    let dir = scratch();
    let launch = variant(
        dir.path(),
        "launch/chain-small.toml",
        "jam",
        &[
            ("seed = 7", "seed = 1"),
            ("load_interval_s = 0.0005", "load_interval_s = 0.005"),
            (
                "concentration = 0.7, side_range_m = [1.2, 2.0], young_pa = 5e8",
                "concentration = 0.9, side_range_m = [1.2, 2.0]",
            ),
            (
                "output = \"../recordings/out/chain-small.mcap\"",
                "output = \"jam.mcap\"",
            ),
        ],
    );
    let run = run_brash(dir.path(), &["run", launch.to_str().unwrap()]);
    assert_ok(&run);
    let out = dir.path().join("jam.mcap");
    let panels = flags_of(&out, "/ice_load_panels");
    let first = panels
        .iter()
        .position(|f| f & 4 != 0)
        .expect("the jam is flagged");
    assert!(
        first > 100,
        "not before the bow is in the ice: sample {first}"
    );
    let stresses = flags_of(&out, "/hot_spot_stress");
    assert_eq!(stresses.iter().position(|f| f & 4 != 0), Some(first));
    let damage: serde_json::Value = serde_json::from_slice(&payloads(&out, "/damage")[0]).unwrap();
    for d in damage["items"].as_array().unwrap() {
        assert!(d["flags"].as_u64().unwrap() & 4 != 0, "{d}");
    }
    let stdout = String::from_utf8_lossy(&run.stdout);
    assert!(
        stdout.contains("INVALID") && stdout.contains("ice jam"),
        "{stdout}"
    );
    let report: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.path().join("jam.coupler.json")).unwrap())
            .unwrap();
    assert!(report["jammed_at_s"].as_f64().unwrap() > 0.5, "{report}");
}
