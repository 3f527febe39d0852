//! The study file's text (`brash study STUDY.toml`): its sections, and the checks that need
//! nothing but the text — TOML with unknown keys refused (named with their line), the study's
//! name, Table 1's sub-condition numbers, the duration, the rule-style method's inputs.
//!
//! Resolving a study into one launch file per sub-condition needs the base scene and every
//! node's parameter checks, and is the command line's (`brash::study::file::resolve`); this part
//! lives beside the launch file's parser so that both are fuzzed alone (`fuzz/`).

use std::collections::BTreeSet;

use serde::{Deserialize, Serialize};

/// A whole study file. Unknown keys are refused.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StudyFile {
    /// `[study]`: what to run.
    pub study: StudySection,
    /// `[fatigue]`: keys set on the fatigue node's parameters of every run (e.g. `user_curve`).
    #[serde(default)]
    pub fatigue: toml::Table,
    /// `[rule]`: the rule-style method's inputs, for the report's comparison (Fig. 12).
    #[serde(default)]
    pub rule: Option<RuleSection>,
}

/// `[study]`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StudySection {
    /// Name of the study (letters, digits, `-`, `_`): the runs are named `NAME-scNN`.
    pub name: String,
    /// The base scene: a launch file with a DEM node (its `scene`) and a fatigue node, relative
    /// to the study file.
    pub base: String,
    /// The study's directory (resolved launch files, recordings, logs, study.json, the report),
    /// relative to the study file. Default: `recordings/out/NAME` under the current directory.
    pub dir: Option<String>,
    /// Table 1's sub-conditions to run (1–12, each once). Default: all twelve.
    pub sub_conditions: Option<Vec<u32>>,
    /// Simulated duration of every run, s (default: the base's).
    pub duration_s: Option<f64>,
    /// Seed of every run (default: the base's).
    pub seed: Option<u64>,
}

/// `[rule]`: inputs of the rule-style method ([`brash_fatigue::simplified`]), per hot spot.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RuleSection {
    /// Weibull shape of the impact load amplitudes.
    pub load_shape: f64,
    /// Weibull scale of the impact load amplitudes, kN.
    pub load_scale_kn: f64,
    /// Impacts per nautical mile sailed in ice.
    pub impacts_per_nmile: f64,
    /// S–N curve name (default `D-air`).
    #[serde(default = "default_curve")]
    pub curve: String,
    /// The hot spots' beam data.
    pub hot_spots: Vec<RuleHotSpot>,
}

fn default_curve() -> String {
    "D-air".into()
}

/// One hot spot of `[rule]`.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RuleHotSpot {
    /// Hot-spot number (HS1 = 1).
    pub id: u32,
    /// Frame span l, m.
    pub frame_span_m: f64,
    /// Section modulus Z of the frame with its effective plating, cm³.
    pub section_modulus_cm3: f64,
    /// Structural stress concentration factor.
    #[serde(default = "one")]
    pub scf: f64,
}

fn one() -> f64 {
    1.0
}

/// Parses and checks a study file's text; `shown` names the file in the messages. The S–N
/// curve named in `[rule]` is checked by the caller, who knows the curves.
pub fn parse_study_text(shown: &str, text: &str) -> Result<StudyFile, String> {
    let file: StudyFile = toml::from_str(text)
        .map_err(|e| format!("{shown}: {}", crate::resolve::toml_error_at(text, &e)))?;
    let s = &file.study;
    if !crate::resolve::is_plain_name(&s.name) {
        return Err(format!(
            "{shown}: study.name = {:?} is not allowed (use letters, digits, '-' and '_')",
            s.name
        ));
    }
    if let Some(list) = &s.sub_conditions {
        let mut seen = BTreeSet::new();
        for &n in list {
            if !(1..=12).contains(&n) {
                return Err(format!(
                    "{shown}: study.sub_conditions: {n} is not in Table 1 (allowed 1 ..= 12)"
                ));
            }
            if !seen.insert(n) {
                return Err(format!(
                    "{shown}: study.sub_conditions: {n} is given twice (each sub-condition once)"
                ));
            }
        }
        if list.is_empty() {
            return Err(format!(
                "{shown}: study.sub_conditions is empty (leave it out for all twelve)"
            ));
        }
    }
    if let Some(d) = s.duration_s
        && !(d.is_finite() && d > 0.0)
    {
        return Err(format!("{shown}: study.duration_s = {d} must be > 0 s"));
    }
    if let Some(rule) = &file.rule {
        check_rule(rule).map_err(|m| format!("{shown}: rule.{m}"))?;
    }
    Ok(file)
}

