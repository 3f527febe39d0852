//! The whole chain as processes (issues 5 and 6 joined): DEM + coupler + FEM + fatigue on the
//! small channel scene; the hot-spot stresses recorded exactly, the damage per hot spot, the FEM
//! report; and the coupler and fatigue stages replayed from the recording reproducing their
//! outputs bit for bit — the coupler's also as a transport-free stage fed in memory (the FEM
//! stage's replay is checked in tests/study.rs, on a smaller model).

mod common;

use common::*;

#[test]
fn the_small_chain_runs_to_damage_and_its_stages_replay_bit_exactly() {
    // chain-small as shipped, its first second (the whole 2 s takes a few minutes here).
    let dir = scratch();
    let text = std::fs::read_to_string(repo().join("launch/chain-small.toml"))
        .unwrap()
        .replace("duration_s = 2.0", "duration_s = 1.0")
        .replace(
            "output = \"../recordings/out/chain-small.mcap\"",
            "output = \"chain.mcap\"",
        );
    let launch = dir.path().join("chain.toml");
    std::fs::write(&launch, text).unwrap();
    let run = run_brash(dir.path(), &["run", launch.to_str().unwrap(), "--verbose"]);
    let log = assert_ok(&run);
    // The nodes downstream of the DEM-coupler loop went to the background once the run
    // started; the loop's own nodes did not.
    for node in ["fem", "fatigue", "recorder"] {
        assert!(
            log.contains(&format!("brash: node '{node}' in the background (nice 19)")),
            "{node}: {log}"
        );
    }
    for node in ["dem", "coupler"] {
        assert!(
            !log.contains(&format!("node '{node}' in the background")),
            "{log}"
        );
    }
    let out = dir.path().join("chain.mcap");
    // 1 s at the 0.5 ms load interval: 2000 samples of the four hot spots.
    let stresses = payloads(&out, "/hot_spot_stress");
    assert_eq!(stresses.len(), 2000);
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
    // The fatigue node's damage for each hot spot, every one within the models' validity: no
    // overlap beyond Hertz's range, no jam, no stress above yield.
    let damage = payloads(&out, "/damage");
    let d: serde_json::Value = serde_json::from_slice(&damage[0]).unwrap();
    assert_eq!(d["items"].as_array().unwrap().len(), 4, "{d}");
    for item in d["items"].as_array().unwrap() {
        assert_eq!(item["flags"], 0, "{item}");
    }
    let stdout = String::from_utf8_lossy(&run.stdout);
    assert!(
        stdout.contains("HS4") && !stdout.contains("INVALID"),
        "{stdout}"
    );
    // The FEM report: model size, method, samples, the panels that carried load.
    let report: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.path().join("chain.fem.json")).unwrap()).unwrap();
    assert_eq!(report["samples"], 2000, "{report}");
    assert_eq!(report["flags"], 0, "{report}");
    assert!(report["free_dofs"].as_u64().unwrap() > 10_000, "{report}");
    assert!(report["panels"].as_u64().unwrap() > 0, "{report}");
    // The FEM node replayed from a recording reproduces its stresses bit for bit: checked in
    // tests/study.rs on a study's smaller model (the same code; here its 35 000 dofs twice took
    // a minute and a half of CI).
    // The coupler replayed from the recorded hull mesh and panel loads: its ice load and bow
    // panel loads bit for bit (the particle states are recorded only as a 3D view, so it runs
    // without them and without their answer, hydro_forces). The jam check runs too: the ship
    // comes with the recorded scene.
    let rerun =
        assert_replays_identically(dir.path(), &out, "coupler", "4000 messages on 2 channels");
    assert!(
        String::from_utf8_lossy(&rerun.stderr).contains("without its answer 'hydro_forces'"),
        "{}",
        String::from_utf8_lossy(&rerun.stderr)
    );
    // The fatigue stage from the recorded stresses: the same damage.
    assert_replays_identically(dir.path(), &out, "fatigue", "1 messages on 1 channel");
    coupler_stage_fed_in_memory_reproduces_the_recording(&out);
    foxglove_views_show_the_chain(&out);
}

