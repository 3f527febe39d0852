//! The study file (TOML) and its resolution into one launch file per sub-condition.
//!
//! ```toml
//! [study]
//! name = "chain-small-study"
//! base = "chain-small.toml"          # the scene (a launch file), relative to this file
//! dir = "../recordings/out/study"     # default: recordings/out/NAME beside the base's outputs
//! sub_conditions = [1, 2, 3]          # Table 1's numbers; default all twelve
//! duration_s = 300.0                  # optional: the base's run.duration_s otherwise
//! seed = 7                            # optional: the base's run.seed otherwise
//!
//! [fatigue]                           # optional: set on the fatigue node of every run
//! user_curve = { name = "my-curve", slopes = [3.0, 5.0], log_a = [12.164, 15.606], knees_n = [1e7] }
//!
//! [rule]                              # optional: the rule-style method beside the direct one
//! load_shape = 1.1                    # Weibull shape of the impact loads
//! load_scale_kn = 120.0               # Weibull scale, kN
//! impacts_per_nmile = 800.0
//! curve = "D-air"
//! hot_spots = [{ id = 1, frame_span_m = 2.4, section_modulus_cm3 = 1200.0, scf = 1.5 }]
//! ```
//!
//! Each sub-condition's speed and ice concentration come from Table 1 and are written into the
//! DEM node's scene, and its number into the fatigue node's `sub_condition` (which gives the
//! fatigue node the same speed and the life distance S of Eq. 22): the three cannot disagree,
//! because no launch file of a study states them twice — a base scene whose fatigue or fluid
//! node sets its own speed or life distance is refused.

use std::path::{Path, PathBuf};

use brash_fatigue::damage::{SubCondition, table1};
pub use brash_launch::study::{RuleHotSpot, RuleSection, StudyFile, StudySection};

use crate::error::CliError;
use crate::launch_edit::{node_param, set_node_param};

/// One sub-condition of a study, resolved.
#[derive(Debug, Clone)]
pub struct ResolvedRun {
    /// Table 1's entry.
    pub condition: SubCondition,
    /// The run's name, `NAME-scNN`.
    pub name: String,
    /// The resolved launch file, in the study's directory.
    pub launch_path: PathBuf,
    /// Its text.
    pub launch_text: String,
    /// The plan it resolves to (checked like `brash run` checks it).
    pub plan: brash_launch::Plan,
    /// The run's recording.
    pub recording: PathBuf,
}

/// A study file resolved: every run's launch file, not yet written.
#[derive(Debug, Clone)]
pub struct Study {
    /// The study file.
    pub path: PathBuf,
    /// Its contents.
    pub file: StudyFile,
    /// The base scene (absolute).
    pub base: PathBuf,
    /// The study's directory (absolute).
    pub dir: PathBuf,
    /// The runs, in sub-condition order.
    pub runs: Vec<ResolvedRun>,
}

fn input(msg: String) -> CliError {
    CliError::Input(msg)
}

/// `path` absolute, with `.` and `..` taken out lexically (`launch/../recordings` →
/// `recordings`), so that the study's files are named plainly.
pub fn normalized(path: &Path) -> PathBuf {
    let abs = std::path::absolute(path).unwrap_or_else(|_| path.to_path_buf());
    let mut out = PathBuf::new();
    for part in abs.components() {
        match part {
            std::path::Component::CurDir => {}
            std::path::Component::ParentDir => {
                out.pop();
            }
            other => out.push(other),
        }
    }
    out
}

/// The only node of `kind` in a launch file's table, by name.
fn only_node(doc: &toml::Table, file: &str, kind: &str) -> Result<String, CliError> {
    let names: Vec<String> = doc
        .get("nodes")
        .and_then(|n| n.as_table())
        .map(|nodes| {
            nodes
                .iter()
                .filter(|(_, n)| n.get("kind").and_then(|k| k.as_str()) == Some(kind))
                .map(|(name, _)| name.clone())
                .collect()
        })
        .unwrap_or_default();
    match names.as_slice() {
        [one] => Ok(one.clone()),
        [] => Err(input(format!(
            "{file}: the base scene has no {kind} node; a study needs one (kind = \"{kind}\")"
        ))),
        _ => Err(input(format!(
            "{file}: the base scene has {} {kind} nodes ({}); a study needs exactly one",
            names.len(),
            names.join(", ")
        ))),
    }
}

