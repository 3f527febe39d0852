//! Palmgren–Miner damage (Eq. 20–21), its scaling to the ship's life (Eq. 22) and the sum over
//! sub-conditions (Eq. 23), with the study plan of the paper's Table 1.

use brash_schemas::ParamError;
use serde::{Deserialize, Serialize};

use crate::FatigueError;
use crate::mean_stress::{CompressiveMean, MeanStressCorrection};
use crate::rainflow::Cycle;
use crate::sn_curve::SnCurve;

/// Design criterion on the total damage of ice-going ships (Lloyd's Register, as the paper cites).
pub const DESIGN_DAMAGE_LIMIT: f64 = 0.5;

/// Metres in a nautical mile.
pub const NMILE_M: f64 = 1852.0;

/// How cycles become damage: correction, curve, thickness.
#[derive(Debug, Clone)]
pub struct DamageModel {
    /// The S–N curve.
    pub curve: SnCurve,
    /// Mean-stress correction.
    pub correction: MeanStressCorrection,
    /// Rule for compressive means.
    pub compressive: CompressiveMean,
    /// Factor on ranges from the thickness correction.
    pub thickness_factor: f64,
}

/// Miner sum of one series, accumulated cycle by cycle (bounded memory).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct MinerSum {
    /// Σ n/N (Eq. 21).
    pub damage: f64,
    /// Σ n (half cycles count ½).
    pub cycles: f64,
    /// Largest counted range, Pa.
    pub max_range_pa: f64,
    /// Number of cycle records added.
    pub records: usize,
}

impl DamageModel {
    /// The model of `curve` with no mean-stress correction and no thickness correction.
    pub fn uncorrected(curve: SnCurve) -> DamageModel {
        DamageModel {
            curve,
            correction: MeanStressCorrection::None,
            compressive: CompressiveMean::Zero,
            thickness_factor: 1.0,
        }
    }

    /// Adds one cycle (Eq. 20: n/N at its corrected range) to `sum`.
    pub fn add(&self, sum: &mut MinerSum, cycle: &Cycle) -> Result<(), FatigueError> {
        let eq = self
            .correction
            .equivalent_range(cycle, self.compressive, sum.records)?;
        let n = self
            .curve
            .cycles_to_failure(eq * self.thickness_factor * 1e-6);
        sum.damage += cycle.count / n;
        sum.cycles += cycle.count;
        sum.max_range_pa = sum.max_range_pa.max(cycle.range);
        sum.records += 1;
        Ok(())
    }
}

/// Life scale S/L of Eq. 22: life distance of the sub-condition over the distance sailed in the
/// counted window.
pub fn life_scale(
    life_distance_nmile: f64,
    speed_kn: f64,
    window_s: f64,
) -> Result<f64, FatigueError> {
    if !(speed_kn > 0.0 && window_s > 0.0 && life_distance_nmile >= 0.0) {
        let (key, value, allowed) = if speed_kn.is_nan() || speed_kn <= 0.0 {
            ("speed_kn", speed_kn, "must be > 0 for the life scaling")
        } else if window_s.is_nan() || window_s <= 0.0 {
            ("window_s", window_s, "must be > 0 for the life scaling")
        } else {
            (
                "life_distance_nmile",
                life_distance_nmile,
                "must be >= 0 for the life scaling",
            )
        };
        return Err(ParamError::value(key, value, allowed).into());
    }
    let sailed_nmile = speed_kn * window_s / 3600.0;
    Ok(life_distance_nmile / sailed_nmile)
}

/// One fatigue sub-condition of a study plan.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SubCondition {
    /// Number (Table 1's first column).
    pub number: u32,
    /// Ship speed, kn.
    pub speed_kn: f64,
    /// Sea-ice concentration, 0–1.
    pub concentration: f64,
    /// Probability of the sub-condition.
    pub probability: f64,
    /// Distance sailed in it over the ship's life, nmile.
    pub life_distance_nmile: f64,
}

/// The paper's Table 1: 3, 6, 9, 12 kn × 50, 70, 90 % concentration, probability 1/12 each,
/// 21 130 nmile each (253 560 nmile in 25 years on the East Siberian route).
pub fn table1() -> Vec<SubCondition> {
    let mut plan = Vec::new();
    for (i, speed) in [3.0, 6.0, 9.0, 12.0].into_iter().enumerate() {
        for (j, c) in [0.5, 0.7, 0.9].into_iter().enumerate() {
            plan.push(SubCondition {
                number: (3 * i + j + 1) as u32,
                speed_kn: speed,
                concentration: c,
                probability: 1.0 / 12.0,
                life_distance_nmile: 21_130.0,
            });
        }
    }
    plan
}

/// Sum over sub-conditions (Eq. 23) and the margin against the design criterion.
pub fn total_damage(per_condition_life_damage: &[f64]) -> (f64, f64) {
    let d: f64 = per_condition_life_damage.iter().sum();
    (
        d,
        if d > 0.0 {
            DESIGN_DAMAGE_LIMIT / d
        } else {
            f64::INFINITY
        },
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sn_curve::KneeConvention;

    #[test]
    fn constant_amplitude_gives_n_over_n_exactly() {
        let curve = SnCurve::by_name("D-air", KneeConvention::Tabulated).unwrap();
        let model = DamageModel::uncorrected(curve.clone());
        let mut sum = MinerSum::default();
        let c = Cycle {
            range: 80e6,
            mean: 0.0,
            count: 1.0,
            start: 0,
            end: 1,
            from: -40e6,
            to: 40e6,
        };
        for _ in 0..1000 {
            model.add(&mut sum, &c).unwrap();
        }
        let expected = 1000.0 / curve.cycles_to_failure(80.0);
        assert!(
            (sum.damage / expected - 1.0).abs() < 1e-12,
            "{} vs {expected}",
            sum.damage
        );
        assert_eq!(sum.cycles, 1000.0);
    }

    #[test]
    fn table1_has_twelve_equal_sub_conditions_summing_to_the_life_distance() {
        let t = table1();
        assert_eq!(t.len(), 12);
        assert_eq!(
            t[4],
            SubCondition {
                number: 5,
                speed_kn: 6.0,
                concentration: 0.7,
                probability: 1.0 / 12.0,
                life_distance_nmile: 21_130.0
            }
        );
        let total: f64 = t.iter().map(|s| s.life_distance_nmile).sum();
        assert_eq!(total, 253_560.0); // 1014.24 nmile × 10 voyages × 25 years
        assert!((t.iter().map(|s| s.probability).sum::<f64>() - 1.0).abs() < 1e-12);
    }

    #[test]
    fn life_scale_is_distance_over_distance_sailed() {
        // 300 s at 6 kn = 0.5 nmile; 21 130 nmile / 0.5 nmile = 42 260.
        assert!((life_scale(21_130.0, 6.0, 300.0).unwrap() - 42_260.0).abs() < 1e-9);
        assert!(life_scale(21_130.0, 0.0, 300.0).is_err());
    }

    #[test]
    fn the_paper_table2_totals_are_the_sums_of_their_conditions() {
        // Eq. 23 on the paper's Table 2, hot spot 4: the printed total is 2.68E-01.
        let hs4 = [
            3.77e-3, 7.30e-3, 9.20e-3, 8.52e-3, 1.15e-2, 1.70e-2, 1.77e-2, 2.48e-2, 3.05e-2,
            3.25e-2, 4.29e-2, 6.24e-2,
        ];
        let (d, margin) = total_damage(&hs4);
        assert!((d - 0.268).abs() < 0.0005, "{d}");
        assert!((margin - 0.5 / d).abs() < 1e-12);
    }
}
