//! Validation and resolution of a launch file into a [`Plan`].

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use brash_schemas::{DefaultRecord, MessageType, catalogue_entry};

use crate::LaunchError;
use crate::file::{ChannelSection, LaunchFile, NodeSection};
use crate::kinds::{BUILTIN_KINDS, KindPorts, builtin_kind};
use crate::plan::*;

/// The largest launch file brash reads, bytes. A scene is a few kB; its text travels to every
/// node and into the recording, so a file of megabytes is a mistake (the wrong file, or data
/// pasted in) — refused before it is read.
pub const MAX_LAUNCH_FILE_BYTES: u64 = 1 << 20;

/// Reads, validates and resolves a launch file. Nothing is started.
pub fn load(path: &Path) -> Result<Plan, LaunchError> {
    resolve_text(path, &read_text(path)?)
}

/// Reads a launch file's text, refusing one over [`MAX_LAUNCH_FILE_BYTES`] before reading it.
pub fn read_text(path: &Path) -> Result<String, LaunchError> {
    if let Ok(meta) = std::fs::metadata(path)
        && meta.len() > MAX_LAUNCH_FILE_BYTES
    {
        return Err(too_large(path, meta.len()));
    }
    std::fs::read_to_string(path)
        .map_err(|e| LaunchError::new(path, format!("cannot read launch file: {e}")))
}

/// A TOML parse error as `line N: message`, the line counted in `text`.
pub(crate) fn toml_error_at(text: &str, e: &toml::de::Error) -> String {
    let at = e
        .span()
        .map(|s| {
            let line = 1 + text[..s.start.min(text.len())].matches('\n').count();
            format!("line {line}: ")
        })
        .unwrap_or_default();
    format!("{at}{}", e.message().trim())
}

/// Whether `name` is allowed as a run's or a study's name: not empty, letters, digits, `-` and
/// `_` only (it names files).
pub(crate) fn is_plain_name(name: &str) -> bool {
    !name.is_empty()
        && name
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || c == '-' || c == '_')
}

/// Validates and resolves launch file text; `path` names the file in errors and anchors relative
/// paths.
pub fn resolve_text(path: &Path, text: &str) -> Result<Plan, LaunchError> {
    if text.len() as u64 > MAX_LAUNCH_FILE_BYTES {
        return Err(too_large(path, text.len() as u64));
    }
    let file: LaunchFile =
        toml::from_str(text).map_err(|e| LaunchError::new(path, toml_error_at(text, &e)))?;
    let base = path.parent().map(Path::to_path_buf).unwrap_or_default();
    let base = if base.as_os_str().is_empty() {
        PathBuf::from(".")
    } else {
        base
    };
    let base = match &file.run.base_dir {
        Some(dir) => {
            let dir = absolute(&base.join(dir));
            if !dir.is_dir() {
                return Err(LaunchError::new(
                    path,
                    format!(
                        "run.base_dir = {:?}: {} is not a directory",
                        dir.display(),
                        dir.display()
                    ),
                ));
            }
            dir
        }
        None => base,
    };
    Resolver { path, base: &base }.resolve(file, text)
}

fn too_large(path: &Path, bytes: u64) -> LaunchError {
    LaunchError::new(
        path,
        format!(
            "the launch file is {:.1} MiB; launch files are limited to {} MiB (a scene is a few kB: is this the right file?)",
            bytes as f64 / (1 << 20) as f64,
            MAX_LAUNCH_FILE_BYTES >> 20
        ),
    )
}

struct Resolver<'a> {
    path: &'a Path,
    base: &'a Path,
}

