//! The report's sections, in the paper's order, each with its figure and the numbers behind it.

use std::collections::BTreeMap;
use std::path::Path;

use super::data::{RunData, thin};
use super::figures::{Chart, Mark, Series, histogram_chart, xy_chart};
use super::paper::{self, TrendCheck};
use super::{Block, Document};
use crate::error::CliError;
use crate::study::file::{RuleSection, StudyFile};
use crate::study::{RunResult, StudyResult};
use brash_schemas::messages::DamageSummary;

/// Points per plotted time history (the SVGs stay small; every sample is in the recordings).
const PLOT_POINTS: usize = 3000;

fn sci(x: f64) -> String {
    if x == 0.0 {
        "0".into()
    } else if x.is_finite() {
        format!("{x:.3e}")
    } else {
        format!("{x}")
    }
}

fn percent(x: f64) -> String {
    format!("{:.0} %", 100.0 * x)
}

/// Draws a figure; a figure that cannot be drawn (nothing to plot) becomes a sentence saying
/// why, never a missing image.
fn figure(doc: &mut Document, dir: &Path, file: &str, caption: String, drawn: Result<(), String>) {
    match drawn {
        Ok(()) => doc.push(Block::Figure(file.into(), caption)),
        Err(why) => {
            let _ = std::fs::remove_file(dir.join(file));
            doc.push(Block::Text(format!("(No figure: {why}.)")))
        }
    }
}

/// Draws a line chart into figure file `file` and adds it to the report ([`figure`]).
fn xy_figure(
    doc: &mut Document,
    dir: &Path,
    file: &str,
    chart: &Chart,
    series: &[Series],
    caption: String,
) {
    let drawn = xy_chart(&dir.join(file), chart, series);
    figure(doc, dir, file, caption, drawn);
}

/// A run's ice concentration in whole per cent (what runs are grouped by).
fn concentration_percent(run: &RunResult) -> u32 {
    (run.concentration * 100.0).round() as u32
}

/// The study's scene: hull, ice thickness, density (t/m³) and friction, from the first run's
/// recorded plan.
struct SceneFacts {
    hull: brash_hull::HullParams,
    thickness_m: f64,
    density_t_m3: f64,
    friction: f64,
}

fn scene_facts(runs: &[RunData]) -> Option<SceneFacts> {
    let plan = runs.first()?.plan.as_ref()?;
    let plan = crate::scene::with_scene(plan).ok()?;
    let scene = plan.scene.clone()?;
    let dem = plan
        .nodes
        .iter()
        .find(|n| matches!(&n.launch, brash_launch::NodeLaunch::Builtin(k) if k == "dem"))?;
    let params: brash_dem::node::DemParams = serde_json::from_value(dem.params.clone()).ok()?;
    Some(SceneFacts {
        hull: scene.hull,
        thickness_m: scene.ice_thickness_m,
        density_t_m3: params.scene.ice.density_kg_m3 / 1000.0,
        friction: params.scene.ice.friction,
    })
}

fn damage_of(run: &RunResult, id: u32) -> Option<f64> {
    run.damage
        .iter()
        .find(|d| d.hot_spot_id == id)
        .map(|d| d.life_damage)
}

/// Builds the whole report.
pub fn build(dir: &Path, r: &StudyResult, runs: &[RunData]) -> Result<Document, CliError> {
    let mut doc = Document::default();
    let study_file: Option<StudyFile> = toml::from_str(&r.study_text).ok();
    let ids: Vec<u32> = r.totals.iter().map(|t| t.hot_spot_id).collect();
    doc.push(Block::Heading(
        1,
        format!("Ice-induced fatigue assessment: {}", r.name),
    ));
    doc.push(Block::Text(format!(
        "The method of Zhang et al. (2024), \"Ice-induced fatigue damage of ships in brash ice channels\": the ice load on the bow from the DEM ice tank, the hot-spot stresses from the FEM hull, rainflow counting, mean-stress correction, the S-N curve and Miner's rule (Eq. 20-22), summed over the sub-conditions of Table 1 (Eq. 23). Study file {}; base scene {}; S-N curve {}; {} sub-condition(s) run ({}), missing from Table 1: {}. Study wall time {:.0} s with {} run(s) at once; brash revision {}.",
        r.study_file.display(),
        r.base.display(),
        r.curve,
        r.runs.len(),
        r.runs.iter().map(|x| x.sub_condition.to_string()).collect::<Vec<_>>().join(", "),
        if r.missing.is_empty() { "none".to_string() } else { r.missing.iter().map(|n| n.to_string()).collect::<Vec<_>>().join(", ") },
        r.wall_s,
        r.jobs,
        runs.first().map_or("unknown", |x| x.git_revision.as_str()),
    )));
    summary(&mut doc, r);
    fig5(&mut doc, dir, r, runs);
    fig6(&mut doc, dir, r, runs);
    fig7(&mut doc, dir, runs);
    let worst = r
        .totals
        .iter()
        .max_by(|a, b| a.total_damage.total_cmp(&b.total_damage))
        .map_or(1, |t| t.hot_spot_id);
    fig9(&mut doc, dir, r, runs, worst);
    fig10(&mut doc, dir, r, runs, &ids, worst);
    speed_scaling(&mut doc, r, runs, &ids);
    table2(&mut doc, dir, r, &ids);
    fig11(&mut doc, dir, r, &ids);
    let rule = study_file.as_ref().and_then(|f| f.rule.clone());
    let rule_ratio = fig12(&mut doc, dir, r, rule.as_ref())?;
    trends(&mut doc, r, &ids, rule_ratio);
    settings(&mut doc, r, runs);
    Ok(doc)
}

fn summary(doc: &mut Document, r: &StudyResult) {
    doc.push(Block::Heading(
        2,
        "Result: damage over the life and the D < 0.5 criterion".into(),
    ));
    let rows = r
        .totals
        .iter()
        .map(|t| {
            vec![
                format!("HS{}", t.hot_spot_id),
                sci(t.total_damage),
                if t.flags != 0 {
                    format!("INVALID ({})", brash_schemas::validity::describe(t.flags))
                } else if t.criterion_met {
                    format!("met, margin {:.2}x", t.margin)
                } else {
                    format!("NOT met (D = {:.3})", t.total_damage)
                },
                paper::TABLE2_TOTALS
                    .get(t.hot_spot_id as usize - 1)
                    .map_or("-".into(), |p| sci(*p)),
            ]
        })
        .collect();
    doc.push(Block::Table(
        vec![
            "hot spot".into(),
            "total damage (Eq. 23)".into(),
            format!("D < {}", r.limit),
            "paper, all 12 sub-conditions".into(),
        ],
        rows,
    ));
    if !r.missing.is_empty() {
        doc.push(Block::Text(format!(
            "The total covers {} of Table 1's 12 sub-conditions: it is not the whole life's damage (the paper's totals are over all twelve).",
            r.runs.len()
        )));
    }
}

