//! `brash fatigue count|damage SERIES.csv`: the fatigue stage on an engineer's own series, for
//! cross-checking other tools. The same code as the fatigue node (brash-fatigue), no second
//! implementation.

use std::io::Write;
use std::path::PathBuf;
use std::process::ExitCode;

use brash_fatigue::assessment::{HotSpotAssessment, MatrixSettings};
use brash_fatigue::damage::{DESIGN_DAMAGE_LIMIT, DamageModel};
use brash_fatigue::matrix::Bins;
use brash_fatigue::mean_stress::{CompressiveMean, MeanStressCorrection};
use brash_fatigue::rainflow::{CountSettings, Cycle, Method, RainflowCounter, Residue};
use brash_fatigue::sn_curve::{KneeConvention, SnCurve};

use crate::error::CliError;
use brash_series::{CsvOptions, Series, read_csv};

/// Which column, counted how.
#[derive(Debug, Clone, clap::Args)]
pub struct CountArgs {
    /// The CSV file: a header row (units in brackets allowed, `HS1 [MPa]`), an optional units
    /// row, `#` comments; `,`, `;` or tab detected.
    pub series: PathBuf,
    /// The value column, by name without its unit (default: the first that is not time).
    #[arg(long)]
    pub column: Option<String>,
    /// Name of the time column (optional; its unit s, ms or min).
    #[arg(long)]
    pub time_column: Option<String>,
    /// The CSV delimiter: one character, or `tab` (default: detected from the header line).
    #[arg(long, value_parser = brash_series::parse_delimiter)]
    pub delimiter: Option<u8>,
    /// Counting method.
    #[arg(long, default_value = "four-point", value_parser = ["four-point", "three-point"])]
    pub method: String,
    /// Residue: count as half cycles, discard, or close fully by repeating it (four-point only).
    #[arg(long, default_value = "repeat", value_parser = ["half", "discard", "repeat"])]
    pub residue: String,
    /// Hysteresis gate, in the units of the series (0 = none).
    #[arg(long, default_value_t = 0.0)]
    pub gate: f64,
}

impl CountArgs {
    fn settings(&self) -> Result<CountSettings, CliError> {
        let method = if self.method == "three-point" {
            Method::ThreePoint
        } else {
            Method::FourPoint
        };
        let residue = match self.residue.as_str() {
            "half" => Residue::Half,
            "discard" => Residue::Discard,
            _ => Residue::Repeat,
        };
        if !(self.gate.is_finite() && self.gate >= 0.0) {
            return Err(CliError::Input(format!(
                "--gate {} must be >= 0",
                self.gate
            )));
        }
        let s = CountSettings {
            method,
            residue,
            gate: self.gate,
        };
        RainflowCounter::new(s)
            .map_err(|e| CliError::Input(format!("--residue {}: {e}", self.residue)))?;
        Ok(s)
    }

    fn column(&self) -> Result<(Series, usize), CliError> {
        let series = read_csv(
            &self.series,
            &CsvOptions {
                time_column: self.time_column.as_deref(),
                delimiter: self.delimiter,
            },
        )?;
        let k = match &self.column {
            Some(c) => series.names.iter().position(|n| n == c).ok_or_else(|| {
                CliError::Input(format!(
                    "{}: no column '{c}' (columns: {})",
                    self.series.display(),
                    series.names.join(", ")
                ))
            })?,
            None => 0,
        };
        Ok((series, k))
    }
}

