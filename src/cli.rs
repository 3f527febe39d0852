//! Command-line definition and dispatch.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Parser, Subcommand};

use crate::error::CliError;

/// The default scene, run by `brash` (and `cargo run --release`) without a subcommand: the whole
/// chain (DEM, coupler, FEM, fatigue) on the small channel scene, a 12 m hull standing for the
/// paper's ship at a cost of about two minutes on two cores.
pub const DEFAULT_SCENE: &str = "launch/chain-small.toml";

#[derive(Parser)]
#[command(
    name = "brash",
    version,
    about = "Ice-induced fatigue damage of ships in brash ice channels (Zhang et al. 2024), as a recorded multi-process dataflow",
    long_about = "brash runs the stages of the method (fluid, DEM ice, coupler, FEM hull, fatigue) as separate \
processes that stream typed messages over iceoryx2 shared memory. Every recorded channel goes into one MCAP file \
per run, which Foxglove opens and any stage can be replayed from.\n\n\
Without a subcommand, brash runs the default scene (launch/chain-small.toml): the whole chain, DEM ice -> coupler -> FEM hull -> fatigue, on a 12 m hull in a brash ice channel, about two minutes on two cores.\n\n\
Exit codes: 0 success; 1 the run or the check failed; 2 bad input (nothing was started or overwritten)."
)]
struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
}