/// The run of the lowest speed, then the highest concentration (the paper's Fig. 5: 3 kn).
fn fig5(doc: &mut Document, dir: &Path, r: &StudyResult, runs: &[RunData]) {
    doc.push(Block::Heading(2, "Ice load on the bow (Fig. 5)".into()));
    let Some(k) = (0..r.runs.len()).min_by(|&a, &b| {
        let (x, y) = (&r.runs[a], &r.runs[b]);
        x.speed_kn
            .total_cmp(&y.speed_kn)
            .then(y.concentration.total_cmp(&x.concentration))
    }) else {
        return;
    };
    let run = &r.runs[k];
    type Sample = (f64, [f64; 3], f64);
    let series_of = |label: &str, colour: usize, f: &dyn Fn(&Sample) -> f64| Series {
        label: label.into(),
        points: thin(&runs[k].ice_load, PLOT_POINTS)
            .iter()
            .map(|s| (s.0, f(s) * 1e-3))
            .collect(),
        colour,
        mark: Mark::Line,
    };
    let series = vec![
        series_of("x (surge)", 0, &|s| s.1[0]),
        series_of("y (sway)", 1, &|s| s.1[1]),
        series_of("z (heave)", 2, &|s| s.1[2]),
        series_of("resultant", 3, &|s| s.2),
    ];
    let title = format!(
        "Ice load on the bow area, sub-condition {} ({} kn, {:.0} %)",
        run.sub_condition,
        run.speed_kn,
        run.concentration * 100.0
    );
    xy_figure(
        doc,
        dir,
        super::FIGURES[0],
        &Chart {
            title: &title,
            x_label: "simulated time, s",
            y_label: "ice load on the bow, kN",
            log_y: false,
        },
        &series,
        format!("Fig. 5: {title}: x, y, z and the resultant (the paper's synthesized load)."),
    );
    doc.push(Block::Text(format!(
        "Mean resultant {:.1} kN over {} samples; {} load peaks above the mean.",
        runs[k].mean_bow_load_n * 1e-3,
        runs[k].ice_load.len(),
        runs[k].load_amplitudes_n.len()
    )));
}

/// Concentrations present, ascending, as per-cent integers (for grouping).
fn concentrations(r: &StudyResult) -> Vec<u32> {
    let mut c: Vec<u32> = r.runs.iter().map(concentration_percent).collect();
    c.sort_unstable();
    c.dedup();
    c
}

fn fig6(doc: &mut Document, dir: &Path, r: &StudyResult, runs: &[RunData]) {
    use brash_coupler::resistance::{
        dubrovin_for_hull, fsicr_channel_resistance_n, fsicr_ship_from_hull,
    };
    doc.push(Block::Heading(
        2,
        "Mean ice load against speed (Fig. 6)".into(),
    ));
    let mut series: Vec<Series> = concentrations(r)
        .iter()
        .enumerate()
        .map(|(k, &c)| Series {
            label: format!("brash, {c} % ice"),
            points: r
                .runs
                .iter()
                .zip(runs)
                .filter(|(x, _)| concentration_percent(x) == c)
                .map(|(x, d)| (x.speed_kn, d.mean_bow_load_n * 1e-3))
                .collect(),
            colour: k,
            mark: Mark::LinePoints,
        })
        .collect();
    let facts = scene_facts(runs);
    let mut rows = Vec::new();
    if let Some(f) = &facts {
        let r_ch = fsicr_channel_resistance_n(&fsicr_ship_from_hull(&f.hull, f.thickness_m));
        let speeds: Vec<f64> = r.runs.iter().map(|x| x.speed_kn).collect();
        let (lo, hi) = speeds
            .iter()
            .fold((f64::MAX, f64::MIN), |(a, b), &s| (a.min(s), b.max(s)));
        series.push(Series {
            label: format!("FSICR R_CH ({} m channel ice)", f.thickness_m),
            points: vec![(lo, r_ch * 1e-3), (hi, r_ch * 1e-3)],
            colour: 5,
            mark: Mark::Dashed,
        });
        for (x, d) in r.runs.iter().zip(runs) {
            let dubrovin = dubrovin_for_hull(
                &f.hull,
                f.thickness_m,
                f.density_t_m3,
                f.friction,
                x.speed_kn * brash_hull::KNOT_M_S,
            );
            rows.push(vec![
                format!("{}", x.sub_condition),
                format!("{}", x.speed_kn),
                format!("{:.0}", x.concentration * 100.0),
                format!("{:.2}", d.mean_bow_load_n * 1e-3),
                format!("{:.2}", r_ch * 1e-3),
                format!("{dubrovin:.4}"),
            ]);
        }
    }
    xy_figure(
        doc,
        dir,
        super::FIGURES[1],
        &Chart {
            title: "Mean ice load on the bow against ship speed",
            x_label: "ship speed, kn",
            y_label: "mean ice load (resultant), kN",
            log_y: false,
        },
        &series,
        "Fig. 6: the mean of the bow's resultant ice load per sub-condition, one line per ice concentration, beside the Finnish-Swedish rules' brash-channel resistance R_CH (independent of speed).".into(),
    );
    if !rows.is_empty() {
        doc.push(Block::Table(
            vec![
                "sub-condition".into(),
                "speed, kn".into(),
                "ice, %".into(),
                "brash mean load, kN".into(),
                "FSICR R_CH, kN".into(),
                "Dubrovin Eq. 17 (the paper's unit, not stated)".into(),
            ],
            rows,
        ));
        doc.push(Block::Text("Dubrovin's load (Eq. 17-19) is evaluated with r = 1, n = 1 and the bow's waterplane fullness as the wedge coefficient, which the paper leaves open; its unit is not stated in the paper, so it is tabulated, not plotted against kN.".into()));
    }
}