/// Reads, checks and resolves a study file: nothing is written or started.
pub fn resolve(path: &Path) -> Result<Study, CliError> {
    let shown = path.display().to_string();
    if let Ok(meta) = std::fs::metadata(path)
        && meta.len() > brash_launch::MAX_LAUNCH_FILE_BYTES
    {
        return Err(input(format!(
            "{shown}: the study file is {} bytes; study files, like launch files, are limited to {} MiB",
            meta.len(),
            brash_launch::MAX_LAUNCH_FILE_BYTES >> 20
        )));
    }
    let text = std::fs::read_to_string(path)
        .map_err(|e| input(format!("{shown}: cannot read the study file: {e}")))?;
    let file = brash_launch::study::parse_study_text(&shown, &text).map_err(input)?;
    if let Some(rule) = &file.rule {
        crate::fatigue_cli::sn_curve(&rule.curve, false)
            .map_err(|e| input(format!("{shown}: rule.curve: {e}")))?;
    }
    let s = &file.study;
    let here = path.parent().unwrap_or(Path::new("."));
    let base = normalized(&here.join(&s.base));
    let dir = match &s.dir {
        Some(d) => here.join(d),
        None => PathBuf::from("recordings/out").join(&s.name),
    };
    let dir = normalized(&dir);
    if dir.exists() && !dir.is_dir() {
        return Err(input(format!(
            "{shown}: study.dir {} exists and is not a directory",
            dir.display()
        )));
    }
    let numbers = file.sub_condition_numbers();
    let base_shown = base.display().to_string();
    let base_text = std::fs::read_to_string(&base).map_err(|e| {
        input(format!(
            "{shown}: study.base {base_shown}: cannot read the base scene: {e}"
        ))
    })?;
    // The base must be a valid scene on its own.
    let base_plan = brash_launch::resolve_text(&base, &base_text)?;
    crate::check::check_plan(&base_plan, &base_shown)?;
    let base_doc: toml::Table =
        toml::from_str(&base_text).map_err(|e| input(format!("{base_shown}: {}", e.message())))?;
    let dem = only_node(&base_doc, &base_shown, "dem")?;
    let fatigue = only_node(&base_doc, &base_shown, "fatigue")?;
    for key in ["speed_kn", "life_distance_nmile"] {
        if node_param(&base_doc, &fatigue, key).is_some() || file.fatigue.contains_key(key) {
            return Err(input(format!(
                "{base_shown}: nodes.{fatigue}.params.{key} is set: in a study each sub-condition's speed and life distance come from Table 1 (through sub_condition), so remove it"
            )));
        }
    }
    if file.fatigue.contains_key("sub_condition") {
        return Err(input(format!(
            "{shown}: fatigue.sub_condition: the study sets each run's sub-condition; remove it"
        )));
    }
    if let Some(nodes) = base_doc.get("nodes").and_then(|n| n.as_table()) {
        for (name, n) in nodes {
            if n.get("kind").and_then(|k| k.as_str()) == Some("fluid")
                && node_param(&base_doc, name, "speed_kn").is_some()
            {
                return Err(input(format!(
                    "{base_shown}: nodes.{name}.params.speed_kn is set: in a study the speed comes from Table 1 through the DEM node's scene; remove it"
                )));
            }
        }
    }
    let base_dir = base.parent().unwrap_or(Path::new("/")).to_path_buf();

    let mut runs = Vec::new();
    for n in numbers {
        let condition = table1()
            .into_iter()
            .find(|c| c.number == n)
            .expect("checked 1..=12");
        let name = format!("{}-sc{n:02}", s.name);
        let launch_path = dir.join(format!("sc{n:02}.toml"));
        let recording = dir.join(format!("sc{n:02}.mcap"));
        let mut doc = base_doc.clone();
        let run = doc
            .get_mut("run")
            .and_then(|r| r.as_table_mut())
            .ok_or_else(|| input(format!("{base_shown}: no [run] table")))?;
        run.insert("name".into(), toml::Value::String(name.clone()));
        // Relative paths of the base scene (its player's recording, a Nastran model …) stay
        // relative to the base scene's directory; the output is absolute, in the study's.
        run.insert(
            "base_dir".into(),
            toml::Value::String(base_dir.display().to_string()),
        );
        run.insert(
            "output".into(),
            toml::Value::String(recording.display().to_string()),
        );
        if let Some(d) = s.duration_s {
            run.insert("duration_s".into(), toml::Value::Float(d));
        }
        if let Some(seed) = s.seed {
            run.insert("seed".into(), toml::Value::Integer(seed as i64));
        }
        set_node_param(
            &mut doc,
            &base_shown,
            &dem,
            "scene.speed_kn",
            toml::Value::Float(condition.speed_kn),
        )?;
        set_node_param(
            &mut doc,
            &base_shown,
            &dem,
            "scene.ice.concentration",
            toml::Value::Float(condition.concentration),
        )?;
        set_node_param(
            &mut doc,
            &base_shown,
            &fatigue,
            "sub_condition",
            toml::Value::Integer(n as i64),
        )?;
        for (key, value) in &file.fatigue {
            set_node_param(&mut doc, &shown, &fatigue, key, value.clone())?;
        }
        let body = toml::to_string(&doc)
            .map_err(|e| CliError::Failed(format!("cannot write a resolved launch file: {e}")))?;
        let launch_text = format!(
            "# Sub-condition {n} of Table 1 ({} kn, {:.0} % ice), resolved by `brash study` from\n# {} and its base scene {}.\n# brash study rewrites this file; edit the study or the base scene instead.\n\n{body}",
            condition.speed_kn,
            condition.concentration * 100.0,
            normalized(path).display(),
            base.display()
        );
        let plan = brash_launch::resolve_text(&launch_path, &launch_text)?;
        let where_ = format!("{shown} (sub-condition {n})");
        crate::check::check_plan(&plan, &where_)?;
        runs.push(ResolvedRun {
            condition,
            name,
            launch_path,
            launch_text,
            plan,
            recording,
        });
    }
    Ok(Study {
        path: normalized(path),
        file,
        base,
        dir,
        runs,
    })
}