/// Issue 19: the recording shows the hull, the ice (plates as boxes), the bow panels' loads
/// (arrows, panels coloured by pressure) and the hot spots (markers coloured by stress) in
/// Foxglove's 3D view: every view message valid against Foxglove's own published JSON Schema,
/// which is the schema the channel is recorded with.
fn foxglove_views_show_the_chain(path: &std::path::Path) {
    let bytes = std::fs::read(path).unwrap();
    let mut per_topic: std::collections::BTreeMap<String, usize> = Default::default();
    let mut validators: std::collections::BTreeMap<String, jsonschema::Validator> =
        Default::default();
    for m in mcap::MessageStream::new(&bytes).unwrap() {
        let m = m.unwrap();
        let schema = m.channel.schema.as_ref().unwrap();
        if !schema.name.starts_with("foxglove.") {
            continue;
        }
        let official = match schema.name.as_str() {
            "foxglove.SceneUpdate" => brash_recording::views::SCENE_UPDATE_SCHEMA,
            "foxglove.FrameTransform" => brash_recording::views::FRAME_TRANSFORM_SCHEMA,
            other => panic!("unexpected view schema {other}"),
        };
        assert_eq!(schema.data.as_ref(), official.as_bytes(), "{}", schema.name);
        let validator = validators.entry(schema.name.clone()).or_insert_with(|| {
            jsonschema::validator_for(&serde_json::from_str(official).unwrap()).unwrap()
        });
        let v: serde_json::Value = serde_json::from_slice(&m.data).unwrap();
        let errors: Vec<String> = validator.iter_errors(&v).map(|e| e.to_string()).collect();
        assert!(errors.is_empty(), "{}: {errors:?}", m.channel.topic);
        *per_topic.entry(m.channel.topic.clone()).or_default() += 1;
    }
    for topic in [
        "/view/hull_mesh",
        "/view/ice",
        "/view/ice_load_panels",
        "/view/hot_spot_stress",
        "/tf",
    ] {
        assert!(
            per_topic.get(topic).is_some_and(|&n| n > 0),
            "{topic}: {per_topic:?}"
        );
    }
    let count = |topic: &str, field: &str| -> usize {
        payloads(path, topic)
            .iter()
            .map(|d| {
                let v: serde_json::Value = serde_json::from_slice(d).unwrap();
                v["entities"][0][field].as_array().map_or(0, |a| a.len())
            })
            .sum()
    };
    assert!(count("/view/hull_mesh", "triangles") == 1);
    assert!(count("/view/ice", "cubes") > 100, "plates drawn as boxes");
    assert!(count("/view/ice_load_panels", "arrows") > 0, "load arrows");
    assert!(
        count("/view/ice_load_panels", "triangles") > 0,
        "loaded panels coloured"
    );
    // Four markers and four labels in every hot-spot view.
    let hs = payloads(path, "/view/hot_spot_stress");
    assert_eq!(count("/view/hot_spot_stress", "spheres"), 4 * hs.len());
    assert_eq!(count("/view/hot_spot_stress", "texts"), 4 * hs.len());
    // The hot spots' sites are recorded too: where each weld toe is, in the hull frame.
    let sites = payloads(path, "/hot_spots");
    let v: serde_json::Value = serde_json::from_slice(&sites[0]).unwrap();
    assert_eq!(v["items"].as_array().unwrap().len(), 4);
    the_shipped_layout_opens_all_of_it(path, &per_topic);
    // The same views drawn by the project (`brash frame`), for where Foxglove is not at hand.
    let dir = path.parent().unwrap();
    let out = run_brash(
        dir,
        &[
            "frame",
            path.to_str().unwrap(),
            "--at",
            "0.9",
            "--out",
            "frame.svg",
        ],
    );
    assert_ok(&out);
    let svg = std::fs::read_to_string(dir.join("frame.svg")).unwrap();
    assert!(
        svg.contains("Plan")
            && svg.contains("Profile")
            && svg.contains("x (m)")
            && svg.contains("z (m)")
    );
    assert!(svg.contains("HS4"), "hot spots labelled");
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("4 hot spots"), "{err}");
}

