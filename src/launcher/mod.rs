//! `brash run`: starts every node of a plan as its own process, watches them, stops them.
//!
//! Sequence: open run control → start every process → wait until each reports ready (so no
//! consumer misses a first message) → start → watch (status, exits, Ctrl-C) → on a failure stop
//! the rest within 2 s → remove everything of the run from shared memory.

mod output_guard;
mod process;
mod progress;

use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use brash_launch::{Plan, RECORDER_NODE};
use brash_runtime::{LauncherLink, Session};
use brash_schemas::messages::NodeStatus;

use crate::error::CliError;
use process::NodeProcess;
pub use process::own_executable;
use progress::Progress;

/// How long nodes may take to open their ports and report ready.
const READY_TIMEOUT: Duration = Duration::from_secs(60);
/// How long stopping nodes get before they are killed.
const STOP_GRACE: Duration = Duration::from_millis(1500);
/// How often the launcher looks at its children.
const POLL: Duration = Duration::from_millis(25);
/// How long a node may stay stopped (SIGSTOP) before the run is stopped, naming it: a stopped
/// node holds up every node it feeds and every node feeding it.
const STOPPED_LIMIT: Duration = Duration::from_millis(500);

/// The nice value of the nodes downstream of a run's feedback loop
/// ([`Plan::downstream_of_loops`]) once the run starts, unless `BRASH_BACKGROUND_NICE` gives
/// another (0 ..= 19; 0 keeps every node at the launcher's priority). On the paper's scene on
/// two cores it took 5 % off the wall time (BENCHMARKS.md, "The preview at 14 steps per
/// contact, and the nodes off the loop in the background"); the results are the same bits.
pub const BACKGROUND_NICE: i32 = 19;

/// The environment variable that overrides [`BACKGROUND_NICE`].
pub const BACKGROUND_NICE_VAR: &str = "BRASH_BACKGROUND_NICE";

/// The nice value for the nodes off the loop: [`BACKGROUND_NICE_VAR`] where set, else
/// [`BACKGROUND_NICE`]; a value that is not a whole number in 0 ..= 19 is refused, naming it.
pub fn background_nice() -> Result<i32, CliError> {
    match std::env::var(BACKGROUND_NICE_VAR) {
        Err(_) => Ok(BACKGROUND_NICE),
        Ok(v) => match v.trim().parse::<i32>() {
            Ok(n) if (0..=19).contains(&n) => Ok(n),
            _ => Err(CliError::Input(format!(
                "{BACKGROUND_NICE_VAR}={v:?}: must be a whole number in 0 ..= 19, the nice value of the nodes downstream of the DEM-coupler loop (0: every node at the launcher's priority; default {BACKGROUND_NICE})"
            ))),
        },
    }
}

/// Options of a launch.
#[derive(Debug, Clone, Default)]
pub struct Options {
    /// Print each node's pid.
    pub verbose: bool,
    /// Show a progress bar (only on a terminal).
    pub progress: bool,
}

/// One node process of a finished run.
#[derive(Debug, Clone)]
pub struct NodeRun {
    /// The node's name.
    pub name: String,
    /// CPU time (user + system), s.
    pub cpu_s: f64,
    /// Wall time from its start to its exit, s.
    pub wall_s: f64,
    /// The nice value it ran at once the run started (0: the launcher's priority).
    pub nice: i32,
}

/// A run that ended well.
#[derive(Debug)]
pub struct Outcome {
    /// Scene name.
    pub scene: String,
    /// Simulated duration reached, s.
    pub sim_time_s: f64,
    /// Wall time, s.
    pub wall_s: f64,
    /// The recording, if the scene records.
    pub recording: Option<PathBuf>,
    /// Each node process: its times and priority.
    pub nodes: Vec<NodeRun>,
}

impl Outcome {
    /// One line for the user.
    pub fn summary(&self) -> String {
        let rtf = if self.wall_s > 0.0 {
            self.sim_time_s / self.wall_s
        } else {
            0.0
        };
        let rec = match &self.recording {
            Some(p) => format!("; recording {}", p.display()),
            None => String::new(),
        };
        let split: Vec<String> = self
            .nodes
            .iter()
            .map(|n| format!("{} {:.2}", n.name, n.cpu_s))
            .collect();
        format!(
            "run '{}' finished: {:.3} s simulated in {:.2} s wall ({rtf:.2}x real time){rec}\n  CPU s per node: {}",
            self.scene,
            self.sim_time_s,
            self.wall_s,
            split.join(", ")
        )
    }
}

