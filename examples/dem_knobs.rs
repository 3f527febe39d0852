//! The DEM's speed knobs on the paper's scene: each whole run's wall time against its damage
//! and peak stress range at every hot spot, beside the reference run (the finest setting).
//!
//! ```text
//! cargo run --release --example dem_knobs -- add TABLE.json "LABEL" RUN.json
//! cargo run --release --example dem_knobs -- plot TABLE.json OUT.svg
//! ```
//!
//! `add` appends one run to the table (created if missing) from what `brash run --json`
//! printed for it (its wall time, and per hot spot the life damage, the largest stress range
//! and the damage's 95 % interval); the table's first run is the reference. `plot` prints the
//! table in Markdown — each run's error against the reference beside the reference's own 95 %
//! interval, which says how much of a DEM knob's "error" is the window's statistics (a DEM
//! run is chaotic: any change gives another realization of the ice) — and draws the
//! speed-against-error plot (`brash::plots::speed_against_error`).

use std::path::Path;

use brash::plots::{SpeedError, SpeedErrorLabels, speed_against_error};
use serde::{Deserialize, Serialize};

/// One run of the scene.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct Run {
    /// The setting, as the legend names it.
    label: String,
    /// Wall time of the whole run (`brash run`), s.
    wall_s: f64,
    /// Per hot spot (HS1, HS2, …): life damage.
    life_damage: Vec<f64>,
    /// Per hot spot: the largest stress range, Pa.
    max_range_pa: Vec<f64>,
    /// Per hot spot: the damage's 95 % interval, relative (null where the run gave none).
    ci95_relative: Vec<Option<f64>>,
    /// Whether every hot spot's result was valid.
    valid: bool,
    /// Where the figures come from when not from a run's output as `add` wrote them.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    note: Option<String>,
}

/// The table: runs of one scene, the first the reference.
#[derive(Debug, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct Table {
    /// What the runs are (the plot's title).
    title: String,
    /// Runs, the reference first.
    runs: Vec<Run>,
}

fn read_json<T: for<'a> Deserialize<'a>>(path: &Path) -> T {
    let text = std::fs::read_to_string(path)
        .unwrap_or_else(|e| panic!("{}: cannot read: {e}", path.display()));
    serde_json::from_str(&text).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// One run from `brash run --json`'s output.
fn run_from_output(label: &str, path: &Path) -> Run {
    let out: serde_json::Value = read_json(path);
    let wall_s = out["wall_s"].as_f64().expect("wall_s");
    let mut damage: Vec<&serde_json::Value> = out["damage"]
        .as_array()
        .expect("damage (a run with a fatigue node)")
        .iter()
        .collect();
    damage.sort_by_key(|d| d["hot_spot_id"].as_u64());
    let field = |d: &serde_json::Value, key: &str| d[key].as_f64();
    Run {
        label: label.to_string(),
        wall_s,
        life_damage: damage
            .iter()
            .map(|d| field(d, "life_damage").expect("life_damage"))
            .collect(),
        max_range_pa: damage
            .iter()
            .map(|d| field(d, "max_range_pa").expect("max_range_pa"))
            .collect(),
        ci95_relative: damage.iter().map(|d| field(d, "ci95_relative")).collect(),
        valid: damage.iter().all(|d| d["valid"].as_bool() == Some(true)),
        note: None,
    }
}

/// Each of `values` relative to its `reference`: (value − reference) / reference.
fn relative(values: &[f64], reference: &[f64]) -> Vec<f64> {
    values
        .iter()
        .zip(reference)
        .map(|(v, r)| (v - r) / r)
        .collect()
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    match args.iter().map(String::as_str).collect::<Vec<_>>()[..] {
        ["add", table, label, run] => {
            let path = Path::new(table);
            let mut t: Table = if path.exists() {
                read_json(path)
            } else {
                Table {
                    title: "DEM settings on the paper's 300 s sub-condition".into(),
                    ..Table::default()
                }
            };
            t.runs.push(run_from_output(label, Path::new(run)));
            let text = serde_json::to_string_pretty(&t).expect("table") + "\n";
            std::fs::write(path, text).expect("write the table");
        }
        ["plot", table, svg] => {
            let t: Table = read_json(Path::new(table));
            let (reference, others) = t.runs.split_first().expect("a reference run");
            let hot_spots = reference.life_damage.len();
            println!(
                "| setting | wall s | life damage {} | damage vs reference | peak range vs reference | valid |",
                (1..=hot_spots)
                    .map(|k| format!("HS{k}"))
                    .collect::<Vec<_>>()
                    .join(" / ")
            );
            println!("|---|---|---|---|---|---|");
            let percent = |v: &[f64]| {
                v.iter()
                    .map(|x| format!("{:+.0} %", 100.0 * x))
                    .collect::<Vec<_>>()
                    .join(" / ")
            };
            let mut points = Vec::new();
            for run in t.runs.iter() {
                let damage = relative(&run.life_damage, &reference.life_damage);
                let peak = relative(&run.max_range_pa, &reference.max_range_pa);
                println!(
                    "| {} | {:.0} | {} | {} | {} | {} |",
                    run.label,
                    run.wall_s,
                    run.life_damage
                        .iter()
                        .map(|d| format!("{d:.3e}"))
                        .collect::<Vec<_>>()
                        .join(" / "),
                    percent(&damage),
                    percent(&peak),
                    if run.valid { "yes" } else { "**no**" }
                );
                if !std::ptr::eq(run, reference) {
                    points.push(SpeedError {
                        label: run.label.clone(),
                        wall_s: run.wall_s,
                        damage_error: damage.iter().map(|x| x.abs()).collect(),
                        peak_error: peak.iter().map(|x| x.abs()).collect(),
                    });
                }
            }
            let ci: Vec<String> = reference
                .ci95_relative
                .iter()
                .map(|c| c.map_or("–".into(), |c| format!("±{:.0} %", 100.0 * c)))
                .collect();
            println!(
                "\nThe reference's own 95 % interval of the damage: {}.",
                ci.join(" / ")
            );
            let reference_label = format!("reference ({})", reference.label);
            let labels = SpeedErrorLabels {
                wall: "wall time of the whole run (brash run, every node a process), s",
                error: "|difference| from the reference, fraction (filled: damage, open: peak range)",
                reference: &reference_label,
            };
            if others.is_empty() {
                eprintln!("only the reference: no plot");
                return;
            }
            speed_against_error(&points, reference.wall_s, &t.title, labels, Path::new(svg))
                .expect("plot");
            eprintln!("plot: {svg}");
        }
        _ => {
            eprintln!(
                "usage: dem_knobs add TABLE.json LABEL RUN.json | dem_knobs plot TABLE.json OUT.svg"
            );
            std::process::exit(2);
        }
    }
}
