//! `brash converge`: how the damage per hot spot depends on the numerical knobs of a scene.
//!
//! For each seed the scene's ice is run once (DEM, coupler and fluid as the launch file has
//! them, every node its own process) at the finest load interval asked; the FEM and fatigue
//! stages then run in memory ([`crate::assess`]) on that load and on the same load averaged
//! over 2, 4 … intervals — exactly the interval means the DEM would publish at the coarser
//! interval with the same motion — so the load interval (= the FEM step) is varied alone. A
//! second knob can be varied beside it (`--vary fem.damping_ratio=0.01,0.02,0.05`): a FEM or
//! fatigue parameter in memory on the same ice, any other node's parameter by a run of the ice
//! per value.
//!
//! The output, per setting: each hot spot's life damage, peak stress and validity; the change
//! when the interval is halved; Richardson's estimate of the converged damage where three
//! intervals show a clean order; the coarsest interval whose damage changes by less than the
//! tolerance when halved; over the sub-windows (and the seeds) a 95 % confidence interval. The
//! table on stdout (`--json`: the whole result), `converge.json` and a plot of damage against
//! interval (`converge.svg`) in the study's directory.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use brash_fatigue::params::FatigueParams;
use brash_fem::params::FemParams;
use brash_fem::stage::FemModel;
use serde::Serialize;

use crate::assess::{RecordedLoads, TailResult, assess};
use crate::error::CliError;

/// What to study.
#[derive(Debug, Clone)]
pub struct ConvergeRequest {
    /// The scene.
    pub launch: PathBuf,
    /// Load intervals (= FEM steps), s; each a whole multiple of the smallest.
    pub intervals_s: Vec<f64>,
    /// A second knob: node, dotted key, values (JSON or bare strings).
    pub vary: Option<(String, String, Vec<serde_json::Value>)>,
    /// Seeds (the scene's own when empty).
    pub seeds: Vec<u64>,
    /// Count the damage from this time on, s (skips the approach to the ice).
    pub from_s: f64,
    /// Sub-windows for the confidence interval.
    pub blocks: usize,
    /// Largest relative change when the interval is halved that counts as converged.
    pub tolerance: f64,
    /// Where runs, tables and the plot go.
    pub dir: Option<PathBuf>,
    /// Print the whole result as JSON.
    pub json: bool,
}

/// One row: a setting's assessment.
#[derive(Debug, Clone, Serialize)]
pub struct Row {
    /// Seed of the ice run.
    pub seed: u64,
    /// The varied knob's value ("" when none).
    pub variant: String,
    /// The assessment.
    pub result: TailResult,
}

/// Per hot spot and variant, over the intervals.
#[derive(Debug, Clone, Serialize)]
pub struct HotSpotConvergence {
    /// The varied knob's value.
    pub variant: String,
    /// Hot spot.
    pub hot_spot_id: u32,
    /// Intervals, s, finest first.
    pub intervals_s: Vec<f64>,
    /// Life damage at each (mean over seeds).
    pub life_damage: Vec<f64>,
    /// Relative change to the next finer interval (none for the finest).
    pub change_to_finer: Vec<Option<f64>>,
    /// Observed order p and Richardson's estimate D∞ from the three finest intervals, when the
    /// changes shrink geometrically (0.5 ≤ p ≤ 4).
    pub richardson: Option<(f64, f64)>,
    /// Over the seeds at the finest interval: mean and 95 % half-width (relative), with ≥ 2 seeds.
    pub seeds_ci95_relative: Option<f64>,
}

/// The whole study.
#[derive(Debug, Clone, Serialize)]
pub struct Study {
    /// The scene.
    pub launch: PathBuf,
    /// Every assessment.
    pub rows: Vec<Row>,
    /// Per hot spot and variant.
    pub convergence: Vec<HotSpotConvergence>,
    /// The coarsest interval whose damage changes by less than the tolerance when halved, at
    /// every hot spot and for every finer pair too (per variant).
    pub converged_interval_s: Vec<(String, Option<f64>)>,
    /// The tolerance.
    pub tolerance: f64,
    /// Wall time of each ice run, s.
    pub ice_runs_wall_s: Vec<f64>,
}

fn input(msg: String) -> CliError {
    CliError::Input(msg)
}