/// Runs `plan` to its end. Errors: [`CliError::Input`] when nothing could be started,
/// [`CliError::Failed`] when the run failed or was interrupted.
pub fn run_plan(plan: &Plan, options: &Options) -> Result<Outcome, CliError> {
    let background_nice = background_nice()?;
    // The shared scene, resolved from its owner before any process starts.
    let plan = &*crate::scene::with_scene(plan).map_err(CliError::Input)?;
    // The output checked and claimed for this run until it ends.
    let _output = output_guard::claim(plan)?;
    // What killed runs (their launcher gone) left in shared memory goes first.
    Session::remove_abandoned();
    let session = Session::new_unique();
    let run_dir = std::env::temp_dir()
        .join("brash-runs")
        .join(session.token());
    std::fs::create_dir_all(&run_dir).map_err(|e| {
        CliError::Failed(format!(
            "cannot create run directory {}: {e}",
            run_dir.display()
        ))
    })?;
    let plan_path = run_dir.join("plan.json");
    std::fs::write(
        &plan_path,
        serde_json::to_vec_pretty(plan).expect("plan serializes"),
    )
    .map_err(|e| CliError::Failed(format!("cannot write {}: {e}", plan_path.display())))?;

    let interrupted = Arc::new(AtomicBool::new(false));
    for sig in [
        signal_hook::consts::SIGINT,
        signal_hook::consts::SIGTERM,
        signal_hook::consts::SIGHUP,
    ] {
        let _ = signal_hook::flag::register(sig, Arc::clone(&interrupted));
    }

    let result = (|| {
        let link =
            LauncherLink::open(plan, &session).map_err(|e| CliError::Failed(e.to_string()))?;
        let mut children = Vec::new();
        for node in &plan.nodes {
            let child =
                NodeProcess::spawn(node, &plan_path, &session, &run_dir).map_err(CliError::Failed);
            match child {
                Ok(c) => {
                    if options.verbose {
                        eprintln!("brash: node '{}' started (pid {})", node.name, c.pid());
                    }
                    children.push(c);
                }
                Err(e) => {
                    stop_all(&link, &mut children);
                    abandon(link);
                    return Err(e);
                }
            }
        }
        let watch = Watch {
            plan,
            background_nice,
            link: &link,
            interrupted: &interrupted,
            stopped_since: std::cell::RefCell::new(vec![None; plan.nodes.len()]),
        };
        let outcome = watch.run(&mut children, options);
        if outcome.is_err() {
            stop_all(&link, &mut children);
            abandon(link);
        } else {
            drop(link);
        }
        outcome
    })();

    let _ = session.remove_leftovers();
    // Where what was recorded went: the recorder's own NAME.incomplete.mcap, or — the recorder
    // killed before it could finish its file — what `brash recover` salvages from NAME.mcap.partial.
    let result = result.map_err(|e| match e {
        CliError::Failed(m) => CliError::Failed(insert_recording_note(&m, plan)),
        other => other,
    });
    // The run's folder (the plan and each node's log) goes in every case: a failure's message
    // already carries the failing node's last log lines.
    let _ = std::fs::remove_dir_all(&run_dir);
    result
}

/// The failed run's message with where its recording went, after the first line (before the
/// failing node's last output).
fn insert_recording_note(message: &str, plan: &Plan) -> String {
    let Some(note) = incomplete_recording(plan) else {
        return message.to_string();
    };
    match message.split_once('\n') {
        Some((first, rest)) => format!("{first}; {note}\n{rest}"),
        None => format!("{message}; {note}"),
    }
}