fn fig7(doc: &mut Document, dir: &Path, runs: &[RunData]) {
    use brash_fatigue::weibull::{fit_lognormal, fit_weibull};
    doc.push(Block::Heading(2, "Ice load amplitudes (Fig. 7)".into()));
    let amps: Vec<f64> = runs
        .iter()
        .flat_map(|d| d.load_amplitudes_n.iter().map(|a| a * 1e-3))
        .collect();
    let (w, l) = match (fit_weibull(&amps), fit_lognormal(&amps)) {
        (Ok(w), Ok(l)) => (w, l),
        (Err(e), _) | (_, Err(e)) => {
            doc.push(Block::Text(format!(
                "(No figure: the {} amplitudes could not be fitted: {e}.)",
                amps.len()
            )));
            return;
        }
    };
    let hi = amps.iter().copied().fold(0.0f64, f64::max);
    let xs: Vec<f64> = (1..=200).map(|k| hi * k as f64 / 200.0).collect();
    let (k, lambda) = (w.distribution.shape, w.distribution.scale);
    let (mu, sigma) = (l.distribution.mu, l.distribution.sigma);
    let weibull_pdf =
        |x: f64| k / lambda * (x / lambda).powf(k - 1.0) * (-(x / lambda).powf(k)).exp();
    let lognormal_pdf = |x: f64| {
        (-(x.ln() - mu).powi(2) / (2.0 * sigma * sigma)).exp()
            / (x * sigma * (2.0 * std::f64::consts::PI).sqrt())
    };
    let curves = vec![
        Series {
            label: format!("Weibull k = {k:.3}, scale = {lambda:.2} kN"),
            points: xs.iter().map(|&x| (x, weibull_pdf(x))).collect(),
            colour: 0,
            mark: Mark::Line,
        },
        Series {
            label: format!("log-normal mu = {mu:.3}, sigma = {sigma:.3}"),
            points: xs.iter().map(|&x| (x, lognormal_pdf(x))).collect(),
            colour: 3,
            mark: Mark::Line,
        },
    ];
    let bins = ((amps.len() as f64).sqrt().ceil() as usize).clamp(5, 40);
    let drawn = histogram_chart(
        &dir.join(super::FIGURES[2]),
        &Chart {
            title: "PDF of the ice load amplitudes, all sub-conditions",
            x_label: "ice load amplitude (peak of the bow resultant above its mean), kN",
            y_label: "probability density, 1/kN",
            log_y: false,
        },
        &amps,
        bins,
        &curves,
    );
    figure(
        doc,
        dir,
        super::FIGURES[2],
        "Fig. 7: the amplitudes' histogram as a density with the maximum-likelihood Weibull and log-normal fits.".into(),
        drawn,
    );
    let better = if w.log_likelihood >= l.log_likelihood {
        "Weibull"
    } else {
        "log-normal"
    };
    doc.push(Block::Table(
        vec![
            "fit".into(),
            "parameters".into(),
            "log-likelihood".into(),
            "KS D".into(),
            "KS p".into(),
        ],
        vec![
            vec![
                "Weibull".into(),
                format!("shape {k:.4}, scale {lambda:.3} kN"),
                format!("{:.2}", w.log_likelihood),
                format!("{:.4}", w.ks_statistic),
                format!("{:.3}", w.ks_p_value),
            ],
            vec![
                "log-normal".into(),
                format!("mu {mu:.4}, sigma {sigma:.4} (ln kN)"),
                format!("{:.2}", l.log_likelihood),
                format!("{:.4}", l.ks_statistic),
                format!("{:.3}", l.ks_p_value),
            ],
        ],
    ));
    doc.push(Block::Text(format!(
        "{} amplitudes; the better fit by likelihood: {better} (the paper finds both plausible, after Leira et al. 2009 and He et al. 2023).",
        amps.len()
    )));
}

fn fig9(doc: &mut Document, dir: &Path, r: &StudyResult, runs: &[RunData], hs: u32) {
    doc.push(Block::Heading(
        2,
        "Hot-spot stress histories (Fig. 9)".into(),
    ));
    let Some(&c) = concentrations(r).first() else {
        return;
    };
    let series: Vec<Series> = r
        .runs
        .iter()
        .zip(runs)
        .filter(|(x, _)| concentration_percent(x) == c)
        .enumerate()
        .filter_map(|(k, (x, d))| {
            Some(Series {
                label: format!("{} kn", x.speed_kn),
                points: thin(d.stress.get(&hs)?, PLOT_POINTS)
                    .iter()
                    .map(|&(t, s)| (t, s * 1e-6))
                    .collect(),
                colour: k,
                mark: Mark::Line,
            })
        })
        .collect();
    let title = format!("Stress at HS{hs}, {c} % ice, each speed");
    xy_figure(
        doc,
        dir,
        super::FIGURES[3],
        &Chart {
            title: &title,
            x_label: "simulated time, s",
            y_label: "hot-spot stress, MPa",
            log_y: false,
        },
        &series,
        format!(
            "Fig. 9: {title} (HS{hs}: the hot spot with the largest total damage; the paper shows HS4 at 50 %)."
        ),
    );
}

/// The mean of `f` of a series' values (NaN for none).
fn mean_by(x: &[(f64, f64)], f: impl Fn(f64) -> f64) -> f64 {
    if x.is_empty() {
        return f64::NAN;
    }
    x.iter().map(|p| f(p.1)).sum::<f64>() / x.len() as f64
}

fn fig10(doc: &mut Document, dir: &Path, r: &StudyResult, runs: &[RunData], ids: &[u32], hs: u32) {
    doc.push(Block::Heading(
        2,
        "Mean stress against speed (Fig. 10)".into(),
    ));
    let series: Vec<Series> = concentrations(r)
        .iter()
        .enumerate()
        .map(|(k, &c)| Series {
            label: format!("HS{hs}, {c} % ice"),
            points: r
                .runs
                .iter()
                .zip(runs)
                .filter(|(x, _)| concentration_percent(x) == c)
                .filter_map(|(x, d)| {
                    Some((x.speed_kn, mean_by(d.stress.get(&hs)?, f64::abs) * 1e-6))
                })
                .collect(),
            colour: k,
            mark: Mark::LinePoints,
        })
        .collect();
    let title = format!("Mean absolute stress of HS{hs} against ship speed");
    xy_figure(
        doc,
        dir,
        super::FIGURES[4],
        &Chart {
            title: &title,
            x_label: "ship speed, kn",
            y_label: "mean of |hot-spot stress| over the run, MPa",
            log_y: false,
        },
        &series,
        format!(
            "Fig. 10: {title}, one line per ice concentration. The time mean of the stress itself is near zero where the hull rings about its static state (the table gives both); the mean of its magnitude is what grows with the load."
        ),
    );
    let mut header = vec!["sub-condition".to_string()];
    header.extend(
        ids.iter()
            .map(|id| format!("HS{id} mean / mean |σ| / peak |σ|, MPa")),
    );
    let rows = r
        .runs
        .iter()
        .zip(runs)
        .map(|(x, d)| {
            let mut row = vec![format!(
                "{} ({} kn, {:.0} %)",
                x.sub_condition,
                x.speed_kn,
                x.concentration * 100.0
            )];
            for id in ids {
                row.push(d.stress.get(id).map_or("-".into(), |s| {
                    let peak = s.iter().map(|p| p.1.abs()).fold(0.0, f64::max);
                    format!(
                        "{:.2} / {:.2} / {:.2}",
                        mean_by(s, |v| v) * 1e-6,
                        mean_by(s, f64::abs) * 1e-6,
                        peak * 1e-6
                    )
                }));
            }
            row
        })
        .collect();
    doc.push(Block::Table(header, rows));
}

