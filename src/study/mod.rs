//! `brash study STUDY.toml`: the paper's assessment over Table 1's sub-conditions (§4–6).
//!
//! The study file names a base scene and the sub-conditions ([`file`]); brash writes one
//! resolved launch file per sub-condition into the study's directory, runs each as its own
//! multi-process `brash run` (up to `--jobs` at once, [`runner`]), and sums the damage of each
//! hot spot over the sub-conditions (Eq. 23) into `study.json`, then writes the report
//! ([`crate::report`]).
//!
//! **Resumable**: a sub-condition whose recording is complete and was made from the same
//! resolved plan (the same run id: the same launch text, name, seed and duration) is not run
//! again; an interrupted study, started again, runs only what is missing and gives the same
//! total bit for bit (the runs are deterministic for a seed and thread count, and the total is
//! summed in sub-condition order).

pub mod file;
pub mod runner;
pub mod slurm;

use std::path::PathBuf;
use std::process::ExitCode;

use brash_fatigue::damage::{DESIGN_DAMAGE_LIMIT, total_damage};
use brash_schemas::messages::DamageSummary;
use serde::{Deserialize, Serialize};

use crate::error::CliError;
pub use file::{Study, resolve};

/// What `brash study` was asked.
#[derive(Debug, Clone)]
pub struct StudyRequest {
    /// The study file.
    pub file: PathBuf,
    /// Runs at once (None: the default for this machine, [`default_jobs`]).
    pub jobs: Option<usize>,
    /// Only write the resolved launch files and say what would run.
    pub dry_run: bool,
    /// Print the result as JSON.
    pub json: bool,
    /// Do not write the report.
    pub no_report: bool,
    /// Re-assess from the study's recorded ice: `Some("fem")` ([`file::replay_from_fem`]).
    pub replay_from: Option<String>,
    /// Submit the runs not done to Slurm instead of running them here ([`slurm::submit`]).
    pub slurm: Option<slurm::SlurmOptions>,
    /// Only show each sub-condition's state (and the Slurm jobs').
    pub status: bool,
    /// Only assemble the total and the report: every run must be done (the Slurm array's
    /// dependent job runs this).
    pub collect: bool,
}

/// Concurrent runs by default: one per core. A run's time is mostly its FEM node's, on one
/// core (direct Newmark's solves); its DEM's thread pool is busy a small part of the run. On
/// two cores, two runs at once of the small study scene took 34 s for four sub-conditions
/// against 66 s one at a time (BENCHMARKS.md, "The study").
pub fn default_jobs() -> usize {
    std::thread::available_parallelism().map_or(1, |n| n.get())
}

/// One sub-condition in `study.json`.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct RunResult {
    /// Table 1's number.
    pub sub_condition: u32,
    /// Ship speed, kn.
    pub speed_kn: f64,
    /// Ice concentration, 0–1.
    pub concentration: f64,
    /// Probability of the sub-condition (Table 1).
    pub probability: f64,
    /// Distance sailed in it over the life, nmile (S of Eq. 22).
    pub life_distance_nmile: f64,
    /// The resolved launch file.
    pub launch: PathBuf,
    /// The recording.
    pub recording: PathBuf,
    /// The run's id (a hash of its resolved plan).
    pub run_id: u64,
    /// Wall time of its run, s (of the run that made the recording, when reused).
    pub wall_s: f64,
    /// True when the recording was reused from an earlier study run.
    pub reused: bool,
    /// The damage of each hot spot in this sub-condition, as its fatigue node published it.
    pub damage: Vec<DamageSummary>,
}

/// One hot spot's total in `study.json`.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct HotSpotTotal {
    /// Hot-spot number.
    pub hot_spot_id: u32,
    /// Σ of the sub-conditions' life damage (Eq. 23).
    pub total_damage: f64,
    /// Limit / total.
    pub margin: f64,
    /// Total < 0.5 (the design criterion) and every sub-condition valid.
    pub criterion_met: bool,
    /// Validity flags OR-ed over the sub-conditions (0: all within the models' validity).
    pub flags: u32,
}

/// `study.json`: what a study found.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct StudyResult {
    /// The study's name.
    pub name: String,
    /// The study file.
    pub study_file: PathBuf,
    /// The base scene.
    pub base: PathBuf,
    /// The study file's text.
    pub study_text: String,
    /// The design damage limit.
    pub limit: f64,
    /// The sub-conditions run, in Table 1's order.
    pub runs: Vec<RunResult>,
    /// Table 1's sub-conditions not in the study.
    pub missing: Vec<u32>,
    /// The totals per hot spot (Eq. 23).
    pub totals: Vec<HotSpotTotal>,
    /// The S–N curve the fatigue nodes used (its name).
    pub curve: String,
    /// Wall time of the whole study command, s.
    pub wall_s: f64,
    /// Concurrent runs.
    pub jobs: usize,
}