/// A launch file's TOML with `changes` applied: (node, dotted key under its params, value).
fn derived_launch(
    text: &str,
    file: &str,
    changes: &[(String, String, toml::Value)],
    output: &Path,
    name: &str,
    seed: u64,
    drop_tail: bool,
) -> Result<String, CliError> {
    let mut doc: toml::Table =
        toml::from_str(text).map_err(|e| input(format!("{file}: {}", e.message())))?;
    let run = doc
        .get_mut("run")
        .and_then(|r| r.as_table_mut())
        .ok_or_else(|| input(format!("{file}: no [run] table")))?;
    run.insert(
        "output".into(),
        toml::Value::String(output.display().to_string()),
    );
    run.insert("name".into(), toml::Value::String(name.into()));
    run.insert("seed".into(), toml::Value::Integer(seed as i64));
    for (node, key, value) in changes {
        crate::launch_edit::set_node_param(&mut doc, file, node, key, value.clone())?;
    }
    if drop_tail {
        // The FEM and fatigue run in memory: the ice run needs only the loads.
        let nodes = doc
            .get_mut("nodes")
            .and_then(|n| n.as_table_mut())
            .expect("checked");
        let tail: Vec<String> = nodes
            .iter()
            .filter(|(_, n)| {
                matches!(
                    n.get("kind").and_then(|k| k.as_str()),
                    Some("fem" | "fatigue")
                )
            })
            .map(|(k, _)| k.clone())
            .collect();
        for k in &tail {
            nodes.remove(k);
        }
        if let Some(channels) = doc.get_mut("channels").and_then(|c| c.as_table_mut()) {
            channels.retain(|_, c| {
                !c.get("from")
                    .and_then(|f| f.as_str())
                    .is_some_and(|f| tail.iter().any(|t| t == f))
            });
            for (_, c) in channels.iter_mut() {
                if let Some(to) = c.get_mut("to").and_then(|t| t.as_array_mut()) {
                    to.retain(|v| !v.as_str().is_some_and(|v| tail.iter().any(|t| t == v)));
                }
            }
        }
    }
    toml::to_string(&doc).map_err(|e| input(format!("{file}: {e}")))
}

/// The node named by `kind` in the plan, with its params.
fn node_of_kind<'a>(
    plan: &'a brash_launch::Plan,
    kind: &str,
) -> Option<&'a brash_launch::NodePlan> {
    plan.nodes
        .iter()
        .find(|n| matches!(&n.launch, brash_launch::NodeLaunch::Builtin(k) if k == kind))
}

/// The hull of the DEM node's scene.
fn dem_hull(plan: &brash_launch::Plan, dem: &str) -> Result<brash_hull::HullParams, CliError> {
    let node = plan.node(dem).expect("checked");
    let params: brash_dem::node::DemParams = serde_json::from_value(node.params.clone())
        .map_err(|e| input(format!("nodes.{dem}.params: {e}")))?;
    params
        .scene
        .hull_params()
        .map_err(|e| input(format!("nodes.{dem}.params.scene: {e}")))
}

/// A TOML value from a JSON one.
fn to_toml(v: &serde_json::Value) -> Result<toml::Value, CliError> {
    toml::Value::try_from(v).map_err(|e| input(format!("value {v}: {e}")))
}

/// Sets the dotted `key` in a JSON object.
fn set_json(root: &mut serde_json::Value, key: &str, value: serde_json::Value) {
    let parts: Vec<&str> = key.split('.').collect();
    let mut slot = root;
    for part in &parts[..parts.len() - 1] {
        if !slot.get(*part).is_some_and(|v| v.is_object()) {
            slot[*part] = serde_json::json!({});
        }
        slot = &mut slot[*part];
    }
    slot[parts[parts.len() - 1]] = value;
}

/// Parses `NODE.KEY=V1,V2,…` (or `;`-separated values): each value JSON if it parses, else a
/// string.
pub fn parse_vary(text: &str) -> Result<(String, String, Vec<serde_json::Value>), CliError> {
    let bad = || {
        input(format!(
            "--vary {text}: expected NODE.KEY=V1,V2,… (e.g. fem.damping_ratio=0.01,0.02)"
        ))
    };
    let (path, values) = text.split_once('=').ok_or_else(bad)?;
    let (node, key) = path.split_once('.').ok_or_else(bad)?;
    if node.is_empty() || key.is_empty() {
        return Err(bad());
    }
    let separator = if values.contains(';') { ';' } else { ',' };
    let values: Vec<serde_json::Value> = values
        .split(separator)
        .map(str::trim)
        .filter(|v| !v.is_empty())
        .map(|v| serde_json::from_str(v).unwrap_or_else(|_| serde_json::Value::String(v.into())))
        .collect();
    if values.is_empty() {
        return Err(bad());
    }
    Ok((node.into(), key.into(), values))
}

