//! Running a study's sub-conditions: each its own `brash run` process (which starts the
//! scene's nodes as processes of their own), up to `jobs` at once, with the study's progress
//! (done, running, ETA) on standard error. A run's own output goes to `scNN.log` beside its
//! recording.

use std::path::Path;
use std::process::{Child, Stdio};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use serde::{Deserialize, Serialize};

use super::file::{ResolvedRun, Study};
use crate::error::CliError;

/// What the study keeps of a finished run beside its recording (`scNN.run.json`).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct RunRecord {
    /// The run id of the plan that made the recording.
    pub run_id: u64,
    /// Its wall time, s.
    pub wall_s: f64,
}

/// How a sub-condition's run ended up: run now, or reused.
#[derive(Debug, Clone)]
pub struct RunOutcome {
    /// Wall time of the run that made the recording, s.
    pub wall_s: f64,
    /// True when an earlier run's recording was reused.
    pub reused: bool,
}

/// Writes `text` to `path` unless it holds exactly that already (so a resumed study leaves its
/// files as they were).
pub fn write_if_changed(path: &Path, text: &str) -> Result<(), CliError> {
    if std::fs::read_to_string(path).is_ok_and(|old| old == text) {
        return Ok(());
    }
    write_atomically(path, text)
}

/// Writes `text` to `path` through a temporary file renamed over it: a reader never sees half a
/// file, and a failed write leaves the old one.
pub fn write_atomically(path: &Path, text: &str) -> Result<(), CliError> {
    let tmp = path.with_extension("tmp");
    std::fs::write(&tmp, text)
        .and_then(|()| std::fs::rename(&tmp, path))
        .map_err(|e| CliError::Failed(format!("cannot write {}: {e}", path.display())))
}

fn record_path(run: &ResolvedRun) -> std::path::PathBuf {
    run.recording.with_extension("run.json")
}

/// A finished run's record when its recording can be reused: complete (a final `NAME.mcap`,
/// which only a successful run writes), made from the same resolved plan (run id), with its
/// damage.
fn reusable(run: &ResolvedRun) -> Option<RunRecord> {
    let rec = brash_recording::Recording::open(&run.recording).ok()?;
    let recorded = rec.plan().ok()?;
    if recorded.run_id != run.plan.run_id {
        return None;
    }
    crate::inspect::final_damage(&rec).ok()?;
    let record: Option<RunRecord> = std::fs::read_to_string(record_path(run))
        .ok()
        .and_then(|t| serde_json::from_str(&t).ok());
    Some(match record {
        Some(r) if r.run_id == run.plan.run_id => r,
        _ => RunRecord {
            run_id: run.plan.run_id,
            wall_s: f64::NAN,
        },
    })
}

/// For each run of the study: `Some` (its record) when it is done already.
pub fn plan_state(study: &Study) -> Vec<Option<RunRecord>> {
    study.runs.iter().map(reusable).collect()
}

fn spawn(run: &ResolvedRun) -> Result<Child, CliError> {
    let mut command = crate::launcher::own_executable().map_err(CliError::Failed)?;
    let log_path = run.recording.with_extension("log");
    let log = std::fs::File::create(&log_path)
        .map_err(|e| CliError::Failed(format!("cannot write {}: {e}", log_path.display())))?;
    let err = log
        .try_clone()
        .map_err(|e| CliError::Failed(format!("{}: {e}", log_path.display())))?;
    command
        .arg("run")
        .arg(&run.launch_path)
        .stdin(Stdio::null())
        .stdout(log)
        .stderr(err)
        .spawn()
        .map_err(|e| CliError::Failed(format!("cannot start the run of {}: {e}", run.name)))
}

fn eta(done_walls: &[f64], remaining: usize, jobs: usize) -> String {
    if done_walls.is_empty() || remaining == 0 {
        return "-".into();
    }
    let mean = done_walls.iter().sum::<f64>() / done_walls.len() as f64;
    let s = mean * remaining.div_ceil(jobs) as f64;
    if s >= 90.0 {
        format!("~{:.0} min", s / 60.0)
    } else {
        format!("~{s:.0} s")
    }
}

