//! End-to-end tests of the fatigue stage: the synthetic-stress scene, its replay, the `brash fatigue`
//! command against an independent rainflow implementation, and its bad inputs.

mod common;

use std::process::Command;

use common::*;

#[test]
fn the_synthetic_stress_scene_runs_and_replays_bit_exactly_into_the_fatigue_node() {
    let (dir, out, run) = run_launch("launch/synthetic-stress.toml", "default.mcap");
    let table = String::from_utf8_lossy(&run.stdout);
    for hs in ["HS1", "HS2", "HS3", "HS4"] {
        assert!(table.contains(hs), "{table}");
    }
    assert_eq!(payloads(&out, "/hot_spot_stress").len(), 15_000);
    assert_eq!(payloads(&out, "/damage").len(), 1);
    // Each damage with its 95 % interval from four 75 s sub-windows (the synthetic series is
    // stationary, so the sub-windows agree within tens of per cent), in the table and the report.
    assert!(table.contains("± 95 %"), "{table}");
    let report: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.path().join("default.fatigue.json")).unwrap())
            .unwrap();
    for (id, hs) in report["hot_spots"].as_object().unwrap() {
        assert_eq!(
            hs["block_life_damage"].as_array().unwrap().len(),
            4,
            "HS{id}"
        );
        let ci = hs["uncertainty"]["ci95_relative"].as_f64().unwrap();
        assert!(ci > 0.0 && ci < 2.0, "HS{id}: ±{ci}");
    }

    // `fatigue total --json` on the one recording: each hot spot's damage is the run's (one
    // sub-condition, Eq. 23 a sum of one), the sub-condition present is the scene's (5) and the
    // other eleven of Table 1 are listed as missing — in the table too.
    let total = run_brash(
        dir.path(),
        &["fatigue", "total", out.to_str().unwrap(), "--json"],
    );
    assert_ok(&total);
    let total: serde_json::Value = serde_json::from_slice(&total.stdout).unwrap();
    assert_eq!(total["sub_conditions_present"], serde_json::json!([5]));
    assert_eq!(
        total["sub_conditions_missing"],
        serde_json::json!([1, 2, 3, 4, 6, 7, 8, 9, 10, 11, 12])
    );
    let spots = total["hot_spots"].as_array().unwrap();
    assert_eq!(spots.len(), 4);
    for spot in spots {
        let id = spot["hot_spot_id"].as_u64().unwrap().to_string();
        let run_damage = report["hot_spots"][&id]["life_damage"].as_f64().unwrap();
        assert_eq!(spot["sub_conditions"], serde_json::json!([5]));
        assert_eq!(spot["total_damage"].as_f64().unwrap(), run_damage, "HS{id}");
        assert_eq!(
            spot["criterion_met"].as_bool().unwrap(),
            run_damage < 0.5,
            "HS{id}"
        );
    }
    let table = run_brash(dir.path(), &["fatigue", "total", out.to_str().unwrap()]);
    assert_ok(&table);
    assert!(
        String::from_utf8_lossy(&table.stdout)
            .contains("present: 5; missing: 1, 2, 3, 4, 6, 7, 8, 9, 10, 11, 12"),
        "{}",
        String::from_utf8_lossy(&table.stdout)
    );

    let replay = run_brash(
        dir.path(),
        &[
            "replay",
            out.to_str().unwrap(),
            "--into",
            "fatigue",
            "--check",
        ],
    );
    assert_ok(&replay);
    assert!(
        String::from_utf8_lossy(&replay.stdout).contains("identical: 1 messages on 1 channels")
    );
}

#[test]
fn astm_example_through_the_command_line() {
    let dir = scratch();
    std::fs::write(
        dir.path().join("s.csv"),
        "x\n-2\n1\n-3\n5\n-1\n3\n-4\n4\n-2\n",
    )
    .unwrap();
    let out = run_brash(
        dir.path(),
        &[
            "fatigue",
            "count",
            "s.csv",
            "--method",
            "three-point",
            "--residue",
            "half",
            "--json",
        ],
    );
    assert_ok(&out);
    let cycles: Vec<serde_json::Value> = serde_json::from_slice(&out.stdout).unwrap();
    let mut by_range = std::collections::BTreeMap::new();
    for c in &cycles {
        *by_range
            .entry(c["range"].as_f64().unwrap() as i64)
            .or_insert(0.0) += c["count"].as_f64().unwrap();
    }
    assert_eq!(
        by_range.into_iter().collect::<Vec<_>>(),
        vec![(3, 0.5), (4, 1.5), (6, 0.5), (8, 1.0), (9, 0.5)]
    );
}

