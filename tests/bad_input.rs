//! Bad inputs: each gives a one-line error naming the file, key or value, and exit code 2;
//! nothing is started and nothing is overwritten.

mod common;

use common::*;

/// Runs brash, expects exit code 2 and a single-line error containing `expected`.
fn refuses(dir: &std::path::Path, args: &[&str], expected: &str) -> String {
    let out = run_brash(dir, args);
    let err = String::from_utf8_lossy(&out.stderr).into_owned();
    assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
    assert_eq!(
        err.trim_end().lines().count(),
        1,
        "{args:?}: not one line:\n{err}"
    );
    assert!(err.starts_with("brash: "), "{err}");
    assert!(
        err.contains(expected),
        "{args:?}: expected {expected:?} in:\n{err}"
    );
    err
}

/// A scene whose recording would overwrite `out/run.mcap`, with one edit applied.
fn edited_scene(dir: &std::path::Path, from: &str, to: &str) -> String {
    let path = Scene::default().write(dir);
    let text = std::fs::read_to_string(&path).unwrap();
    assert!(text.contains(from), "the scene has no {from:?}");
    std::fs::write(&path, text.replacen(from, to, 1)).unwrap();
    path.display().to_string()
}

fn assert_nothing_started_or_overwritten(dir: &std::path::Path) {
    let good = dir.join("out/run.mcap");
    assert_eq!(
        std::fs::read(&good).unwrap(),
        b"good",
        "the earlier result was touched"
    );
    let files: Vec<_> = std::fs::read_dir(dir.join("out"))
        .unwrap()
        .flatten()
        .map(|e| e.file_name())
        .collect();
    assert_eq!(files.len(), 1, "something was written: {files:?}");
}

fn with_good_result() -> tempfile::TempDir {
    let dir = scratch();
    std::fs::create_dir_all(dir.path().join("out")).unwrap();
    std::fs::write(dir.path().join("out/run.mcap"), b"good").unwrap();
    dir
}

#[test]
fn malformed_toml_is_refused_with_its_line() {
    let dir = with_good_result();
    let scene = edited_scene(dir.path(), "[nodes.relay]", "[nodes.relay");
    refuses(dir.path(), &["run", &scene], "scene.toml: line ");
    assert_nothing_started_or_overwritten(dir.path());
}

#[test]
fn unknown_key_is_refused_naming_it() {
    let dir = with_good_result();
    let scene = edited_scene(dir.path(), "buffer = 8", "bufer = 8");
    refuses(dir.path(), &["run", &scene], "unknown field `bufer`");
    assert_nothing_started_or_overwritten(dir.path());
}

#[test]
fn out_of_range_value_is_refused_with_the_allowed_range() {
    let dir = with_good_result();
    let scene = edited_scene(dir.path(), "buffer = 8", "buffer = 100000");
    refuses(
        dir.path(),
        &["run", &scene],
        "channels.hot_spot_stress.buffer = 100000 is out of range (allowed 1 ..= 4096)",
    );
    assert_nothing_started_or_overwritten(dir.path());
}

#[test]
fn a_consumer_whose_input_type_differs_from_its_producer_is_refused() {
    let dir = with_good_result();
    let scene = edited_scene(
        dir.path(),
        r#"inputs = { hot_spot_stress = "HotSpotStress" }"#,
        r#"inputs = { hot_spot_stress = "IceLoad" }"#,
    );
    refuses(
        dir.path(),
        &["run", &scene],
        "consumer 'relay' expects IceLoad but producer 'source' sends HotSpotStress",
    );
    assert_nothing_started_or_overwritten(dir.path());
}

#[test]
fn a_missing_node_is_refused() {
    let dir = with_good_result();
    let scene = edited_scene(
        dir.path(),
        r#"to = ["relay", "sink"]"#,
        r#"to = ["relay", "fem"]"#,
    );
    refuses(
        dir.path(),
        &["run", &scene],
        "channels.hot_spot_stress.to: \"fem\" is no such node",
    );
    assert_nothing_started_or_overwritten(dir.path());
}