/// The shipped Foxglove layout against this recording and the panels' documented settings
/// (3D: `topics`, `followTf`; Plot: `paths[].value` message paths; Table: `topicPath`): every
/// panel placed is configured, every topic it names is recorded, every message path resolves
/// to a number in a recorded message.
fn the_shipped_layout_opens_all_of_it(
    path: &std::path::Path,
    views: &std::collections::BTreeMap<String, usize>,
) {
    let layout: serde_json::Value = serde_json::from_slice(
        &std::fs::read(repo().join("recordings/brash.foxglove-layout.json")).unwrap(),
    )
    .unwrap();
    let configs = layout["configById"].as_object().unwrap();
    fn placed(node: &serde_json::Value, out: &mut Vec<String>) {
        match node {
            serde_json::Value::String(id) => out.push(id.clone()),
            serde_json::Value::Object(o) => {
                placed(&o["first"], out);
                placed(&o["second"], out);
            }
            other => panic!("layout node {other}"),
        }
    }
    let mut panels = Vec::new();
    placed(&layout["layout"], &mut panels);
    assert_eq!(panels.len(), configs.len(), "{panels:?}");
    let first = |topic: &str| -> serde_json::Value {
        let data = payloads(path, topic);
        assert!(
            !data.is_empty(),
            "the layout names {topic}, which is not recorded"
        );
        serde_json::from_slice(&data[data.len() / 2]).unwrap()
    };
    // A Foxglove message path of the forms the layout uses: /topic.items[K].field[I] and
    // /topic.items[:]{key==N}.field.
    let resolve = |message_path: &str| -> serde_json::Value {
        let (topic, rest) = message_path[1..].split_once('.').unwrap();
        let mut v = first(&format!("/{topic}"));
        for part in rest.split('.') {
            let (name, tail) = part.split_once('[').map_or((part, ""), |(n, t)| (n, t));
            v = v[name].clone();
            if let Some(filter) = tail.strip_prefix(":]{") {
                let (key, value) = filter.trim_end_matches('}').split_once("==").unwrap();
                let value: u64 = value.parse().unwrap();
                v = v
                    .as_array()
                    .unwrap()
                    .iter()
                    .find(|i| i[key] == value)
                    .cloned()
                    .unwrap_or_else(|| panic!("{message_path}: no item {key} == {value}"));
            } else if !tail.is_empty() {
                let index: usize = tail.trim_end_matches(']').parse().unwrap();
                v = v[index].clone();
            }
        }
        v
    };
    for id in &panels {
        let config = &configs[id];
        match id.split('!').next().unwrap() {
            "3D" => {
                for topic in config["topics"].as_object().unwrap().keys() {
                    assert!(
                        views.contains_key(topic),
                        "3D panel: {topic} is not a recorded view"
                    );
                }
                let tf: serde_json::Value =
                    serde_json::from_slice(&payloads(path, "/tf")[0]).unwrap();
                assert_eq!(config["followTf"], tf["child_frame_id"]);
            }
            "Plot" => {
                for p in config["paths"].as_array().unwrap() {
                    let value = p["value"].as_str().unwrap();
                    assert!(
                        resolve(value).is_number(),
                        "Plot path {value} is not a number"
                    );
                }
            }
            "Table" => {
                let value = config["topicPath"].as_str().unwrap();
                let items = resolve(value);
                assert!(
                    items.as_array().is_some_and(|a| a.len() == 4),
                    "Table {value}: {items}"
                );
            }
            other => panic!("panel type {other} is not one the layout is checked for"),
        }
    }
}

/// The coupler's transport-free stage fed the recording's hull mesh and panel loads in memory,
/// with the recorded scene: every bow panel load and ice load as recorded, bit for bit.
fn coupler_stage_fed_in_memory_reproduces_the_recording(path: &std::path::Path) {
    use brash_coupler::stage::CouplerStage;
    use brash_schemas::envelope::decode;
    use brash_schemas::messages::{HullPanelLoad, HullTriangle, IceLoad, PanelIceLoad};

    let rec = brash_recording::Recording::open(path).unwrap();
    let plan = rec.plan().unwrap();
    let coupler = plan.node("coupler").unwrap();
    let params: brash_coupler::params::CouplerParams =
        serde_json::from_value(coupler.params.clone()).unwrap();
    let fluid = params.fluid_model(false).unwrap();
    let mut stage = CouplerStage::new(params, fluid, plan.scene.clone()).unwrap();
    let id = |name: &str| rec.channel(name).unwrap().id;
    let (mesh, loads, panels, totals) = (
        id("hull_mesh"),
        id("hull_panel_loads"),
        id("ice_load_panels"),
        id("ice_load"),
    );
    let mut recorded_panels = Vec::new();
    let mut recorded_totals = Vec::new();
    let mut fresh_panels = Vec::new();
    let mut fresh_totals = Vec::new();
    for m in rec.messages() {
        if m.channel_id == mesh {
            // The DEM sends the mesh in one message (the end of stream is not recorded).
            let e = decode::<HullTriangle>(&m.data).unwrap();
            stage.on_hull_mesh(&e.items);
            stage.hull_mesh_done();
        } else if m.channel_id == loads {
            let e = decode::<HullPanelLoad>(&m.data).unwrap();
            if !e.header.end_of_stream {
                stage
                    .on_panel_loads(
                        e.header.step,
                        e.header.sim_time_s,
                        &e.items,
                        |step, t, total, p| {
                            fresh_totals.push((step, t.to_bits(), format!("{total:?}")));
                            fresh_panels.push((step, t.to_bits(), format!("{p:?}")));
                            Ok::<(), ()>(())
                        },
                    )
                    .unwrap();
            }
        } else if m.channel_id == panels {
            let e = decode::<PanelIceLoad>(&m.data).unwrap();
            if !e.header.end_of_stream {
                let t = e.header.sim_time_s.to_bits();
                recorded_panels.push((e.header.step, t, format!("{:?}", e.items)));
            }
        } else if m.channel_id == totals {
            let e = decode::<IceLoad>(&m.data).unwrap();
            if !e.header.end_of_stream {
                let t = e.header.sim_time_s.to_bits();
                recorded_totals.push((e.header.step, t, format!("{:?}", e.items[0])));
            }
        }
    }
    assert_eq!(recorded_panels.len(), 2000);
    assert_eq!(fresh_panels.len(), recorded_panels.len());
    for (fresh, recorded) in fresh_panels.iter().zip(&recorded_panels) {
        assert_eq!(fresh, recorded);
    }
    assert_eq!(fresh_totals, recorded_totals);
}