/// Runs the study.
pub fn converge(req: &ConvergeRequest) -> Result<ExitCode, CliError> {
    let file = req.launch.display().to_string();
    let text = std::fs::read_to_string(&req.launch)
        .map_err(|e| input(format!("{file}: cannot read: {e}")))?;
    let plan = brash_launch::load(&req.launch)?;
    crate::check::check_plan(&plan, &file)?;
    for kind in ["dem", "fem", "fatigue"] {
        if node_of_kind(&plan, kind).is_none() {
            return Err(input(format!(
                "{file}: no '{kind}' node: converge studies the whole chain (dem → coupler → fem → fatigue)"
            )));
        }
    }
    let dem_name = node_of_kind(&plan, "dem").expect("checked").name.clone();
    let mut intervals = req.intervals_s.clone();
    intervals.sort_by(f64::total_cmp);
    intervals.dedup();
    let finest = *intervals
        .first()
        .ok_or_else(|| input("--intervals: give at least one load interval".into()))?;
    if !(finest > 0.0 && finest.is_finite()) {
        return Err(input(format!("--intervals: {finest} s must be > 0")));
    }
    let factors: Vec<usize> = intervals
        .iter()
        .map(|&h| {
            let k = (h / finest).round();
            if (h / finest - k).abs() > 1e-9 * k.max(1.0) {
                Err(input(format!(
                    "--intervals: {h} s is not a whole multiple of the finest, {finest} s"
                )))
            } else {
                Ok(k as usize)
            }
        })
        .collect::<Result<_, _>>()?;
    if !(req.tolerance > 0.0 && req.tolerance < 1.0) {
        return Err(input(format!(
            "--tolerance: {} must lie in (0, 1)",
            req.tolerance
        )));
    }
    let seeds = if req.seeds.is_empty() {
        vec![plan.seed]
    } else {
        req.seeds.clone()
    };
    let dir = req.dir.clone().unwrap_or_else(|| {
        let base = plan
            .output
            .as_ref()
            .and_then(|o| o.parent().map(Path::to_path_buf))
            .unwrap_or_else(|| PathBuf::from("."));
        base.join(format!("{}-converge", plan.name))
    });
    std::fs::create_dir_all(&dir)
        .map_err(|e| input(format!("cannot create {}: {e}", dir.display())))?;
    let dir = std::path::absolute(&dir).unwrap_or(dir);
    // Which variants need their own ice run.
    let (vary_node, vary_key, vary_values) = match &req.vary {
        Some((n, k, v)) => (Some(n.clone()), k.clone(), v.clone()),
        None => (None, String::new(), vec![serde_json::Value::Null]),
    };
    let vary_kind = vary_node.as_ref().map(|n| {
        plan.node(n)
            .map(|p| match &p.launch {
                brash_launch::NodeLaunch::Builtin(k) => k.clone(),
                _ => String::new(),
            })
            .ok_or_else(|| input(format!("--vary: no node '{n}' in {file}")))
    });
    let vary_kind = vary_kind.transpose()?;
    let in_memory = matches!(vary_kind.as_deref(), None | Some("fem" | "fatigue"));
    let label = |v: &serde_json::Value| match v {
        serde_json::Value::Null => String::new(),
        serde_json::Value::String(s) => s.clone(),
        other => other.to_string(),
    };

    let fem_node = node_of_kind(&plan, "fem").expect("checked");
    let fatigue_node = node_of_kind(&plan, "fatigue").expect("checked");
    let mut rows = Vec::new();
    let mut ice_runs_wall_s = Vec::new();
    let ice_variants: Vec<serde_json::Value> = if in_memory {
        vec![serde_json::Value::Null]
    } else {
        vary_values.clone()
    };
    for &seed in &seeds {
        for ice_variant in &ice_variants {
            let mut changes = vec![(
                dem_name.clone(),
                "load_interval_s".to_string(),
                toml::Value::Float(finest),
            )];
            if !ice_variant.is_null() {
                changes.push((
                    vary_node.clone().expect("a variant has a node"),
                    vary_key.clone(),
                    to_toml(ice_variant)?,
                ));
            }
            let tag = format!(
                "seed{seed}{}",
                if ice_variant.is_null() {
                    String::new()
                } else {
                    format!(
                        "-{}",
                        label(ice_variant).replace(|c: char| !c.is_ascii_alphanumeric(), "_")
                    )
                }
            );
            let recording = dir.join(format!("ice-{tag}.mcap"));
            let derived = derived_launch(
                &text,
                &file,
                &changes,
                &recording,
                &format!("converge-{tag}"),
                seed,
                true,
            )?;
            // Relative paths in the scene stay relative to the original launch file.
            let launch_path = req
                .launch
                .parent()
                .unwrap_or(Path::new("."))
                .join(format!(".converge-{tag}.toml"));
            let ice_plan = brash_launch::resolve_text(&launch_path, &derived)?;
            std::fs::write(dir.join(format!("ice-{tag}.toml")), &derived).map_err(|e| {
                CliError::Failed(format!("cannot write the derived launch file: {e}"))
            })?;
            eprintln!(
                "brash converge: ice run {tag} at {} ms ({} s simulated)",
                finest * 1e3,
                ice_plan.duration_s
            );
            let outcome = crate::launcher::run_plan(
                &ice_plan,
                &crate::launcher::Options {
                    verbose: false,
                    progress: true,
                },
            )?;
            ice_runs_wall_s.push(outcome.wall_s);
            let loads = RecordedLoads::read(&recording)?;
            // The FEM and fatigue variants on this ice.
            let tail_variants: Vec<serde_json::Value> = if in_memory {
                vary_values.clone()
            } else {
                vec![serde_json::Value::Null]
            };
            for tail_variant in &tail_variants {
                let mut fem_json = fem_node.params.clone();
                let mut fatigue_json = fatigue_node.params.clone();
                if !tail_variant.is_null() {
                    match vary_kind.as_deref() {
                        Some("fem") => set_json(&mut fem_json, &vary_key, tail_variant.clone()),
                        Some("fatigue") => {
                            set_json(&mut fatigue_json, &vary_key, tail_variant.clone())
                        }
                        _ => {}
                    }
                }
                let fem: FemParams = serde_json::from_value(fem_json)
                    .map_err(|e| input(format!("{file}: nodes.{}.params: {e}", fem_node.name)))?;
                let fatigue: FatigueParams = serde_json::from_value(fatigue_json).map_err(|e| {
                    input(format!("{file}: nodes.{}.params: {e}", fatigue_node.name))
                })?;
                let hull = match fem.own_hull().map_err(|e| input(e.to_string()))? {
                    Some(h) => h,
                    None => dem_hull(&plan, &dem_name)?,
                };
                let settings = fem
                    .settings(&hull, finest)
                    .map_err(|e| input(format!("{file}: nodes.{}.params.{e}", fem_node.name)))?;
                let mut setup = FemModel::new(settings, &hull, None)
                    .map_err(|e| CliError::Failed(format!("fem: {e}")))?;
                let variant = if tail_variant.is_null() {
                    label(ice_variant)
                } else {
                    label(tail_variant)
                };
                for (&h, &k) in intervals.iter().zip(&factors) {
                    setup.settings.dt_s = h;
                    let coarse = loads.coarsened(k);
                    let result = assess(&setup, &coarse, &fatigue, req.from_s, req.blocks)?;
                    eprintln!(
                        "brash converge: seed {seed}{} at {:.3} ms: {} ({:.1} s)",
                        if variant.is_empty() {
                            String::new()
                        } else {
                            format!(", {variant}")
                        },
                        h * 1e3,
                        result
                            .hot_spots
                            .iter()
                            .map(|d| format!("HS{} {:.3e}", d.hot_spot_id, d.life_damage))
                            .collect::<Vec<_>>()
                            .join(", "),
                        result.wall_s
                    );
                    rows.push(Row {
                        seed,
                        variant: variant.clone(),
                        result,
                    });
                }
            }
        }
    }
    let study = summarize(
        &req.launch,
        rows,
        &intervals,
        req.tolerance,
        ice_runs_wall_s,
    );
    let json = serde_json::to_string_pretty(&study).expect("serializes");
    std::fs::write(dir.join("converge.json"), &json)
        .map_err(|e| CliError::Failed(format!("cannot write converge.json: {e}")))?;
    crate::plots::damage_against_interval(&study, &dir.join("converge.svg"))
        .map_err(|e| CliError::Failed(format!("cannot draw converge.svg: {e}")))?;
    if req.json {
        println!("{json}");
    } else {
        print_table(&study);
        println!(
            "\nwritten: {} and {}",
            dir.join("converge.json").display(),
            dir.join("converge.svg").display()
        );
    }
    Ok(ExitCode::SUCCESS)
}