#[test]
fn truncated_mcap_is_refused_by_inspect_and_replay() {
    let dir = scratch();
    let scene = Scene {
        messages: 200,
        ..Default::default()
    }
    .write(dir.path());
    assert_ok(&run_brash(dir.path(), &["run", scene.to_str().unwrap()]));
    let bytes = std::fs::read(dir.path().join("out/run.mcap")).unwrap();
    std::fs::write(dir.path().join("cut.mcap"), &bytes[..bytes.len() / 2]).unwrap();
    refuses(
        dir.path(),
        &["inspect", "cut.mcap"],
        "cut.mcap: not a complete MCAP recording",
    );
    refuses(
        dir.path(),
        &["replay", "cut.mcap", "--into", "relay"],
        "cut.mcap: not a complete MCAP recording",
    );
}

#[test]
fn unknown_node_for_into_is_refused_listing_the_nodes() {
    let dir = scratch();
    let scene = Scene {
        messages: 50,
        ..Default::default()
    }
    .write(dir.path());
    assert_ok(&run_brash(dir.path(), &["run", scene.to_str().unwrap()]));
    refuses(
        dir.path(),
        &["replay", "out/run.mcap", "--into", "fem"],
        "--into fem: no such node in the recorded run (nodes: relay, sink, source)",
    );
}

#[test]
fn import_refuses_bad_series_naming_the_row() {
    let dir = scratch();
    let cases = [
        (
            "time,HS1\n0.0,1.0\n0.1,nan\n",
            "row 3, column 'HS1': nan is not finite",
        ),
        (
            "time,HS1\n0.0,1.0\n0.1,inf\n",
            "row 3, column 'HS1': inf is not finite",
        ),
        (
            "time,HS1\n0.0,1.0\n0.2,2.0\n0.1,3.0\n",
            "row 4: time 0.1 s does not increase",
        ),
        (
            "time,HS1\n0.0,1.0\n0.1,1e308\n",
            "row 3, column 'HS1': 1e308 MPa is beyond any stress",
        ),
        ("time,HS1\n", "no data rows"),
        ("", "empty file"),
        ("t,HS1\n0,1\n", "no time column 'time'"),
        // Line numbers count comments and the units row: the file's own lines.
        (
            "# gauge 3\ntime,HS1\ns,MPa\n0,1\n1,\"2\"x\n",
            "row 5, column 'HS1': '2x' is not a number",
        ),
        (
            "time [h],HS1\n0,1\n",
            "time column 'time': unit 'h' is not a time unit",
        ),
        (
            "time,HS1 [ksi]\n0,1\n",
            "column 'HS1' is in ksi (its header says so), but --unit MPa",
        ),
        ("time,HS1\n0,1,2\n", "row 2: 3 cells, the header has 2"),
        (
            "time,HS1 [kPa]\n0,1\n",
            "column 'HS1' is in kPa (its header says so), but --unit MPa was given",
        ),
        (
            "time,HS1.stress,HS1.flags\n0,1,0.5\n",
            "column 'HS1.flags': flags are whole numbers",
        ),
        (
            "time,HS1.stress,HS3.flags\n0,1,0\n",
            "column 'HS3.flags': no HS3.stress column",
        ),
    ];
    for (i, (csv, expected)) in cases.iter().enumerate() {
        let file = format!("s{i}.csv");
        std::fs::write(dir.path().join(&file), csv).unwrap();
        refuses(
            dir.path(),
            &["import", &file, "--output", "m.mcap", "--unit", "MPa"],
            expected,
        );
        assert!(!dir.path().join("m.mcap").exists());
    }
}

