//! `brash import`: a measured time series (CSV) into a recording, replayable into a node.

use std::collections::BTreeMap;
use std::path::PathBuf;
use std::process::ExitCode;

use brash_launch::{ChannelPlan, NodeLaunch, NodePlan, Overflow, Plan, RecordMode, RecordPlan};
use brash_recording::{Completion, RUN_METADATA, RecordingWriter};
use brash_schemas::messages::HotSpotStress;
use brash_schemas::{MessageHeader, MessageType, catalogue_entry, envelope};

use crate::error::CliError;

/// What to import.
pub struct ImportRequest {
    /// The CSV file.
    pub csv: PathBuf,
    /// The recording to write.
    pub output: PathBuf,
    /// The channel.
    pub channel: String,
    /// The time column.
    pub time_column: String,
    /// Unit of the value columns without a unit of their own: Pa, kPa or MPa (default MPa).
    pub unit: Option<String>,
    /// The CSV delimiter (`None`: detected).
    pub delimiter: Option<u8>,
    /// Replace an existing output.
    pub force: bool,
}

/// Name of the node that stands for the measurement in the recording's plan.
const SOURCE_NODE: &str = "measurement";

/// Imports the series.
pub fn import(req: &ImportRequest) -> Result<ExitCode, CliError> {
    let file = req.csv.display().to_string();
    let bad = |m: String| CliError::Input(format!("{file}: {m}"));
    if let Some(c) = catalogue_entry(&req.channel)
        && c.message != MessageType::HotSpotStress
    {
        return Err(bad(format!(
            "--channel {}: carries {}, but import writes HotSpotStress (measured stresses)",
            req.channel, c.message
        )));
    }
    if let Some(u) = &req.unit
        && brash_series::stress_scale(u).is_none()
    {
        return Err(bad(format!("--unit {u}: allowed Pa, kPa, MPa")));
    }
    if req.output.exists() && !req.force {
        return Err(CliError::Input(format!(
            "--output {} exists: give another file, or --force to replace it",
            req.output.display()
        )));
    }
    let series = brash_series::read_csv(
        &req.csv,
        &brash_series::CsvOptions {
            time_column: Some(&req.time_column),
            delimiter: req.delimiter,
        },
    )?;
    let columns = hot_spot_columns(&req.csv, &series)?;
    let mut scales = Vec::with_capacity(columns.len());
    let mut units = Vec::with_capacity(columns.len());
    for c in &columns {
        let (scale, unit) =
            brash_series::column_stress_scale(&req.csv, &series, c.stress, req.unit.as_deref())?;
        check_column_magnitudes(&req.csv, &series, c.stress, scale, &unit)?;
        scales.push(scale);
        units.push(unit);
    }
    let rows: Vec<(f64, Vec<HotSpotStress>)> = series
        .time
        .iter()
        .enumerate()
        .map(|(r, &t)| {
            let items = columns
                .iter()
                .zip(&scales)
                .map(|(c, &scale)| HotSpotStress {
                    hot_spot_id: c.id,
                    flags: c.flags.map(|f| series.columns[f][r] as u32).unwrap_or(0),
                    stress_pa: series.columns[c.stress][r] * scale,
                })
                .collect();
            (t, items)
        })
        .collect();
    let text = std::fs::read_to_string(&req.csv).map_err(|e| bad(e.to_string()))?;

    let plan = import_plan(
        req,
        &text,
        columns.len(),
        rows.last().map(|r| r.0).unwrap_or(0.0),
    );
    let out = std::path::absolute(&req.output).unwrap_or_else(|_| req.output.clone());
    let fail = |e: brash_recording::WriterError| CliError::Failed(e.to_string());
    let mut writer = RecordingWriter::create(&out).map_err(fail)?;
    let mut meta = BTreeMap::new();
    meta.insert(
        "plan".into(),
        serde_json::to_string(&plan).expect("serializes"),
    );
    meta.insert("scene".into(), plan.name.clone());
    meta.insert("imported_from".into(), file.clone());
    meta.insert(
        "columns".into(),
        columns
            .iter()
            .map(|c| format!("HS{} = {}", c.id, series.names[c.stress]))
            .collect::<Vec<_>>()
            .join(", "),
    );
    meta.insert(
        "unit".into(),
        format!("{} (stored in Pa)", units.join(", ")),
    );
    meta.insert("git_revision".into(), env!("BRASH_GIT_REVISION").into());
    writer.write_metadata(RUN_METADATA, meta).map_err(fail)?;
    let id = writer
        .add_exact_channel(&req.channel, MessageType::HotSpotStress, 1)
        .map_err(fail)?;
    for (step, (t, items)) in rows.iter().enumerate() {
        let header = MessageHeader {
            run_id: plan.run_id,
            step: step as u64,
            sim_time_s: *t,
            end_of_stream: false,
        };
        let data = envelope::encode(&header, items).map_err(|e| CliError::Failed(e.to_string()))?;
        writer.write(id, &header, &data).map_err(fail)?;
    }
    let path = writer.finish(Completion::Complete).map_err(fail)?;
    eprintln!(
        "brash: imported {} rows x {} hot spots ({} .. {} s) into {} on channel '{}'",
        rows.len(),
        columns.len(),
        rows[0].0,
        rows.last().unwrap().0,
        path.display(),
        req.channel
    );
    Ok(ExitCode::SUCCESS)
}