impl Resolver<'_> {
    fn err(&self, message: impl Into<String>) -> LaunchError {
        LaunchError::new(self.path, message)
    }

    fn range(
        &self,
        key: &str,
        value: Option<i64>,
        default: i64,
        lo: i64,
        hi: i64,
    ) -> Result<u32, LaunchError> {
        let v = value.unwrap_or(default);
        if v < lo || v > hi {
            return Err(self.err(format!(
                "{key} = {v} is out of range (allowed {lo} ..= {hi})"
            )));
        }
        Ok(v as u32)
    }

    fn resolve(&self, file: LaunchFile, text: &str) -> Result<Plan, LaunchError> {
        let run = &file.run;
        if !is_plain_name(&run.name) {
            return Err(self.err(format!(
                "run.name = {:?} is not allowed (use letters, digits, '-' and '_')",
                run.name
            )));
        }
        if !(run.duration_s.is_finite() && run.duration_s > 0.0 && run.duration_s <= 1e7) {
            return Err(self.err(format!(
                "run.duration_s = {} is out of range (allowed > 0 and <= 1e7 s)",
                run.duration_s
            )));
        }
        if file.nodes.is_empty() {
            return Err(self.err("no [nodes.*] section: a run needs at least one node"));
        }

        // Ports each node declares, by channel name.
        let mut declared: BTreeMap<&str, NodePorts> = BTreeMap::new();
        let mut nodes = Vec::new();
        for (name, section) in &file.nodes {
            if name == RECORDER_NODE {
                return Err(self.err(format!(
                    "nodes.{name}: the name '{RECORDER_NODE}' is reserved for the recorder, which brash adds itself"
                )));
            }
            check_identifier(name).map_err(|m| self.err(format!("nodes.{name}: {m}")))?;
            let (launch, ports) = self.node_ports(name, section)?;
            declared.insert(name, ports);
            nodes.push(NodePlan {
                name: name.clone(),
                launch,
                inputs: Vec::new(),
                outputs: Vec::new(),
                params: serde_json::to_value(&section.params).expect("TOML table converts to JSON"),
            });
        }

        let mut channels = Vec::new();
        for (name, section) in &file.channels {
            channels.push(self.channel(name, section, &declared)?);
        }

        // Every declared port must be wired.
        for (node, ports) in &declared {
            for (port, _) in ports.inputs.iter().chain(ports.outputs.iter()) {
                if !ports.optional.contains(port)
                    && !channels.iter().any(|c: &ChannelPlan| &c.name == port)
                {
                    return Err(self.err(format!(
                        "nodes.{node}: port '{port}' has no [channels.{port}] section (add one, or remove the port)"
                    )));
                }
            }
        }

        let any_recorded = channels.iter().any(|c| c.record.mode != RecordMode::Off);
        if any_recorded {
            for c in channels
                .iter_mut()
                .filter(|c| c.record.mode != RecordMode::Off)
            {
                c.consumers.push(RECORDER_NODE.to_string());
            }
            nodes.push(NodePlan {
                name: RECORDER_NODE.to_string(),
                launch: NodeLaunch::Builtin(RECORDER_NODE.to_string()),
                inputs: Vec::new(),
                outputs: Vec::new(),
                params: serde_json::Value::Object(Default::default()),
            });
        }
        for node in &mut nodes {
            node.inputs = channels
                .iter()
                .filter(|c| c.consumers.contains(&node.name))
                .map(|c| c.name.clone())
                .collect();
            node.outputs = channels
                .iter()
                .filter(|c| c.producer == node.name)
                .map(|c| c.name.clone())
                .collect();
        }

        let output = if any_recorded {
            Some(match &run.output {
                Some(p) => absolute(&self.base.join(p)),
                None => {
                    absolute(&PathBuf::from("recordings/out").join(format!("{}.mcap", run.name)))
                }
            })
        } else {
            None
        };
        if let Some(out) = &output
            && out.extension().and_then(|e| e.to_str()) != Some("mcap")
        {
            return Err(self.err(format!(
                "run.output = {:?} must end in .mcap",
                out.display()
            )));
        }

        let mut plan = Plan {
            launch_path: absolute(self.path),
            launch_text: text.to_string(),
            name: run.name.clone(),
            seed: run.seed,
            duration_s: run.duration_s,
            output,
            run_id: 0,
            nodes,
            channels,
            scene: None,
            base_dir: absolute(self.base),
        };
        plan.run_id = run_id_of(&plan);
        Ok(plan)
    }

    fn node_ports(
        &self,
        name: &str,
        s: &NodeSection,
    ) -> Result<(NodeLaunch, NodePorts), LaunchError> {
        let parse_ports = |what: &str,
                           map: &BTreeMap<String, String>|
         -> Result<Vec<(String, MessageType)>, LaunchError> {
            map.iter()
                .map(|(ch, ty)| {
                    MessageType::from_name(ty)
                        .map(|t| (ch.clone(), t))
                        .map_err(|e| self.err(format!("nodes.{name}.{what}.{ch}: {e}")))
                })
                .collect()
        };
        match (&s.kind, &s.program) {
            (Some(_), Some(_)) => Err(self.err(format!(
                "nodes.{name}: give either 'kind' (a built-in node) or 'program' (an executable), not both"
            ))),
            (None, None) => Err(self.err(format!(
                "nodes.{name}: missing 'kind' (one of: {}) or 'program'",
                kind_names()
            ))),
            (Some(kind), None) => {
                let spec = builtin_kind(kind).ok_or_else(|| {
                    self.err(format!("nodes.{name}.kind = {kind:?} is not a node kind (allowed: {})", kind_names()))
                })?;
                if !s.inputs.is_empty() || !s.outputs.is_empty() {
                    return Err(self.err(format!(
                        "nodes.{name}: 'inputs'/'outputs' are only for programs; kind '{kind}' declares its own ports"
                    )));
                }
                let ports = match spec.ports {
                    KindPorts::Fixed {
                        inputs,
                        outputs,
                        optional,
                        ..
                    } => NodePorts {
                        inputs: inputs.iter().map(|(c, t)| (c.to_string(), *t)).collect(),
                        outputs: outputs.iter().map(|(c, t)| (c.to_string(), *t)).collect(),
                        outputs_from_channels: false,
                        optional: optional.iter().map(|c| c.to_string()).collect(),
                    },
                    KindPorts::OutputsFromChannels => NodePorts { outputs_from_channels: true, ..Default::default() },
                };
                Ok((NodeLaunch::Builtin(kind.clone()), ports))
            }
            (None, Some(program)) => {
                let path = self.base.join(program);
                if !path.is_file() {
                    return Err(self.err(format!(
                        "nodes.{name}.program = {program:?}: no such file ({})",
                        path.display()
                    )));
                }
                let ports = NodePorts {
                    inputs: parse_ports("inputs", &s.inputs)?,
                    outputs: parse_ports("outputs", &s.outputs)?,
                    outputs_from_channels: false,
                    optional: Vec::new(),
                };
                Ok((NodeLaunch::Program(absolute(&path)), ports))
            }
        }
    }

    fn channel(
        &self,
        name: &str,
        s: &ChannelSection,
        declared: &BTreeMap<&str, NodePorts>,
    ) -> Result<ChannelPlan, LaunchError> {
        let key = format!("channels.{name}");
        check_identifier(name).map_err(|m| self.err(format!("{key}: {m}")))?;
        let catalogue = catalogue_entry(name);
        let message = match (&s.message_type, catalogue) {
            (Some(t), cat) => {
                let t =
                    MessageType::from_name(t).map_err(|e| self.err(format!("{key}.type: {e}")))?;
                if let Some(cat) = cat
                    && cat.message != t
                {
                    return Err(self.err(format!(
                            "{key}.type = {:?}: catalogue channel '{name}' carries {} (remove 'type' or rename the channel)",
                            t.name(),
                            cat.message
                        )));
                }
                t
            }
            (None, Some(cat)) => cat.message,
            (None, None) => {
                return Err(self.err(format!(
                    "{key}: '{name}' is not a catalogue channel, so it needs a 'type' (one of: {})",
                    MessageType::ALL
                        .iter()
                        .map(|t| t.name())
                        .collect::<Vec<_>>()
                        .join(", ")
                )));
            }
        };
        if matches!(message, MessageType::RunControl | MessageType::NodeStatus) {
            return Err(self.err(format!(
                "{key}: {message} channels belong to the launcher and cannot be declared"
            )));
        }

        let producer = declared.get(s.from.as_str()).ok_or_else(|| {
            self.err(format!(
                "{key}.from = {:?}: no such node (nodes: {})",
                s.from,
                keys(declared)
            ))
        })?;
        match producer.output_type(name) {
            Some(t) if t == message => {}
            Some(t) => {
                return Err(self.err(format!(
                    "{key}: producer '{}' sends {t} but the channel carries {message}",
                    s.from
                )));
            }
            None if producer.outputs_from_channels => {}
            None => {
                return Err(self.err(format!(
                    "{key}.from = {:?}: that node has no output '{name}'",
                    s.from
                )));
            }
        }
        let mut consumers = Vec::new();
        for to in &s.to {
            let consumer = declared.get(to.as_str()).ok_or_else(|| {
                self.err(format!(
                    "{key}.to: {to:?} is no such node (nodes: {})",
                    keys(declared)
                ))
            })?;
            match consumer.input_type(name) {
                Some(t) if t == message => {}
                Some(t) => {
                    return Err(self.err(format!(
                        "{key}: consumer '{to}' expects {t} but producer '{}' sends {message}",
                        s.from
                    )));
                }
                None => {
                    return Err(self.err(format!("{key}.to: node '{to}' has no input '{name}'")));
                }
            }
            if consumers.contains(to) {
                return Err(self.err(format!("{key}.to: '{to}' is listed twice")));
            }
            consumers.push(to.clone());
        }

        let overflow =
            match s.overflow.as_deref().unwrap_or("block") {
                "block" => Overflow::Block,
                "discard" => Overflow::Discard,
                other => return Err(self.err(format!(
                    "{key}.overflow = {other:?} is not allowed (allowed: \"block\", \"discard\")"
                ))),
            };
        let default_record = catalogue.map(|c| c.record).unwrap_or(DefaultRecord::Exact);
        let has_view = matches!(
            message,
            MessageType::ParticleState
                | MessageType::HullPose
                | MessageType::HullTriangle
                | MessageType::PanelIceLoad
                | MessageType::HotSpotStress
        );
        let mode = match s.record.as_deref() {
            None => match default_record {
                DefaultRecord::Exact => RecordMode::Exact,
                DefaultRecord::View => RecordMode::View,
                DefaultRecord::ExactAndView => RecordMode::ExactAndView,
                DefaultRecord::Off => RecordMode::Off,
            },
            Some("exact") => RecordMode::Exact,
            Some("view") => RecordMode::View,
            Some("exact+view") => RecordMode::ExactAndView,
            Some("off") => RecordMode::Off,
            Some(other) => {
                return Err(self.err(format!("{key}.record = {other:?} is not allowed (allowed: \"exact\", \"view\", \"exact+view\", \"off\")")));
            }
        };
        if matches!(mode, RecordMode::View | RecordMode::ExactAndView) && !has_view {
            return Err(self.err(format!(
                "{key}.record = \"{}\": there is no 3D view of {message} (views exist for ParticleState, HullPose, HullTriangle, PanelIceLoad, HotSpotStress)",
                s.record.as_deref().unwrap_or("view")
            )));
        }
        if s.view_decimate.is_some() && mode != RecordMode::ExactAndView {
            return Err(self.err(format!(
                "{key}.view_decimate applies to record = \"exact+view\" only (with \"view\", decimate is the view's)"
            )));
        }
        let default_decimate = if mode == RecordMode::View && message == MessageType::ParticleState
        {
            10
        } else {
            1
        };
        // Views of per-load-step channels: one in 20 (every 10 ms at a 0.5 ms load interval).
        let default_view_decimate = match message {
            MessageType::PanelIceLoad | MessageType::HotSpotStress => 20,
            MessageType::ParticleState => 10,
            _ => 1,
        };
        let record = RecordPlan {
            mode,
            decimate: self.range(
                &format!("{key}.decimate"),
                s.decimate,
                default_decimate,
                1,
                1_000_000,
            )?,
            view_max_objects: self.range(
                &format!("{key}.view_max_objects"),
                s.view_max_objects,
                5000,
                1,
                1_000_000,
            )?,
            view_decimate: self.range(
                &format!("{key}.view_decimate"),
                s.view_decimate,
                default_view_decimate,
                1,
                1_000_000,
            )?,
        };
        Ok(ChannelPlan {
            name: name.to_string(),
            message,
            producer: s.from.clone(),
            consumers,
            buffer: self.range(&format!("{key}.buffer"), s.buffer, 16, 1, 4096)?,
            history: self.range(&format!("{key}.history"), s.history, 0, 0, 1024)?,
            overflow,
            record,
            max_items: self.range(&format!("{key}.max_items"), s.max_items, 1, 1, 100_000_000)?,
        })
    }
}