/// The kinds a study replays from its recordings with `--replay-from fem`: everything after
/// the ice.
const TAIL_KINDS: [&str; 2] = ["fem", "fatigue"];

/// The study's re-assessment from its recorded ice (`brash study --replay-from fem`): for each
/// sub-condition a launch file in `DIR/replay-fem/` with a player of the sub-condition's
/// recording (its hull mesh, bow panel loads and ice load) feeding the base scene's FEM and
/// fatigue nodes as they are now — so a changed structure or S–N curve is assessed on the same
/// ice without running it again. The ice part of the plan (every node but the FEM and the
/// fatigue node, the seed, the duration) must be the one the recording was made with.
pub fn replay_from_fem(study: &Study) -> Result<Study, CliError> {
    let mut missing = Vec::new();
    let mut runs = Vec::new();
    let dir = study.dir.join("replay-fem");
    for run in &study.runs {
        let rec = match brash_recording::Recording::open(&run.recording) {
            Ok(r) => r,
            Err(_) => {
                missing.push(format!("sc{:02}", run.condition.number));
                continue;
            }
        };
        let recorded = rec.plan()?;
        let shown = run.recording.display().to_string();
        // The ice must be the recorded one: the same nodes before the FEM, the same params,
        // seed and duration.
        let ice = |p: &brash_launch::Plan| -> Vec<(String, String)> {
            p.nodes
                .iter()
                .filter(|n| {
                    !matches!(&n.launch, brash_launch::NodeLaunch::Builtin(k) if TAIL_KINDS.contains(&k.as_str()) || k == brash_launch::RECORDER_NODE)
                })
                .map(|n| (n.name.clone(), n.params.to_string()))
                .collect()
        };
        if ice(&recorded) != ice(&run.plan)
            || recorded.seed != run.plan.seed
            || recorded.duration_s != run.plan.duration_s
        {
            return Err(input(format!(
                "{shown}: the ice of sub-condition {} has changed since it was recorded (a node before the FEM, the seed or the duration): run the study without --replay-from to compute it",
                run.condition.number
            )));
        }
        let scene = crate::scene::with_scene(&recorded)
            .map_err(|e| input(format!("{shown}: {e}")))?
            .scene
            .clone()
            .ok_or_else(|| input(format!("{shown}: the recording has no scene (no DEM node)")))?;
        for ch in ["hull_mesh", "ice_load_panels", "ice_load"] {
            if !rec.channel(ch).is_some_and(|c| c.is_complete()) {
                return Err(input(format!(
                    "{shown}: channel '{ch}' is not recorded exactly and completely: the FEM cannot be replayed from it"
                )));
            }
        }
        runs.push(replay_run(study, run, &dir, &scene)?);
    }
    if !missing.is_empty() {
        return Err(input(format!(
            "--replay-from fem: no complete recording of {} in {}: run the study first",
            missing.join(", "),
            study.dir.display()
        )));
    }
    Ok(Study {
        path: study.path.clone(),
        file: study.file.clone(),
        base: study.base.clone(),
        dir,
        runs,
    })
}

