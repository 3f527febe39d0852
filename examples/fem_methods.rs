//! The FEM stage's methods side by side on a recording's bow panel loads, in memory: direct
//! Newmark once (the reference, kept in `DIR/direct.json` so that later runs reuse it), then
//! each variant — a JSON object of FEM parameters merged into the scene's, e.g.
//! `{"method":"ritz","ritz_blocks":3}` — with its wall time, its peak stress and its largest
//! error against direct Newmark at every hot spot (relative to the direct peak, as the FEM
//! report's validation measures it).
//!
//! ```text
//! cargo run --release --example fem_methods -- launch/channel-6kn-90.toml RUN.mcap DIR \
//!     '{"method":"ritz","ritz_blocks":3}' '{"method":"ritz","ritz_blocks":5}'
//! ```
//!
//! The scene's launch file gives the FEM node's parameters and the DEM node's hull; the
//! recording gives the loads (its `ice_load_panels` and `hull_mesh` channels). The structure
//! and its modes are built once; only the method's own settings may change between variants
//! (method, ritz_blocks, integrator), not the structure.

use std::path::PathBuf;
use std::time::Instant;

use brash::assess::RecordedLoads;
use brash::plots::SpeedError;
use brash_fatigue::params::FatigueParams;
use brash_fatigue::stage::FatigueStage;
use brash_fem::params::FemParams;
use brash_fem::stage::{FemModel, FemStage};

/// Per hot spot, the stress series, Pa.
type Series = Vec<Vec<f64>>;

/// Per hot spot, the life damage of the series by the scene's fatigue node (samples `dt` apart).
fn damage(fatigue: &FatigueParams, series: &Series, dt: f64) -> Vec<f64> {
    let mut stage = FatigueStage::new(fatigue, 0).expect("fatigue parameters");
    let samples = series.first().map_or(0, Vec::len);
    for n in 0..samples {
        for (k, s) in series.iter().enumerate() {
            stage
                .push(k as u32 + 1, n as f64 * dt, s[n], 0, 0)
                .expect("stress sample");
        }
    }
    stage
        .finish()
        .expect("assessment")
        .iter()
        .map(|r| r.life_damage)
        .collect()
}