#[test]
fn an_imported_series_is_replayable_and_exports_back_exactly() {
    let dir = scratch();
    std::fs::write(
        dir.path().join("gauge.csv"),
        "time,HS1,HS2\n0.0,1.5,-2.25\n0.5,3.0,0.1\n1.0,-4.0,7.0\n",
    )
    .unwrap();
    assert_ok(&run_brash(
        dir.path(),
        &["import", "gauge.csv", "--output", "m.mcap", "--unit", "MPa"],
    ));
    let out = run_brash(
        dir.path(),
        &["inspect", "m.mcap", "--csv", "hot_spot_stress"],
    );
    assert_ok(&out);
    let csv = String::from_utf8_lossy(&out.stdout);
    let lines: Vec<_> = csv.lines().collect();
    assert_eq!(lines[0], "time [s],HS1.stress [Pa],HS2.stress [Pa]");
    assert_eq!(lines[1], "0.0,1500000.0,-2250000.0");
    assert_eq!(lines[3], "1.0,-4000000.0,7000000.0");
    let long = run_brash(
        dir.path(),
        &["inspect", "m.mcap", "--csv", "hot_spot_stress", "--long"],
    );
    let long = String::from_utf8_lossy(&long.stdout);
    let lines: Vec<_> = long.lines().collect();
    assert_eq!(lines[0], "sim_time_s,step,item,flags,hot_spot_id,stress_pa");
    assert_eq!(lines[1], "0.0,0,0,0,1,1500000.0");
    assert_eq!(lines[6], "1.0,2,1,0,2,7000000.0");
    let info =
        String::from_utf8_lossy(&run_brash(dir.path(), &["inspect", "m.mcap"]).stdout).into_owned();
    assert!(
        info.contains("/hot_spot_stress") && info.contains("brash.HotSpotStress"),
        "{info}"
    );
    // The same summary as JSON: the channel, its schema, its three messages and their times.
    let json = run_brash(dir.path(), &["inspect", "m.mcap", "--json"]);
    assert_ok(&json);
    let json: serde_json::Value = serde_json::from_slice(&json.stdout).unwrap();
    let channels = json["channels"].as_array().unwrap();
    let c = channels
        .iter()
        .find(|c| c["topic"] == "/hot_spot_stress")
        .unwrap_or_else(|| panic!("{json}"));
    assert_eq!(c["schema"], "brash.HotSpotStress");
    assert_eq!(c["messages"], 3);
    assert_eq!(
        (c["first_s"].as_f64(), c["last_s"].as_f64()),
        (Some(0.0), Some(1.0))
    );
    assert_eq!(json["time_s"], serde_json::json!([0.0, 1.0]));
    assert!(json["size_bytes"].as_u64().unwrap() > 0);

    // Fed live into a consumer by the player node, recorded again: the same bytes.
    let scene = format!(
        r#"
[run]
name = "measured"
duration_s = 1.0
output = "out/replayed.mcap"

[nodes.feed]
kind = "player"
params = {{ recording = "m.mcap" }}

[nodes.sink]
program = "{sink}"
inputs = {{ hot_spot_stress = "HotSpotStress" }}

[channels.hot_spot_stress]
from = "feed"
to = ["sink"]
"#,
        sink = fixture("fixture-sink").display()
    );
    std::fs::write(dir.path().join("measured.toml"), scene).unwrap();
    assert_ok(&run_brash(dir.path(), &["run", "measured.toml"]));
    let original = payloads(&dir.path().join("m.mcap"), "/hot_spot_stress");
    assert_eq!(original.len(), 3);
    assert_eq!(
        payloads(&dir.path().join("out/replayed.mcap"), "/hot_spot_stress"),
        original
    );
}