#[derive(Subcommand)]
enum Command {
    /// Run a scene: start every node and the recorder as separate processes.
    ///
    /// Shows progress (simulated time, real-time factor, ETA). Ctrl-C stops every process; the
    /// recording is kept as NAME.incomplete.mcap. If a node dies, brash stops the others within
    /// 2 s, names the node and exits with 1; a good recording from an earlier run is never
    /// overwritten by a failed one.
    ///
    /// Once the run starts, the nodes downstream of the DEM-coupler loop (FEM, fatigue,
    /// recorder) run at nice 19, so that on a machine with few cores they take what the loop
    /// leaves idle instead of preempting it; BRASH_BACKGROUND_NICE=N sets another value
    /// (0 ..= 19, 0 for none). Only the speed depends on it.
    Run {
        /// The launch file (TOML).
        #[arg(default_value = DEFAULT_SCENE)]
        launch: PathBuf,
        /// Write the recording here instead of the launch file's run.output.
        #[arg(long)]
        output: Option<PathBuf>,
        /// Change one key of the launch file for this run, checked like the file itself:
        /// `NODE.KEY=VALUE` sets `nodes.NODE.params.KEY` (dotted: `dem.scene.speed_kn=9`),
        /// `run.KEY=VALUE` a key of `[run]` (`run.duration_s=6`). The value is TOML (`5`,
        /// `"direct"`, `[1, 2]`) or else a string (`fem.method=direct`). Repeatable; the run
        /// records the launch file as changed.
        #[arg(long = "set", value_name = "NODE.KEY=VALUE")]
        set: Vec<String>,
        /// Print each node's process id as it starts.
        #[arg(long)]
        verbose: bool,
        /// Print the result as JSON on standard output (progress stays on standard error):
        /// {"scene", "recording", "sim_time_s", "wall_s", "nodes": [{"name", "cpu_s",
        /// "wall_s", "nice"}], "damage": [{"hot_spot_id", "sub_condition", "cycle_count",
        /// "max_range_pa", "window_damage", "life_scale", "life_damage", "ci95_relative",
        /// "flags", "valid", "validity", "criterion_met"}] (empty without a fatigue node)}.
        #[arg(long)]
        json: bool,
    },
    /// Replay a recording into one node: the unchanged node is fed its recorded inputs.
    ///
    /// The node's inputs must have been recorded exactly (record = "exact", decimate = 1). With
    /// --check, the node's fresh outputs are compared bit for bit with the recorded ones, step by
    /// step, and the first divergence is reported (channel, step, field, both values).
    Replay {
        /// The recording (MCAP).
        recording: PathBuf,
        /// The node to replay into (its name in the recorded run).
        #[arg(long)]
        into: String,
        /// Start of the replayed window, simulated seconds.
        #[arg(long)]
        from: Option<f64>,
        /// End of the replayed window, simulated seconds.
        #[arg(long)]
        to: Option<f64>,
        /// 0: as fast as possible (lossless); X: X times real time.
        #[arg(long, default_value_t = 0.0)]
        speed: f64,
        /// Compare the node's outputs with the recorded ones.
        #[arg(long)]
        check: bool,
        /// Record the replayed node's outputs here (default: a temporary file, removed). An
        /// existing file is refused unless --force.
        #[arg(long)]
        output: Option<PathBuf>,
        /// Replace an existing --output.
        #[arg(long, requires = "output")]
        force: bool,
        /// Set one of the replayed node's parameters, as under [nodes.NAME.params] in a launch
        /// file: KEY=VALUE, the key dotted (mean_stress.rule), the value TOML (5, 2.5e8,
        /// "D-air") or a bare word (curve=D-air). Repeatable; checked before anything starts.
        #[arg(long, value_name = "KEY=VALUE")]
        set: Vec<String>,
        /// A TOML file of the replayed node's parameters (applied before --set).
        #[arg(long, value_name = "FILE")]
        params: Option<PathBuf>,
        /// Print the result as JSON: {"node", "sim_time_s", "wall_s", "output" (or null),
        /// "check": null or {"result": "identical" | "diverged" | "nothing to compare",
        /// "channels", "messages", "divergence"}}.
        #[arg(long)]
        json: bool,
    },
    /// Show what a recording holds: channels, types, message counts, time range, metadata.
    Inspect {
        /// The recording (MCAP).
        recording: PathBuf,
        /// Export this channel as CSV: one row per message, `time [s]` then one column per
        /// item and field, named LABEL.field [unit] (`HS1.stress [Pa]`, `panel3.force.x [N]`),
        /// which `brash import` and `brash fatigue` read back unchanged.
        #[arg(long, value_name = "CHANNEL")]
        csv: Option<String>,
        /// With --csv: one row per item instead (sim_time_s, step, item, then the wire fields).
        #[arg(long, requires = "csv")]
        long: bool,
        /// Write the CSV to this file instead of standard output.
        #[arg(long, requires = "csv")]
        out: Option<PathBuf>,
        /// Print the summary as JSON: {"recording", "size_bytes", "run" (the run's metadata),
        /// "time_s" ([first, last], simulated), "channels": [{"topic", "schema", "messages",
        /// "first_s", "last_s", "record", "decimate"}], "metadata_records"}.
        #[arg(long, conflicts_with = "csv")]
        json: bool,
    },
    /// Import a measured time series (CSV) into a recording, to replay it into a node.
    ///
    /// The CSV has a header row; one column is time, the others are one hot spot each (hot
    /// spots numbered 1, 2, … in column order, or by their names HS1.stress, HS2.flags … as
    /// `brash inspect --csv hot_spot_stress` writes them, which reads back unchanged). Units in
    /// the header (`HS1 [MPa]`, `time [ms]`) or in a units row below it; `#` comments; quoted
    /// fields; `,`, `;` (with decimal commas) or tab. Each row becomes one message.
    Import {
        /// The CSV file (at most 512 MiB).
        csv: PathBuf,
        /// The recording to write (an existing file is refused unless --force).
        #[arg(long)]
        output: PathBuf,
        /// Replace an existing --output.
        #[arg(long)]
        force: bool,
        /// The channel to write (a HotSpotStress channel).
        #[arg(long, default_value = "hot_spot_stress")]
        channel: String,
        /// Name of the time column (without its unit; s unless the file says ms or min).
        #[arg(long, default_value = "time")]
        time_column: String,
        /// Unit of the value columns that state none (default MPa); a column's own unit wins, a
        /// different --unit is refused.
        #[arg(long, value_parser = ["Pa", "kPa", "MPa"])]
        unit: Option<String>,
        /// The CSV delimiter: one character, or `tab` (default: detected from the header line).
        #[arg(long, value_parser = brash_series::parse_delimiter)]
        delimiter: Option<u8>,
    },
    /// The fatigue stage on a CSV series: rainflow cycles, or damage.
    /// How the damage depends on the load interval (= the FEM step) and one other knob: the ice
    /// run once per seed at the finest interval, the FEM and fatigue stages in memory on it and on
    /// its coarser interval means; a table (change when halved, Richardson's estimate, the
    /// coarsest converged interval, 95 % intervals over sub-windows and seeds), converge.json and
    /// converge.svg (damage against interval) in the study's directory.
    Converge {
        /// The scene (a launch file with dem, coupler, fem and fatigue nodes).
        launch: PathBuf,
        /// Load intervals, s, comma-separated; each a whole multiple of the smallest.
        #[arg(
            long,
            default_value = "0.005,0.0025,0.001,0.0005,0.00025",
            value_delimiter = ','
        )]
        intervals: Vec<f64>,
        /// A second knob: NODE.KEY=V1,V2,… (values as JSON, or bare strings), e.g.
        /// `fem.damping_ratio=0.01,0.02,0.05` or `fem.integrator={"scheme":"generalized_alpha","spectral_radius":0.8}`
        /// (use `;` between values that hold commas). A FEM or fatigue key is varied in memory on the
        /// same ice; any other node's key by an ice run per value.
        #[arg(long)]
        vary: Option<String>,
        /// Seeds of the ice, comma-separated (default: the scene's).
        #[arg(long, value_delimiter = ',')]
        seeds: Vec<u64>,
        /// Count the damage from this simulated time on, s.
        #[arg(long, default_value_t = 0.0)]
        from: f64,
        /// Sub-windows for the confidence interval of each damage.
        #[arg(long, default_value_t = 4)]
        blocks: usize,
        /// Largest relative change on halving the interval that counts as converged.
        #[arg(long, default_value_t = 0.10)]
        tolerance: f64,
        /// Directory for the runs, converge.json and converge.svg (default: beside the scene's
        /// recording, NAME-converge/).
        #[arg(long)]
        dir: Option<PathBuf>,
        /// Print the whole result as JSON instead of the table.
        #[arg(long)]
        json: bool,
    },
    /// The assessment over Table 1's sub-conditions: one run per sub-condition, the total damage
    /// per hot spot (Eq. 23) and the report.
    ///
    /// The study file names a base scene (a launch file with a DEM and a fatigue node) and the
    /// sub-conditions (default: Table 1's twelve: 3, 6, 9, 12 kn x 50, 70, 90 %, 21 130 nmile
    /// each). brash writes one resolved launch file per sub-condition into the study's directory
    /// (the speed and concentration into the DEM's scene, the number into the fatigue node's
    /// sub_condition: they cannot disagree), runs them, each its own `brash run`, up to --jobs
    /// at once, and writes study.json and report.html / report.md. Resumable: a sub-condition
    /// whose recording is complete and was made from the same resolved plan is not run again, so
    /// an interrupted study is resumed by running the same command.
    ///
    /// Study file keys: [study] name, base, dir, sub_conditions, duration_s, seed; [fatigue]
    /// keys set on every run's fatigue node (e.g. user_curve); [rule] the rule-style method's
    /// inputs for the report (load_shape, load_scale_kn, impacts_per_nmile, curve, hot_spots =
    /// [{ id, frame_span_m, section_modulus_cm3, scf }]).
    Study {
        /// The study file (TOML).
        study: PathBuf,
        /// Runs at once (default: half the machine's cores, at least 1).
        #[arg(long)]
        jobs: Option<usize>,
        /// Only write the resolved launch files and list what is done and what would run.
        #[arg(long)]
        dry_run: bool,
        /// Do not write the report.
        #[arg(long)]
        no_report: bool,
        /// Re-assess from the study's recordings instead of running the ice again: `fem` plays
        /// each sub-condition's recorded hull mesh and bow panel loads into the base scene's FEM
        /// and fatigue nodes as they are now (a changed structure or S-N curve), into
        /// DIR/replay-fem/ (its own study.json and report). Unchanged, it reproduces the
        /// study's damage bit for bit.
        #[arg(long, value_name = "STAGE", value_parser = ["fem"])]
        replay_from: Option<String>,
        /// Submit the sub-conditions not done to Slurm as a job array (one task = one
        /// sub-condition's `brash run`) and a job depending on it that assembles the total and
        /// the report (`--collect`). The scripts are written to DIR/slurm/ first.
        #[arg(long, conflicts_with_all = ["dry_run", "status", "collect"])]
        slurm: bool,
        /// CPUs per Slurm task (the DEM's thread pool and the FEM: 2 by default).
        #[arg(long, default_value_t = 2, requires = "slurm")]
        slurm_cpus: usize,
        /// More arguments for sbatch, e.g. "--partition=long --time=04:00:00".
        #[arg(long, requires = "slurm", allow_hyphen_values = true)]
        sbatch_args: Option<String>,
        /// Show each sub-condition's state: done (with its wall time), queued or running in
        /// Slurm, or not done; and the assembling job's.
        #[arg(long, conflicts_with_all = ["dry_run", "collect"])]
        status: bool,
        /// Only assemble study.json and the report from complete recordings; fail naming the
        /// sub-conditions not done (what the Slurm array's dependent job runs).
        #[arg(long, conflicts_with = "dry_run")]
        collect: bool,
        /// Print study.json's content instead of the table: {"name", "runs": [{"sub_condition",
        /// "speed_kn", "concentration", "probability", "life_distance_nmile", "launch",
        /// "recording", "run_id", "wall_s", "reused", "damage": [DamageSummary]}], "missing",
        /// "totals": [{"hot_spot_id", "total_damage", "margin", "criterion_met", "flags"}],
        /// "limit", "curve", "wall_s", "jobs"} (damage dimensionless, stresses Pa, times s).
        #[arg(long)]
        json: bool,
    },
    /// Write a study's report (report.html and report.md with SVG figures) from its directory.
    ///
    /// The figures in the paper's order: the ice load history (Fig. 5), the mean ice load against
    /// speed beside FSICR's R_CH and Dubrovin (Fig. 6), the ice load amplitudes' PDF with Weibull
    /// and log-normal fits (Fig. 7), hot-spot stress histories (Fig. 9), mean stress against
    /// speed (Fig. 10), the damage table beside the paper's Table 2, the error rate against HS1
    /// (Fig. 11), the rule-style method beside the direct one (Fig. 12, when the study gives
    /// [rule]) and the D < 0.5 criterion; each run's settings and wall time.
    Report {
        /// The study's directory (holding study.json).
        dir: PathBuf,
    },
    /// Draw one instant of a recording as the Foxglove layout's 3D panel shows it: the hull, the
    /// ice pieces, the bow panels' load arrows and the hot spots coloured by stress, in plan and
    /// profile (SVG), from the recording's 3D views — for where Foxglove is not at hand.
    Frame {
        /// The recording (MCAP).
        recording: PathBuf,
        /// The instant, simulated seconds (default: the end).
        #[arg(long)]
        at: Option<f64>,
        /// The SVG to write.
        #[arg(long, default_value = "frame.svg")]
        out: PathBuf,
    },
    /// Salvage a damaged recording: every intact message into a new, complete MCAP file.
    ///
    /// Like `mcap recover`: chunks whose CRC does not match (a flipped bit), that do not
    /// decompress or do not parse are left out and counted; a file cut short or mis-framed is
    /// read up to where it breaks. A run killed mid-way leaves NAME.mcap.partial or
    /// NAME.incomplete.mcap: this makes a readable recording of what it had written.
    Recover {
        /// The damaged recording.
        input: PathBuf,
        /// The salvaged recording to write (must not exist, unless --force).
        output: PathBuf,
        /// Replace OUTPUT if it exists.
        #[arg(long)]
        force: bool,
        /// Print what was salvaged as JSON: {"input", "output", "messages_written", "channels",
        /// "intact_chunks", "damaged_chunks": [{"chunk", "why"}], "metadata_records",
        /// "data_section_damaged", "stopped"}.
        #[arg(long)]
        json: bool,
    },
    /// The fatigue stage on your own series (CSV): rainflow counting, distribution fits, damage,
    /// the total over sub-conditions, and the rule-style method.
    #[command(subcommand)]
    Fatigue(FatigueCommand),
    /// List the channel catalogue: every channel of the pipeline, its type and record policy.
    Channels {
        /// Print JSON instead: [{"name", "type", "producer", "consumers", "record", "doc"}].
        #[arg(long)]
        json: bool,
    },
    /// Print a shell completion script: `brash completions bash > ~/.local/share/bash-completion/completions/brash`
    /// (zsh: into a directory of $fpath as _brash; fish: ~/.config/fish/completions/brash.fish).
    Completions {
        /// The shell.
        shell: clap_complete::Shell,
    },
    /// Print the manual page (roff) of brash, or write one page per command into a directory:
    /// `brash man --dir ~/.local/share/man/man1`, then `man brash-study`.
    Man {
        /// Write brash.1 and brash-COMMAND.1 … here instead of printing brash.1.
        #[arg(long, value_name = "DIR")]
        dir: Option<PathBuf>,
    },
    /// Run a built-in node process (used by `brash run`; not for direct use).
    #[command(hide = true)]
    Node {
        /// The node kind.
        kind: String,
        /// --plan PLAN --node NAME --session TOKEN
        #[arg(trailing_var_arg = true, allow_hyphen_values = true)]
        args: Vec<String>,
    },
}

