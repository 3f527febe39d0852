//! Mean-stress correction: the equivalent fully reversed (R = −1) range of a cycle.
//!
//! Goodman (the paper's Eq. 24): S_a/S_c + S_m/S_u = 1, so S_c = S_a / (1 − S_m/S_u).
//! Gerber: S_c = S_a / (1 − (S_m/S_u)²). Soderberg: S_c = S_a / (1 − S_m/S_y).
//! Compressive mean stress: by default treated as zero (no credit taken, the usual conservative
//! rule); [`CompressiveMean::Apply`] applies the formula as it stands (a compressive mean then
//! lowers the equivalent range; Gerber, being even in S_m, always raises it).

use brash_schemas::ParamError;
use serde::{Deserialize, Serialize};

use crate::FatigueError;
use crate::rainflow::Cycle;

/// The correction to apply.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "rule", rename_all = "kebab-case", deny_unknown_fields)]
pub enum MeanStressCorrection {
    /// No correction: the range as counted.
    None,
    /// Goodman, ultimate strength S_u (Pa).
    Goodman {
        /// Ultimate tensile strength, Pa.
        ultimate_pa: f64,
    },
    /// Gerber, ultimate strength S_u (Pa).
    Gerber {
        /// Ultimate tensile strength, Pa.
        ultimate_pa: f64,
    },
    /// Soderberg, yield strength S_y (Pa).
    Soderberg {
        /// Yield strength, Pa.
        yield_pa: f64,
    },
}

/// Rule for compressive mean stress.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum CompressiveMean {
    /// S_m < 0 is taken as 0 (default).
    #[default]
    Zero,
    /// The formula is applied to S_m < 0 as it stands.
    Apply,
}

impl MeanStressCorrection {
    /// The equivalent R = −1 range of `cycle` (Pa). `cycle_index` names the cycle in errors.
    pub fn equivalent_range(
        &self,
        cycle: &Cycle,
        compressive: CompressiveMean,
        cycle_index: usize,
    ) -> Result<f64, FatigueError> {
        let sa = 0.5 * cycle.range;
        let sm = if cycle.mean < 0.0 && compressive == CompressiveMean::Zero {
            0.0
        } else {
            cycle.mean
        };
        let (limit, ratio) = match *self {
            MeanStressCorrection::None => return Ok(cycle.range),
            MeanStressCorrection::Goodman { ultimate_pa } => (ultimate_pa, sm / ultimate_pa),
            MeanStressCorrection::Gerber { ultimate_pa } => {
                (ultimate_pa, (sm / ultimate_pa).powi(2))
            }
            MeanStressCorrection::Soderberg { yield_pa } => (yield_pa, sm / yield_pa),
        };
        if ratio >= 1.0 {
            return Err(FatigueError::MeanAboveStrength {
                cycle: cycle_index,
                start: cycle.start,
                mean_pa: cycle.mean,
                strength_pa: limit,
            });
        }
        Ok(2.0 * sa / (1.0 - ratio))
    }

    /// Checks the strength is a positive number.
    pub fn validate(&self) -> Result<(), FatigueError> {
        let v = match *self {
            MeanStressCorrection::None => return Ok(()),
            MeanStressCorrection::Goodman { ultimate_pa }
            | MeanStressCorrection::Gerber { ultimate_pa } => ultimate_pa,
            MeanStressCorrection::Soderberg { yield_pa } => yield_pa,
        };
        if v.is_finite() && v > 0.0 {
            Ok(())
        } else {
            Err(ParamError::value(
                "mean-stress correction strength",
                format!("{v} Pa"),
                "must be > 0",
            )
            .into())
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cycle(range: f64, mean: f64) -> Cycle {
        Cycle {
            range,
            mean,
            count: 1.0,
            start: 7,
            end: 9,
            from: mean - range / 2.0,
            to: mean + range / 2.0,
        }
    }

    #[test]
    fn goodman_satisfies_eq_24() {
        let su = 500e6;
        let c = cycle(100e6, 100e6);
        let sc = MeanStressCorrection::Goodman { ultimate_pa: su }
            .equivalent_range(&c, CompressiveMean::Zero, 0)
            .unwrap()
            / 2.0;
        // S_a/S_c + S_m/S_u = 1
        assert!((50e6 / sc + 100e6 / su - 1.0).abs() < 1e-12);
    }

    #[test]
    fn gerber_and_soderberg_bracket_goodman() {
        let c = cycle(100e6, 150e6);
        let eq =
            |m: MeanStressCorrection| m.equivalent_range(&c, CompressiveMean::Zero, 0).unwrap();
        let gerber = eq(MeanStressCorrection::Gerber { ultimate_pa: 500e6 });
        let goodman = eq(MeanStressCorrection::Goodman { ultimate_pa: 500e6 });
        let soderberg = eq(MeanStressCorrection::Soderberg { yield_pa: 355e6 });
        assert!(gerber < goodman && goodman < soderberg);
        assert!((gerber - 100e6 / (1.0 - 0.09)).abs() < 1.0);
    }

    #[test]
    fn compressive_mean_rule_is_applied_as_stated() {
        let c = cycle(100e6, -100e6);
        let g = MeanStressCorrection::Goodman { ultimate_pa: 500e6 };
        assert_eq!(
            g.equivalent_range(&c, CompressiveMean::Zero, 0).unwrap(),
            100e6
        );
        assert!(g.equivalent_range(&c, CompressiveMean::Apply, 0).unwrap() < 100e6);
    }

    #[test]
    fn a_mean_at_or_above_the_strength_is_an_error_naming_the_cycle() {
        let c = cycle(10e6, 500e6);
        let e = MeanStressCorrection::Goodman { ultimate_pa: 500e6 }
            .equivalent_range(&c, CompressiveMean::Zero, 42)
            .unwrap_err();
        assert!(
            e.to_string().contains("cycle 42 (starting at sample 7)"),
            "{e}"
        );
    }
}