#[test]
fn bad_node_parameters_are_refused_before_anything_starts() {
    // chain-small with one bad value per node kind: each exits 2 naming the file, the node's key
    // and what is allowed; nothing is started (no recording, no report) and the good result stays.
    let cases = [
        (
            "sub_condition = 5",
            "sub_condition = 13",
            "nodes.fatigue.params: sub_condition = 13 is not in Table 1 (allowed 1 ..= 12)",
        ),
        (
            "curve = \"D-air\"",
            "curve = \"D-airr\"",
            "nodes.fatigue.params",
        ),
        (
            "method = \"direct\"",
            "methd = \"direct\"",
            "nodes.fem.params: unknown field `methd`",
        ),
        (
            "method = \"direct\"",
            "method = \"direct\"\nintegrator = { scheme = \"generalized_alpha\", spectral_radius = 1.5 }",
            "nodes.fem.params: integrator.spectral_radius: 1.5 must lie in [0, 1]",
        ),
        (
            "method = \"direct\"",
            "method = \"ritz\"\nvalidation_s = 2.0",
            "nodes.fem.params: validation_s: 2 s does not end before the run's last sample (1.9995 s)",
        ),
        (
            "method = \"direct\"",
            "method = \"ritz\"\nmodes = 20\nritz_modes = 30",
            "nodes.fem.params: ritz_modes: 30 must be at most modes = 20 (the modes found)",
        ),
        (
            "method = \"direct\"",
            "method = \"direct\"\ndamping_ratio = -0.1",
            "nodes.fem.params: damping_ratio: -0.1 must lie in [0, 1)",
        ),
        (
            "method = \"direct\"",
            "method = \"direct\"\nhull = \"cargo-120m\"",
            "nodes.fem.params: hull: the FEM node's hull differs from the DEM scene's (dem)",
        ),
        (
            "concentration = 0.7",
            "concentratoin = 0.7",
            "nodes.dem.params: unknown field `concentratoin`",
        ),
        (
            "window = { ahead_m = 8.0",
            "level_ice = { model = \"rigd\" }\nwindow = { ahead_m = 8.0",
            "nodes.dem.params: unknown variant `rigd`, expected `bonded` or `rigid`",
        ),
        (
            "speed_kn = 6.0",
            "speed_kn = 60.0",
            "nodes.dem.params: scene: speed_kn = 60 is out of range (allowed 0 ..= 30)",
        ),
        (
            "load_interval_s = 0.0005",
            "load_interval_s = 0.0005\ncoupling = \"pipelind\"",
            "nodes.dem.params: unknown variant `pipelind`, expected `lock_step` or `pipelined`",
        ),
        (
            "load_interval_s = 0.0005",
            "load_interval_s = 0.0005\nstep_divides = \"coupling\"",
            "nodes.dem.params: unknown variant `coupling`, expected `load_interval` or `coupling_interval`",
        ),
        (
            "load_interval_s = 0.0005",
            "load_interval_s = 0.0007",
            "nodes.dem.params: load_interval_s = 0.0007 and coupling_interval_s = 0.01: one must be a whole multiple of the other",
        ),
        (
            "fluid = \"still\"",
            "fluid = \"stil\"",
            "nodes.coupler.params: unknown variant `stil`, expected `still` or `potential`",
        ),
        (
            "bow = { x_from_m = 2.5 }",
            "bow = { x_from_m = 2.5 }, jam = { speed_loss = 0.0 }",
            "nodes.coupler.params: jam.speed_loss = 0 must be > 0",
        ),
    ];
    let chain = std::fs::read_to_string(repo().join("launch/chain-small.toml")).unwrap();
    // The fluid node is in the potential-flow channel scene: a bad grid and a bad wave source.
    let potential =
        std::fs::read_to_string(repo().join("launch/channel-small-potential.toml")).unwrap();
    let fluid_cases = [
        (
            "spacing_m = [0.25, 0.2, 0.2]",
            "spacing_m = [0.25, 0.0, 0.2]",
            "nodes.fluid.params: grid.spacing_m = [0.25, 0.0, 0.2]: each must be > 0",
        ),
        (
            "[nodes.fluid.params]",
            "[nodes.fluid.params]\nwaves = { sources = \"stern\" }",
            "nodes.fluid.params: unknown variant `stern`, expected `forebody` or `hull`",
        ),
        (
            "speed_kn = 6.0",
            "speed_kn = \"six\"",
            "nodes.dem.params: invalid type: string \"six\", expected f64",
        ),
    ];
    let all = cases.iter().map(|c| (&chain, "chain-small", *c)).chain(
        fluid_cases
            .iter()
            .map(|c| (&potential, "channel-small-potential", *c)),
    );
    for (text, scene_name, (from, to, expected)) in all {
        let dir = with_good_result();
        assert!(text.contains(from), "{scene_name} has no {from:?}");
        let scene = dir.path().join("scene.toml");
        std::fs::write(
            &scene,
            text.replacen(from, to, 1).replace(
                &format!("output = \"../recordings/out/{scene_name}.mcap\""),
                "output = \"out/run.mcap\"",
            ),
        )
        .unwrap();
        refuses(dir.path(), &["run", scene.to_str().unwrap()], expected);
        assert_nothing_started_or_overwritten(dir.path());
    }
}