#[derive(Default)]
struct NodePorts {
    inputs: Vec<(String, MessageType)>,
    outputs: Vec<(String, MessageType)>,
    outputs_from_channels: bool,
    /// Ports that need no channel.
    optional: Vec<String>,
}

impl NodePorts {
    fn input_type(&self, channel: &str) -> Option<MessageType> {
        self.inputs
            .iter()
            .find(|(c, _)| c == channel)
            .map(|(_, t)| *t)
    }
    fn output_type(&self, channel: &str) -> Option<MessageType> {
        self.outputs
            .iter()
            .find(|(c, _)| c == channel)
            .map(|(_, t)| *t)
    }
}

fn kind_names() -> String {
    BUILTIN_KINDS
        .iter()
        .map(|k| k.name)
        .collect::<Vec<_>>()
        .join(", ")
}

fn keys(map: &BTreeMap<&str, NodePorts>) -> String {
    map.keys().copied().collect::<Vec<_>>().join(", ")
}

fn check_identifier(name: &str) -> Result<(), String> {
    let ok = !name.is_empty()
        && name.len() <= 64
        && name
            .chars()
            .all(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || c == '_')
        && name.chars().next().is_some_and(|c| c.is_ascii_lowercase());
    if ok {
        Ok(())
    } else {
        Err(format!(
            "name {name:?} is not allowed (lower-case letters, digits and '_', starting with a letter, at most 64)"
        ))
    }
}