/// The totals of each hot spot over `runs` (Eq. 23), in sub-condition order.
pub fn totals(runs: &[RunResult]) -> Vec<HotSpotTotal> {
    let mut ids: Vec<u32> = runs
        .iter()
        .flat_map(|r| r.damage.iter().map(|d| d.hot_spot_id))
        .collect();
    ids.sort_unstable();
    ids.dedup();
    ids.into_iter()
        .map(|id| {
            let (mut damages, mut flags) = (Vec::new(), 0);
            for r in runs {
                for d in r.damage.iter().filter(|d| d.hot_spot_id == id) {
                    damages.push(d.life_damage);
                    flags |= d.flags;
                }
            }
            let (total, margin) = total_damage(&damages);
            HotSpotTotal {
                hot_spot_id: id,
                total_damage: total,
                margin,
                criterion_met: total < DESIGN_DAMAGE_LIMIT && flags == 0,
                flags,
            }
        })
        .collect()
}

/// The name of the S–N curve of a resolved run's fatigue node.
fn curve_name(plan: &brash_launch::Plan) -> String {
    plan.nodes
        .iter()
        .find(|n| matches!(&n.launch, brash_launch::NodeLaunch::Builtin(k) if k == "fatigue"))
        .and_then(|n| {
            serde_json::from_value::<brash_fatigue::params::FatigueParams>(n.params.clone()).ok()
        })
        .map(|p| match p.user_curve {
            Some(u) => format!("{} (user curve)", u.name),
            None => p.curve,
        })
        .unwrap_or_default()
}

/// `brash study`.
pub fn study(req: &StudyRequest) -> Result<ExitCode, CliError> {
    let started = std::time::Instant::now();
    let mut study = resolve(&req.file)?;
    match req.replay_from.as_deref() {
        None => {}
        Some("fem") => study = file::replay_from_fem(&study)?,
        Some(other) => {
            return Err(CliError::Input(format!(
                "--replay-from {other}: only \"fem\" (the FEM and fatigue nodes on the recorded ice)"
            )));
        }
    }
    let jobs = req.jobs.unwrap_or_else(default_jobs);
    if jobs == 0 {
        return Err(CliError::Input("--jobs 0: give at least 1".into()));
    }
    std::fs::create_dir_all(&study.dir).map_err(|e| {
        CliError::Input(format!(
            "study directory {}: cannot create it: {e}",
            study.dir.display()
        ))
    })?;
    for run in &study.runs {
        runner::write_if_changed(&run.launch_path, &run.launch_text)?;
    }
    let state = runner::plan_state(&study);
    if req.status {
        slurm::status(&study, &state)?;
        return Ok(ExitCode::SUCCESS);
    }
    let pending: Vec<usize> = (0..state.len()).filter(|&k| state[k].is_none()).collect();
    if req.collect && !pending.is_empty() {
        let names: Vec<String> = pending
            .iter()
            .map(|&k| format!("sc{:02}", study.runs[k].condition.number))
            .collect();
        return Err(CliError::Failed(format!(
            "--collect: {} not done (no complete recording of the resolved plan): run the study, or see `brash study {} --status`",
            names.join(", "),
            req.file.display()
        )));
    }
    if let Some(options) = &req.slurm
        && !pending.is_empty()
    {
        let mut collect_args = Vec::new();
        if let Some(stage) = &req.replay_from {
            collect_args.extend(["--replay-from".to_string(), stage.clone()]);
        }
        if req.no_report {
            collect_args.push("--no-report".into());
        }
        let s = slurm::submit(&study, &pending, &collect_args, options)?;
        eprintln!(
            "brash study: {} sub-condition(s) submitted to Slurm as array job {} ({} of {} done already); job {} assembles the total and the report when every task has succeeded. `brash study {} --status` shows where they are.",
            pending.len(),
            s.array_job,
            study.runs.len() - pending.len(),
            study.runs.len(),
            s.total_job,
            req.file.display()
        );
        return Ok(ExitCode::SUCCESS);
    }
    if req.dry_run {
        for (run, reuse) in study.runs.iter().zip(&state) {
            println!(
                "sc{:02}  {:>4} kn  {:>3.0} %  {}  {}",
                run.condition.number,
                run.condition.speed_kn,
                run.condition.concentration * 100.0,
                if reuse.is_some() {
                    "done (reused)"
                } else {
                    "to run"
                },
                run.launch_path.display()
            );
        }
        return Ok(ExitCode::SUCCESS);
    }
    let outcomes = runner::run_all(&study, &state, jobs)?;
    let mut runs = Vec::new();
    for (run, outcome) in study.runs.iter().zip(outcomes) {
        let damage =
            crate::inspect::final_damage(&brash_recording::Recording::open(&run.recording)?)?;
        // The sub-condition is set by construction; a recording that says otherwise is not
        // this study's.
        if let Some(d) = damage
            .iter()
            .find(|d| d.sub_condition != run.condition.number)
        {
            return Err(CliError::Failed(format!(
                "{}: HS{} carries sub-condition {}, the study asked for {}",
                run.recording.display(),
                d.hot_spot_id,
                d.sub_condition,
                run.condition.number
            )));
        }
        runs.push(RunResult {
            sub_condition: run.condition.number,
            speed_kn: run.condition.speed_kn,
            concentration: run.condition.concentration,
            probability: run.condition.probability,
            life_distance_nmile: run.condition.life_distance_nmile,
            launch: run.launch_path.clone(),
            recording: run.recording.clone(),
            run_id: run.plan.run_id,
            wall_s: outcome.wall_s,
            reused: outcome.reused,
            damage,
        });
    }
    let present: Vec<u32> = runs.iter().map(|r| r.sub_condition).collect();
    let result = StudyResult {
        name: study.file.study.name.clone(),
        study_file: study.path.clone(),
        base: study.base.clone(),
        study_text: std::fs::read_to_string(&study.path).unwrap_or_default(),
        limit: DESIGN_DAMAGE_LIMIT,
        totals: totals(&runs),
        missing: (1..=12).filter(|n| !present.contains(n)).collect(),
        curve: study
            .runs
            .first()
            .map(|r| curve_name(&r.plan))
            .unwrap_or_default(),
        runs,
        wall_s: started.elapsed().as_secs_f64(),
        jobs,
    };
    let json_path = study.dir.join("study.json");
    runner::write_atomically(
        &json_path,
        &serde_json::to_string_pretty(&result).expect("serializes"),
    )?;
    if !req.no_report {
        crate::report::write(&study.dir, &result)?;
    }
    if req.json {
        println!(
            "{}",
            serde_json::to_string_pretty(&result).expect("serializes")
        );
    } else {
        print_table(&result);
        eprintln!("brash study: {}", json_path.display());
        if !req.no_report {
            eprintln!(
                "brash study: report {}",
                study.dir.join("report.html").display()
            );
        }
    }
    Ok(ExitCode::SUCCESS)
}

