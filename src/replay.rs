//! `brash replay`: feed a recording into one unchanged node and, with `--check`, compare its
//! outputs with the recorded ones bit for bit.

use std::path::PathBuf;
use std::process::ExitCode;

use brash_launch::{
    ChannelPlan, NodeLaunch, NodePlan, Plan, RECORDER_NODE, RecordMode, RecordPlan,
};
use brash_recording::Recording;

use crate::error::CliError;
use crate::launcher;

mod compare;
pub mod params;

/// What to replay.
pub struct ReplayRequest {
    /// The recording.
    pub recording: PathBuf,
    /// The node to feed.
    pub into: String,
    /// Window start, s.
    pub from: Option<f64>,
    /// Window end, s.
    pub to: Option<f64>,
    /// Pace.
    pub speed: f64,
    /// Compare outputs.
    pub check: bool,
    /// Where to record the replayed outputs.
    pub output: Option<PathBuf>,
    /// Replace an existing `output`.
    pub force: bool,
    /// `KEY=VALUE` settings of the replayed node's parameters.
    pub set: Vec<String>,
    /// A TOML file of the replayed node's parameters (applied before `set`).
    pub params_file: Option<PathBuf>,
    /// Print the result as JSON.
    pub json: bool,
}

/// Name of the player node that feeds the replayed node.
const FEED_NODE: &str = "replay_feed";

