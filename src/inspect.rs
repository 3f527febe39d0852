//! `brash inspect`: what a recording holds, and CSV export of a channel.

use std::io::Write;
use std::path::Path;
use std::process::ExitCode;

use brash_recording::{RUN_METADATA, Recording};
use serde_json::Value;

use crate::error::CliError;

/// Prints the summary of `path` (as JSON with `json`), or exports `csv_channel` as CSV.
pub fn inspect(
    path: &Path,
    csv_channel: Option<&str>,
    out: Option<&Path>,
    layout: CsvLayout,
    json: bool,
) -> Result<ExitCode, CliError> {
    let rec = Recording::open(path)?;
    match csv_channel {
        Some(channel) => export_csv(&rec, channel, out, layout),
        None if json => {
            println!("{:#}", summary_json(&rec));
            Ok(ExitCode::SUCCESS)
        }
        None => {
            print_summary(&rec);
            Ok(ExitCode::SUCCESS)
        }
    }
}

/// The summary as JSON: `{"recording", "size_bytes", "run": {…the run's metadata…},
/// "time_s": [first, last] (simulated), "channels": [{"topic", "schema", "messages", "first_s",
/// "last_s", "record", "decimate"}], "metadata_records": […]}`.
fn summary_json(rec: &Recording) -> Value {
    let size = std::fs::metadata(rec.path()).map(|m| m.len()).unwrap_or(0);
    let run: serde_json::Map<String, Value> = rec
        .metadata()
        .get(RUN_METADATA)
        .map(|m| {
            m.iter()
                .map(|(k, v)| (k.clone(), Value::String(v.clone())))
                .collect()
        })
        .unwrap_or_default();
    let ranges: Vec<_> = rec
        .channels()
        .iter()
        .filter_map(|c| c.time_range_ns)
        .collect();
    let time_s = match (
        ranges.iter().map(|r| r.0).min(),
        ranges.iter().map(|r| r.1).max(),
    ) {
        (Some(lo), Some(hi)) => serde_json::json!([lo as f64 * 1e-9, hi as f64 * 1e-9]),
        _ => Value::Null,
    };
    let channels: Vec<Value> = rec
        .channels()
        .iter()
        .map(|c| {
            let (a, b) = c
                .time_range_ns
                .map(|(a, b)| (Value::from(a as f64 * 1e-9), Value::from(b as f64 * 1e-9)))
                .unwrap_or((Value::Null, Value::Null));
            serde_json::json!({
                "topic": c.topic,
                "schema": c.schema_name,
                "messages": c.message_count,
                "first_s": a,
                "last_s": b,
                "record": c.metadata.get("brash.record"),
                "decimate": c.metadata.get("brash.decimate").and_then(|d| d.parse::<u64>().ok()),
            })
        })
        .collect();
    let other: Vec<&String> = rec
        .metadata()
        .keys()
        .filter(|k| k.as_str() != RUN_METADATA)
        .collect();
    serde_json::json!({
        "recording": rec.path().display().to_string(),
        "size_bytes": size,
        "run": run,
        "time_s": time_s,
        "channels": channels,
        "metadata_records": other,
    })
}