#[derive(Subcommand)]
enum FatigueCommand {
    /// Rainflow-count a column: prints the cycle list (range, mean, count, start, end).
    Count {
        #[command(flatten)]
        args: crate::fatigue_cli::CountArgs,
        /// Print a JSON array of {range, mean, count, start, end}.
        #[arg(long)]
        json: bool,
        /// Range bins of a range–mean matrix, lo,hi,n (printed to standard error).
        #[arg(long, requires = "mean_bins")]
        range_bins: Option<String>,
        /// Mean bins of the range–mean matrix, lo,hi,n.
        #[arg(long, requires = "range_bins")]
        mean_bins: Option<String>,
        /// Level bins of a from–to matrix, lo,hi,n (printed to standard error).
        #[arg(long)]
        from_to_bins: Option<String>,
    },
    /// Sum the damage of each hot spot over the sub-conditions of several runs (Eq. 23).
    Total {
        /// Recordings of runs with a fatigue node (one per sub-condition).
        #[arg(required = true)]
        recordings: Vec<std::path::PathBuf>,
        /// Print JSON instead: {"limit", "hot_spots": [{"hot_spot_id", "sub_conditions",
        /// "life_damage" (per sub-condition), "total_damage", "margin", "criterion_met"}],
        /// "sub_conditions_present", "sub_conditions_missing"} (sub-conditions of Table 1, 1–12;
        /// damage dimensionless).
        #[arg(long)]
        json: bool,
        /// Sum runs of different ships or structures anyway (by default they are refused: their
        /// recorded plans must show one hull and one FEM model).
        #[arg(long)]
        allow_mixed: bool,
    },
    /// Fit Weibull and log-normal distributions (maximum likelihood) to a column of amplitudes.
    Fit {
        /// The CSV file.
        series: std::path::PathBuf,
        /// The column (default: the first).
        #[arg(long)]
        column: Option<String>,
        /// Print JSON instead: {"column", "values", "weibull": {"shape", "scale",
        /// "log_likelihood", "ks_statistic", "ks_p_value"}, "lognormal": {"mu", "sigma", …},
        /// "better_fit"} (the scale in the column's unit).
        #[arg(long)]
        json: bool,
    },
    /// The simplified, rule-style assessment (for comparison with the chain, as the paper's
    /// Fig. 12 does): Weibull impact loads, an impact rate per nautical mile, beam-theory
    /// stress σ = SCF·F·l/(8 Z), one cycle per impact, the Weibull closed form on an S–N
    /// curve. Not Lloyd's Register's procedure (which is not public); its assumptions are
    /// printed with the result.
    Rule {
        #[command(flatten)]
        args: crate::fatigue_cli::RuleArgs,
        /// Print JSON instead: {"inputs", "curve", "stress_range_mpa": {"shape", "scale"},
        /// "stress_per_kn_mpa", "cycles", "life_damage", "limit", "criterion_met", "margin",
        /// "assumptions": […]}.
        #[arg(long)]
        json: bool,
    },
    /// Fatigue damage of a column: rainflow, optional Goodman correction, S-N curve, Miner.
    Damage {
        #[command(flatten)]
        args: crate::fatigue_cli::CountArgs,
        #[command(flatten)]
        damage: crate::fatigue_cli::DamageArgs,
        /// Print JSON instead: {"window_damage", "life_scale", "life_damage", "cycles",
        /// "largest_range_pa", "limit", "criterion_met", "margin"} (damage dimensionless,
        /// stresses in Pa).
        #[arg(long)]
        json: bool,
    },
}