/// `brash fatigue count`.
pub fn count(
    args: &CountArgs,
    json: bool,
    bins: Option<(Vec<f64>, Vec<f64>)>,
    from_to: Option<Vec<f64>>,
) -> Result<ExitCode, CliError> {
    let settings = args.settings()?;
    let (series, k) = args.column()?;
    let mut counter = RainflowCounter::new(settings).expect("checked");
    let mut cycles: Vec<Cycle> = Vec::new();
    for (i, &x) in series.columns[k].iter().enumerate() {
        counter.push(x, i as u64, &mut |c| cycles.push(c));
    }
    counter.finish(&mut |c| cycles.push(c));
    if let Some(c) = cycles
        .iter()
        .find(|c| !(c.range.is_finite() && c.mean.is_finite()))
    {
        return Err(CliError::Input(format!(
            "{}: the cycle from sample {} to {} has a range of {}: the values are too large to count (their differences overflow)",
            args.series.display(),
            c.start,
            c.end,
            c.range
        )));
    }
    let mut out = std::io::BufWriter::new(std::io::stdout().lock());
    let written = if json {
        let list: Vec<_> = cycles
            .iter()
            .map(|c| serde_json::json!({ "range": c.range, "mean": c.mean, "count": c.count, "start": c.start, "end": c.end }))
            .collect();
        writeln!(out, "{}", serde_json::Value::Array(list))
    } else {
        writeln!(
            out,
            "{:>16} {:>16} {:>6} {:>10} {:>10}",
            "range", "mean", "count", "start", "end"
        )
        .and_then(|()| {
            cycles.iter().try_for_each(|c| {
                writeln!(
                    out,
                    "{:>16.6} {:>16.6} {:>6} {:>10} {:>10}",
                    c.range, c.mean, c.count, c.start, c.end
                )
            })
        })
    };
    match written.and_then(|()| out.flush()) {
        // A closed pipe (`… | head`) is the reader's choice, not an error.
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => return Ok(ExitCode::SUCCESS),
        Err(e) => return Err(CliError::Failed(format!("writing cycles: {e}"))),
        Ok(()) => {}
    }
    drop(out);
    if !json {
        let n: f64 = cycles.iter().map(|c| c.count).sum();
        eprintln!(
            "brash: {} cycle records, {n} cycles, from {} samples of '{}'",
            cycles.len(),
            series.time.len(),
            series.names[k]
        );
    }
    if let Some(edges) = from_to {
        let b = Bins { edges };
        let mut m = brash_fatigue::matrix::Matrix::new(b.clone(), b);
        for c in &cycles {
            brash_fatigue::matrix::add_from_to(&mut m, c);
        }
        print_matrix("from-to matrix (rows: from level, columns: to level", &m);
    }
    if let Some((range_edges, mean_edges)) = bins {
        let mut h = brash_fatigue::matrix::Histogram::new(Bins {
            edges: range_edges.clone(),
        });
        let mut m = brash_fatigue::matrix::Matrix::new(
            Bins { edges: range_edges },
            Bins { edges: mean_edges },
        );
        for c in &cycles {
            h.add(c);
            brash_fatigue::matrix::add_range_mean(&mut m, c);
        }
        print_matrix(
            "range-mean matrix (rows: range bins, columns: mean bins",
            &m,
        );
        eprintln!("range histogram ({} cycles outside):", h.outside);
        for (i, n) in h.counts.iter().enumerate() {
            eprintln!(
                "[{:>10.3}, {:>10.3}) {n}",
                h.bins.edges[i],
                h.bins.edges[i + 1]
            );
        }
    }
    Ok(ExitCode::SUCCESS)
}

fn print_matrix(title: &str, m: &brash_fatigue::matrix::Matrix) {
    eprintln!("{title}; {} cycles outside):", m.outside);
    for i in 0..m.rows.len() {
        let row: Vec<String> = (0..m.cols.len())
            .map(|j| format!("{:>7}", m.at(i, j)))
            .collect();
        eprintln!(
            "[{:>10.3}, {:>10.3}) {}",
            m.rows.edges[i],
            m.rows.edges[i + 1],
            row.join(" ")
        );
    }
}

/// How damage is computed.
#[derive(Debug, Clone, clap::Args)]
pub struct DamageArgs {
    /// S–N curve: D-air, F-seawater-cp, E-free-corrosion, FAT90 …
    #[arg(long, default_value = "D-air")]
    pub curve: String,
    /// Use log a₂ recomputed for continuity at the knee instead of the tabulated one.
    #[arg(long)]
    pub continuous_knee: bool,
    /// Goodman correction (Eq. 24) with this ultimate strength, MPa.
    #[arg(long, value_name = "SU_MPA")]
    pub goodman: Option<f64>,
    /// Apply the correction to compressive means too (default: compressive means count as zero).
    #[arg(long)]
    pub apply_compressive_mean: bool,
    /// Life scale S/L (Eq. 22).
    #[arg(long, default_value_t = 1.0)]
    pub scale: f64,
    /// Plate thickness, mm (thickness correction above 25 mm).
    #[arg(long, default_value_t = 25.0)]
    pub thickness_mm: f64,
    /// Unit of the series (default: the column's unit in the file's header or units row, else
    /// MPa).
    #[arg(long, value_parser = ["Pa", "kPa", "MPa"])]
    pub unit: Option<String>,
}

