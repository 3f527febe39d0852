//! `brash study --slurm`: the sub-conditions as a Slurm job array (one task = one
//! sub-condition's `brash run`), and a job that depends on it and assembles the total and the
//! report (`brash study --collect`); `brash study --status` shows where each sub-condition is.
//!
//! What is submitted is written into `DIR/slurm/` first (`array.sh`, `total.sh`, `jobs.json`),
//! so a user can read, change and submit it by hand as well.

use std::path::Path;
use std::process::Command;

use serde::{Deserialize, Serialize};

use super::file::Study;
use super::runner::{RunRecord, write_atomically};
use crate::error::CliError;

/// What was submitted (`DIR/slurm/jobs.json`).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Submission {
    /// The array's job id.
    pub array_job: String,
    /// The assembling job's id.
    pub total_job: String,
    /// Array task index → sub-condition.
    pub tasks: Vec<(usize, u32)>,
}

/// How `--slurm` submits.
#[derive(Debug, Clone)]
pub struct SlurmOptions {
    /// CPUs per array task (`--cpus-per-task`).
    pub cpus_per_task: usize,
    /// Extra `sbatch` arguments for both jobs (e.g. `--partition=… --time=…`).
    pub sbatch_args: Vec<String>,
}

fn shell_quote(s: &str) -> String {
    format!("'{}'", s.replace('\'', r"'\''"))
}

fn sbatch(args: &[String], script: &Path) -> Result<String, CliError> {
    let out = Command::new("sbatch")
        .arg("--parsable")
        .args(args)
        .arg(script)
        .output()
        .map_err(|e| {
            CliError::Failed(format!(
                "cannot run sbatch ({e}): is Slurm installed here? (scripts/slurm-single-node.sh sets up a one-machine Slurm)"
            ))
        })?;
    if !out.status.success() {
        return Err(CliError::Failed(format!(
            "sbatch {} failed: {}",
            script.display(),
            String::from_utf8_lossy(&out.stderr).trim()
        )));
    }
    // `--parsable` prints "jobid" or "jobid;cluster".
    let text = String::from_utf8_lossy(&out.stdout);
    Ok(text.trim().split(';').next().unwrap_or("").to_string())
}

/// Writes the job scripts for the runs not done (`pending`, indices into `study.runs`) and
/// submits them: the array, then the total depending on it. `collect_args` are the arguments
/// of the assembling `brash study` besides the study file.
pub fn submit(
    study: &Study,
    pending: &[usize],
    collect_args: &[String],
    options: &SlurmOptions,
) -> Result<Submission, CliError> {
    let dir = study.dir.join("slurm");
    std::fs::create_dir_all(&dir)
        .map_err(|e| CliError::Failed(format!("cannot create {}: {e}", dir.display())))?;
    let exe = std::env::current_exe()
        .map_err(|e| CliError::Failed(format!("cannot find the brash executable: {e}")))?;
    let exe = shell_quote(&exe.display().to_string());
    let mut launches = String::new();
    let mut records = String::new();
    for &k in pending {
        let run = &study.runs[k];
        launches.push_str(&format!(
            "    {}\n",
            shell_quote(&run.launch_path.display().to_string())
        ));
        records.push_str(&format!(
            "    {}\n",
            shell_quote(&format!(
                "{}|{}",
                run.recording.with_extension("run.json").display(),
                run.plan.run_id
            ))
        ));
    }
    let name = &study.file.study.name;
    let array = dir.join("array.sh");
    let array_text = format!(
        "#!/bin/bash\n# One task per sub-condition of study '{name}': its resolved launch file run by `brash run`.\n# Written by `brash study --slurm`; the task's output: slurm/task-ARRAYID_INDEX.out.\n#SBATCH --job-name=brash-{name}\n#SBATCH --cpus-per-task={cpus}\n#SBATCH --output={out}\nset -euo pipefail\nlaunches=(\n{launches})\nrecords=(\n{records})\nstart=$(date +%s%N)\n{exe} run \"${{launches[$SLURM_ARRAY_TASK_ID]}}\"\nns=$(( $(date +%s%N) - start ))\nrecord=\"${{records[$SLURM_ARRAY_TASK_ID]}}\"\n# The run's wall time beside its recording, as a local study keeps it.\nprintf '{{\"run_id\":%s,\"wall_s\":%d.%09d}}\\n' \"${{record#*|}}\" $((ns / 1000000000)) $((ns % 1000000000)) > \"${{record%|*}}\"\n",
        cpus = options.cpus_per_task,
        out = dir.join("task-%A_%a.out").display(),
    );
    write_atomically(&array, &array_text)?;
    let total = dir.join("total.sh");
    let mut collect = vec![
        exe.clone(),
        "study".into(),
        shell_quote(&study.path.display().to_string()),
        "--collect".into(),
    ];
    collect.extend(collect_args.iter().map(|a| shell_quote(a)));
    let total_text = format!(
        "#!/bin/bash\n# The total (Eq. 23) and the report of study '{name}' once every task has succeeded.\n# Written by `brash study --slurm`.\n#SBATCH --job-name=brash-{name}-total\n#SBATCH --cpus-per-task=1\n#SBATCH --output={out}\nset -euo pipefail\nexec {collect}\n",
        out = dir.join("total-%j.out").display(),
        collect = collect.join(" ")
    );
    write_atomically(&total, &total_text)?;
    let mut args = options.sbatch_args.clone();
    args.push(format!("--array=0-{}", pending.len() - 1));
    let array_job = sbatch(&args, &array)?;
    let mut args = options.sbatch_args.clone();
    args.push(format!("--dependency=afterok:{array_job}"));
    let total_job = sbatch(&args, &total)?;
    let submission = Submission {
        array_job,
        total_job,
        tasks: pending
            .iter()
            .enumerate()
            .map(|(i, &k)| (i, study.runs[k].condition.number))
            .collect(),
    };
    write_atomically(
        &dir.join("jobs.json"),
        &serde_json::to_string_pretty(&submission).expect("serializes"),
    )?;
    Ok(submission)
}