fn print_summary(rec: &Recording) {
    let size = std::fs::metadata(rec.path()).map(|m| m.len()).unwrap_or(0);
    println!(
        "recording  {} ({:.1} KiB)",
        rec.path().display(),
        size as f64 / 1024.0
    );
    if let Some(run) = rec.metadata().get(RUN_METADATA) {
        for key in [
            "scene",
            "seed",
            "run_id",
            "duration_s",
            "launch_path",
            "git_revision",
            "crate_versions",
        ] {
            if let Some(v) = run.get(key) {
                println!("{key:<10} {v}");
            }
        }
    }
    let all: Vec<_> = rec
        .channels()
        .iter()
        .filter_map(|c| c.time_range_ns)
        .collect();
    if let (Some(lo), Some(hi)) = (all.iter().map(|r| r.0).min(), all.iter().map(|r| r.1).max()) {
        println!(
            "time       {:.6} .. {:.6} s (simulated)",
            lo as f64 * 1e-9,
            hi as f64 * 1e-9
        );
    }
    println!();
    println!(
        "{:<22} {:<24} {:>9} {:>14} {:>14}  record",
        "topic", "schema", "messages", "first (s)", "last (s)"
    );
    for c in rec.channels() {
        let (a, b) = c
            .time_range_ns
            .map(|(a, b)| (a as f64 * 1e-9, b as f64 * 1e-9))
            .unwrap_or((0.0, 0.0));
        let record = match (
            c.metadata.get("brash.record"),
            c.metadata.get("brash.decimate"),
        ) {
            (Some(m), Some(d)) if d != "1" => format!("{m}, every {d}"),
            (Some(m), _) => m.clone(),
            _ => "-".into(),
        };
        println!(
            "{:<22} {:<24} {:>9} {:>14.6} {:>14.6}  {record}",
            c.topic, c.schema_name, c.message_count, a, b
        );
    }
    let other: Vec<_> = rec
        .metadata()
        .keys()
        .filter(|k| k.as_str() != RUN_METADATA)
        .collect();
    if !other.is_empty() {
        println!(
            "\nmetadata records: {}",
            other
                .iter()
                .map(|s| s.as_str())
                .collect::<Vec<_>>()
                .join(", ")
        );
    }
}

fn export_csv(
    rec: &Recording,
    channel: &str,
    out: Option<&Path>,
    layout: CsvLayout,
) -> Result<ExitCode, CliError> {
    let info = rec.channel(channel).ok_or_else(|| {
        let names: Vec<_> = rec
            .channels()
            .iter()
            .map(|c| c.name().to_string())
            .collect();
        CliError::Input(format!(
            "{}: no channel '{channel}' (channels: {})",
            rec.path().display(),
            names.join(", ")
        ))
    })?;
    if !info.schema_name.starts_with("brash.") {
        return Err(CliError::Input(format!(
            "{}: '{channel}' is a 3D view ({}); CSV export is for brash channels",
            rec.path().display(),
            info.schema_name
        )));
    }
    let mut sink: Box<dyn Write> = match out {
        Some(p) => Box::new(std::io::BufWriter::new(
            std::fs::File::create(p)
                .map_err(|e| CliError::Input(format!("{}: {e}", p.display())))?,
        )),
        None => Box::new(std::io::BufWriter::new(std::io::stdout().lock())),
    };
    let io = |e: std::io::Error| CliError::Failed(format!("writing CSV: {e}"));
    match write_rows(rec, info.id, layout, &mut sink) {
        // A closed pipe (`brash inspect … --csv X | head`) is the reader's choice, not an error.
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => Ok(ExitCode::SUCCESS),
        Err(e) => Err(io(e)),
        Ok(()) => Ok(ExitCode::SUCCESS),
    }
}

fn write_rows(
    rec: &Recording,
    channel_id: u16,
    layout: CsvLayout,
    sink: &mut dyn Write,
) -> std::io::Result<()> {
    match layout {
        CsvLayout::Long => write_long(rec, channel_id, sink),
        CsvLayout::Wide => write_wide(rec, channel_id, sink),
    }
}

/// How `inspect --csv` lays a channel out.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CsvLayout {
    /// One row per message: `time [s]`, then every item's fields as columns named
    /// `LABEL.field [unit]` (LABEL from the item's id: `HS3`, `panel12`, `piece7`, or none when
    /// a message has one item), padding (`reserved`) left out and `flags` only where some item
    /// has one set. What `brash import` and `brash fatigue` read back.
    Wide,
    /// One row per item: `sim_time_s, step, item`, then the item's fields by their wire names.
    Long,
}