fn run(setup: &FemModel, loads: &RecordedLoads) -> (Series, f64) {
    let clock = Instant::now();
    let mut stage = FemStage::new(setup).expect("stage");
    stage.set_hull_mesh(&loads.triangles);
    let mut series: Series = vec![Vec::new(); setup.outputs.len()];
    for (t, items) in &loads.samples {
        let out = stage.on_loads(*t, items).expect("loads");
        for (k, s) in out.iter().enumerate() {
            series[k].push(s.stress_pa);
        }
    }
    if let Some(k) = stage.report().kernel {
        eprintln!(
            "kernel: {} lags ({:.2} s), tail {:.1e} ({}), {} modes split off, {} patterns, made in {:.1} s",
            k.lags,
            k.length_s,
            k.tail_ratio,
            if k.converged {
                "met"
            } else {
                "NOT met: cut at impulse_max_s"
            },
            k.modes,
            k.patterns,
            k.seconds
        );
    }
    (series, clock.elapsed().as_secs_f64())
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    if args.len() < 3 {
        eprintln!("usage: fem_methods LAUNCH RECORDING DIR [VARIANT_JSON ...]");
        std::process::exit(2);
    }
    let (launch, recording, dir) = (
        PathBuf::from(&args[0]),
        PathBuf::from(&args[1]),
        PathBuf::from(&args[2]),
    );
    std::fs::create_dir_all(&dir).expect("output directory");
    let plan = brash_launch::load(&launch).expect("launch file");
    let of_kind = |kind: &str| {
        plan.nodes
            .iter()
            .find(|n| matches!(&n.launch, brash_launch::NodeLaunch::Builtin(k) if k == kind))
            .unwrap_or_else(|| panic!("no {kind} node"))
    };
    let dem: brash_dem::node::DemParams =
        serde_json::from_value(of_kind("dem").params.clone()).expect("dem params");
    let hull = dem.scene.hull_params().expect("hull");
    let mut fem_json = of_kind("fem").params.clone();
    // Changes to the scene's FEM parameters for the model and every variant (e.g. `{"modes":
    // 300}`: the damping band follows the modes kept, so the reference changes with it).
    if let Ok(base) = std::env::var("BRASH_FEM_BASE") {
        let base: serde_json::Value = serde_json::from_str(&base).expect("BRASH_FEM_BASE JSON");
        for (k, v) in base.as_object().expect("a JSON object") {
            fem_json[k] = v.clone();
        }
    }
    let mut loads = RecordedLoads::read(&recording).expect("recording");
    // The recording's loads as means over `BRASH_COARSEN` samples (e.g. 1 ms → 2 ms).
    if let Ok(factor) = std::env::var("BRASH_COARSEN") {
        loads = loads.coarsened(factor.parse().expect("BRASH_COARSEN: a whole number"));
    }
    if std::env::var_os("BRASH_ALL_PANELS_FIRST").is_some() {
        // Every panel that ever carries load named in the first sample (with zero load), so
        // that the Ritz basis is built once, up front, instead of growing as panels appear.
        let mut seen: std::collections::BTreeSet<u32> =
            loads.samples[0].1.iter().map(|p| p.panel_id).collect();
        let mut extra = Vec::new();
        for (_, items) in &loads.samples {
            for p in items {
                if seen.insert(p.panel_id) {
                    extra.push(brash_schemas::messages::PanelIceLoad {
                        panel_id: p.panel_id,
                        ..Default::default()
                    });
                }
            }
        }
        eprintln!("{} panels named in the first sample", extra.len());
        loads.samples[0].1.extend(extra);
    }
    let dt = loads.interval_s();
    let fatigue: FatigueParams =
        serde_json::from_value(of_kind("fatigue").params.clone()).expect("fatigue params");
    let settings_of = |changes: &serde_json::Value| {
        let mut json = fem_json.clone();
        for (k, v) in changes.as_object().expect("a JSON object") {
            json[k] = v.clone();
        }
        json["validation_s"] = serde_json::json!(0.0);
        let params: FemParams = serde_json::from_value(json).expect("fem params");
        params.settings(&hull, dt).expect("settings")
    };
    let clock = Instant::now();
    let mut setup = FemModel::new(
        settings_of(&serde_json::json!({"method": "direct"})),
        &hull,
        None,
    )
    .expect("model");
    eprintln!(
        "model: {} free dofs, {} samples at {} ms, set up in {:.1} s; modes {:?} Hz, damping {:?}",
        setup.system.pattern.dim(),
        loads.samples.len(),
        dt * 1e3,
        clock.elapsed().as_secs_f64(),
        setup.mode_range_hz(),
        setup.system.damping
    );
    let cache = dir.join("direct.json");
    let (reference, direct_s): (Series, f64) = match std::fs::read(&cache) {
        Ok(bytes) => serde_json::from_slice(&bytes).expect("cached reference"),
        Err(_) => {
            let r = run(&setup, &loads);
            std::fs::write(&cache, serde_json::to_vec(&r).expect("json")).expect("cache");
            r
        }
    };
    let peak = |s: &[f64]| s.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let reference_damage = damage(&fatigue, &reference, dt);
    println!(
        "direct: {direct_s:.1} s; peaks {}; life damage {}",
        reference
            .iter()
            .map(|s| format!("{:.3} MPa", peak(s) / 1e6))
            .collect::<Vec<_>>()
            .join(", "),
        reference_damage
            .iter()
            .map(|d| format!("{d:.3e}"))
            .collect::<Vec<_>>()
            .join(", ")
    );
    for v in &args[3..] {
        let changes: serde_json::Value = serde_json::from_str(v).expect("variant JSON");
        let s = settings_of(&changes);
        setup.settings.method = s.method;
        setup.settings.ritz_blocks = s.ritz_blocks;
        setup.settings.ritz_modes = s.ritz_modes;
        setup.settings.integrator = s.integrator;
        setup.settings.impulse_tolerance = s.impulse_tolerance;
        setup.settings.impulse_max_s = s.impulse_max_s;
        let (series, wall_s) = run(&setup, &loads);
        let variant_damage = damage(&fatigue, &series, dt);
        let cells: Vec<String> = series
            .iter()
            .zip(&reference)
            .zip(variant_damage.iter().zip(&reference_damage))
            .map(|((s, r), (d, dr))| {
                let worst = s
                    .iter()
                    .zip(r)
                    .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
                format!(
                    "err {:7.3} %, peak {:+7.3} %, damage {:+7.3} %",
                    100.0 * worst / peak(r),
                    100.0 * (peak(s) / peak(r) - 1.0),
                    100.0 * (d / dr - 1.0)
                )
            })
            .collect();
        println!("{v}: {wall_s:.1} s; {}", cells.join(" | "));
        let name = v.replace(|c: char| !c.is_ascii_alphanumeric(), "_");
        std::fs::write(
            dir.join(format!("{name}.json")),
            serde_json::to_vec(&(series, wall_s)).expect("json"),
        )
        .expect("write");
    }
    // Every variant run into DIR so far (this call's and earlier ones'), on one plot.
    let fraction = |a: f64, b: f64| if b > 0.0 { (a / b - 1.0).abs() } else { 0.0 };
    let mut points = Vec::new();
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .expect("DIR")
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| {
            p.extension().is_some_and(|e| e == "json")
                && p.file_name().is_some_and(|n| n != "direct.json")
        })
        .collect();
    files.sort();
    for file in files {
        let Ok((series, wall_s)) =
            serde_json::from_slice::<(Series, f64)>(&std::fs::read(&file).expect("variant file"))
        else {
            continue;
        };
        let d = damage(&fatigue, &series, dt);
        let label = file
            .file_stem()
            .and_then(|n| n.to_str())
            .unwrap_or("?")
            .split('_')
            .filter(|w| !w.is_empty() && *w != "method")
            .fold(String::new(), |mut label, w| {
                // "0 01" was "0.01" before the file name lost its punctuation.
                let decimal = label.ends_with(" 0") && w.bytes().all(|b| b.is_ascii_digit());
                label.push(if decimal { '.' } else { ' ' });
                label.push_str(w);
                label
            })
            .trim()
            .replacen("impulse impulse ", "impulse, ", 1)
            .replacen("ritz ritz ", "ritz, ", 1);
        points.push(SpeedError {
            label,
            wall_s,
            damage_error: d
                .iter()
                .zip(&reference_damage)
                .map(|(d, r)| fraction(*d, *r))
                .collect(),
            peak_error: series
                .iter()
                .zip(&reference)
                .map(|(s, r)| fraction(peak(s), peak(r)))
                .collect(),
        });
    }
    if !points.is_empty() {
        let svg = dir.join("speed-error.svg");
        brash::plots::speed_against_error(
            &points,
            direct_s,
            &format!(
                "FEM methods beside direct Newmark: {} samples at {} ms",
                loads.samples.len(),
                dt * 1e3
            ),
            brash::plots::SpeedErrorLabels::FEM,
            &svg,
        )
        .expect("plot");
        eprintln!("plot: {}", svg.display());
    }
}