/// Each damage's relative change to the next finer interval's (none for the finest), the
/// damages ordered finest first.
pub fn changes_to_finer(life_damage: &[f64]) -> Vec<Option<f64>> {
    (0..life_damage.len())
        .map(|i| {
            (i > 0 && life_damage[i - 1] > 0.0).then(|| life_damage[i] / life_damage[i - 1] - 1.0)
        })
        .collect()
}

/// How many intervals above the finest are converged: interval i counts when halving it — and
/// every finer one — changes the damage by less than `tolerance` (so the coarsest converged
/// interval is the count's index; 0: none).
pub fn converged_count(change_to_finer: &[Option<f64>], tolerance: f64) -> usize {
    change_to_finer
        .iter()
        .skip(1)
        .take_while(|c| c.is_some_and(|c| c.abs() < tolerance))
        .count()
}

/// The observed order p and Richardson's estimate D∞ = D_h + (D_h − D_2h)/(2^p − 1) from the
/// three finest intervals h, 2h, 4h, where the changes shrink geometrically with
/// 0.5 ≤ p ≤ 4 (otherwise the order is not clean and no estimate is given).
pub fn richardson(intervals: &[f64], life_damage: &[f64]) -> Option<(f64, f64)> {
    if intervals.len() < 3
        || (intervals[1] / intervals[0] - 2.0).abs() > 1e-9
        || (intervals[2] / intervals[1] - 2.0).abs() > 1e-9
    {
        return None;
    }
    let (d1, d2, d4) = (life_damage[0], life_damage[1], life_damage[2]);
    let ratio = (d4 - d2) / (d2 - d1);
    if !(ratio > 0.0 && ratio.is_finite()) {
        return None;
    }
    let p = ratio.log2();
    (0.5..=4.0)
        .contains(&p)
        .then(|| (p, d1 + (d1 - d2) / (2f64.powf(p) - 1.0)))
}