fn write_long(rec: &Recording, channel_id: u16, sink: &mut dyn Write) -> std::io::Result<()> {
    let mut columns: Option<Vec<String>> = None;
    for m in rec.messages().filter(|m| m.channel_id == channel_id) {
        let v: Value = serde_json::from_slice(&m.data).map_err(std::io::Error::other)?;
        let header = &v["header"];
        for (index, item) in v["items"].as_array().into_iter().flatten().enumerate() {
            let mut fields = Vec::new();
            flatten(item, String::new(), &mut fields);
            if columns.is_none() {
                let names: Vec<String> = fields.iter().map(|(k, _)| k.clone()).collect();
                writeln!(sink, "sim_time_s,step,item,{}", names.join(","))?;
                columns = Some(names);
            }
            let values: Vec<&str> = fields.iter().map(|(_, v)| v.as_str()).collect();
            writeln!(
                sink,
                "{},{},{index},{}",
                header["sim_time_s"],
                header["step"],
                values.join(",")
            )?;
        }
    }
    sink.flush()
}

/// The label of an item in the wide layout, from its id field (whose key is returned too), or
/// its index.
fn item_label(
    item: &serde_json::Map<String, Value>,
    index: usize,
    items: usize,
) -> (String, Option<&'static str>) {
    for (key, prefix) in [
        ("hot_spot_id", "HS"),
        ("panel_id", "panel"),
        ("particle_id", "piece"),
    ] {
        if let Some(id) = item.get(key).and_then(Value::as_u64) {
            return (format!("{prefix}{id}"), Some(key));
        }
    }
    if items == 1 {
        (String::new(), None)
    } else {
        (format!("item{index}"), None)
    }
}

/// A wire field name's quantity and SI unit: `stress_pa` → (`stress`, `Pa`).
fn field_unit(field: &str) -> (&str, Option<&'static str>) {
    const SUFFIXES: [(&str, &str); 12] = [
        ("_rad_s", "rad/s"),
        ("_m_s", "m/s"),
        ("_nm", "N·m"),
        ("_pa", "Pa"),
        ("_kg", "kg"),
        ("_m2", "m²"),
        ("_m3", "m³"),
        ("_j", "J"),
        ("_n", "N"),
        ("_m", "m"),
        ("_s", "s"),
        ("_deg", "deg"),
    ];
    SUFFIXES
        .iter()
        .find_map(|(suffix, unit)| field.strip_suffix(suffix).map(|q| (q, Some(*unit))))
        .unwrap_or((field, None))
}