/// A ratio to three significant figures (`×154`, `×2.70`, `×0.524`).
fn ratio3(x: f64) -> String {
    if !x.is_finite() || x <= 0.0 {
        return format!("{x}");
    }
    let decimals = (2 - x.log10().floor() as i32).max(0) as usize;
    format!("{x:.decimals$}")
}

/// Standard deviation of a stress series, Pa.
fn standard_deviation(x: &[(f64, f64)]) -> f64 {
    let mean = mean_by(x, |v| v);
    mean_by(x, |v| (v - mean).powi(2)).sqrt()
}

/// One hot spot's damage between the slowest and the fastest run at one ice concentration,
/// taken apart: life damage = (cycles per nautical mile) × (mean damage of a cycle) × the life's
/// distance, the same for every sub-condition of Table 1.
#[derive(Debug, Clone, Copy, PartialEq)]
struct SpeedRise {
    /// Stress standard deviation, fast over slow.
    stress_sd: f64,
    /// Cycles counted per nautical mile sailed, fast over slow.
    cycles_per_mile: f64,
    /// Mean damage of a counted cycle, fast over slow.
    damage_per_cycle: f64,
    /// Life damage, fast over slow (the product of the two before).
    life_damage: f64,
}

impl SpeedRise {
    /// The rise from `slow` to `fast` at one hot spot: the stress s.d. of each run and its
    /// damage summary. Cycles per mile from the life scale S/L (L the window's distance, S the
    /// same for both): cycles / L = cycles · (S/L) / S.
    fn of(slow: (f64, &DamageSummary), fast: (f64, &DamageSummary)) -> SpeedRise {
        let per_mile = |d: &DamageSummary| d.cycle_count * d.life_scale;
        let per_cycle = |d: &DamageSummary| d.window_damage / d.cycle_count;
        SpeedRise {
            stress_sd: fast.0 / slow.0,
            cycles_per_mile: per_mile(fast.1) / per_mile(slow.1),
            damage_per_cycle: per_cycle(fast.1) / per_cycle(slow.1),
            life_damage: fast.1.life_damage / slow.1.life_damage,
        }
    }
}

/// Why the damage rises as it does with speed: at each ice concentration, the slowest run
/// against the fastest, per hot spot, the life damage's rise taken apart into cycles per
/// nautical mile and the mean damage of a cycle, beside the stress standard deviation's rise
/// and what that rise alone gives on the S–N curve (r^m for its inverse slopes m). An
/// implausible rise is then seen to come from the loads' amplitudes or from their count.
fn speed_scaling(doc: &mut Document, r: &StudyResult, runs: &[RunData], ids: &[u32]) {
    let mut by_concentration: BTreeMap<u32, Vec<usize>> = BTreeMap::new();
    for (i, x) in r.runs.iter().enumerate() {
        by_concentration
            .entry(concentration_percent(x))
            .or_default()
            .push(i);
    }
    let slopes: Vec<f64> = brash_fatigue::sn_curve::SnCurve::by_name(
        &r.curve,
        brash_fatigue::sn_curve::KneeConvention::Tabulated,
    )
    .map(|c| c.segments.iter().map(|s| s.m).collect())
    .unwrap_or_default();
    let mut rows = Vec::new();
    for (percent, members) in by_concentration {
        let speed = |i: &usize| r.runs[*i].speed_kn;
        let (Some(slow), Some(fast)) = (
            members.iter().min_by(|a, b| speed(a).total_cmp(&speed(b))),
            members.iter().max_by(|a, b| speed(a).total_cmp(&speed(b))),
        ) else {
            continue;
        };
        if speed(slow) >= speed(fast) {
            continue;
        }
        let mut row = vec![
            format!("{percent}"),
            format!(
                "{} → {} (sub-conditions {} → {})",
                speed(slow),
                speed(fast),
                r.runs[*slow].sub_condition,
                r.runs[*fast].sub_condition
            ),
        ];
        for id in ids {
            let side = |i: usize| {
                let d = r.runs[i].damage.iter().find(|d| d.hot_spot_id == *id)?;
                let sd = standard_deviation(runs.get(i)?.stress.get(id)?);
                (sd > 0.0 && d.cycle_count > 0.0 && d.window_damage > 0.0).then_some((sd, d))
            };
            row.push(match (side(*slow), side(*fast)) {
                (Some(a), Some(b)) => {
                    let rise = SpeedRise::of(a, b);
                    let by_slopes: Vec<String> = slopes
                        .iter()
                        .map(|m| ratio3(rise.stress_sd.powf(*m)))
                        .collect();
                    let slopes_text = if by_slopes.is_empty() {
                        String::new()
                    } else {
                        format!(" (r^m: {})", by_slopes.join(" … "))
                    };
                    format!(
                        "damage ×{} = cycles/nmile ×{} · damage of a cycle ×{}; stress s.d. r = {}{slopes_text}",
                        ratio3(rise.life_damage),
                        ratio3(rise.cycles_per_mile),
                        ratio3(rise.damage_per_cycle),
                        ratio3(rise.stress_sd)
                    )
                }
                _ => "-".into(),
            });
        }
        rows.push(row);
    }
    if rows.is_empty() {
        return;
    }
    doc.push(Block::Heading(
        3,
        "What the damage's rise with speed is made of".into(),
    ));
    let mut header = vec!["ice, %".to_string(), "speed, kn".to_string()];
    header.extend(ids.iter().map(|id| format!("HS{id}")));
    doc.push(Block::Table(header, rows));
    let slopes_words = if slopes.is_empty() {
        format!(
            "the S-N curve {} (its slopes not known to the report)",
            r.curve
        )
    } else {
        format!(
            "{}'s inverse slopes m = {}",
            r.curve,
            slopes
                .iter()
                .map(|m| format!("{m}"))
                .collect::<Vec<_>>()
                .join(", ")
        )
    };
    doc.push(Block::Text(format!(
        "Each sub-condition's life damage is its cycles per nautical mile times the mean damage of a cycle times the same life distance, so the rise from the slowest to the fastest run is the product of those two rises. A stress history r times larger in amplitude, its cycles unchanged, has each cycle's damage r^m times larger, m between the S-N curve's slopes (below the knee the steeper one holds): {slopes_words}. A cycle's damage rising as r^m says the rise comes from the loads' amplitudes, not from more cycles."
    )));
}