/// The S–N curve `--curve NAME`, with the knee's log a₂ tabulated or (`continuous_knee`)
/// recomputed for continuity.
pub fn sn_curve(name: &str, continuous_knee: bool) -> Result<SnCurve, CliError> {
    let knee = if continuous_knee {
        KneeConvention::Continuous
    } else {
        KneeConvention::Tabulated
    };
    SnCurve::by_name(name, knee).map_err(|e| CliError::Input(format!("--curve: {e}")))
}

/// `brash fatigue damage`.
pub fn damage(args: &CountArgs, d: &DamageArgs, json: bool) -> Result<ExitCode, CliError> {
    let settings = args.settings()?;
    let (series, k) = args.column()?;
    let curve = sn_curve(&d.curve, d.continuous_knee)?;
    let correction = match d.goodman {
        Some(su) => MeanStressCorrection::Goodman {
            ultimate_pa: su * 1e6,
        },
        None => MeanStressCorrection::None,
    };
    if !(d.scale.is_finite() && d.scale > 0.0) {
        return Err(CliError::Input(format!("--scale {} must be > 0", d.scale)));
    }
    let model = DamageModel {
        thickness_factor: curve.thickness_factor(d.thickness_mm),
        curve,
        correction,
        compressive: if d.apply_compressive_mean {
            CompressiveMean::Apply
        } else {
            CompressiveMean::Zero
        },
    };
    let (unit, unit_name) =
        brash_series::column_stress_scale(&args.series, &series, k, d.unit.as_deref())?;
    let file = args.series.display().to_string();
    crate::import::check_stress_magnitudes(&args.series, &series, unit, &unit_name)?;
    let mut a = HotSpotAssessment::new(settings, model, &MatrixSettings::default())
        .map_err(|e| CliError::Input(e.to_string()))?;
    for (&t, &x) in series.time.iter().zip(&series.columns[k]) {
        a.push(t, x * unit)
            .map_err(|e| CliError::Input(format!("{file}: {e}")))?;
    }
    let a = a
        .finish()
        .map_err(|e| CliError::Input(format!("{file}: {e}")))?;
    let life = a.miner.damage * d.scale;
    if json {
        let v = serde_json::json!({
            "window_damage": a.miner.damage,
            "life_scale": d.scale,
            "life_damage": life,
            "cycles": a.miner.cycles,
            "largest_range_pa": a.miner.max_range_pa,
            "limit": DESIGN_DAMAGE_LIMIT,
            "criterion_met": life < DESIGN_DAMAGE_LIMIT,
            "margin": DESIGN_DAMAGE_LIMIT / life,
        });
        println!("{v:#}");
        return Ok(ExitCode::SUCCESS);
    }
    println!("window damage (Eq. 21)  {:.6e}", a.miner.damage);
    println!("life scale S/L (Eq. 22) {:.6e}", d.scale);
    println!("damage                  {life:.6e}");
    println!("cycles                  {}", a.miner.cycles);
    println!(
        "largest range           {:.6} MPa",
        a.miner.max_range_pa * 1e-6
    );
    println!(
        "criterion D < {DESIGN_DAMAGE_LIMIT}: {} (margin {:.3}x)",
        if life < DESIGN_DAMAGE_LIMIT {
            "met"
        } else {
            "NOT met"
        },
        DESIGN_DAMAGE_LIMIT / life
    );
    Ok(ExitCode::SUCCESS)
}

/// The inputs of `brash fatigue rule`, in the units engineers quote them in.
#[derive(Debug, clap::Args)]
pub struct RuleArgs {
    /// Weibull shape k of the ice impact load amplitudes (e.g. from `brash fatigue fit` on the
    /// DEM's ice-load peaks).
    #[arg(long)]
    pub load_shape: f64,
    /// Weibull scale of the ice impact load amplitudes, kN.
    #[arg(long, value_name = "KN")]
    pub load_scale_kn: f64,
    /// Ice impacts per nautical mile sailed in ice.
    #[arg(long)]
    pub impacts_per_nmile: f64,
    /// Distance sailed in ice over the life, nautical miles.
    #[arg(long, value_name = "NMILE")]
    pub life_nmile: f64,
    /// Frame span l, m.
    #[arg(long, value_name = "M")]
    pub frame_span_m: f64,
    /// Section modulus Z of frame with effective plating, cm³.
    #[arg(long, value_name = "CM3")]
    pub section_modulus_cm3: f64,
    /// Structural stress concentration factor at the hot spot.
    #[arg(long, default_value_t = 1.0)]
    pub scf: f64,
    /// S–N curve: D-air, F-seawater-cp, E-free-corrosion, FAT90 …
    #[arg(long, default_value = "D-air")]
    pub curve: String,
    /// Use log a₂ recomputed for continuity at the knee instead of the tabulated one.
    #[arg(long)]
    pub continuous_knee: bool,
}