/// The study's summary over its rows.
pub fn summarize(
    launch: &Path,
    rows: Vec<Row>,
    intervals: &[f64],
    tolerance: f64,
    ice_runs_wall_s: Vec<f64>,
) -> Study {
    let mut variants: Vec<String> = Vec::new();
    for r in &rows {
        if !variants.contains(&r.variant) {
            variants.push(r.variant.clone());
        }
    }
    let hot_spot_count = rows.first().map_or(0, |r| r.result.hot_spots.len());
    let mut convergence = Vec::new();
    let mut converged_interval_s = Vec::new();
    for variant in &variants {
        let mut converged = intervals.len() - 1;
        for k in 0..hot_spot_count {
            let per_interval: Vec<Vec<f64>> = intervals
                .iter()
                .map(|&h| {
                    rows.iter()
                        .filter(|r| {
                            &r.variant == variant && (r.result.interval_s - h).abs() < 1e-12
                        })
                        .map(|r| r.result.hot_spots[k].life_damage)
                        .collect()
                })
                .collect();
            let life_damage: Vec<f64> = per_interval
                .iter()
                .map(|d| d.iter().sum::<f64>() / d.len().max(1) as f64)
                .collect();
            let change_to_finer = changes_to_finer(&life_damage);
            converged = converged.min(converged_count(&change_to_finer, tolerance));
            let richardson = richardson(intervals, &life_damage);
            let seeds_ci95_relative = (per_interval[0].len() >= 2).then(|| {
                let d = &per_interval[0];
                let m = d.iter().sum::<f64>() / d.len() as f64;
                let var = d.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (d.len() - 1) as f64;
                brash_fatigue::assessment::t_975(d.len() - 1) * (var / d.len() as f64).sqrt() / m
            });
            convergence.push(HotSpotConvergence {
                variant: variant.clone(),
                hot_spot_id: k as u32 + 1,
                intervals_s: intervals.to_vec(),
                life_damage,
                change_to_finer,
                richardson,
                seeds_ci95_relative,
            });
        }
        // Interval i is converged when halving it (and every finer one) changes the damage by
        // less than the tolerance: the coarsest such at every hot spot.
        let coarsest = (converged >= 1).then(|| intervals[converged]);
        converged_interval_s.push((variant.clone(), coarsest));
    }
    Study {
        launch: launch.to_path_buf(),
        rows,
        convergence,
        converged_interval_s,
        tolerance,
        ice_runs_wall_s,
    }
}