fn table2(doc: &mut Document, dir: &Path, r: &StudyResult, ids: &[u32]) {
    doc.push(Block::Heading(
        2,
        "Damage per hot spot and sub-condition, beside the paper's Table 2".into(),
    ));
    let mut header = vec!["sub-condition".to_string()];
    header.extend(
        ids.iter()
            .map(|id| format!("HS{id}: brash / paper (ratio)")),
    );
    let mut rows = Vec::new();
    for run in &r.runs {
        let mut row = vec![format!(
            "{} ({} kn, {:.0} %)",
            run.sub_condition,
            run.speed_kn,
            run.concentration * 100.0
        )];
        for &id in ids {
            let d = run.damage.iter().find(|d| d.hot_spot_id == id);
            row.push(match d {
                None => "-".into(),
                Some(d) => {
                    let mine = if d.flags != 0 {
                        format!("INVALID {}", sci(d.life_damage))
                    } else {
                        sci(d.life_damage)
                    };
                    match paper::table2(run.sub_condition, id) {
                        Some(p) => format!("{mine} / {} ({:.3}x)", sci(p), d.life_damage / p),
                        None => mine,
                    }
                }
            });
        }
        rows.push(row);
    }
    let mut total = vec!["total (Eq. 23)".to_string()];
    for t in &r.totals {
        total.push(match paper::TABLE2_TOTALS.get(t.hot_spot_id as usize - 1) {
            Some(p) => format!(
                "{} / {} ({:.3}x)",
                sci(t.total_damage),
                sci(*p),
                t.total_damage / p
            ),
            None => sci(t.total_damage),
        });
    }
    rows.push(total);
    doc.push(Block::Table(header, rows));
    doc.push(Block::Text(format!(
        "The paper's values are with its low-temperature S-N curve (Wang et al. 2021), whose parameters are not published; brash's with {}. The paper's totals are over all 12 sub-conditions. No number here is tuned to the paper's.",
        r.curve
    )));
    let mut series = Vec::new();
    for (k, &id) in ids.iter().enumerate() {
        series.push(Series {
            label: format!("HS{id} brash"),
            points: r
                .runs
                .iter()
                .filter_map(|x| Some((x.sub_condition as f64, damage_of(x, id)?)))
                .collect(),
            colour: k,
            mark: Mark::LinePoints,
        });
        let paper_points: Vec<(f64, f64)> = r
            .runs
            .iter()
            .filter_map(|x| Some((x.sub_condition as f64, paper::table2(x.sub_condition, id)?)))
            .collect();
        if !paper_points.is_empty() {
            series.push(Series {
                label: format!("HS{id} paper"),
                points: paper_points,
                colour: k,
                mark: Mark::Dashed,
            });
        }
    }
    xy_figure(
        doc,
        dir,
        super::FIGURES[5],
        &Chart {
            title: "Life damage per sub-condition: brash (solid) and the paper's Table 2 (dashed)",
            x_label: "sub-condition (Table 1)",
            y_label: "life damage in the sub-condition (Eq. 22), -",
            log_y: true,
        },
        &series,
        "Table 2 as a figure: brash's damage per sub-condition beside the paper's.".into(),
    );
}

fn fig11(doc: &mut Document, dir: &Path, r: &StudyResult, ids: &[u32]) {
    doc.push(Block::Heading(2, "Error rate against HS1 (Fig. 11)".into()));
    let Some(&first) = ids.first() else {
        return;
    };
    let series: Vec<Series> = ids
        .iter()
        .skip(1)
        .enumerate()
        .map(|(k, &id)| Series {
            label: format!("HS{id}"),
            points: r
                .runs
                .iter()
                .filter_map(|x| {
                    let d1 = damage_of(x, first).filter(|d| *d > 0.0)?;
                    Some((
                        x.sub_condition as f64,
                        100.0 * (damage_of(x, id)? - d1) / d1,
                    ))
                })
                .collect(),
            colour: k + 1,
            mark: Mark::LinePoints,
        })
        .collect();
    xy_figure(
        doc,
        dir,
        super::FIGURES[6],
        &Chart {
            title: "Damage error rate e_i = (d_i - d_1) / d_1 of each hot spot against HS1",
            x_label: "sub-condition (Table 1)",
            y_label: "error rate against HS1, %",
            log_y: false,
        },
        &series,
        "Fig. 11: the damage error rate against HS1 per sub-condition.".into(),
    );
    let total_of = |id: u32| {
        r.totals
            .iter()
            .find(|t| t.hot_spot_id == id)
            .map(|t| t.total_damage)
    };
    let items: Vec<String> = series
        .iter()
        .zip(ids.iter().skip(1))
        .map(|(s, &id)| {
            let mean = s.points.iter().map(|p| p.1).sum::<f64>() / s.points.len().max(1) as f64;
            let of_totals = match (total_of(first), total_of(id)) {
                (Some(d1), Some(d)) if d1 > 0.0 => format!("{:.0} %", 100.0 * (d - d1) / d1),
                _ => "-".into(),
            };
            let printed = paper::ERROR_RATE_PERCENT
                .get((id as usize).wrapping_sub(2))
                .map_or(String::new(), |p| format!("; the paper's, of its totals: {p:.0} %"));
            format!("HS{id}: error rate of the totals {of_totals} (mean over the sub-conditions {mean:.0} %){printed}")
        })
        .collect();
    doc.push(Block::List(items));
}

/// The rule-style damage per hot spot; returns (hot spot, rule, direct) per hot spot given.
fn fig12(
    doc: &mut Document,
    dir: &Path,
    r: &StudyResult,
    rule: Option<&RuleSection>,
) -> Result<Vec<(u32, f64, f64)>, CliError> {
    use brash_fatigue::simplified::{SimplifiedInputs, simplified_damage};
    doc.push(Block::Heading(
        2,
        "The rule-style method beside the direct one (Fig. 12)".into(),
    ));
    let Some(rule) = rule else {
        doc.push(Block::Text("(No figure: the study file has no [rule] section; give the impact load distribution, the impact rate and each hot spot's frame span and section modulus to compare the rule-style method with the chain, as `brash fatigue rule` does for one hot spot.)".into()));
        return Ok(Vec::new());
    };
    let curve = crate::fatigue_cli::sn_curve(&rule.curve, false)?;
    let life_nmile: f64 = r.runs.iter().map(|x| x.life_distance_nmile).sum();
    let mut out = Vec::new();
    for h in &rule.hot_spots {
        let Some(direct) = r.totals.iter().find(|t| t.hot_spot_id == h.id) else {
            continue;
        };
        let inputs = SimplifiedInputs {
            load_amplitude_n: brash_fatigue::weibull::Weibull {
                shape: rule.load_shape,
                scale: rule.load_scale_kn * 1e3,
            },
            impacts_per_nmile: rule.impacts_per_nmile,
            life_distance_nmile: life_nmile,
            frame_span_m: h.frame_span_m,
            section_modulus_m3: h.section_modulus_cm3 * 1e-6,
            stress_concentration: h.scf,
        };
        let res = simplified_damage(&inputs, &curve)
            .map_err(|e| CliError::Input(format!("study [rule], hot spot {}: {e}", h.id)))?;
        out.push((h.id, res.damage, direct.total_damage));
    }
    let series = vec![
        Series {
            label: "direct (brash chain, Eq. 23)".into(),
            points: out.iter().map(|&(id, _, d)| (id as f64, d)).collect(),
            colour: 0,
            mark: Mark::LinePoints,
        },
        Series {
            label: format!("rule-style ({})", rule.curve),
            points: out.iter().map(|&(id, d, _)| (id as f64, d)).collect(),
            colour: 3,
            mark: Mark::LinePoints,
        },
    ];
    xy_figure(
        doc,
        dir,
        super::FIGURES[7],
        &Chart {
            title: "Total damage per hot spot: the rule-style method and the direct one",
            x_label: "hot spot",
            y_label: "total damage over the sub-conditions run, -",
            log_y: true,
        },
        &series,
        format!(
            "Fig. 12: the rule-style method ({} nmile in ice, {} impacts per nmile, Weibull loads k = {}, scale {} kN) beside the chain's totals.",
            life_nmile, rule.impacts_per_nmile, rule.load_shape, rule.load_scale_kn
        ),
    );
    doc.push(Block::Table(
        vec![
            "hot spot".into(),
            "rule-style".into(),
            "direct".into(),
            "rule / direct".into(),
        ],
        out.iter()
            .map(|&(id, rule, direct)| {
                vec![
                    format!("HS{id}"),
                    sci(rule),
                    sci(direct),
                    format!("{:.3}", rule / direct),
                ]
            })
            .collect(),
    ));
    Ok(out)
}