/// The simplified method's assumptions, as printed with its result.
const RULE_ASSUMPTIONS: [&str; 5] = [
    "ice impact load amplitudes are Weibull distributed with the given shape and scale",
    "impacts over the life = rate per nautical mile × life distance, whatever the ice concentration and the ship-ice relative speed (why the rule method is conservative)",
    "one impact's hot-spot stress from beam theory: a frame fixed at both ends, loaded at mid-span, sigma = SCF F l / (8 Z)",
    "each impact is one stress cycle from zero to sigma (R = 0), no mean-stress correction",
    "damage by the Weibull closed form of Miner's sum on the S-N curve (no rainflow counting)",
];

/// `brash fatigue rule`: the simplified, rule-style assessment
/// ([`brash_fatigue::simplified`]), its assumptions printed with it.
pub fn rule(r: &RuleArgs, json: bool) -> Result<ExitCode, CliError> {
    use brash_fatigue::simplified::{SimplifiedInputs, simplified_damage, stress_per_newton};
    let curve = sn_curve(&r.curve, r.continuous_knee)?;
    let inputs = SimplifiedInputs {
        load_amplitude_n: brash_fatigue::weibull::Weibull {
            shape: r.load_shape,
            scale: r.load_scale_kn * 1e3,
        },
        impacts_per_nmile: r.impacts_per_nmile,
        life_distance_nmile: r.life_nmile,
        frame_span_m: r.frame_span_m,
        section_modulus_m3: r.section_modulus_cm3 * 1e-6,
        stress_concentration: r.scf,
    };
    let result = simplified_damage(&inputs, &curve).map_err(|e| {
        // The library names its own keys; say which option that is.
        CliError::Input(format!(
            "fatigue rule: {e} (--load-shape, --load-scale-kn, --impacts-per-nmile, --life-nmile, --frame-span-m, --section-modulus-cm3, --scf)"
        ))
    })?;
    let per_kn_mpa = stress_per_newton(&inputs) * 1e3 * 1e-6;
    let met = result.damage < DESIGN_DAMAGE_LIMIT;
    let margin = DESIGN_DAMAGE_LIMIT / result.damage;
    if json {
        let v = serde_json::json!({
            "inputs": inputs,
            "curve": r.curve,
            "stress_range_mpa": result.stress_range_mpa,
            "stress_per_kn_mpa": per_kn_mpa,
            "cycles": result.cycles,
            "life_damage": result.damage,
            "limit": DESIGN_DAMAGE_LIMIT,
            "criterion_met": met,
            "margin": margin,
            "assumptions": RULE_ASSUMPTIONS,
        });
        println!("{v:#}");
        return Ok(ExitCode::SUCCESS);
    }
    println!(
        "simplified rule-style assessment (not Lloyd's Register's procedure, which is not public)"
    );
    println!("assumptions:");
    for (k, a) in RULE_ASSUMPTIONS.iter().enumerate() {
        println!("  {}. {a}", k + 1);
    }
    println!("stress per kN of impact    {per_kn_mpa:.6} MPa");
    println!(
        "stress ranges (Weibull)    shape {:.4}, scale {:.4} MPa",
        result.stress_range_mpa.shape, result.stress_range_mpa.scale
    );
    println!("cycles over the life       {:.6e}", result.cycles);
    println!("damage ({})          {:.6e}", r.curve, result.damage);
    println!(
        "criterion D < {DESIGN_DAMAGE_LIMIT}: {} (margin {margin:.3}x)",
        if met { "met" } else { "NOT met" }
    );
    Ok(ExitCode::SUCCESS)
}