/// Runs every run of `study` not done in `state`, up to `jobs` at once, and returns each run's
/// outcome in the study's order. Ctrl-C (SIGINT) or SIGTERM stops the running ones (their
/// recordings kept as `NAME.incomplete.mcap` by `brash run`) and returns an error saying how
/// to resume; a failed run lets the others finish, then fails naming it and its log.
pub fn run_all(
    study: &Study,
    state: &[Option<RunRecord>],
    jobs: usize,
) -> Result<Vec<RunOutcome>, CliError> {
    let stop = Arc::new(AtomicBool::new(false));
    for signal in [
        signal_hook::consts::SIGINT,
        signal_hook::consts::SIGTERM,
        signal_hook::consts::SIGHUP,
    ] {
        signal_hook::flag::register(signal, Arc::clone(&stop))
            .map_err(|e| CliError::Failed(format!("cannot install the signal handler: {e}")))?;
    }
    let total = study.runs.len();
    let mut outcomes: Vec<Option<RunOutcome>> = state
        .iter()
        .map(|s| {
            s.as_ref().map(|r| RunOutcome {
                wall_s: r.wall_s,
                reused: true,
            })
        })
        .collect();
    let reused = outcomes.iter().filter(|o| o.is_some()).count();
    if reused > 0 {
        eprintln!(
            "brash study: {reused} of {total} sub-conditions done already (complete recordings of the same plan), reused"
        );
    }
    let mut pending: Vec<usize> = (0..total).filter(|&k| outcomes[k].is_none()).collect();
    pending.reverse();
    let mut running: Vec<(usize, Child, Instant)> = Vec::new();
    let mut walls = Vec::new();
    let mut failed: Vec<String> = Vec::new();
    let to_run = pending.len();
    let mut finished = 0usize;
    loop {
        if stop.load(Ordering::Relaxed) {
            break;
        }
        while running.len() < jobs
            && let Some(k) = pending.pop()
        {
            let run = &study.runs[k];
            let child = spawn(run)?;
            eprintln!(
                "brash study: sc{:02} ({} kn, {:.0} %) started [{finished}/{to_run} done, {} running, ETA {}]",
                run.condition.number,
                run.condition.speed_kn,
                run.condition.concentration * 100.0,
                running.len() + 1,
                eta(&walls, pending.len() + running.len() + 1, jobs)
            );
            running.push((k, child, Instant::now()));
        }
        if running.is_empty() {
            break;
        }
        std::thread::sleep(Duration::from_millis(100));
        let mut k = 0;
        while k < running.len() {
            let status = running[k]
                .1
                .try_wait()
                .map_err(|e| CliError::Failed(format!("cannot wait for a run: {e}")))?;
            let Some(status) = status else {
                k += 1;
                continue;
            };
            let (index, _, since) = running.swap_remove(k);
            let run = &study.runs[index];
            let wall_s = since.elapsed().as_secs_f64();
            finished += 1;
            if status.success() {
                walls.push(wall_s);
                write_atomically(
                    &record_path(run),
                    &serde_json::to_string(&RunRecord {
                        run_id: run.plan.run_id,
                        wall_s,
                    })
                    .expect("serializes"),
                )?;
                outcomes[index] = Some(RunOutcome {
                    wall_s,
                    reused: false,
                });
                eprintln!(
                    "brash study: sc{:02} done in {wall_s:.1} s [{finished}/{to_run} done, {} running, ETA {}]",
                    run.condition.number,
                    running.len(),
                    eta(&walls, pending.len() + running.len(), jobs)
                );
            } else {
                let log = run.recording.with_extension("log");
                eprintln!(
                    "brash study: sc{:02} FAILED ({status}); its output: {}",
                    run.condition.number,
                    log.display()
                );
                failed.push(format!(
                    "sc{:02} (see {})",
                    run.condition.number,
                    log.display()
                ));
            }
        }
    }
    if stop.load(Ordering::Relaxed) {
        // The runs got the terminal's SIGINT themselves; a SIGTERM sent to the study alone is
        // passed on. Each keeps what it recorded as NAME.incomplete.mcap.
        for (_, child, _) in &running {
            // SAFETY: kill(2) with a child's pid and a valid signal number has no memory effects.
            unsafe {
                libc::kill(child.id() as i32, libc::SIGTERM);
            }
        }
        for (_, child, _) in &mut running {
            let _ = child.wait();
        }
        let done = outcomes.iter().filter(|o| o.is_some()).count();
        return Err(CliError::Failed(format!(
            "study interrupted: {done} of {total} sub-conditions done; run the same command again to resume (finished runs are reused)"
        )));
    }
    if !failed.is_empty() {
        return Err(CliError::Failed(format!(
            "{} of {total} runs failed: {}; the others' recordings are kept and reused when the study is run again",
            failed.len(),
            failed.join(", ")
        )));
    }
    Ok(outcomes
        .into_iter()
        .map(|o| o.expect("every run finished"))
        .collect())
}