impl StudyFile {
    /// Table 1's sub-conditions the study runs, in the order given (default: all twelve).
    pub fn sub_condition_numbers(&self) -> Vec<u32> {
        self.study
            .sub_conditions
            .clone()
            .unwrap_or_else(|| (1..=12).collect())
    }
}

fn check_rule(r: &RuleSection) -> Result<(), String> {
    let positive = |key: &str, v: f64| {
        if v.is_finite() && v > 0.0 {
            Ok(())
        } else {
            Err(format!("{key} = {v} must be > 0"))
        }
    };
    positive("load_shape", r.load_shape)?;
    positive("load_scale_kn", r.load_scale_kn)?;
    positive("impacts_per_nmile", r.impacts_per_nmile)?;
    if r.hot_spots.is_empty() {
        return Err(
            "hot_spots is empty: give each hot spot's frame_span_m and section_modulus_cm3".into(),
        );
    }
    for h in &r.hot_spots {
        positive(
            &format!("hot_spots (id {}) frame_span_m", h.id),
            h.frame_span_m,
        )?;
        positive(
            &format!("hot_spots (id {}) section_modulus_cm3", h.id),
            h.section_modulus_cm3,
        )?;
        positive(&format!("hot_spots (id {}) scf", h.id), h.scf)?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    const GOOD: &str = "[study]\nname = \"s\"\nbase = \"b.toml\"\nsub_conditions = [4, 12]\n";

    #[test]
    fn a_study_text_is_parsed_and_its_numbers_kept_in_order() {
        let f = parse_study_text("s.study.toml", GOOD).unwrap();
        assert_eq!(f.sub_condition_numbers(), vec![4, 12]);
        let all =
            parse_study_text("s.study.toml", "[study]\nname = \"s\"\nbase = \"b\"\n").unwrap();
        assert_eq!(all.sub_condition_numbers(), (1..=12).collect::<Vec<_>>());
    }

    #[test]
    fn a_bad_study_text_is_refused_naming_the_key_and_what_is_allowed() {
        for (text, says) in [
            (
                GOOD.replace("[4, 12]", "[4, 13]"),
                "13 is not in Table 1 (allowed 1 ..= 12)",
            ),
            (GOOD.replace("[4, 12]", "[4, 4]"), "4 is given twice"),
            (GOOD.replace("[4, 12]", "[]"), "sub_conditions is empty"),
            (
                GOOD.replace("\"s\"", "\"a b\""),
                "study.name = \"a b\" is not allowed",
            ),
            (
                format!("{GOOD}duration_s = -1.0\n"),
                "study.duration_s = -1 must be > 0 s",
            ),
            (
                format!("{GOOD}speed = 3\n"),
                "line 5: unknown field `speed`",
            ),
            (
                format!(
                    "{GOOD}[rule]\nload_shape = 0.0\nload_scale_kn = 1.0\nimpacts_per_nmile = 1.0\nhot_spots = []\n"
                ),
                "rule.load_shape = 0 must be > 0",
            ),
        ] {
            let e = parse_study_text("s.study.toml", &text).unwrap_err();
            assert!(
                e.starts_with("s.study.toml: ") && e.contains(says),
                "{text}\n{e}"
            );
        }
    }
}
