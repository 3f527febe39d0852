//! Helpers of the multi-process tests: scenes built from the transport fixtures, and running the
//! real `brash` binary on them.

#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// The repository root (launch files, reference recordings).
pub fn repo() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// The `brash` binary under test.
pub fn brash() -> PathBuf {
    PathBuf::from(env!("CARGO_BIN_EXE_brash"))
}

/// A fixture binary (built beside `brash` by the workspace's `cargo test`).
pub fn fixture(name: &str) -> PathBuf {
    let p = brash().parent().unwrap().join(name);
    assert!(
        p.is_file(),
        "fixture {} is missing: run the tests with `cargo test --workspace` (it builds tests/fixtures)",
        p.display()
    );
    p
}

/// A scratch directory, removed at the end of the test.
pub fn scratch() -> tempfile::TempDir {
    tempfile::Builder::new()
        .prefix("brash-test-")
        .tempdir()
        .unwrap()
}

/// The scene source → (relay, sink) with the relay's output and the source's output recorded.
pub struct Scene {
    pub messages: u64,
    pub hot_spots: u32,
    pub seed: u64,
    pub source_delay_ms: u64,
    pub sink_delay_us: u64,
    pub views: bool,
}

impl Default for Scene {
    fn default() -> Self {
        Scene {
            messages: 500,
            hot_spots: 3,
            seed: 11,
            source_delay_ms: 0,
            sink_delay_us: 0,
            views: false,
        }
    }
}

impl Scene {
    /// Writes the launch file into `dir`; the recording goes to `dir/out/run.mcap`.
    pub fn write(&self, dir: &Path) -> PathBuf {
        let views = if self.views {
            r#"
[channels.particle_states]
from = "source"
decimate = 5
view_max_objects = 20

[channels.hull_pose]
from = "source"

[channels.hull_mesh]
from = "source"
"#
        } else {
            ""
        };
        let view_outputs = if self.views {
            r#", particle_states = "ParticleState", hull_pose = "HullPose", hull_mesh = "HullTriangle""#
        } else {
            ""
        };
        let text = format!(
            r#"
[run]
name = "transport"
seed = {seed}
duration_s = {duration}
output = "out/run.mcap"

[nodes.source]
program = "{source}"
outputs = {{ hot_spot_stress = "HotSpotStress"{view_outputs} }}
params = {{ messages = {messages}, hot_spots = {hot_spots}, delay_ms = {sdelay}, views = {views_flag} }}

[nodes.relay]
program = "{relay}"
inputs = {{ hot_spot_stress = "HotSpotStress" }}
outputs = {{ stress_envelope = "HotSpotStress" }}

[nodes.sink]
program = "{sink}"
inputs = {{ hot_spot_stress = "HotSpotStress" }}
params = {{ delay_us = {kdelay} }}

[channels.hot_spot_stress]
from = "source"
to = ["relay", "sink"]
buffer = 8

[channels.stress_envelope]
type = "HotSpotStress"
from = "relay"
{views}"#,
            seed = self.seed,
            duration = self.messages as f64 * 0.01,
            source = fixture("fixture-source").display(),
            relay = fixture("fixture-relay").display(),
            sink = fixture("fixture-sink").display(),
            messages = self.messages,
            hot_spots = self.hot_spots,
            sdelay = self.source_delay_ms,
            kdelay = self.sink_delay_us,
            views_flag = self.views,
        );
        let path = dir.join("scene.toml");
        std::fs::write(&path, text).unwrap();
        path
    }
}

/// Runs `brash ARGS` in `dir` and returns its output.
pub fn run_brash(dir: &Path, args: &[&str]) -> Output {
    Command::new(brash())
        .args(args)
        .current_dir(dir)
        .output()
        .unwrap()
}

/// Runs `brash run` on a launch file of the repository, recording into a scratch directory;
/// fails the test if the run fails. The directory, the recording's path and the run's output.
pub fn run_launch(launch: &str, recording: &str) -> (tempfile::TempDir, PathBuf, Output) {
    let dir = scratch();
    let out = dir.path().join(recording);
    let scene = repo().join(launch);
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
    (dir, out, run)
}

/// Asserts success and returns stderr.
pub fn assert_ok(out: &Output) -> String {
    let err = String::from_utf8_lossy(&out.stderr).into_owned();
    assert!(
        out.status.success(),
        "brash failed ({:?}):\n{err}\n{}",
        out.status,
        String::from_utf8_lossy(&out.stdout)
    );
    err
}

/// Reads the JSON payload of every message of `topic`, in order, with brash's reader.
pub fn payloads(recording: &Path, topic: &str) -> Vec<Vec<u8>> {
    let bytes = std::fs::read(recording).unwrap();
    mcap::MessageStream::new(&bytes)
        .unwrap()
        .map(|m| m.unwrap())
        .filter(|m| m.channel.topic == topic)
        .map(|m| m.data.into_owned())
        .collect()
}

/// The Python interpreter with the `mcap` and `jsonschema` packages (.ci/run makes `.venv`).
pub fn python() -> PathBuf {
    if let Ok(p) = std::env::var("BRASH_TEST_PYTHON") {
        return PathBuf::from(p);
    }
    let venv = Path::new(env!("CARGO_MANIFEST_DIR")).join(".venv/bin/python");
    if venv.is_file() {
        venv
    } else {
        PathBuf::from("python3")
    }
}

/// Runs the independent reader (`tests/independent_reader.py`) on a recording.
pub fn independent_read(recording: &Path, sample_topic: &str, n: usize) -> serde_json::Value {
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/independent_reader.py");
    let out = Command::new(python())
        .arg(script)
        .arg(recording)
        .arg(sample_topic)
        .arg(n.to_string())
        .output()
        .expect("python3 runs");
    assert!(
        out.status.success(),
        "independent reader failed (needs the PyPI packages mcap and jsonschema: `python3 -m venv .venv && .venv/bin/pip install mcap jsonschema`, as .ci/run does):\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap()
}

/// Replays `recording` into `node` with `--check` and asserts the check's line reports
/// `identical` with `expected` (e.g. "2000 messages on 1 channel"); returns the run's output.
pub fn assert_replays_identically(
    dir: &Path,
    recording: &Path,
    node: &str,
    expected: &str,
) -> Output {
    let rerun = run_brash(
        dir,
        &[
            "replay",
            recording.to_str().unwrap(),
            "--into",
            node,
            "--check",
        ],
    );
    assert_ok(&rerun);
    let stdout = String::from_utf8_lossy(&rerun.stdout);
    assert!(
        stdout.contains(&format!("identical: {expected}")),
        "replay into {node}: {stdout}"
    );
    rerun
}