/// Pairs (lower, higher) of runs that differ in one of speed / concentration only, ordered by
/// it, with the damage of hot spot `id` in both.
/// Neighbouring runs along one variable with the other held (`key`: (held, along)), at hot spot
/// `id`: (lower's damage, higher's damage, either flagged outside the models' validity).
fn pairs_along(
    r: &StudyResult,
    id: u32,
    key: impl Fn(&RunResult) -> (u32, u32),
) -> Vec<(f64, f64, bool)> {
    let mut groups: BTreeMap<u32, Vec<(u32, f64, bool)>> = BTreeMap::new();
    for x in &r.runs {
        if let Some(d) = x.damage.iter().find(|d| d.hot_spot_id == id) {
            let (group, along) = key(x);
            groups
                .entry(group)
                .or_default()
                .push((along, d.life_damage, d.flags != 0));
        }
    }
    let mut pairs = Vec::new();
    for mut g in groups.into_values() {
        g.sort_by_key(|e| e.0);
        pairs.extend(g.windows(2).map(|w| (w[0].1, w[1].1, w[0].2 || w[1].2)));
    }
    pairs
}

fn trends(doc: &mut Document, r: &StudyResult, ids: &[u32], rule: Vec<(u32, f64, f64)>) {
    doc.push(Block::Heading(2, "The paper's trends, checked".into()));
    let mut checks = Vec::new();
    for (statement, key) in [
        (
            "damage rises with ice concentration at each speed",
            (|x: &RunResult| ((x.speed_kn * 10.0) as u32, concentration_percent(x)))
                as fn(&RunResult) -> (u32, u32),
        ),
        (
            "damage rises with speed at each ice concentration",
            |x: &RunResult| (concentration_percent(x), (x.speed_kn * 10.0) as u32),
        ),
    ] {
        let (mut holds, mut of, mut flagged, mut worst) = (0, 0, 0, f64::INFINITY);
        for &id in ids {
            for (lo, hi, invalid) in pairs_along(r, id, key) {
                of += 1;
                flagged += usize::from(invalid);
                if hi > lo {
                    holds += 1;
                }
                if lo > 0.0 {
                    worst = worst.min(hi / lo);
                }
            }
        }
        checks.push(TrendCheck {
            statement: statement.into(),
            holds,
            of,
            not_established: None,
            detail: if of > 0 {
                let invalid = if flagged > 0 {
                    format!("; {flagged} of the {of} pairs include an INVALID run")
                } else {
                    String::new()
                };
                format!("smallest ratio of the higher to the lower {worst:.3}{invalid}")
            } else {
                "no pair of runs differing in it alone".into()
            },
        });
    }
    if ids.len() >= 2 {
        let ordered = r
            .runs
            .iter()
            .filter(|x| {
                let d: Vec<Option<f64>> = ids.iter().map(|&id| damage_of(x, id)).collect();
                d.windows(2)
                    .all(|w| matches!((w[0], w[1]), (Some(a), Some(b)) if b > a))
            })
            .count();
        let names: Vec<String> = ids.iter().rev().map(|id| format!("HS{id}")).collect();
        let totals: Vec<String> = r
            .totals
            .iter()
            .map(|t| format!("HS{} {}", t.hot_spot_id, sci(t.total_damage)))
            .collect();
        checks.push(TrendCheck {
            statement: format!("{} in every sub-condition", names.join(" > ")),
            holds: ordered,
            of: r.runs.len(),
            not_established: None,
            detail: format!("totals {}", totals.join(", ")),
        });
    }
    if !rule.is_empty() {
        let conservative = rule.iter().filter(|(_, a, b)| a > b).count();
        let ratios: Vec<String> = rule
            .iter()
            .map(|(id, a, b)| format!("HS{id} {:.2}", a / b))
            .collect();
        checks.push(TrendCheck {
            statement: format!(
                "the rule-style method is more conservative than the direct one (the paper: about {}x)",
                paper::RULE_OVER_DIRECT
            ),
            holds: conservative,
            of: rule.len(),
            not_established: None,
            detail: format!("rule / direct: {}", ratios.join(", ")),
        });
    }
    let below = r.totals.iter().filter(|t| t.total_damage < r.limit).count();
    let invalid = r.totals.iter().filter(|t| t.flags != 0).count();
    let smallest_margin = sci(r
        .totals
        .iter()
        .map(|t| t.margin)
        .fold(f64::INFINITY, f64::min));
    checks.push(TrendCheck {
        statement: format!(
            "every hot spot meets D < {} (the paper: all four do)",
            r.limit
        ),
        holds: r.totals.iter().filter(|t| t.criterion_met).count(),
        of: r.totals.len(),
        // A total from a flagged run neither meets nor fails the criterion: its number is below
        // or above the limit, but the model was outside its validity.
        not_established: (invalid > 0).then(|| {
            format!(
                "{invalid} of {} totals INVALID (a run outside the models' validity)",
                r.totals.len()
            )
        }),
        detail: format!(
            "{below} of {} totals below the limit; smallest margin {smallest_margin} (limit / total)",
            r.totals.len()
        ),
    });
    doc.push(Block::Table(
        vec!["the paper states".into(), "brash".into(), "numbers".into()],
        checks
            .iter()
            .map(|c| {
                vec![
                    c.statement.clone(),
                    if c.of == 0 {
                        "not checked".into()
                    } else if let Some(why) = &c.not_established {
                        format!("not established: {why}")
                    } else if c.holds_fully() {
                        format!("holds ({} of {})", c.holds, c.of)
                    } else {
                        format!("DISAGREES ({} of {} hold)", c.holds, c.of)
                    },
                    c.detail.clone(),
                ]
            })
            .collect(),
    ));
    doc.push(Block::Text("Where brash disagrees with the paper the table says so and by how much; the scene, the structure and the S-N curve are brash's own, and no parameter was tuned to the paper's results.".into()));
}