#[test]
fn three_point_counting_agrees_with_the_python_rainflow_package() {
    // The `rainflow` package (PyPI) implements ASTM E1049-85 three-point counting with the
    // residue as half cycles: the same cycles, independently implemented.
    let dir = scratch();
    let csv = random_stress_csv(0x9e37_79b9, 5000, |u| (u - 0.5) * 200.0);
    std::fs::write(dir.path().join("s.csv"), &csv).unwrap();
    let ours = run_brash(
        dir.path(),
        &[
            "fatigue",
            "count",
            "s.csv",
            "--method",
            "three-point",
            "--residue",
            "half",
            "--json",
        ],
    );
    assert_ok(&ours);
    let ours: Vec<serde_json::Value> = serde_json::from_slice(&ours.stdout).unwrap();
    let script = "import json,sys,rainflow\nv=[float(l) for l in open(sys.argv[1]).read().split()[1:]]\n\
print(json.dumps([[r,m,c,i,j] for r,m,c,i,j in rainflow.extract_cycles(v)]))";
    let theirs = Command::new(python())
        .args(["-c", script])
        .arg(dir.path().join("s.csv"))
        .output()
        .unwrap();
    assert!(
        theirs.status.success(),
        "python rainflow: {}",
        String::from_utf8_lossy(&theirs.stderr)
    );
    let theirs: Vec<Vec<f64>> = serde_json::from_slice(&theirs.stdout).unwrap();
    let key = |r: f64, m: f64, c: f64| {
        (
            (r * 1e6).round() as i64,
            (m * 1e6).round() as i64,
            (c * 2.0) as i64,
        )
    };
    let mut a: Vec<_> = ours
        .iter()
        .map(|c| {
            key(
                c["range"].as_f64().unwrap(),
                c["mean"].as_f64().unwrap(),
                c["count"].as_f64().unwrap(),
            )
        })
        .collect();
    let mut b: Vec<_> = theirs.iter().map(|c| key(c[0], c[1], c[2])).collect();
    a.sort();
    b.sort();
    assert!(a.len() > 1000);
    assert_eq!(a, b);
}

#[test]
fn fatigue_command_bad_inputs_are_named() {
    let dir = scratch();
    std::fs::write(
        dir.path().join("s.csv"),
        "t,x\n0,1\n1,400\n2,480\n3,470\n4,480\n",
    )
    .unwrap();
    std::fs::write(dir.path().join("nan.csv"), "x\n1\nnan\n").unwrap();
    let check = |args: &[&str], expected: &str| {
        let out = run_brash(dir.path(), args);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains(expected), "{args:?}: {err}");
    };
    check(
        &["fatigue", "damage", "s.csv", "--curve", "D-water"],
        "unknown S-N curve 'D-water'",
    );
    check(
        &["fatigue", "damage", "nan.csv"],
        "row 3, column 'x': nan is not finite",
    );
    check(
        &[
            "fatigue",
            "damage",
            "s.csv",
            "--time-column",
            "t",
            "--goodman",
            "450",
        ],
        "mean stress 475000000 Pa reaches the strength 450000000 Pa",
    );
    check(
        &[
            "fatigue",
            "count",
            "s.csv",
            "--method",
            "three-point",
            "--residue",
            "repeat",
        ],
        "needs method = \"four-point\"",
    );
    check(&["fatigue", "count", "empty.csv"], "empty.csv");
}