/// Once every node has stopped: where a failed run's recording is, salvaging the recorder's
/// unfinished file when the recorder could not finish it itself.
fn incomplete_recording(plan: &Plan) -> Option<String> {
    let out = plan.output.as_ref()?;
    let stem = out.file_stem()?.to_string_lossy().into_owned();
    let incomplete = out.with_file_name(format!("{stem}.incomplete.mcap"));
    let partial = std::path::PathBuf::from(format!("{}.partial", out.display()));
    if partial.is_file() {
        // The recorder renames its file when it finishes it: a partial one left after every
        // node has stopped is this run's, unfinished.
        let tmp = incomplete.with_extension("mcap.recovering");
        return Some(match brash_recording::recover::recover(&partial, &tmp) {
            Ok(r) => {
                let _ = std::fs::rename(&tmp, &incomplete);
                let _ = std::fs::remove_file(&partial);
                format!(
                    "the recorder did not finish its file: {} messages salvaged from it into {}",
                    r.messages_written,
                    incomplete.display()
                )
            }
            Err(e) => {
                let _ = std::fs::remove_file(&tmp);
                format!(
                    "the recorder did not finish its file, which is kept as {}; salvaging it failed here ({e}): `brash recover` it to another disk",
                    partial.display()
                )
            }
        });
    }
    if incomplete.is_file() {
        Some(format!(
            "the recording so far is in {}",
            incomplete.display()
        ))
    } else {
        Some("nothing was recorded".into())
    }
}

/// Lets go of the launcher's ports after a failed run without iceoryx2's clean-up of dead
/// nodes, which its drop runs: a node killed while it was creating a shared-memory segment leaves
/// the segment at size zero, and iceoryx2 0.10's `DynamicStorage` open retries such a segment
/// without its timeout (`MappingSizeIsZero`), so the drop spun for ever and `brash run` never
/// returned (seen in `tests/dataflow.rs`' seeded kills: every node gone, the launcher asleep in
/// `blocking_cleanup_dead_nodes`). The session's files are removed right after by
/// `Session::remove_leftovers`, which needs no segment opened.
fn abandon(link: LauncherLink) {
    std::mem::forget(link);
}

fn stop_all(link: &LauncherLink, children: &mut [NodeProcess]) {
    let _ = link.stop();
    for c in children.iter_mut() {
        c.terminate();
    }
    let deadline = Instant::now() + STOP_GRACE;
    while Instant::now() < deadline && children.iter_mut().any(|c| c.poll().is_none()) {
        std::thread::sleep(Duration::from_millis(10));
    }
    for c in children.iter_mut() {
        if c.poll().is_none() {
            c.kill();
        }
    }
}

struct Watch<'a> {
    plan: &'a Plan,
    /// The nice value of the nodes downstream of the loop once the run starts.
    background_nice: i32,
    link: &'a LauncherLink,
    interrupted: &'a AtomicBool,
    /// Since when each node has been seen stopped (the watchdog), by index.
    stopped_since: std::cell::RefCell<Vec<Option<Instant>>>,
}