#[test]
fn values_too_large_to_be_stresses_are_refused_not_counted_to_infinity() {
    let dir = scratch();
    std::fs::write(
        dir.path().join("huge.csv"),
        "time,HS1\n0.0,0.0\n0.1,1e308\n0.2,-1e308\n0.3,1e308\n0.4,0.0\n",
    )
    .unwrap();
    refuses(
        dir.path(),
        &[
            "fatigue",
            "count",
            "huge.csv",
            "--time-column",
            "time",
            "--column",
            "HS1",
        ],
        "the values are too large to count",
    );
    refuses(
        dir.path(),
        &[
            "fatigue",
            "damage",
            "huge.csv",
            "--time-column",
            "time",
            "--column",
            "HS1",
            "--curve",
            "D-air",
        ],
        "is beyond any stress",
    );
}

#[test]
fn a_launch_file_of_megabytes_is_refused_before_it_is_read() {
    // A valid scene padded with 50 MB of comment: refused by its size (once, 2.4–3 GB of
    // memory across the processes and a copy in the recording).
    let dir = scratch();
    let mut text = std::fs::read_to_string(repo().join("launch/synthetic-stress.toml")).unwrap();
    let line = format!("# {}\n", "x".repeat(1000));
    text.push_str(&line.repeat(50_000));
    let scene = dir.path().join("huge.toml");
    std::fs::write(&scene, &text).unwrap();
    let started = std::time::Instant::now();
    refuses(
        dir.path(),
        &["run", scene.to_str().unwrap()],
        "the launch file is 47.8 MiB; launch files are limited to 1 MiB",
    );
    assert!(started.elapsed() < std::time::Duration::from_secs(5));
    // A study file likewise.
    let study = dir.path().join("huge.study.toml");
    std::fs::write(
        &study,
        format!(
            "[study]\nname = \"t\"\nbase = \"x.toml\"\n{}",
            line.repeat(2000)
        ),
    )
    .unwrap();
    refuses(
        dir.path(),
        &["study", study.to_str().unwrap()],
        "limited to 1 MiB",
    );
}