/// Parses `lo,hi,n` into bin edges.
pub fn parse_bins(spec: &str) -> Result<Vec<f64>, CliError> {
    let parts: Vec<&str> = spec.split(',').collect();
    let bad = || CliError::Input(format!("bins '{spec}': give lo,hi,n (e.g. 0,200,20)"));
    if parts.len() != 3 {
        return Err(bad());
    }
    let lo: f64 = parts[0].trim().parse().map_err(|_| bad())?;
    let hi: f64 = parts[1].trim().parse().map_err(|_| bad())?;
    let n: usize = parts[2].trim().parse().map_err(|_| bad())?;
    Bins::uniform(lo, hi, n)
        .map(|b| b.edges)
        .map_err(|e| CliError::Input(e.to_string()))
}

/// `brash fatigue fit`.
pub fn fit(path: &std::path::Path, column: Option<&str>, json: bool) -> Result<ExitCode, CliError> {
    let series = read_csv(path, &CsvOptions::default())?;
    let k = match column {
        Some(c) => series.names.iter().position(|n| n == c).ok_or_else(|| {
            CliError::Input(format!(
                "{}: no column '{c}' (columns: {})",
                path.display(),
                series.names.join(", ")
            ))
        })?,
        None => 0,
    };
    let data = &series.columns[k];
    let bad = |e: brash_fatigue::FatigueError| {
        CliError::Input(format!(
            "{}: column '{}': {e}",
            path.display(),
            series.names[k]
        ))
    };
    let w = brash_fatigue::weibull::fit_weibull(data).map_err(bad)?;
    let l = brash_fatigue::weibull::fit_lognormal(data).map_err(bad)?;
    let better = if w.log_likelihood >= l.log_likelihood {
        "weibull"
    } else {
        "log-normal"
    };
    if json {
        let v = serde_json::json!({
            "column": series.names[k],
            "values": data.len(),
            "weibull": {
                "shape": w.distribution.shape,
                "scale": w.distribution.scale,
                "log_likelihood": w.log_likelihood,
                "ks_statistic": w.ks_statistic,
                "ks_p_value": w.ks_p_value,
            },
            "lognormal": {
                "mu": l.distribution.mu,
                "sigma": l.distribution.sigma,
                "log_likelihood": l.log_likelihood,
                "ks_statistic": l.ks_statistic,
                "ks_p_value": l.ks_p_value,
            },
            "better_fit": better,
        });
        println!("{v:#}");
        return Ok(ExitCode::SUCCESS);
    }
    println!("{} values of '{}'", data.len(), series.names[k]);
    println!(
        "weibull     shape k = {:.4}  scale = {:.4}   log-likelihood {:.2}  KS D = {:.4} (p = {:.3})",
        w.distribution.shape, w.distribution.scale, w.log_likelihood, w.ks_statistic, w.ks_p_value
    );
    println!(
        "log-normal  mu = {:.4}  sigma = {:.4}        log-likelihood {:.2}  KS D = {:.4} (p = {:.3})",
        l.distribution.mu, l.distribution.sigma, l.log_likelihood, l.ks_statistic, l.ks_p_value
    );
    println!("better fit by likelihood: {better}");
    Ok(ExitCode::SUCCESS)
}

/// What makes two runs' damages summable (Eq. 23): the same ship (the hull of the run's scene)
/// and the same structure (the FEM node's model: its structure parameters or Nastran model,
/// hull and hot spots), as recorded in each run's plan. `None` parts: not recorded (a run
/// without a scene or an FEM node, e.g. imported stresses).
#[derive(Debug, Clone, PartialEq)]
struct ShipAndStructure {
    hull: Option<String>,
    structure: Option<String>,
}

fn ship_and_structure(rec: &brash_recording::Recording) -> ShipAndStructure {
    let plan = rec.plan().ok();
    let plan = plan
        .as_ref()
        .and_then(|p| crate::scene::with_scene(p).ok().map(|p| p.into_owned()));
    let hull = plan
        .as_ref()
        .and_then(|p| p.scene.as_ref())
        .map(|s| serde_json::to_string(&s.hull).unwrap_or_default());
    let structure = plan.as_ref().and_then(|p| {
        p.nodes
            .iter()
            .find(|n| matches!(&n.launch, brash_launch::NodeLaunch::Builtin(k) if k == "fem"))
            .map(|n| {
                // What the model is built from; the method, step and damping do not change it.
                let keys = ["structure", "model", "hull", "hull_params", "hot_spots"];
                let picked: serde_json::Map<String, serde_json::Value> = keys
                    .iter()
                    .filter_map(|k| n.params.get(*k).map(|v| (k.to_string(), v.clone())))
                    .collect();
                serde_json::Value::Object(picked).to_string()
            })
    });
    ShipAndStructure { hull, structure }
}