fn import_plan(req: &ImportRequest, text: &str, hot_spots: usize, end_s: f64) -> Plan {
    let mut plan = Plan {
        launch_path: std::path::absolute(&req.csv).unwrap_or_else(|_| req.csv.clone()),
        launch_text: String::new(),
        name: "import".into(),
        seed: 0,
        duration_s: end_s.max(f64::MIN_POSITIVE),
        output: None,
        run_id: 0,
        scene: None,
        base_dir: Default::default(),
        nodes: vec![NodePlan {
            name: SOURCE_NODE.into(),
            launch: NodeLaunch::Builtin("player".into()),
            inputs: vec![],
            outputs: vec![req.channel.clone()],
            params: serde_json::json!({}),
        }],
        channels: vec![ChannelPlan {
            name: req.channel.clone(),
            message: MessageType::HotSpotStress,
            producer: SOURCE_NODE.into(),
            consumers: vec![],
            buffer: 64,
            history: 0,
            overflow: Overflow::Block,
            record: RecordPlan {
                mode: RecordMode::Exact,
                decimate: 1,
                view_max_objects: 1,
                view_decimate: 1,
            },
            max_items: hot_spots as u32,
        }],
    };
    // The run id of an import is a hash of the imported text, so re-importing gives the same id.
    plan.run_id = brash_launch::fnv1a_64(text.as_bytes());
    plan
}

/// The largest |stress| a series may hold, Pa: a thousand times any structural steel's
/// strength. Beyond it the value is not a stress (and ranges of such values overflow).
pub const MAX_STRESS_PA: f64 = 1e12;

/// Refuses a value of any column whose magnitude in Pa (`value × scale`) passes
/// [`MAX_STRESS_PA`], naming its row (the file's line) and column.
pub fn check_stress_magnitudes(
    file: &std::path::Path,
    series: &brash_series::Series,
    scale: f64,
    unit: &str,
) -> Result<(), CliError> {
    (0..series.columns.len())
        .try_for_each(|k| check_column_magnitudes(file, series, k, scale, unit))
}

/// [`check_stress_magnitudes`] for column `k`.
pub fn check_column_magnitudes(
    file: &std::path::Path,
    series: &brash_series::Series,
    k: usize,
    scale: f64,
    unit: &str,
) -> Result<(), CliError> {
    let column = &series.columns[k];
    if let Some(r) = column.iter().position(|v| {
        (v * scale).abs().partial_cmp(&MAX_STRESS_PA) != Some(std::cmp::Ordering::Less)
    }) {
        return Err(CliError::Input(format!(
            "{}: row {}, column '{}': {:e} {unit} is beyond any stress (|value| < {:e} Pa allowed)",
            file.display(),
            series.lines[r],
            series.names[k],
            column[r],
            MAX_STRESS_PA
        )));
    }
    Ok(())
}

/// One hot spot of an imported series: its id, its stress column, its flags column if any.
struct HotSpotColumn {
    id: u32,
    stress: usize,
    flags: Option<usize>,
}

/// The hot spots of a series. Columns named as `brash inspect --csv` writes them
/// (`HS3.stress`, `HS3.flags`) keep their hot spot's id and flags; otherwise each column is
/// one hot spot, numbered 1, 2 … in column order.
fn hot_spot_columns(
    file: &std::path::Path,
    series: &brash_series::Series,
) -> Result<Vec<HotSpotColumn>, CliError> {
    let labelled = |name: &str, field: &str| -> Option<u32> {
        name.strip_prefix("HS")?.strip_suffix(field)?.parse().ok()
    };
    let wide: Vec<Option<u32>> = series
        .names
        .iter()
        .map(|n| labelled(n, ".stress"))
        .collect();
    if wide.iter().all(Option::is_none) {
        return Ok((0..series.names.len())
            .map(|k| HotSpotColumn {
                id: k as u32 + 1,
                stress: k,
                flags: None,
            })
            .collect());
    }
    let mut columns: Vec<HotSpotColumn> = Vec::new();
    for (k, name) in series.names.iter().enumerate() {
        if let Some(id) = wide[k] {
            columns.push(HotSpotColumn {
                id,
                stress: k,
                flags: None,
            });
        } else if labelled(name, ".flags").is_none() {
            return Err(CliError::Input(format!(
                "{}: column '{name}' is neither HSn.stress nor HSn.flags, as the other columns are",
                file.display()
            )));
        }
    }
    for (k, name) in series.names.iter().enumerate() {
        if let Some(id) = labelled(name, ".flags") {
            let c = columns.iter_mut().find(|c| c.id == id).ok_or_else(|| {
                CliError::Input(format!(
                    "{}: column '{name}': no HS{id}.stress column",
                    file.display()
                ))
            })?;
            if series.columns[k]
                .iter()
                .any(|&f| f < 0.0 || f.fract() != 0.0 || f > u32::MAX as f64)
            {
                return Err(CliError::Input(format!(
                    "{}: column '{name}': flags are whole numbers from 0 to {}",
                    file.display(),
                    u32::MAX
                )));
            }
            c.flags = Some(k);
        }
    }
    Ok(columns)
}