#[test]
fn the_fem_node_takes_a_users_nastran_model() {
    // The small ship's plating written as a Nastran deck, read by the FEM node instead of its
    // generated structure, with the hot spots listed in the launch file; the modal method with
    // its validation window.
    let dir = scratch();
    let hull: brash_hull::HullParams = serde_json::from_value(serde_json::json!({
        "length_m": 12.0, "breadth_m": 3.0, "draught_m": 1.0, "depth_m": 2.0, "bow_length_m": 4.0,
        "stern_length_m": 3.0, "stem_angle_deg": 30.0, "entrance_half_angle_deg": 30.0, "flare_deg": 10.0
    }))
    .unwrap();
    let mut params = brash_fem::ship::ShipStructureParams::for_hull(&hull);
    params.side_thickness_m = 0.006;
    params.bottom_thickness_m = 0.006;
    params.deck_thickness_m = 0.005;
    params.hatch.coaming_thickness_m = 0.005;
    params.stiffener_spacing_m = 0.25;
    params.frame_spacing_m = 1.0;
    params.element_size_m = 0.3;
    params.growth_ratio = 2.0;
    let ship = params.build(&hull).unwrap();
    std::fs::write(
        dir.path().join("ship.bdf"),
        brash_fem::nastran::write(&ship.structure),
    )
    .unwrap();
    let hot_spots = serde_json::to_string(&ship.hot_spots).unwrap();
    let launch = std::fs::read_to_string(repo().join("launch/chain-small.toml"))
        .unwrap()
        .replace("duration_s = 2.0", "duration_s = 0.5")
        .replace(
            "method = \"direct\"",
            &format!(
                "method = \"modal\"\nmodes = 20\nvalidation_s = 0.2\nmodel = \"ship.bdf\"\nhot_spots = {}",
                json_to_toml_array(&hot_spots)
            ),
        )
        .replace(
            "output = \"../recordings/out/chain-small.mcap\"",
            "output = \"nastran.mcap\"",
        );
    let path = dir.path().join("nastran.toml");
    std::fs::write(&path, launch).unwrap();
    let run = run_brash(dir.path(), &["run", path.to_str().unwrap()]);
    assert_ok(&run);
    let out = dir.path().join("nastran.mcap");
    assert_eq!(payloads(&out, "/hot_spot_stress").len(), 1000);
    let report: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.path().join("nastran.fem.json")).unwrap())
            .unwrap();
    assert_eq!(report["beams"], 0, "the deck has the plating only");
    assert_eq!(report["hot_spots"].as_array().unwrap().len(), 4);
    // The modal method, checked against direct Newmark run alongside for the first 0.2 s
    // (401 samples): an error per hot spot, and the direct peaks it is relative to.
    assert_eq!(report["validation_samples"], 401, "{report}");
    let errors = report["error_against_direct"].as_array().unwrap();
    assert_eq!(errors.len(), 4);
    assert!(
        errors.iter().all(|e| e.as_f64().unwrap().is_finite()),
        "{report}"
    );
    assert_eq!(
        report["validation_direct_peak_pa"]
            .as_array()
            .unwrap()
            .len(),
        4
    );
}

/// A JSON array of objects as a TOML inline array of inline tables.
fn json_to_toml_array(json: &str) -> String {
    let v: serde_json::Value = serde_json::from_str(json).unwrap();
    let items: Vec<String> = v
        .as_array()
        .unwrap()
        .iter()
        .map(|o| {
            let fields: Vec<String> = o
                .as_object()
                .unwrap()
                .iter()
                .map(|(k, v)| format!("{k} = {v}"))
                .collect();
            format!("{{ {} }}", fields.join(", "))
        })
        .collect();
    format!("[{}]", items.join(", "))
}