/// A catalogue record policy as launch files spell it.
fn record_name(r: brash_schemas::DefaultRecord) -> &'static str {
    match r {
        brash_schemas::DefaultRecord::Exact => "exact",
        brash_schemas::DefaultRecord::View => "view",
        brash_schemas::DefaultRecord::ExactAndView => "exact+view",
        brash_schemas::DefaultRecord::Off => "off",
    }
}

/// `brash man`: the page of brash to standard output, or every command's page into `dir`.
fn man(dir: Option<&std::path::Path>) -> Result<ExitCode, CliError> {
    let cmd = <Cli as clap::CommandFactory>::command();
    match dir {
        None => {
            clap_mangen::Man::new(cmd)
                .render(&mut std::io::stdout())
                .map_err(|e| CliError::Failed(format!("writing the manual page: {e}")))?;
        }
        Some(dir) => {
            if !dir.is_dir() {
                return Err(CliError::Input(format!(
                    "--dir {}: not a directory (create it first)",
                    dir.display()
                )));
            }
            clap_mangen::generate_to(cmd, dir)
                .map_err(|e| CliError::Failed(format!("{}: {e}", dir.display())))?;
            eprintln!("brash: manual pages written to {}", dir.display());
        }
    }
    Ok(ExitCode::SUCCESS)
}