/// Runs a replay.
pub fn replay(req: &ReplayRequest) -> Result<ExitCode, CliError> {
    let rec_path = std::path::absolute(&req.recording).unwrap_or_else(|_| req.recording.clone());
    let recording = Recording::open(&rec_path)?;
    let mut recorded = recording.plan()?;
    let file = rec_path.display();
    // A recording made before the scene travelled with the plan: resolve it from the recorded
    // DEM node, which the replay does not start.
    if recorded.scene.is_none() {
        recorded.scene = crate::scene::resolve(&recorded).ok().flatten();
    }
    if recorded.node(&req.into).is_none() {
        add_builtin_node(&mut recorded, &req.into, &recording);
    }
    let node = recorded
        .node(&req.into)
        .filter(|n| n.name != RECORDER_NODE)
        .ok_or_else(|| {
            let names: Vec<_> = recorded
                .nodes
                .iter()
                .filter(|n| n.name != RECORDER_NODE)
                .map(|n| n.name.as_str())
                .collect();
            CliError::Input(format!(
                "{file}: --into {}: no such node in the recorded run (nodes: {}), nor a built-in node kind whose inputs the recording holds",
                req.into,
                names.join(", ")
            ))
        })?
        .clone();
    let mut node = without_unrecorded_answers(node, &recording);
    params::apply(&mut node.params, req.params_file.as_deref(), &req.set)?;
    let node = &node;
    for (flag, v) in [("--from", req.from), ("--to", req.to)] {
        if v.is_some_and(|v| !v.is_finite() || v < 0.0) {
            return Err(CliError::Input(format!(
                "{flag} = {} is out of range (a simulated time >= 0 s)",
                v.unwrap()
            )));
        }
    }
    if !(req.speed.is_finite() && req.speed >= 0.0) {
        return Err(CliError::Input(format!(
            "--speed = {} is out of range (0 = as fast as possible, or > 0)",
            req.speed
        )));
    }
    // A node without inputs (a source such as the DEM running dry) is re-run with its
    // recorded parameters and seed: the check is then one of determinism.
    for input in &node.inputs {
        match recording.channel(input) {
            Some(c) if c.is_complete() => {}
            Some(_) => {
                return Err(CliError::Input(format!(
                    "{file}: input '{input}' of '{}' was not recorded exactly and completely (it needs record = \"exact\", decimate = 1)",
                    node.name
                )));
            }
            None => {
                return Err(CliError::Input(format!(
                    "{file}: input '{input}' of '{}' is not in the recording",
                    node.name
                )));
            }
        }
    }

    if let Some(p) = &req.output
        && p.exists()
        && !req.force
    {
        return Err(CliError::Input(format!(
            "--output {} exists: give another file, or --force to replace it (the replay's recording replaces it only once complete)",
            p.display()
        )));
    }
    let (capture, temporary) = match &req.output {
        Some(p) => (std::path::absolute(p).unwrap_or_else(|_| p.clone()), false),
        None => (
            std::env::temp_dir().join(format!(
                "brash-replay-{}-{}.mcap",
                std::process::id(),
                node.name
            )),
            true,
        ),
    };
    // A temporary capture is removed however the replay ends.
    struct RemoveOnDrop(Option<PathBuf>);
    impl Drop for RemoveOnDrop {
        fn drop(&mut self) {
            // The capture, its incomplete form and the node's report beside it (STEM.*).
            let Some(p) = &self.0 else { return };
            let (Some(dir), Some(stem)) = (p.parent(), p.file_stem()) else {
                return;
            };
            let prefix = format!("{}.", stem.to_string_lossy());
            for e in std::fs::read_dir(dir).into_iter().flatten().flatten() {
                if e.file_name().to_string_lossy().starts_with(&prefix) {
                    let _ = std::fs::remove_file(e.path());
                }
            }
        }
    }
    let _temporary_capture = RemoveOnDrop(temporary.then(|| capture.clone()));
    let plan = replay_plan(
        &recorded,
        node,
        &rec_path,
        req,
        req.check || !temporary,
        &capture,
    );
    if !req.set.is_empty() || req.params_file.is_some() {
        crate::check::check_plan(&plan, &format!("{file}: replay into '{}'", node.name))?;
    }
    let outcome = launcher::run_plan(
        &plan,
        &launcher::Options {
            verbose: false,
            progress: true,
        },
    )?;
    eprintln!(
        "brash: replayed into '{}': {:.3} s simulated in {:.2} s wall{}",
        node.name,
        outcome.sim_time_s,
        outcome.wall_s,
        if temporary {
            String::new()
        } else {
            format!("; outputs recorded in {}", capture.display())
        }
    );

    let check = if req.check {
        let fresh = Recording::open(&capture).map_err(|e| CliError::Failed(e.to_string()))?;
        let window = req.from.is_some() || req.to.is_some();
        Some((
            compare::compare(&recording, &fresh, &node.outputs, window)?,
            window,
        ))
    } else {
        None
    };
    let code = match &check {
        Some((compare::Report::Diverged(_), _)) => ExitCode::from(1),
        _ => ExitCode::SUCCESS,
    };
    if req.json {
        let check = check.map(|(report, _)| match report {
            compare::Report::Identical { channels: 0, .. } => {
                serde_json::json!({ "result": "nothing to compare", "channels": 0, "messages": 0, "divergence": null })
            }
            compare::Report::Identical { channels, messages } => {
                serde_json::json!({ "result": "identical", "channels": channels, "messages": messages, "divergence": null })
            }
            compare::Report::Diverged(d) => {
                serde_json::json!({ "result": "diverged", "channels": null, "messages": null, "divergence": d })
            }
        });
        println!(
            "{:#}",
            serde_json::json!({
                "node": node.name,
                "sim_time_s": outcome.sim_time_s,
                "wall_s": outcome.wall_s,
                "output": (!temporary).then(|| capture.display().to_string()),
                "check": check,
            })
        );
        return Ok(code);
    }
    match check {
        Some((compare::Report::Identical { channels: 0, .. }, _)) => {
            println!(
                "replay check: nothing to compare: the recording holds none of the outputs of '{}'",
                node.name
            );
        }
        Some((compare::Report::Identical { channels, messages }, _)) => {
            println!(
                "replay check: identical: {messages} messages on {channels} channels compared bit for bit"
            );
        }
        Some((compare::Report::Diverged(d), window)) => {
            println!("replay check: DIVERGED: {d}");
            if window {
                println!(
                    "  (with --from/--to the node starts fresh inside the window: a node with state diverges there by design)"
                );
            }
        }
        None => {}
    }
    Ok(code)
}

/// `node` without the inputs that the recording holds only as a view (or not at all) and whose
/// only use is an output answering them message for message (the kind's `answers`, e.g. the
/// coupler's `particle_states` → `hydro_forces`): the replay then runs without both and checks
/// the node's other outputs. Any other input missing is refused later, naming it.
fn without_unrecorded_answers(node: NodePlan, recording: &Recording) -> NodePlan {
    let NodeLaunch::Builtin(kind) = &node.launch else {
        return node;
    };
    let Some(brash_launch::KindSpec {
        ports: brash_launch::KindPorts::Fixed { answers, .. },
        ..
    }) = brash_launch::builtin_kind(kind)
    else {
        return node;
    };
    let mut node = node;
    for (input, output) in answers.iter() {
        let exact = recording.channel(input).is_some_and(|c| c.is_complete());
        if node.inputs.iter().any(|i| i == input) && !exact {
            eprintln!(
                "brash: '{input}' is recorded only as a view: '{}' is replayed without it, and without its answer '{output}'",
                node.name
            );
            node.inputs.retain(|i| i != input);
            node.outputs.retain(|o| o != output);
        }
    }
    node
}