/// The FEM report's `error_against_direct` (the worst |method − direct| over the validation
/// window, relative to direct Newmark's peak, per hot spot) in words: the worst hot spot's, in
/// percent, the window's length in samples and where it began (`start_s`, the first loaded
/// sample; absent in reports written before it was recorded). Where direct Newmark's peak over
/// the window (`direct_peaks`) was zero at every hot spot, no load reached the structure in it
/// and the comparison says nothing: "not validated".
fn reduced_model_error(
    errors: &serde_json::Value,
    validation_samples: Option<u64>,
    direct_peaks: Option<&serde_json::Value>,
    start_s: Option<f64>,
) -> String {
    let unloaded = direct_peaks
        .and_then(|p| p.as_array())
        .is_some_and(|p| !p.is_empty() && p.iter().all(|v| v.as_f64() == Some(0.0)));
    if unloaded {
        return format!(
            "not validated: no load reached the structure in the validation window ({} samples)",
            validation_samples.map_or("-".into(), |n| n.to_string())
        );
    }
    let worst = errors
        .as_array()
        .into_iter()
        .flatten()
        .enumerate()
        .filter_map(|(i, e)| e.as_f64().map(|e| (i + 1, e)))
        .max_by(|a, b| a.1.total_cmp(&b.1));
    let samples = validation_samples.map_or(String::new(), |n| format!(" over {n} samples"))
        + &start_s.map_or(String::new(), |t| format!(" from t = {t:.3} s"));
    match worst {
        Some((hot_spot, e)) => {
            format!(
                "at most {:.2e} % of direct's peak (HS{hot_spot}){samples}",
                e * 100.0
            )
        }
        None => "not validated".into(),
    }
}

/// What a run's FEM report (`NAME.fem.json`, absent for a run without one) says of its
/// reduced model's check against direct Newmark, in words for the settings table.
fn fem_validation_words(method: &str, report: Option<&serde_json::Value>) -> String {
    let samples = report
        .and_then(|j| j.get("validation_samples"))
        .and_then(|n| n.as_u64());
    match report
        .and_then(|j| j.get("error_against_direct"))
        .filter(|v| !v.is_null())
    {
        Some(errors) => {
            let peaks = report.and_then(|j| j.get("validation_direct_peak_pa"));
            let start = report
                .and_then(|j| j.get("validation_start_s"))
                .and_then(|t| t.as_f64());
            reduced_model_error(errors, samples, peaks, start)
        }
        None if method == "direct" => "(direct: none)".into(),
        None if samples == Some(0) => {
            "not validated: no load reached the structure during the run".into()
        }
        None => "not validated".into(),
    }
}