impl Watch<'_> {
    fn run(&self, children: &mut [NodeProcess], options: &Options) -> Result<Outcome, CliError> {
        let n = self.plan.nodes.len();
        let mut state = vec![0u32; n];
        let mut sim_time = vec![0.0f64; n];

        // 1. Every node ready (ports open), then connected (ports joined to their peers).
        self.wait_for_all(NodeStatus::READY, children, &mut state, &mut sim_time)?;
        self.link
            .connect()
            .map_err(|e| CliError::Failed(e.to_string()))?;
        self.wait_for_all(NodeStatus::CONNECTED, children, &mut state, &mut sim_time)?;

        // 2. Start (the nodes off the loop to the background: their set-up, before, ran at
        //    full priority beside the others') and watch.
        self.link
            .start()
            .map_err(|e| CliError::Failed(e.to_string()))?;
        if self.background_nice > 0 {
            let downstream = self.plan.downstream_of_loops();
            for c in children.iter_mut() {
                if downstream.contains(&c.name()) {
                    if let Err(e) = c.set_nice(self.background_nice) {
                        // Only the speed depends on it: say so and go on.
                        eprintln!("brash: {e}; it runs at full priority");
                    } else if options.verbose {
                        eprintln!(
                            "brash: node '{}' in the background (nice {})",
                            c.name(),
                            self.background_nice
                        );
                    }
                }
            }
        }
        let started = Instant::now();
        let mut bar = Progress::new(self.plan, options.progress);
        let mut exit_sent = false;
        loop {
            self.link.wait(POLL);
            self.take_status(&mut state, &mut sim_time)?;
            let all_exited = self.check_children(children)?;
            self.check_interrupt()?;
            let progress = (0..n)
                .filter(|&i| self.plan.nodes[i].name != RECORDER_NODE)
                .map(|i| sim_time[i])
                .fold(f64::INFINITY, f64::min);
            bar.update(
                if progress.is_finite() { progress } else { 0.0 },
                started.elapsed(),
            );
            if !exit_sent && state.iter().all(|&s| s >= NodeStatus::FINISHED) {
                self.link
                    .exit()
                    .map_err(|e| CliError::Failed(e.to_string()))?;
                exit_sent = true;
            }
            if all_exited {
                break;
            }
        }
        bar.finish();
        let reached = sim_time.iter().copied().fold(0.0, f64::max);
        Ok(Outcome {
            scene: self.plan.name.clone(),
            sim_time_s: reached,
            wall_s: started.elapsed().as_secs_f64(),
            recording: self.plan.output.clone(),
            nodes: children
                .iter()
                .map(|c| {
                    let (cpu_s, wall_s) = c.times().unwrap_or_default();
                    NodeRun {
                        name: c.name().to_string(),
                        cpu_s,
                        wall_s,
                        nice: c.nice(),
                    }
                })
                .collect(),
        })
    }

    fn wait_for_all(
        &self,
        wanted: u32,
        children: &mut [NodeProcess],
        state: &mut [u32],
        sim_time: &mut [f64],
    ) -> Result<(), CliError> {
        let t0 = Instant::now();
        while state.iter().any(|&s| s < wanted) {
            self.link.wait(POLL);
            self.take_status(state, sim_time)?;
            self.check_children(children)?;
            self.check_interrupt()?;
            if t0.elapsed() > READY_TIMEOUT {
                let late: Vec<_> = (0..state.len())
                    .filter(|&i| state[i] < wanted)
                    .map(|i| self.plan.nodes[i].name.as_str())
                    .collect();
                return Err(CliError::Failed(format!(
                    "nodes did not get ready within {READY_TIMEOUT:?}: {}",
                    late.join(", ")
                )));
            }
        }
        Ok(())
    }

    fn take_status(&self, state: &mut [u32], sim_time: &mut [f64]) -> Result<(), CliError> {
        for s in self
            .link
            .drain_status()
            .map_err(|e| CliError::Failed(e.to_string()))?
        {
            if s.node_index < state.len() {
                state[s.node_index] = state[s.node_index].max(s.state);
                sim_time[s.node_index] = sim_time[s.node_index].max(s.sim_time_s);
            }
        }
        Ok(())
    }

    /// True when every child has exited successfully; an error naming the first that failed,
    /// or the first that has been stopped (SIGSTOP) for longer than [`STOPPED_LIMIT`].
    fn check_children(&self, children: &mut [NodeProcess]) -> Result<bool, CliError> {
        let mut all = true;
        let mut stopped_since = self.stopped_since.borrow_mut();
        for (k, c) in children.iter_mut().enumerate() {
            match c.poll() {
                None => {
                    all = false;
                    let since = &mut stopped_since[k];
                    if c.is_stopped() {
                        let t = *since.get_or_insert_with(Instant::now);
                        if t.elapsed() > STOPPED_LIMIT {
                            return Err(CliError::Failed(format!(
                                "node '{}' (pid {}) is stopped (SIGSTOP) and has not run for {:.1} s: it holds up the nodes it feeds and is fed by; stopped the run",
                                c.name(),
                                c.pid(),
                                t.elapsed().as_secs_f64()
                            )));
                        }
                    } else {
                        *since = None;
                    }
                }
                Some(Ok(())) => {}
                Some(Err(how)) => {
                    let tail = c.log_tail(5);
                    return Err(CliError::Failed(format!(
                        "node '{}' {how}; stopped the other nodes{}",
                        c.name(),
                        if tail.is_empty() {
                            String::new()
                        } else {
                            format!("\n  last output of '{}':\n{tail}", c.name())
                        }
                    )));
                }
            }
        }
        Ok(all)
    }

    fn check_interrupt(&self) -> Result<(), CliError> {
        if self.interrupted.load(Ordering::Relaxed) {
            return Err(CliError::Failed("interrupted; stopped every node".into()));
        }
        Ok(())
    }
}