/// An item's fields as (column name without unit, unit, value), wire names made readable:
/// arrays of three as `.x .y .z`, `*_wxyz` as `.w .x .y .z`.
fn wide_fields(
    item: &serde_json::Map<String, Value>,
    (label, id_key): &(String, Option<&'static str>),
) -> Vec<WideCell> {
    let mut out = Vec::new();
    for (key, value) in item {
        if key == "reserved" || Some(key.as_str()) == *id_key {
            continue;
        }
        let (quantity, unit) = field_unit(key);
        let base = if label.is_empty() {
            quantity.to_string()
        } else {
            format!("{label}.{quantity}")
        };
        match value {
            Value::Array(a) => {
                let scalars = a.iter().all(|x| !x.is_array() && !x.is_object());
                let (base, axes): (String, &[&str]) = match (a.len(), base.strip_suffix("_wxyz")) {
                    (4, Some(b)) if scalars => (b.to_string(), &["w", "x", "y", "z"]),
                    (3, _) if scalars => (base.clone(), &["x", "y", "z"]),
                    _ => (base.clone(), &[]),
                };
                for (i, x) in a.iter().enumerate() {
                    let name = match axes.get(i) {
                        Some(axis) => format!("{base}.{axis}"),
                        None => format!("{base}[{i}]"),
                    };
                    let mut inner = Vec::new();
                    flatten(x, name, &mut inner);
                    for (n, v) in inner {
                        out.push((n, unit, serde_json::from_str(&v).unwrap_or(Value::Null)));
                    }
                }
            }
            v => out.push((base, unit, v.clone())),
        }
    }
    out
}

/// One cell of the wide layout: column name (without unit), unit, value.
type WideCell = (String, Option<&'static str>, Value);

/// One message's time and cells in the wide layout, items labelled.
fn wide_cells(data: &[u8]) -> std::io::Result<(String, Vec<WideCell>)> {
    let v: Value = serde_json::from_slice(data).map_err(std::io::Error::other)?;
    let items = v["items"].as_array().cloned().unwrap_or_default();
    let mut labels: Vec<_> = items
        .iter()
        .enumerate()
        .filter_map(|(i, item)| Some(item_label(item.as_object()?, i, items.len())))
        .collect();
    // Ids that repeat within a message (the triangles of one hull panel) label nothing: such
    // items are numbered instead, their id kept as a field.
    let unique: std::collections::HashSet<&String> = labels.iter().map(|l| &l.0).collect();
    if unique.len() < labels.len() {
        labels = (0..labels.len())
            .map(|i| (format!("item{i}"), None))
            .collect();
    }
    let cells = items
        .iter()
        .filter_map(Value::as_object)
        .zip(&labels)
        .flat_map(|(item, label)| wide_fields(item, label))
        .collect();
    Ok((v["header"]["sim_time_s"].to_string(), cells))
}

fn is_flags(name: &str) -> bool {
    name == "flags" || name.ends_with(".flags")
}

fn write_wide(rec: &Recording, channel_id: u16, sink: &mut dyn Write) -> std::io::Result<()> {
    // Two passes over the recording (which is in memory), so that no table is held: the first
    // finds the columns — the union over the messages, items come and go — and which flags
    // columns have a flag set somewhere (only those are written); the second writes the rows.
    let mut columns: Vec<(String, Option<&'static str>)> = Vec::new();
    let mut index: std::collections::HashMap<String, usize> = Default::default();
    let mut flags_set: std::collections::HashSet<usize> = Default::default();
    for m in rec.messages().filter(|m| m.channel_id == channel_id) {
        for (name, unit, value) in wide_cells(&m.data)?.1 {
            let col = *index.entry(name.clone()).or_insert_with(|| {
                columns.push((name.clone(), unit));
                columns.len() - 1
            });
            if is_flags(&name) && value.as_u64() != Some(0) {
                flags_set.insert(col);
            }
        }
    }
    let keep: Vec<usize> = (0..columns.len())
        .filter(|&c| !is_flags(&columns[c].0) || flags_set.contains(&c))
        .collect();
    let quote = |s: &str| {
        if s.contains([',', '"', '\n']) {
            format!("\"{}\"", s.replace('"', "\"\""))
        } else {
            s.to_string()
        }
    };
    let mut header = vec!["time [s]".to_string()];
    for &c in &keep {
        let (name, unit) = &columns[c];
        header.push(quote(&match unit {
            Some(u) => format!("{name} [{u}]"),
            None => name.clone(),
        }));
    }
    writeln!(sink, "{}", header.join(","))?;
    let mut line = vec![String::new(); columns.len()];
    for m in rec.messages().filter(|m| m.channel_id == channel_id) {
        let (time, cells) = wide_cells(&m.data)?;
        line.iter_mut().for_each(String::clear);
        for (name, _, v) in cells {
            line[index[&name]] = match v {
                Value::String(s) => quote(&s),
                v => v.to_string(),
            };
        }
        write!(sink, "{time}")?;
        for &c in &keep {
            write!(sink, ",{}", line[c])?;
        }
        writeln!(sink)?;
    }
    sink.flush()
}

fn flatten(v: &Value, path: String, out: &mut Vec<(String, String)>) {
    match v {
        Value::Object(map) => {
            for (k, x) in map {
                flatten(
                    x,
                    if path.is_empty() {
                        k.clone()
                    } else {
                        format!("{path}.{k}")
                    },
                    out,
                );
            }
        }
        Value::Array(items) => {
            for (i, x) in items.iter().enumerate() {
                flatten(x, format!("{path}[{i}]"), out);
            }
        }
        other => out.push((path, other.to_string())),
    }
}

/// Prints where the nodes' reports of a run are (NAME.fatigue.json, NAME.fem.json …, written
/// beside its recording) and how to look at the recording.
pub fn print_reports(recording: &Path) {
    let reports: Vec<String> = ["fatigue.json", "fem.json", "coupler.json"]
        .iter()
        .map(|ext| recording.with_extension(ext))
        .filter(|p| p.is_file())
        .map(|p| p.display().to_string())
        .collect();
    if !reports.is_empty() {
        println!("reports: {}", reports.join(", "));
    }
    println!(
        "recording: {} (open it in Foxglove; `brash inspect` lists its channels; `brash study` runs Table 1's sub-conditions of a scene with a report)",
        recording.display()
    );
}

/// A run's final damage per hot spot: the last message of its recording's `damage` channel
/// (what `fatigue total`, `study` and the run's table read).
pub fn final_damage(
    rec: &Recording,
) -> Result<Vec<brash_schemas::messages::DamageSummary>, CliError> {
    let path = rec.path().display();
    let info = rec
        .channel("damage")
        .filter(|c| c.is_complete())
        .ok_or_else(|| {
            CliError::Input(format!(
                "{path}: no exactly recorded 'damage' channel (a run with a fatigue node has one)"
            ))
        })?;
    let last = rec
        .messages()
        .filter(|m| m.channel_id == info.id)
        .last()
        .ok_or_else(|| CliError::Input(format!("{path}: the 'damage' channel is empty")))?;
    let msg = brash_schemas::envelope::decode::<brash_schemas::messages::DamageSummary>(&last.data)
        .map_err(|e| CliError::Input(format!("{path}: {e}")))?;
    Ok(msg.items)
}

/// `brash run --json`: the run's outcome and its final damage per hot spot.
pub fn run_json(outcome: &crate::launcher::Outcome) -> Value {
    let damage: Vec<Value> = outcome
        .recording
        .as_deref()
        .and_then(|p| Recording::open(p).ok())
        .and_then(|rec| final_damage(&rec).ok())
        .unwrap_or_default()
        .iter()
        .map(|d| {
            serde_json::json!({
                "hot_spot_id": d.hot_spot_id,
                "sub_condition": d.sub_condition,
                "cycle_count": d.cycle_count,
                "max_range_pa": d.max_range_pa,
                "window_damage": d.window_damage,
                "life_scale": d.life_scale,
                "life_damage": d.life_damage,
                "ci95_relative": d.ci95_relative,
                "flags": d.flags,
                "valid": d.flags == 0,
                "validity": brash_schemas::validity::describe(d.flags),
                "criterion_met": d.flags == 0
                    && d.life_damage < brash_fatigue::damage::DESIGN_DAMAGE_LIMIT,
            })
        })
        .collect();
    serde_json::json!({
        "scene": outcome.scene,
        "recording": outcome.recording,
        "sim_time_s": outcome.sim_time_s,
        "wall_s": outcome.wall_s,
        "nodes": outcome.nodes.iter().map(|n| serde_json::json!({
            "name": n.name, "cpu_s": n.cpu_s, "wall_s": n.wall_s, "nice": n.nice,
        })).collect::<Vec<_>>(),
        "damage": damage,
    })
}

/// Prints the damage table of a recording's `damage` channel, if it has one.
pub fn print_damage(path: &Path) {
    let Ok(rec) = Recording::open(path) else {
        return;
    };
    let Ok(items) = final_damage(&rec) else {
        return;
    };
    println!(
        "{:<9} {:>13} {:>10} {:>12} {:>14} {:>13} {:>8} {:>11}",
        "hot spot",
        "sub-condition",
        "cycles",
        "max range",
        "window damage",
        "life damage",
        "± 95 %",
        "D < 0.5"
    );
    let mut invalid = Vec::new();
    for d in &items {
        let verdict = if d.flags != 0 {
            invalid.push(format!(
                "HS{}: {}",
                d.hot_spot_id,
                brash_schemas::validity::describe(d.flags)
            ));
            "INVALID".to_string()
        } else if d.life_damage < brash_fatigue::damage::DESIGN_DAMAGE_LIMIT {
            format!(
                "met {:.0}x",
                brash_fatigue::damage::DESIGN_DAMAGE_LIMIT / d.life_damage
            )
        } else {
            "NOT met".to_string()
        };
        println!(
            "HS{:<7} {:>13} {:>10.1} {:>8.3} MPa {:>14.4e} {:>13.4e} {:>8} {:>11}",
            d.hot_spot_id,
            if d.sub_condition == 0 {
                "-".to_string()
            } else {
                d.sub_condition.to_string()
            },
            d.cycle_count,
            d.max_range_pa * 1e-6,
            d.window_damage,
            d.life_damage,
            if d.ci95_relative > 0.0 {
                format!("{:.0} %", 100.0 * d.ci95_relative)
            } else {
                "-".into()
            },
            verdict
        );
    }
    println!(
        "(± 95 %: the interval of each life damage from the spread of its window's sub-windows, each assessed alone)"
    );
    if !invalid.is_empty() {
        println!(
            "INVALID: these damages come from stress histories outside the models' validity ({}); see the nodes' messages and reports",
            invalid.join("; ")
        );
    }
}

/// `brash recover IN OUT`: every intact message of a damaged recording into a new one.
pub fn recover(
    input: &Path,
    output: &Path,
    force: bool,
    json: bool,
) -> Result<std::process::ExitCode, CliError> {
    if !input.is_file() {
        return Err(CliError::Input(format!(
            "{}: no such file",
            input.display()
        )));
    }
    if output.exists() && !force {
        return Err(CliError::Input(format!(
            "{} exists: give another output, or --force to replace it",
            output.display()
        )));
    }
    if std::path::absolute(input).ok() == std::path::absolute(output).ok() {
        return Err(CliError::Input(
            "the output is the input: give another output (the damaged file is kept)".into(),
        ));
    }
    // Written beside the output and renamed when complete: a failed recovery leaves nothing.
    let tmp = output.with_extension("mcap.recovering");
    let r = brash_recording::recover::recover(input, &tmp).map_err(|e| {
        let _ = std::fs::remove_file(&tmp);
        CliError::Failed(format!("recover: {e}"))
    })?;
    std::fs::rename(&tmp, output)
        .map_err(|e| CliError::Failed(format!("cannot write {}: {e}", output.display())))?;
    let s = &r.salvage;
    if json {
        let v = serde_json::json!({
            "input": input,
            "output": output,
            "messages_written": r.messages_written,
            "channels": r.channels,
            "intact_chunks": s.intact_chunks,
            "damaged_chunks": s.damaged_chunks.iter().map(|(k, why)| serde_json::json!({"chunk": k, "why": why})).collect::<Vec<_>>(),
            "metadata_records": s.metadata_records,
            "data_section_damaged": s.data_section_damaged,
            "stopped": s.stopped,
        });
        println!("{v:#}");
    } else {
        println!(
            "{}: {} messages on {} channels salvaged into {} ({} intact chunks, {} damaged, {} metadata records)",
            input.display(),
            r.messages_written,
            r.channels,
            output.display(),
            s.intact_chunks,
            s.damaged_chunks.len(),
            s.metadata_records
        );
        for (k, why) in &s.damaged_chunks {
            println!("  chunk {k} left out: {why}");
        }
        if let Some(why) = &s.stopped {
            println!("  read up to where it breaks: {why}");
        }
        if s.data_section_damaged {
            println!(
                "  the data section's CRC did not match: a metadata record or an index was damaged (the metadata kept may be among it)"
            );
        }
    }
    Ok(std::process::ExitCode::SUCCESS)
}