/// Issue 19: `inspect --csv` writes the wide table (time × series, units in the header) that
/// `import` and `fatigue` read back unchanged; CSV from spreadsheets reads too (quoted fields,
/// `;` with decimal commas, a units row, comments).
#[test]
fn the_wide_csv_export_reads_back_unchanged_into_import_and_fatigue() {
    let dir = scratch();
    let path = |f: &str| dir.path().join(f);
    // A gauge file as a spreadsheet writes it: ';', decimal commas, a units row, a comment, a
    // quoted name; and one flag set (its own column, as the export names it).
    std::fs::write(
        path("gauge.csv"),
        "# strain gauges, bow, 2026-03-02\n\"time\";\"HS1.stress\";HS1.flags;HS2.stress\ns;MPa;;kPa\n0;1,5;0;-2250\n0,5;3;4;100\n1;-4,25;0;7000\n1,5;2;0;-10\n",
    )
    .unwrap();
    assert_ok(&run_brash(
        dir.path(),
        &["import", "gauge.csv", "--output", "a.mcap"],
    ));
    let wide = run_brash(
        dir.path(),
        &["inspect", "a.mcap", "--csv", "hot_spot_stress"],
    );
    assert_ok(&wide);
    let wide = String::from_utf8_lossy(&wide.stdout).into_owned();
    assert_eq!(
        wide.lines().next(),
        Some("time [s],HS1.flags,HS1.stress [Pa],HS2.stress [Pa]"),
        "{wide}"
    );
    std::fs::write(path("wide.csv"), &wide).unwrap();
    assert_ok(&run_brash(
        dir.path(),
        &["import", "wide.csv", "--output", "b.mcap"],
    ));
    // The same messages: times, ids, flags and stresses to the bit.
    let long = |f: &str| {
        let out = run_brash(
            dir.path(),
            &["inspect", f, "--csv", "hot_spot_stress", "--long"],
        );
        assert_ok(&out);
        String::from_utf8_lossy(&out.stdout).into_owned()
    };
    let (a, b) = (long("a.mcap"), long("b.mcap"));
    assert_eq!(a, b);
    assert!(a.contains("0.5,1,0,4,1,3000000.0"), "{a}");
    assert!(a.contains("1.0,2,1,0,2,7000000.0"), "{a}");
    // fatigue reads the wide file's Pa from its header: the same damage as from the MPa file.
    let damage = |file: &str, column: &str| {
        let out = run_brash(
            dir.path(),
            &[
                "fatigue",
                "damage",
                file,
                "--time-column",
                "time",
                "--column",
                column,
                "--json",
            ],
        );
        assert_ok(&out);
        serde_json::from_slice::<serde_json::Value>(&out.stdout).unwrap()["window_damage"]
            .as_f64()
            .unwrap()
    };
    std::fs::write(
        path("mpa.csv"),
        "time,HS2\n0,-2.25\n0.5,0.1\n1,7\n1.5,-0.01\n",
    )
    .unwrap();
    let d = damage("mpa.csv", "HS2");
    assert!(d > 0.0);
    assert_eq!(damage("wide.csv", "HS2.stress"), d);
    // An existing output is kept unless --force.
    let before = std::fs::read(path("b.mcap")).unwrap();
    refuses(
        dir.path(),
        &["import", "gauge.csv", "--output", "b.mcap"],
        "--output b.mcap exists: give another file, or --force",
    );
    assert_eq!(std::fs::read(path("b.mcap")).unwrap(), before);
    assert_ok(&run_brash(
        dir.path(),
        &["import", "gauge.csv", "--output", "b.mcap", "--force"],
    ));
    // A tab-separated file, and a unit the reader does not know.
    std::fs::write(path("tab.csv"), "time\tHS1 [ksi]\n0\t1\n").unwrap();
    refuses(
        dir.path(),
        &["import", "tab.csv", "--output", "t.mcap"],
        "column 'HS1': unit 'ksi' is not a stress unit (allowed: Pa, kPa, MPa",
    );
}