/// The default scene's text, built into the binary: `brash` run where `launch/chain-small.toml`
/// is not (an installed binary, another directory) runs this copy.
const DEFAULT_SCENE_TEXT: &str = include_str!("../launch/chain-small.toml");

/// The plan of `launch`; the built-in copy of the default scene when `launch` is the default
/// and no such file is here (its recording then goes to ./recordings/out/).
fn load_scene(launch: &std::path::Path, sets: &[String]) -> Result<brash_launch::Plan, CliError> {
    let here = std::env::current_dir()
        .map_err(|e| CliError::Input(format!("the current directory: {e}")))?;
    load_scene_in(launch, &here, sets)
}

/// [`load_scene`] with `here` as the current directory: the launch file (or, for the default
/// scene where there is none, the built-in copy) with the `brash run --set` changes applied.
fn load_scene_in(
    launch: &std::path::Path,
    here: &std::path::Path,
    sets: &[String],
) -> Result<brash_launch::Plan, CliError> {
    let path = here.join(launch);
    let text = if launch == std::path::Path::new(DEFAULT_SCENE) && !path.exists() {
        eprintln!(
            "brash: no {DEFAULT_SCENE} here: running the built-in copy of the default scene (recording into {})",
            here.join("recordings/out").display()
        );
        DEFAULT_SCENE_TEXT.to_string()
    } else {
        brash_launch::read_text(&path)?
    };
    if sets.is_empty() {
        return Ok(brash_launch::resolve_text(&path, &text)?);
    }
    let changed = crate::launch_edit::apply_sets(&text, &launch.display().to_string(), sets)?;
    brash_launch::resolve_text(&path, &changed).map_err(|e| {
        CliError::Input(format!(
            "{e} (in the launch file as changed by --set {}; line numbers are of the changed file)",
            sets.join(" --set ")
        ))
    })
}