/// The state Slurm gives each of `jobs` (job ids, array tasks as `ID_INDEX`), from `squeue`;
/// jobs no longer queued are absent.
fn queue_states(jobs: &[&str]) -> std::collections::BTreeMap<String, String> {
    let mut states = std::collections::BTreeMap::new();
    let Ok(out) = Command::new("squeue")
        .args(["-h", "-r", "-o", "%i %T", "-j"])
        .arg(jobs.join(","))
        .output()
    else {
        return states;
    };
    for line in String::from_utf8_lossy(&out.stdout).lines() {
        if let Some((id, state)) = line.split_once(' ') {
            states.insert(id.trim().to_string(), state.trim().to_string());
        }
    }
    states
}

/// `brash study --status`: each sub-condition done, running, queued or not done; and the
/// assembling job. Works without Slurm too (then only done / not done).
pub fn status(study: &Study, done: &[Option<RunRecord>]) -> Result<(), CliError> {
    let jobs_path = study.dir.join("slurm/jobs.json");
    let submission: Option<Submission> = std::fs::read_to_string(&jobs_path)
        .ok()
        .and_then(|t| serde_json::from_str(&t).ok());
    let states = match &submission {
        Some(s) => queue_states(&[&s.array_job, &s.total_job]),
        None => Default::default(),
    };
    for (run, record) in study.runs.iter().zip(done) {
        let n = run.condition.number;
        let state = if let Some(r) = record {
            if r.wall_s.is_finite() {
                format!("done ({:.0} s)", r.wall_s)
            } else {
                "done".into()
            }
        } else if let Some(s) = &submission {
            match s.tasks.iter().find(|t| t.1 == n) {
                Some((index, _)) => {
                    let task = format!("{}_{index}", s.array_job);
                    match states.get(&task) {
                        Some(state) => format!("{} (task {task})", state.to_lowercase()),
                        // A pending array's tasks are listed as one "ID_[a-b]" line.
                        None if states
                            .keys()
                            .any(|k| k.starts_with(&format!("{}_[", s.array_job))) =>
                        {
                            format!("pending (task {task})")
                        }
                        None => format!(
                            "not done: task {task} ended without a complete recording (see {})",
                            study.dir.join(format!("slurm/task-{task}.out")).display()
                        ),
                    }
                }
                None => "not done (not in the submitted array)".into(),
            }
        } else {
            "not done".into()
        };
        println!(
            "sc{n:02}  {:>4} kn  {:>3.0} %  {state}",
            run.condition.speed_kn,
            run.condition.concentration * 100.0
        );
    }
    if let Some(s) = &submission {
        let total = match states.get(&s.total_job) {
            Some(state) => state.to_lowercase(),
            None if study.dir.join("study.json").is_file() => {
                "finished (study.json written)".into()
            }
            None => "not queued (it ran, or was cancelled because a task failed)".into(),
        };
        println!("total (job {}): {total}", s.total_job);
    } else {
        println!("(not submitted to Slurm: `brash study FILE --slurm` submits the runs not done)");
    }
    Ok(())
}