/// One sub-condition's replay launch file: player → the run's FEM node → its fatigue node.
fn replay_run(
    study: &Study,
    run: &ResolvedRun,
    dir: &Path,
    scene: &brash_hull::ShipScene,
) -> Result<ResolvedRun, CliError> {
    let shown = run.launch_path.display().to_string();
    let doc: toml::Table =
        toml::from_str(&run.launch_text).map_err(|e| input(format!("{shown}: {}", e.message())))?;
    let nodes = doc
        .get("nodes")
        .and_then(|n| n.as_table())
        .ok_or_else(|| input(format!("{shown}: no nodes")))?;
    let fem = only_node(&doc, &shown, "fem")?;
    let fatigue = only_node(&doc, &shown, "fatigue")?;
    let player = "ice";
    let mut out = toml::Table::new();
    let mut run_table = doc["run"].as_table().cloned().unwrap_or_default();
    let n = run.condition.number;
    let recording = dir.join(format!("sc{n:02}.mcap"));
    run_table.insert(
        "name".into(),
        toml::Value::String(format!("{}-fem", run.name)),
    );
    run_table.insert(
        "output".into(),
        toml::Value::String(recording.display().to_string()),
    );
    out.insert("run".into(), toml::Value::Table(run_table));
    let mut new_nodes = toml::Table::new();
    let mut player_params = toml::Table::new();
    player_params.insert(
        "recording".into(),
        toml::Value::String(run.recording.display().to_string()),
    );
    let mut player_node = toml::Table::new();
    player_node.insert("kind".into(), toml::Value::String("player".into()));
    player_node.insert("params".into(), toml::Value::Table(player_params));
    new_nodes.insert(player.into(), toml::Value::Table(player_node));
    new_nodes.insert(fem.clone(), nodes[&fem].clone());
    new_nodes.insert(fatigue.clone(), nodes[&fatigue].clone());
    out.insert("nodes".into(), toml::Value::Table(new_nodes));
    // The FEM without the DEM's scene: the recorded hull and load interval, given to it.
    let hull = toml::Value::try_from(scene.hull)
        .map_err(|e| CliError::Failed(format!("cannot write the hull: {e}")))?;
    set_node_param(&mut out, &shown, &fem, "hull_params", hull)?;
    set_node_param(
        &mut out,
        &shown,
        &fem,
        "dt_s",
        toml::Value::Float(scene.load_interval_s),
    )?;
    // The channels: the ice's three from the player (as the run declared them), the tail's
    // as they were.
    let channels = doc
        .get("channels")
        .and_then(|c| c.as_table())
        .cloned()
        .unwrap_or_default();
    let mut new_channels = toml::Table::new();
    for (name, section) in &channels {
        let mut section = section
            .as_table()
            .cloned()
            .ok_or_else(|| input(format!("{shown}: channels.{name} is not a table")))?;
        let from = section.get("from").and_then(|f| f.as_str()).unwrap_or("");
        match name.as_str() {
            "hull_mesh" | "ice_load_panels" | "ice_load" => {
                section.insert("from".into(), toml::Value::String(player.into()));
                if let Some(to) = section.get("to").and_then(|t| t.as_array()).cloned() {
                    let to: Vec<toml::Value> = to
                        .into_iter()
                        .filter(|t| t.as_str() == Some(fem.as_str()))
                        .collect();
                    section.insert("to".into(), toml::Value::Array(to));
                }
                // Played channels are recorded exactly, so the replay is replayable in turn.
                section.remove("record");
                section.remove("decimate");
                new_channels.insert(name.clone(), toml::Value::Table(section));
            }
            _ if from == fem || from == fatigue => {
                new_channels.insert(name.clone(), toml::Value::Table(section));
            }
            _ => {}
        }
    }
    if !new_channels.contains_key("hull_mesh") || !new_channels.contains_key("ice_load_panels") {
        return Err(input(format!(
            "{shown}: the base scene has no hull_mesh or ice_load_panels channel into the FEM"
        )));
    }
    out.insert("channels".into(), toml::Value::Table(new_channels));
    let body = toml::to_string(&out)
        .map_err(|e| CliError::Failed(format!("cannot write a replay launch file: {e}")))?;
    let launch_path = dir.join(format!("sc{n:02}.toml"));
    let launch_text = format!(
        "# Sub-condition {n} of Table 1 re-assessed from the recorded ice of {}: the FEM and fatigue\n# nodes of {} as they are now, fed by a player. Written by `brash study --replay-from fem`.\n\n{body}",
        run.recording.display(),
        study.base.display()
    );
    let plan = brash_launch::resolve_text(&launch_path, &launch_text)?;
    crate::check::check_plan(&plan, &format!("{shown} (replay from fem)"))?;
    Ok(ResolvedRun {
        condition: run.condition,
        name: format!("{}-fem", run.name),
        launch_path,
        launch_text,
        plan,
        recording,
    })
}