/// Issue 19: `replay --into NODE --set KEY=VALUE` (and `--params FILE`) runs the node with
/// those parameters, checked first like a launch file's; the replay's plan records them.
#[test]
fn replay_sets_the_nodes_parameters_checked_before_it_starts() {
    let dir = scratch();
    std::fs::write(
        dir.path().join("gauge.csv"),
        "time,HS1\n0,10\n0.5,-20\n1,30\n1.5,-5\n",
    )
    .unwrap();
    assert_ok(&run_brash(
        dir.path(),
        &["import", "gauge.csv", "--output", "m.mcap"],
    ));
    for (set, expected) in [
        (
            "sub_condition=13",
            "sub_condition = 13 is not in Table 1 (allowed 1 ..= 12)",
        ),
        (
            "curv=D-air",
            "unknown field `curv`, expected one of `curve`",
        ),
        ("sub_condition", "--set sub_condition: give KEY=VALUE"),
    ] {
        refuses(
            dir.path(),
            &[
                "replay", "m.mcap", "--into", "fatigue", "--set", set, "--output", "f.mcap",
            ],
            expected,
        );
        assert!(!dir.path().join("f.mcap").exists());
    }
    std::fs::write(dir.path().join("p.toml"), "curve = \"F-seawater-cp\"\n").unwrap();
    assert_ok(&run_brash(
        dir.path(),
        &[
            "replay",
            "m.mcap",
            "--into",
            "fatigue",
            "--params",
            "p.toml",
            "--set",
            "sub_condition=5",
            "--output",
            "f.mcap",
        ],
    ));
    let rec = brash_recording::Recording::open(&dir.path().join("f.mcap")).unwrap();
    let plan = rec.plan().unwrap();
    let params = &plan.node("fatigue").unwrap().params;
    assert_eq!(params["sub_condition"], 5);
    assert_eq!(params["curve"], "F-seawater-cp");
    let damage = String::from_utf8_lossy(
        &run_brash(
            dir.path(),
            &["inspect", "f.mcap", "--csv", "damage", "--long"],
        )
        .stdout,
    )
    .into_owned();
    // Sub-condition 5 of Table 1 (6 kn, 21 130 nmi of the life): S/L = 21 130 nmi / (6 kn · 1.5 s)
    // (Eq. 22).
    let row: Vec<&str> = damage.lines().nth(1).unwrap().split(',').collect();
    let header: Vec<&str> = damage.lines().next().unwrap().split(',').collect();
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    assert_eq!(row[col("sub_condition")], "5");
    let scale: f64 = row[col("life_scale")].parse().unwrap();
    let expected = 21_130.0 * 1852.0 / (6.0 * 1852.0 / 3600.0 * 1.5);
    assert!(
        (scale / expected - 1.0).abs() < 1e-9,
        "{scale} vs {expected}"
    );
}

#[test]
fn a_run_set_with_a_typo_or_a_bad_value_is_refused_before_anything_starts() {
    // `brash run --set` edits the launch file for one run; what it sets is checked like the file.
    let dir = tempfile::tempdir().unwrap();
    let scene = format!("{}/launch/chain-small.toml", env!("CARGO_MANIFEST_DIR"));
    refuses(
        dir.path(),
        &["run", &scene, "--set", "fem.methd=direct"],
        "unknown field `methd`",
    );
    refuses(
        dir.path(),
        &["run", &scene, "--set", "fem.impulse_tolerance=0"],
        "impulse_tolerance",
    );
    refuses(
        dir.path(),
        &["run", &scene, "--set", "nosuchnode.a=1"],
        "no node 'nosuchnode'",
    );
    refuses(dir.path(), &["run", &scene, "--set", "method"], "KEY=VALUE");
}

/// The nodes off the DEM-coupler loop run at a lower priority; BRASH_BACKGROUND_NICE sets it,
/// and a value the kernel would not take (or a typo) is refused before anything starts.
#[test]
fn a_background_priority_out_of_range_is_refused_before_anything_starts() {
    let dir = scratch();
    let scene = repo().join("launch/synthetic-stress.toml");
    for bad in ["20", "-1", "low"] {
        let out = std::process::Command::new(brash())
            .args(["run", scene.to_str().unwrap(), "--output", "x.mcap"])
            .env("BRASH_BACKGROUND_NICE", bad)
            .current_dir(dir.path())
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{bad}: {err}");
        assert!(
            err.starts_with("brash: BRASH_BACKGROUND_NICE=")
                && err.contains("must be a whole number in 0 ..= 19"),
            "{bad}: {err}"
        );
        assert!(!dir.path().join("x.mcap").exists());
    }
}