fn settings(doc: &mut Document, r: &StudyResult, runs: &[RunData]) {
    doc.push(Block::Heading(
        2,
        "Runs: settings, wall time and the reduced models' reported error".into(),
    ));
    let rows = r
        .runs
        .iter()
        .zip(runs)
        .map(|(x, d)| {
            let plan = d.plan.as_ref();
            let fem = plan.and_then(|p| {
                p.nodes.iter().find(
                    |n| matches!(&n.launch, brash_launch::NodeLaunch::Builtin(k) if k == "fem"),
                )
            });
            let method = fem
                .and_then(|n| n.params.get("method"))
                .and_then(|m| m.as_str())
                .unwrap_or("direct")
                .to_string();
            let report = d.fem_report.as_ref();
            let dofs = report
                .and_then(|j| j.get("free_dofs"))
                .map_or("-".into(), |v| v.to_string());
            let error = fem_validation_words(&method, report);
            let interval = plan
                .and_then(|p| crate::scene::with_scene(p).ok())
                .and_then(|p| p.scene.as_ref().map(|s| s.load_interval_s * 1e3));
            vec![
                format!("{}", x.sub_condition),
                format!("{}", x.speed_kn),
                format!("{:.0}", x.concentration * 100.0),
                plan.map_or("-".into(), |p| p.seed.to_string()),
                plan.map_or("-".into(), |p| format!("{}", p.duration_s)),
                interval.map_or("-".into(), |i| format!("{i}")),
                method,
                dofs,
                error,
                if x.wall_s.is_finite() {
                    format!("{:.1}", x.wall_s)
                } else {
                    "-".into()
                },
                if x.reused {
                    "reused".into()
                } else {
                    "run".into()
                },
                percent(x.probability),
            ]
        })
        .collect();
    doc.push(Block::Table(
        vec![
            "sub-condition".into(),
            "speed, kn".into(),
            "ice, %".into(),
            "seed".into(),
            "simulated, s".into(),
            "load interval, ms".into(),
            "FEM method".into(),
            "FEM dofs".into(),
            "reduced model's error against direct".into(),
            "wall, s".into(),
            "this study".into(),
            "probability".into(),
        ],
        rows,
    ));
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::study::HotSpotTotal;

    fn result(totals: Vec<HotSpotTotal>) -> StudyResult {
        StudyResult {
            name: "t".into(),
            study_file: "t.study.toml".into(),
            base: "t.toml".into(),
            study_text: String::new(),
            limit: 0.5,
            runs: Vec::new(),
            missing: Vec::new(),
            totals,
            curve: "D-air".into(),
            wall_s: 0.0,
            jobs: 1,
        }
    }

    fn total(id: u32, damage: f64, flags: u32) -> HotSpotTotal {
        HotSpotTotal {
            hot_spot_id: id,
            total_damage: damage,
            margin: 0.5 / damage,
            criterion_met: damage < 0.5 && flags == 0,
            flags,
        }
    }

    /// The row of the trends table whose statement contains `statement`, for hot spots `ids`.
    fn trend_row(r: &StudyResult, ids: &[u32], statement: &str) -> Vec<String> {
        let mut doc = Document::default();
        trends(&mut doc, r, ids, Vec::new());
        let Some(Block::Table(_, rows)) = doc.blocks.iter().find(|b| matches!(b, Block::Table(..)))
        else {
            panic!("no trends table")
        };
        rows.iter()
            .find(|row| row[0].contains(statement))
            .unwrap_or_else(|| panic!("no row {statement:?}"))
            .clone()
    }

    /// The row of the D < 0.5 check in the trends table.
    fn criterion_row(r: &StudyResult) -> Vec<String> {
        trend_row(r, &[1, 2], "meets D < 0.5")
    }

    #[test]
    fn a_flagged_total_below_the_limit_neither_meets_nor_fails_the_criterion() {
        // Both totals below 0.5, one from a run outside the models' validity: not established,
        // and the numbers still say both are below.
        let row = criterion_row(&result(vec![total(1, 0.04, 0), total(2, 0.01, 18)]));
        assert!(
            row[1].starts_with("not established: 1 of 2 totals INVALID"),
            "{row:?}"
        );
        assert!(
            row[2].starts_with("2 of 2 totals below the limit"),
            "{row:?}"
        );
        // Valid and below: holds; valid and one above: disagrees.
        let row = criterion_row(&result(vec![total(1, 0.04, 0), total(2, 0.01, 0)]));
        assert_eq!(row[1], "holds (2 of 2)");
        let row = criterion_row(&result(vec![total(1, 0.7, 0), total(2, 0.01, 0)]));
        assert_eq!(row[1], "DISAGREES (1 of 2 hold)");
        assert!(
            row[2].starts_with("1 of 2 totals below the limit"),
            "{row:?}"
        );
    }

    #[test]
    fn ratios_are_given_to_three_significant_figures() {
        assert_eq!(ratio3(154.23), "154");
        assert_eq!(ratio3(80.84), "80.8");
        assert_eq!(ratio3(2.699), "2.70");
        assert_eq!(ratio3(0.5238), "0.524");
        assert_eq!(ratio3(1234.4), "1234");
    }

    #[test]
    fn a_trend_over_an_invalid_run_says_so() {
        let run = |n: u32, speed_kn: f64, damage: f64, flags: u32| RunResult {
            sub_condition: n,
            speed_kn,
            concentration: 0.9,
            probability: 1.0 / 12.0,
            life_distance_nmile: 21_130.0,
            launch: "sc.toml".into(),
            recording: "sc.mcap".into(),
            run_id: 0,
            wall_s: 1.0,
            reused: false,
            damage: vec![DamageSummary {
                hot_spot_id: 1,
                sub_condition: n,
                flags,
                reserved: 0,
                window_damage: damage,
                life_scale: 1.0,
                life_damage: damage,
                cycle_count: 1.0,
                max_range_pa: 0.0,
                ci95_relative: 0.0,
            }],
        };
        let mut r = result(vec![total(1, 0.03, 18)]);
        r.runs = vec![
            run(6, 6.0, 1e-3, 0),
            run(9, 9.0, 2e-3, 0),
            run(12, 12.0, 4e-2, 18),
        ];
        let speed = trend_row(&r, &[1], "rises with speed");
        assert_eq!(speed[1], "holds (2 of 2)");
        assert!(
            speed[2].ends_with("; 1 of the 2 pairs include an INVALID run"),
            "{speed:?}"
        );
    }

    #[test]
    fn a_speed_rise_is_taken_apart_into_cycles_per_mile_and_damage_per_cycle() {
        let summary = |cycles: f64, window: f64, life: f64| DamageSummary {
            hot_spot_id: 1,
            sub_condition: 0,
            flags: 0,
            reserved: 0,
            window_damage: window,
            life_scale: life / window,
            life_damage: life,
            cycle_count: cycles,
            max_range_pa: 0.0,
            ci95_relative: 0.0,
        };
        // 6 kn: 100 cycles, window damage 1e-6, over a life of scale S/L = 1000; 12 kn over the
        // same time sails twice as far (its S/L half): 150 cycles, window damage 6e-6.
        let slow = summary(100.0, 1e-6, 1e-3);
        let fast = summary(150.0, 6e-6, 3e-3);
        let rise = SpeedRise::of((2.0, &slow), (5.0, &fast));
        // Cycles per mile: (150/12)/(100/6) = 0.75; per cycle (6e-6/150)/(1e-6/100) = 4;
        // the life damage 3x = 0.75 x 4: the decomposition is exact.
        assert!((rise.cycles_per_mile - 0.75).abs() < 1e-12, "{rise:?}");
        assert!((rise.damage_per_cycle - 4.0).abs() < 1e-12, "{rise:?}");
        assert!((rise.life_damage - 3.0).abs() < 1e-12, "{rise:?}");
        assert!((rise.cycles_per_mile * rise.damage_per_cycle - rise.life_damage).abs() < 1e-12);
        assert!((rise.stress_sd - 2.5).abs() < 1e-12);
    }

    #[test]
    fn the_reduced_models_error_is_stated_in_percent_at_its_worst_hot_spot() {
        let errors = serde_json::json!([5.06e-10, 4.7e-11, 1.2e-3, 4.2e-11]);
        assert_eq!(
            reduced_model_error(
                &errors,
                Some(501),
                Some(&serde_json::json!([1e6, 2e6])),
                None
            ),
            "at most 1.20e-1 % of direct's peak (HS3) over 501 samples"
        );
        assert_eq!(
            reduced_model_error(&serde_json::json!([]), None, None, None),
            "not validated"
        );
        // At 3 kn the bow meets no ice in the first second: a window of zeros proves nothing.
        assert_eq!(
            reduced_model_error(
                &serde_json::json!([0.0, 0.0]),
                Some(501),
                Some(&serde_json::json!([0.0, 0.0])),
                None
            ),
            "not validated: no load reached the structure in the validation window (501 samples)"
        );
    }

    #[test]
    fn the_settings_table_says_where_the_validation_window_began_and_when_it_had_no_load() {
        let report = serde_json::json!({
            "error_against_direct": [1.2e-3, 4.0e-4],
            "validation_samples": 501,
            "validation_start_s": 12.25,
            "validation_direct_peak_pa": [1e6, 2e6],
        });
        assert_eq!(
            fem_validation_words("impulse", Some(&report)),
            "at most 1.20e-1 % of direct's peak (HS1) over 501 samples from t = 12.250 s"
        );
        let unloaded = serde_json::json!({
            "error_against_direct": null,
            "validation_samples": 0,
            "validation_start_s": null,
        });
        assert_eq!(
            fem_validation_words("impulse", Some(&unloaded)),
            "not validated: no load reached the structure during the run"
        );
        assert_eq!(
            fem_validation_words("direct", Some(&unloaded)),
            "(direct: none)"
        );
        assert_eq!(fem_validation_words("impulse", None), "not validated");
        // A report written before the window's start was recorded reads as before.
        let older = serde_json::json!({
            "error_against_direct": [1.2e-3],
            "validation_samples": 201,
        });
        assert_eq!(
            fem_validation_words("modal", Some(&older)),
            "at most 1.20e-1 % of direct's peak (HS1) over 201 samples"
        );
    }
}