fn print_table(study: &Study) {
    for c in &study.convergence {
        if c.hot_spot_id == 1 {
            println!(
                "\n{}load interval = FEM step: life damage per hot spot (change when halved)",
                if c.variant.is_empty() {
                    String::new()
                } else {
                    format!("[{}] ", c.variant)
                }
            );
        }
        let cells: Vec<String> = c
            .intervals_s
            .iter()
            .zip(&c.life_damage)
            .zip(&c.change_to_finer)
            .map(|((h, d), ch)| {
                format!(
                    "{:.3} ms: {d:.3e}{}",
                    h * 1e3,
                    ch.map(|v| format!(" ({:+.1} %)", 100.0 * v))
                        .unwrap_or_default()
                )
            })
            .collect();
        println!(
            "  HS{}  {}{}{}",
            c.hot_spot_id,
            cells.join("  "),
            c.richardson
                .map(|(p, d)| format!("  Richardson: order {p:.2}, D∞ = {d:.3e}"))
                .unwrap_or_default(),
            c.seeds_ci95_relative
                .map(|r| format!("  seeds: ±{:.0} % (95 %)", 100.0 * r))
                .unwrap_or_default()
        );
    }
    for (variant, h) in &study.converged_interval_s {
        println!(
            "{}converged (every halving below it changes the damage by < {:.0} % at every hot spot): {}",
            if variant.is_empty() {
                String::new()
            } else {
                format!("[{variant}] ")
            },
            100.0 * study.tolerance,
            h.map(|h| format!("{:.3} ms and finer", h * 1e3))
                .unwrap_or_else(|| "not within these intervals".into())
        );
    }
    let invalid: Vec<String> = study
        .rows
        .iter()
        .flat_map(|r| {
            r.result
                .hot_spots
                .iter()
                .filter(|d| d.flags != 0)
                .map(move |d| {
                    format!(
                        "seed {} {} {:.3} ms HS{}: {}",
                        r.seed,
                        r.variant,
                        r.result.interval_s * 1e3,
                        d.hot_spot_id,
                        brash_schemas::validity::describe(d.flags)
                    )
                })
        })
        .collect();
    if !invalid.is_empty() {
        println!(
            "\nINVALID (outside the models' validity):\n  {}",
            invalid.join("\n  ")
        );
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn richardson_recovers_a_power_law_and_refuses_a_noisy_one() {
        // D(h) = 3 − 5 h² (h in ms): order 2, limit 3.
        let h = [0.25, 0.5, 1.0, 2.5];
        let d: Vec<f64> = h.iter().map(|h| 3.0 - 5.0 * h * h).collect();
        let (p, d_inf) = richardson(&h, &d).unwrap();
        assert!(
            (p - 2.0).abs() < 1e-9 && (d_inf - 3.0).abs() < 1e-9,
            "{p} {d_inf}"
        );
        // Changes that grow when refined: no clean order.
        assert!(richardson(&h, &[1.0, 1.1, 1.12, 1.3]).is_none());
        // Not halvings: none.
        assert!(richardson(&[1.0, 3.0, 9.0], &[1.0, 2.0, 3.0]).is_none());
    }

    #[test]
    fn the_coarsest_converged_interval_needs_every_finer_halving_within_tolerance() {
        // Finest first: changes +5 %, −8 %, −30 %: intervals 1 and 2 converged, 3 not.
        let changes = changes_to_finer(&[1.0, 1.05, 0.966, 0.676]);
        assert_eq!(converged_count(&changes, 0.10), 2);
        // A large change near the finest end stops the count even if coarser ones are small.
        let changes = changes_to_finer(&[1.0, 1.5, 1.52, 1.53]);
        assert_eq!(converged_count(&changes, 0.10), 0);
    }

    #[test]
    fn parse_vary_reads_json_and_bare_values() {
        let (n, k, v) = parse_vary("fem.damping_ratio=0.01,0.02").unwrap();
        assert_eq!((n.as_str(), k.as_str()), ("fem", "damping_ratio"));
        assert_eq!(v, vec![serde_json::json!(0.01), serde_json::json!(0.02)]);
        let (_, k, v) = parse_vary(r#"fem.integrator={"scheme":"generalized_alpha","spectral_radius":0.8};{"scheme":"average_acceleration"}"#).unwrap();
        assert_eq!(k, "integrator");
        assert_eq!(v[0]["spectral_radius"], 0.8);
        let (_, _, v) = parse_vary("fem.method=direct,quasi_static").unwrap();
        assert_eq!(v[1], serde_json::json!("quasi_static"));
        for bad in ["fem", "fem.x", "damping=0.1", ".x=1", "fem.x="] {
            assert!(parse_vary(bad).is_err(), "{bad}");
        }
    }
}