/// Parses the command line and runs it.
pub fn run() -> Result<ExitCode, CliError> {
    let cli = Cli::parse();
    match cli.command.unwrap_or(Command::Run {
        launch: DEFAULT_SCENE.into(),
        output: None,
        set: Vec::new(),
        verbose: false,
        json: false,
    }) {
        Command::Run {
            launch,
            output,
            set,
            verbose,
            json,
        } => {
            let mut plan = load_scene(&launch, &set)?;
            crate::check::check_plan(&plan, &launch.display().to_string())?;
            if let Some(out) = output {
                if plan.output.is_none() {
                    return Err(CliError::Input(format!(
                        "{}: --output given, but the scene records nothing",
                        launch.display()
                    )));
                }
                plan.output = Some(std::path::absolute(&out).unwrap_or(out));
            }
            let outcome = crate::launcher::run_plan(
                &plan,
                &crate::launcher::Options {
                    verbose,
                    progress: true,
                },
            )?;
            eprintln!("brash: {}", outcome.summary());
            if json {
                println!("{:#}", crate::inspect::run_json(&outcome));
            } else if let Some(rec) = &outcome.recording {
                crate::inspect::print_damage(rec);
                crate::inspect::print_reports(rec);
            }
            Ok(ExitCode::SUCCESS)
        }
        Command::Replay {
            recording,
            into,
            from,
            to,
            speed,
            check,
            output,
            force,
            set,
            params,
            json,
        } => crate::replay::replay(&crate::replay::ReplayRequest {
            recording,
            into,
            from,
            to,
            speed,
            check,
            output,
            force,
            set,
            params_file: params,
            json,
        }),
        Command::Inspect {
            recording,
            csv,
            long,
            out,
            json,
        } => crate::inspect::inspect(
            &recording,
            csv.as_deref(),
            out.as_deref(),
            if long {
                crate::inspect::CsvLayout::Long
            } else {
                crate::inspect::CsvLayout::Wide
            },
            json,
        ),
        Command::Import {
            csv,
            output,
            force,
            channel,
            time_column,
            unit,
            delimiter,
        } => crate::import::import(&crate::import::ImportRequest {
            csv,
            output,
            channel,
            time_column,
            unit,
            delimiter,
            force,
        }),
        Command::Fatigue(FatigueCommand::Count {
            args,
            json,
            range_bins,
            mean_bins,
            from_to_bins,
        }) => {
            let bins = match (range_bins, mean_bins) {
                (Some(r), Some(m)) => Some((
                    crate::fatigue_cli::parse_bins(&r)?,
                    crate::fatigue_cli::parse_bins(&m)?,
                )),
                _ => None,
            };
            let from_to = from_to_bins
                .map(|b| crate::fatigue_cli::parse_bins(&b))
                .transpose()?;
            crate::fatigue_cli::count(&args, json, bins, from_to)
        }
        Command::Fatigue(FatigueCommand::Total {
            recordings,
            json,
            allow_mixed,
        }) => crate::fatigue_cli::total(&recordings, json, allow_mixed),
        Command::Fatigue(FatigueCommand::Fit {
            series,
            column,
            json,
        }) => crate::fatigue_cli::fit(&series, column.as_deref(), json),
        Command::Fatigue(FatigueCommand::Rule { args, json }) => {
            crate::fatigue_cli::rule(&args, json)
        }
        Command::Fatigue(FatigueCommand::Damage { args, damage, json }) => {
            crate::fatigue_cli::damage(&args, &damage, json)
        }
        Command::Converge {
            launch,
            intervals,
            vary,
            seeds,
            from,
            blocks,
            tolerance,
            dir,
            json,
        } => crate::converge::converge(&crate::converge::ConvergeRequest {
            launch,
            intervals_s: intervals,
            vary: vary.map(|v| crate::converge::parse_vary(&v)).transpose()?,
            seeds,
            from_s: from,
            blocks,
            tolerance,
            dir,
            json,
        }),
        Command::Study {
            study,
            jobs,
            dry_run,
            no_report,
            replay_from,
            slurm,
            slurm_cpus,
            sbatch_args,
            status,
            collect,
            json,
        } => crate::study::study(&crate::study::StudyRequest {
            file: study,
            jobs,
            dry_run,
            json,
            no_report,
            replay_from,
            slurm: slurm.then(|| crate::study::slurm::SlurmOptions {
                cpus_per_task: slurm_cpus,
                sbatch_args: sbatch_args
                    .map(|a| a.split_whitespace().map(String::from).collect())
                    .unwrap_or_default(),
            }),
            status,
            collect,
        }),
        Command::Report { dir } => crate::report::report(&dir),
        Command::Frame { recording, at, out } => crate::frame::frame(&recording, at, &out),
        Command::Recover {
            input,
            output,
            force,
            json,
        } => crate::inspect::recover(&input, &output, force, json),
        Command::Channels { json: true } => {
            let list: Vec<serde_json::Value> = brash_schemas::CATALOGUE
                .iter()
                .map(|c| {
                    serde_json::json!({
                        "name": c.name,
                        "type": c.message.name(),
                        "producer": c.producer,
                        "consumers": c.consumers,
                        "record": record_name(c.record),
                        "doc": c.doc,
                    })
                })
                .collect();
            println!("{:#}", serde_json::Value::Array(list));
            Ok(ExitCode::SUCCESS)
        }
        Command::Completions { shell } => {
            let mut cmd = <Cli as clap::CommandFactory>::command();
            clap_complete::generate(shell, &mut cmd, "brash", &mut std::io::stdout());
            Ok(ExitCode::SUCCESS)
        }
        Command::Man { dir } => man(dir.as_deref()),
        Command::Channels { json: false } => {
            println!(
                "{:<18} {:<15} {:<10} {:<22} {:<10} what",
                "channel", "type", "producer", "consumers", "record"
            );
            for c in brash_schemas::CATALOGUE {
                println!(
                    "{:<18} {:<15} {:<10} {:<22} {:<10} {}",
                    c.name,
                    c.message.name(),
                    c.producer,
                    c.consumers.join(","),
                    record_name(c.record),
                    c.doc
                );
            }
            Ok(ExitCode::SUCCESS)
        }
        Command::Node { kind, args } => Ok(crate::node::run(&kind, args)),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_default_scene_is_found_from_any_directory() {
        let empty = tempfile::tempdir().unwrap();
        let plan = load_scene_in(std::path::Path::new(DEFAULT_SCENE), empty.path(), &[]).unwrap();
        assert_eq!(plan.name, "chain-small");
        assert_eq!(
            plan.output.as_deref(),
            Some(
                empty
                    .path()
                    .join("recordings/out/chain-small.mcap")
                    .as_path()
            )
        );
        // In the repository it is the file itself, which the built-in copy is.
        let repo = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
        let file = load_scene_in(std::path::Path::new(DEFAULT_SCENE), repo, &[]).unwrap();
        assert_eq!(file.launch_text, plan.launch_text);
        assert_eq!(file.run_id, plan.run_id);
    }

    #[test]
    fn completions_and_man_pages_are_generated() {
        let mut cmd = <Cli as clap::CommandFactory>::command();
        let mut bash = Vec::new();
        clap_complete::generate(clap_complete::Shell::Bash, &mut cmd, "brash", &mut bash);
        let bash = String::from_utf8(bash).unwrap();
        assert!(
            bash.contains("complete -F _brash") && bash.contains("--replay-from"),
            "{bash}"
        );
        let dir = tempfile::tempdir().unwrap();
        man(Some(dir.path())).unwrap();
        let study = std::fs::read_to_string(dir.path().join("brash-study.1")).unwrap();
        assert!(
            study.contains(".TH brash-study") && study.contains("Resumable"),
            "{study}"
        );
        assert!(dir.path().join("brash-fatigue-rule.1").is_file());
    }
}