/// The damage table of a study: one row per hot spot, one column per sub-condition, the total.
pub fn print_table(r: &StudyResult) {
    let mut header = format!("{:<9}", "hot spot");
    for run in &r.runs {
        header.push_str(&format!(" {:>10}", format!("sc{:02}", run.sub_condition)));
    }
    header.push_str(&format!(" {:>11} {:>12}", "total", "D < 0.5"));
    println!("{header}");
    for t in &r.totals {
        let mut row = format!("HS{:<7}", t.hot_spot_id);
        for run in &r.runs {
            let d = run.damage.iter().find(|d| d.hot_spot_id == t.hot_spot_id);
            row.push_str(&format!(
                " {:>10}",
                d.map_or("-".into(), |d| format!("{:.3e}", d.life_damage))
            ));
        }
        let verdict = if t.flags != 0 {
            "INVALID".to_string()
        } else if t.criterion_met {
            format!("met {:.1}x", t.margin)
        } else {
            "NOT met".into()
        };
        row.push_str(&format!(" {:>11.4e} {:>12}", t.total_damage, verdict));
        println!("{row}");
    }
    println!(
        "(life damage per sub-condition, Eq. 22, and their sum, Eq. 23; S-N curve {}; missing from Table 1: {})",
        r.curve,
        if r.missing.is_empty() {
            "none".to_string()
        } else {
            r.missing
                .iter()
                .map(|n| n.to_string())
                .collect::<Vec<_>>()
                .join(", ")
        }
    );
    let invalid: Vec<String> = r
        .totals
        .iter()
        .filter(|t| t.flags != 0)
        .map(|t| {
            format!(
                "HS{}: {}",
                t.hot_spot_id,
                brash_schemas::validity::describe(t.flags)
            )
        })
        .collect();
    if !invalid.is_empty() {
        println!(
            "INVALID: some damages come from stress histories outside the models' validity ({})",
            invalid.join("; ")
        );
    }
}