fn absolute(p: &Path) -> PathBuf {
    let p = if p.is_absolute() {
        p.to_path_buf()
    } else {
        std::env::current_dir().unwrap_or_default().join(p)
    };
    // Normalise `.` and `..` without touching the file system (the output need not exist yet).
    let mut out = PathBuf::new();
    for c in p.components() {
        match c {
            std::path::Component::CurDir => {}
            std::path::Component::ParentDir => {
                out.pop();
            }
            other => out.push(other),
        }
    }
    out
}

/// The run id: FNV-1a over the scene name, seed, duration and launch text (not the file's
/// location, so a moved launch file keeps its id).
fn run_id_of(plan: &Plan) -> u64 {
    let bytes = serde_json::to_vec(&(&plan.name, plan.seed, plan.duration_s, &plan.launch_text))
        .expect("serializes");
    fnv1a_64(&bytes)
}

/// FNV-1a, 64 bit: the hash behind run ids (stable across platforms and versions).
pub fn fnv1a_64(bytes: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in bytes {
        h ^= b as u64;
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

#[cfg(test)]
mod tests {
    use super::*;

    const GOOD: &str = r#"
[run]
name = "t"
seed = 3
duration_s = 1.0

[nodes.feed]
kind = "player"
params = { recording = "x.mcap" }

[channels.ice_load]
from = "feed"
"#;

    fn resolve(text: &str) -> Result<Plan, LaunchError> {
        resolve_text(Path::new("launch/test.toml"), text)
    }

    #[test]
    fn a_good_file_resolves_with_the_recorder_added() {
        let plan = resolve(GOOD).unwrap();
        assert_eq!(plan.nodes.len(), 2);
        assert_eq!(plan.nodes[1].name, RECORDER_NODE);
        let ch = plan.channel("ice_load").unwrap();
        assert_eq!(ch.message, MessageType::IceLoad);
        assert_eq!(ch.consumers, vec![RECORDER_NODE.to_string()]);
        assert!(ch.record.is_complete());
        assert_eq!(plan.nodes[0].outputs, vec!["ice_load".to_string()]);
    }

    #[test]
    fn run_id_is_stable_and_follows_the_seed() {
        let a = resolve(GOOD).unwrap().run_id;
        assert_eq!(a, resolve(GOOD).unwrap().run_id);
        assert_ne!(
            a,
            resolve(&GOOD.replace("seed = 3", "seed = 4"))
                .unwrap()
                .run_id
        );
    }

    #[test]
    fn relative_paths_follow_base_dir_where_given() {
        let here = std::env::current_dir().unwrap();
        // Without base_dir: the launch file's directory.
        let plan =
            resolve(&GOOD.replace("duration_s = 1.0", "duration_s = 1.0\noutput = \"o.mcap\""))
                .unwrap();
        assert_eq!(plan.base_dir(), here.join("launch").as_path());
        assert_eq!(plan.output.unwrap(), here.join("launch/o.mcap"));
        // With it (relative to the file): outputs and node files anchor there.
        let dir = std::env::temp_dir();
        let text = GOOD.replace(
            "duration_s = 1.0",
            &format!(
                "duration_s = 1.0\noutput = \"o.mcap\"\nbase_dir = \"{}\"",
                dir.display()
            ),
        );
        let plan = resolve(&text).unwrap();
        assert_eq!(plan.base_dir(), dir.as_path());
        assert_eq!(plan.output.unwrap(), dir.join("o.mcap"));
        // A plan recorded before base_dir existed reads the launch file's directory.
        let mut old = resolve(GOOD).unwrap();
        old.base_dir = PathBuf::new();
        assert_eq!(old.base_dir(), here.join("launch").as_path());
        // A base_dir that is not a directory is refused, naming the key.
        let e = error_of(&GOOD.replace(
            "duration_s = 1.0",
            "duration_s = 1.0\nbase_dir = \"/no/such/dir\"",
        ));
        assert!(
            e.contains("run.base_dir") && e.contains("is not a directory"),
            "{e}"
        );
    }

    #[test]
    fn the_nodes_downstream_of_the_loop_are_those_the_loop_does_not_wait_for() {
        let here = std::env::current_dir().unwrap();
        let launch = |name: &str| load(&here.join("../../launch").join(name)).unwrap();
        // The paper's chain: the DEM and the coupler answer each other; the fluid feeds the
        // coupler; the FEM, the fatigue node and the recorder only consume.
        let plan = launch("channel-6kn-90.toml");
        let mut downstream = plan.downstream_of_loops();
        downstream.sort();
        assert_eq!(downstream, ["fatigue", "fem", RECORDER_NODE]);
        // A pipeline without a loop: every stage sets its pace, none goes to the background.
        let plan = resolve(GOOD).unwrap();
        assert!(plan.downstream_of_loops().is_empty());
        // A node that feeds the loop stays in the foreground however far upstream it is.
        let mut plan = launch("channel-6kn-90.toml");
        plan.channels.push(ChannelPlan {
            name: "fem_back_into_the_loop".into(),
            consumers: vec!["coupler".into()],
            producer: "fem".into(),
            ..plan.channels[0].clone()
        });
        // (the FEM is then in a loop itself: it feeds the coupler, which answers the DEM,
        // which feeds the FEM)
        let mut downstream = plan.downstream_of_loops();
        downstream.sort();
        assert_eq!(downstream, ["fatigue", RECORDER_NODE]);
    }

    fn error_of(text: &str) -> String {
        resolve(text).unwrap_err().to_string()
    }

    #[test]
    fn unknown_key_is_named_with_its_line() {
        let e = error_of(&GOOD.replace("from = \"feed\"", "from = \"feed\"\nbufer = 3"));
        assert!(
            e.starts_with("launch/test.toml: line 13: unknown field `bufer`"),
            "{e}"
        );
    }

    #[test]
    fn out_of_range_value_names_key_and_range() {
        let e = error_of(&GOOD.replace("from = \"feed\"", "from = \"feed\"\nbuffer = 0"));
        assert_eq!(
            e,
            "launch/test.toml: channels.ice_load.buffer = 0 is out of range (allowed 1 ..= 4096)"
        );
        let e = error_of(&GOOD.replace("duration_s = 1.0", "duration_s = -1.0"));
        assert!(e.contains("run.duration_s = -1 is out of range"), "{e}");
    }

    #[test]
    fn missing_node_and_wrong_kind_are_named() {
        let e = error_of(&GOOD.replace("from = \"feed\"", "from = \"dem\""));
        assert!(
            e.contains("channels.ice_load.from = \"dem\": no such node (nodes: feed)"),
            "{e}"
        );
        let e = error_of(&GOOD.replace("kind = \"player\"", "kind = \"plyer\""));
        assert!(
            e.contains("nodes.feed.kind = \"plyer\" is not a node kind (allowed: player, fatigue, dem, coupler, fluid, fem)"),
            "{e}"
        );
    }

    #[test]
    fn type_mismatch_between_catalogue_and_declared_type_is_refused() {
        let e = error_of(&GOOD.replace(
            "from = \"feed\"",
            "from = \"feed\"\ntype = \"HotSpotStress\"",
        ));
        assert!(
            e.contains("catalogue channel 'ice_load' carries IceLoad"),
            "{e}"
        );
    }

    #[test]
    fn malformed_toml_is_one_line() {
        let e = error_of("[run\nname=");
        assert!(e.starts_with("launch/test.toml: line 1:"), "{e}");
        assert!(!e.trim_end().contains('\n'), "{e}");
    }
}