/// Adds a built-in node kind with fixed ports (e.g. `fatigue`) and default parameters to a
/// recorded plan, when every input it takes is a channel of the recording: how an imported
/// measurement is replayed into a stage that was never part of the recorded run.
fn add_builtin_node(plan: &mut Plan, kind: &str, recording: &Recording) {
    let Some(spec) = brash_launch::builtin_kind(kind) else {
        return;
    };
    let brash_launch::KindPorts::Fixed {
        inputs, outputs, ..
    } = spec.ports
    else {
        return;
    };
    if inputs.is_empty()
        || !inputs
            .iter()
            .all(|(ch, _)| recording.channel(ch).is_some() && plan.channel(ch).is_some())
    {
        return;
    }
    for (ch, ty) in outputs {
        if plan.channel(ch).is_none() {
            let like = plan.channels[0].clone();
            plan.channels.push(ChannelPlan {
                name: ch.to_string(),
                message: *ty,
                producer: kind.to_string(),
                consumers: vec![],
                ..like
            });
        }
    }
    plan.nodes.push(NodePlan {
        name: kind.to_string(),
        launch: NodeLaunch::Builtin(kind.to_string()),
        inputs: inputs.iter().map(|(c, _)| c.to_string()).collect(),
        outputs: outputs.iter().map(|(c, _)| c.to_string()).collect(),
        params: serde_json::json!({}),
    });
}

/// The plan of a replay: a player feeding `node`'s recorded inputs, the node itself, and (when
/// capturing) the recorder taking its outputs. The recorded run id is kept, so that the node
/// produces the same headers as in the recorded run.
fn replay_plan(
    recorded: &Plan,
    node: &NodePlan,
    recording: &std::path::Path,
    req: &ReplayRequest,
    capture_outputs: bool,
    capture: &std::path::Path,
) -> Plan {
    let exact = RecordPlan {
        mode: RecordMode::Exact,
        decimate: 1,
        view_max_objects: 1,
        view_decimate: 1,
    };
    let off = RecordPlan {
        mode: RecordMode::Off,
        ..exact
    };
    let mut channels: Vec<ChannelPlan> = Vec::new();
    for c in &recorded.channels {
        if node.inputs.contains(&c.name) {
            channels.push(ChannelPlan {
                producer: FEED_NODE.into(),
                consumers: vec![node.name.clone()],
                record: off,
                ..c.clone()
            });
        } else if node.outputs.contains(&c.name) {
            let consumers = if capture_outputs {
                vec![RECORDER_NODE.to_string()]
            } else {
                vec![]
            };
            let record = if capture_outputs { exact } else { off };
            channels.push(ChannelPlan {
                consumers,
                record,
                ..c.clone()
            });
        }
    }
    let mut params = serde_json::json!({ "recording": recording, "speed": req.speed });
    if let Some(f) = req.from {
        params["from_s"] = f.into();
    }
    if let Some(t) = req.to {
        params["to_s"] = t.into();
    }
    let mut nodes = Vec::new();
    if !node.inputs.is_empty() {
        nodes.push(NodePlan {
            name: FEED_NODE.into(),
            launch: NodeLaunch::Builtin("player".into()),
            inputs: vec![],
            outputs: node.inputs.clone(),
            params,
        });
    }
    nodes.push(node.clone());
    if capture_outputs && !node.outputs.is_empty() {
        nodes.push(NodePlan {
            name: RECORDER_NODE.into(),
            launch: NodeLaunch::Builtin(RECORDER_NODE.into()),
            inputs: node.outputs.clone(),
            outputs: vec![],
            params: serde_json::json!({}),
        });
    }
    Plan {
        name: format!("replay-{}", node.name),
        output: if capture_outputs && !node.outputs.is_empty() {
            Some(capture.to_path_buf())
        } else {
            None
        },
        nodes,
        channels,
        ..recorded.clone()
    }
}