#[test]
fn fatigue_damage_and_fit_print_json_that_matches_their_tables() {
    // The same CSV through the table and through --json: the same figures (the table rounds).
    let dir = scratch();
    let csv = random_stress_csv(0x2545_f491, 2000, |u| 20.0 + u * 80.0);
    std::fs::write(dir.path().join("s.csv"), &csv).unwrap();
    let damage = |json: bool| {
        let mut args = vec!["fatigue", "damage", "s.csv", "--scale", "1000"];
        if json {
            args.push("--json");
        }
        let out = run_brash(dir.path(), &args);
        assert_ok(&out);
        String::from_utf8_lossy(&out.stdout).into_owned()
    };
    let v: serde_json::Value = serde_json::from_str(&damage(true)).unwrap();
    let table = damage(false);
    let row = |name: &str| -> f64 {
        let line = table.lines().find(|l| l.starts_with(name)).unwrap();
        line.split_whitespace()
            .nth_back(0)
            .unwrap()
            .parse()
            .unwrap()
    };
    let life = v["life_damage"].as_f64().unwrap();
    assert!(life > 0.0);
    assert!((row("damage ") / life - 1.0).abs() < 1e-5, "{table}\n{v}");
    assert_eq!(row("cycles"), v["cycles"].as_f64().unwrap());
    assert_eq!(life, v["window_damage"].as_f64().unwrap() * 1000.0);
    assert!(
        v["largest_range_pa"].as_f64().unwrap() > 1.0,
        "stresses in Pa: {v}"
    );

    let fit = run_brash(dir.path(), &["fatigue", "fit", "s.csv", "--json"]);
    assert_ok(&fit);
    let f: serde_json::Value = serde_json::from_slice(&fit.stdout).unwrap();
    assert_eq!(f["values"], 2000);
    assert_eq!(f["column"], "stress");
    let (lw, ll) = (
        f["weibull"]["log_likelihood"].as_f64().unwrap(),
        f["lognormal"]["log_likelihood"].as_f64().unwrap(),
    );
    assert_eq!(
        f["better_fit"],
        if lw >= ll { "weibull" } else { "log-normal" }
    );
    assert!(f["weibull"]["shape"].as_f64().unwrap() > 0.0);
}

#[test]
fn fatigue_rule_gives_the_simplified_assessment_with_its_assumptions() {
    // Weibull loads k = 3.636, 98.296 kN; 100 impacts per nmile over 21 130 nmile; a 2.4 m frame
    // of Z = 1200 cm³ with SCF 1.5: σ per impact = SCF F l / (8 Z), so the stress-range scale is
    // 98.296e3 × 2.4 / (8 × 1.2e-3) × 1.5 = 36.86 MPa, 2.113e6 cycles, and the damage the
    // Weibull closed form on D-air.
    let dir = scratch();
    let args = [
        "fatigue",
        "rule",
        "--load-shape",
        "3.636",
        "--load-scale-kn",
        "98.296",
        "--impacts-per-nmile",
        "100",
        "--life-nmile",
        "21130",
        "--frame-span-m",
        "2.4",
        "--section-modulus-cm3",
        "1200",
        "--scf",
        "1.5",
    ];
    let mut with_json = args.to_vec();
    with_json.push("--json");
    let out = run_brash(dir.path(), &with_json);
    assert_ok(&out);
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let scale = 98.296e3 * 2.4 / (8.0 * 1.2e-3) * 1.5 * 1e-6;
    assert!((v["stress_range_mpa"]["scale"].as_f64().unwrap() / scale - 1.0).abs() < 1e-12);
    assert_eq!(v["stress_range_mpa"]["shape"], 3.636);
    assert_eq!(v["cycles"], 2_113_000.0);
    let curve = brash_fatigue::sn_curve::SnCurve::by_name(
        "D-air",
        brash_fatigue::sn_curve::KneeConvention::Tabulated,
    )
    .unwrap();
    let expected = brash_fatigue::weibull::weibull_damage(
        brash_fatigue::weibull::Weibull {
            shape: 3.636,
            scale,
        },
        2_113_000.0,
        &curve,
    );
    let damage = v["life_damage"].as_f64().unwrap();
    assert!(
        (damage / expected - 1.0).abs() < 1e-9,
        "{damage} against {expected}"
    );
    assert_eq!(v["assumptions"].as_array().unwrap().len(), 5);
    // The table says the same, with its assumptions.
    let table = run_brash(dir.path(), &args);
    assert_ok(&table);
    let text = String::from_utf8_lossy(&table.stdout);
    assert!(
        text.contains("assumptions:") && text.contains("sigma = SCF F l / (8 Z)"),
        "{text}"
    );
    assert!(text.contains(&format!("{damage:.6e}")), "{text}");
    // A section modulus of zero is refused, naming it.
    let mut bad = args.to_vec();
    bad[13] = "0";
    let out = run_brash(dir.path(), &bad);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("section_modulus_m3 = 0"), "{err}");
}

/// A one-column CSV ("stress") of `n` values `value(u)`, u uniform in [0, 1) from a xorshift
/// generator started at `seed` (the same values every run).
fn random_stress_csv(seed: u64, n: usize, value: impl Fn(f64) -> f64) -> String {
    let mut x = seed;
    let mut csv = String::from("stress\n");
    for _ in 0..n {
        x ^= x << 13;
        x ^= x >> 7;
        x ^= x << 17;
        csv.push_str(&format!("{}\n", value((x >> 40) as f64 / 16777216.0)));
    }
    csv
}
