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
    /// Unit of the values: Pa, kPa or MPa.
    pub unit: String,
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
    let scale = match req.unit.as_str() {
        "Pa" => 1.0,
        "kPa" => 1e3,
        "MPa" => 1e6,
        other => return Err(bad(format!("--unit {other}: allowed Pa, kPa, MPa"))),
    };
    let series = crate::series::read_csv(&req.csv, Some(&req.time_column))?;
    check_stress_magnitudes(&req.csv, &series, scale, &req.unit)?;
    let rows: Vec<(f64, Vec<HotSpotStress>)> = series
        .time
        .iter()
        .enumerate()
        .map(|(r, &t)| {
            let items = (0..series.columns.len())
                .map(|k| HotSpotStress {
                    hot_spot_id: k as u32 + 1,
                    flags: 0,
                    stress_pa: series.columns[k][r] * scale,
                })
                .collect();
            (t, items)
        })
        .collect();
    let text = std::fs::read_to_string(&req.csv).map_err(|e| bad(e.to_string()))?;
    let value_cols: Vec<usize> = (0..series.columns.len()).collect();
    let names = &series.names;

    let plan = import_plan(
        req,
        &text,
        value_cols.len(),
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
        value_cols
            .iter()
            .enumerate()
            .map(|(k, &c)| format!("HS{} = {}", k + 1, names[c]))
            .collect::<Vec<_>>()
            .join(", "),
    );
    meta.insert("unit".into(), format!("{} (stored in Pa)", req.unit));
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
        value_cols.len(),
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

/// Refuses a value whose magnitude in Pa (`value × scale`) passes [`MAX_STRESS_PA`], naming its
/// row (the header is row 1) and column.
pub fn check_stress_magnitudes(
    file: &std::path::Path,
    series: &crate::series::Series,
    scale: f64,
    unit: &str,
) -> Result<(), CliError> {
    for (k, column) in series.columns.iter().enumerate() {
        if let Some(r) = column.iter().position(|v| {
            (v * scale).abs().partial_cmp(&MAX_STRESS_PA) != Some(std::cmp::Ordering::Less)
        }) {
            return Err(CliError::Input(format!(
                "{}: row {}, column '{}': {:e} {unit} is beyond any stress (|value| < {:e} Pa allowed)",
                file.display(),
                r + 2,
                series.names[k],
                column[r],
                MAX_STRESS_PA
            )));
        }
    }
    Ok(())
}