/// `brash fatigue total`: the damage of each hot spot summed over the sub-conditions of several
/// runs (Eq. 23), read from their `damage` channels, and the D < 0.5 criterion. The runs must be
/// of one ship and one structure (their recorded plans say), unless `allow_mixed`.
pub fn total(recordings: &[PathBuf], json: bool, allow_mixed: bool) -> Result<ExitCode, CliError> {
    use std::collections::BTreeMap;
    let mut per_spot: BTreeMap<u32, Vec<(u32, f64)>> = BTreeMap::new();
    let mut first: Option<(&PathBuf, ShipAndStructure)> = None;
    for path in recordings {
        let rec = brash_recording::Recording::open(path)?;
        let this = ship_and_structure(&rec);
        match &first {
            None => first = Some((path, this)),
            Some((first_path, f)) if !allow_mixed && *f != this => {
                let what = if f.hull != this.hull {
                    "ship (the hull of the run's scene)"
                } else {
                    "structure (the FEM node's model)"
                };
                return Err(CliError::Input(format!(
                    "{} is of another {what} than {}: Eq. 23 sums the sub-conditions of one ship and one structure; give the runs of one, or --allow-mixed to sum them anyway",
                    path.display(),
                    first_path.display()
                )));
            }
            Some(_) => {}
        }
        for d in crate::inspect::final_damage(&rec)? {
            let entries = per_spot.entry(d.hot_spot_id).or_default();
            if d.sub_condition != 0 && entries.iter().any(|(s, _)| *s == d.sub_condition) {
                return Err(CliError::Input(format!(
                    "{}: HS{} sub-condition {} is already in an earlier recording (each sub-condition once)",
                    path.display(),
                    d.hot_spot_id,
                    d.sub_condition
                )));
            }
            entries.push((d.sub_condition, d.life_damage));
        }
    }
    // Table 1's sub-conditions (1–12) present in some hot spot's damage, and those missing.
    let present: std::collections::BTreeSet<u32> = per_spot
        .values()
        .flatten()
        .map(|e| e.0)
        .filter(|s| (1..=12).contains(s))
        .collect();
    let missing: Vec<u32> = (1..=12).filter(|s| !present.contains(s)).collect();
    if json {
        let spots: Vec<serde_json::Value> = per_spot
            .iter()
            .map(|(id, entries)| {
                let damages: Vec<f64> = entries.iter().map(|e| e.1).collect();
                let (d, margin) = brash_fatigue::damage::total_damage(&damages);
                serde_json::json!({
                    "hot_spot_id": id,
                    "sub_conditions": entries.iter().map(|e| e.0).collect::<Vec<_>>(),
                    "life_damage": damages,
                    "total_damage": d,
                    "margin": margin,
                    "criterion_met": d < DESIGN_DAMAGE_LIMIT,
                })
            })
            .collect();
        let v = serde_json::json!({
            "limit": DESIGN_DAMAGE_LIMIT,
            "hot_spots": spots,
            "sub_conditions_present": present,
            "sub_conditions_missing": missing,
        });
        println!("{v:#}");
        return Ok(ExitCode::SUCCESS);
    }
    println!(
        "{:<9} {:>15} {:>14} {:>16}",
        "hot spot", "sub-conditions", "total damage", "D < 0.5"
    );
    for (id, entries) in &per_spot {
        let damages: Vec<f64> = entries.iter().map(|e| e.1).collect();
        let (d, margin) = brash_fatigue::damage::total_damage(&damages);
        println!(
            "HS{id:<7} {:>15} {d:>14.4e} {:>16}",
            entries.len(),
            if d < DESIGN_DAMAGE_LIMIT {
                format!("met, {margin:.2}x")
            } else {
                "NOT met".into()
            }
        );
    }
    println!(
        "Table 1 sub-conditions present: {}; missing: {}",
        join_ids(present.iter().copied()),
        join_ids(missing.iter().copied())
    );
    Ok(ExitCode::SUCCESS)
}

/// "1, 2, 5", or "none".
fn join_ids(ids: impl Iterator<Item = u32>) -> String {
    let list: Vec<String> = ids.map(|s| s.to_string()).collect();
    if list.is_empty() {
        "none".into()
    } else {
        list.join(", ")
    }
}
