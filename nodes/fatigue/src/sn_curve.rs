//! S–N curves: N(S) = 10^(log a_i) · S^(−m_i) on each segment, S the stress range in MPa.
//!
//! * **DNV-RP-C203** (B1 … W3) in air (knee at N = 10⁷), in seawater with cathodic protection
//!   (log a₁ lower by 0.4, knee at N = 10⁶, log a₂ as in air) and under free corrosion (one slope,
//!   m = 3), with the thickness correction (t/25 mm)^k for t > 25 mm.
//! * **IIW** FAT classes: N = 2·10⁶ (FAT/S)³ down to the knee at N = 10⁷, then slope m₂
//!   (22 by default, the IIW 2016 value for variable amplitude; 5 for the older Miner-modified rule).
//! * **User curves** of one, two or three slopes (the paper's low-temperature curve is one).
//!
//! Knee convention for two-slope DNV curves: the tabulated log a₂ makes the curve jump very
//! slightly at the knee (D in air: 15.606 tabulated against 15.6067 for continuity).
//! [`KneeConvention::Tabulated`] (default) uses the printed value and finds the knee stress from
//! the first segment; [`KneeConvention::Continuous`] recomputes log a₂ so the curve is continuous.

use serde::{Deserialize, Serialize};

use crate::FatigueError;

/// One segment of a curve: N = 10^log_a · S^(−m) for N up to `n_end` (the next knee).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Segment {
    /// Inverse slope m.
    pub m: f64,
    /// log₁₀ a (S in MPa).
    pub log_a: f64,
    /// Cycles at the end of this segment (the knee); infinity for the last.
    pub n_end: f64,
}

/// An S–N curve.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SnCurve {
    /// Name, e.g. `D-air`.
    pub name: String,
    /// Segments, from low to high cycle numbers.
    pub segments: Vec<Segment>,
    /// Reference thickness of the thickness correction, mm.
    pub reference_thickness_mm: f64,
    /// Thickness exponent k.
    pub thickness_exponent: f64,
}

/// Knee convention for the tabulated two-slope curves.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum KneeConvention {
    /// The printed log a₂.
    #[default]
    Tabulated,
    /// log a₂ recomputed for continuity at the knee.
    Continuous,
}

/// DNV-RP-C203 (2016) curves in air: name, log a₁, m₁, log a₂ (m₂ = 5), thickness exponent k.
const DNV_AIR: &[(&str, f64, f64, f64, f64)] = &[
    ("B1", 15.117, 4.0, 17.146, 0.0),
    ("B2", 14.885, 4.0, 16.856, 0.0),
    ("C", 12.592, 3.0, 16.320, 0.05),
    ("C1", 12.449, 3.0, 16.081, 0.10),
    ("C2", 12.301, 3.0, 15.835, 0.15),
    ("D", 12.164, 3.0, 15.606, 0.20),
    ("E", 12.010, 3.0, 15.350, 0.20),
    ("F", 11.855, 3.0, 15.091, 0.25),
    ("F1", 11.699, 3.0, 14.832, 0.25),
    ("F3", 11.546, 3.0, 14.576, 0.25),
    ("G", 11.398, 3.0, 14.330, 0.25),
    ("W1", 11.261, 3.0, 14.101, 0.25),
    ("W2", 11.107, 3.0, 13.845, 0.25),
    ("W3", 10.970, 3.0, 13.617, 0.25),
];

/// DNV-RP-C203 (2016) Table 2-4, free corrosion: log a (m = 3), same order as [`DNV_AIR`].
const DNV_FREE_CORROSION: &[f64] = &[
    12.436, 12.262, 12.115, 11.972, 11.824, 11.687, 11.533, 11.378, 11.222, 11.068, 10.921, 10.784,
    10.630, 10.493,
];

impl SnCurve {
    /// Looks a curve up by name: `D-air`, `F-seawater-cp`, `E-free-corrosion` (DNV), `FAT90`
    /// (IIW, m₂ = 22).
    pub fn by_name(name: &str, knee: KneeConvention) -> Result<SnCurve, FatigueError> {
        if let Some(fat) = name.strip_prefix("FAT") {
            let fat: f64 = fat.parse().map_err(|_| unknown(name))?;
            return Ok(SnCurve::iiw(fat, 22.0));
        }
        let (class, env) = name.split_once('-').ok_or_else(|| unknown(name))?;
        let i = DNV_AIR
            .iter()
            .position(|c| c.0 == class)
            .ok_or_else(|| unknown(name))?;
        let (_, log_a1, m1, log_a2, k) = DNV_AIR[i];
        let two_slope = |log_a1: f64, n_knee: f64| {
            let s_knee_log = (log_a1 - n_knee.log10()) / m1;
            let log_a2 = match knee {
                KneeConvention::Tabulated => log_a2,
                KneeConvention::Continuous => n_knee.log10() + 5.0 * s_knee_log,
            };
            vec![
                Segment {
                    m: m1,
                    log_a: log_a1,
                    n_end: n_knee,
                },
                Segment {
                    m: 5.0,
                    log_a: log_a2,
                    n_end: f64::INFINITY,
                },
            ]
        };
        let segments = match env {
            "air" => two_slope(log_a1, 1e7),
            "seawater-cp" => two_slope(log_a1 - 0.4, 1e6),
            "free-corrosion" => vec![Segment {
                m: 3.0,
                log_a: DNV_FREE_CORROSION[i],
                n_end: f64::INFINITY,
            }],
            _ => return Err(unknown(name)),
        };
        Ok(SnCurve {
            name: name.to_string(),
            segments,
            reference_thickness_mm: 25.0,
            thickness_exponent: k,
        })
    }

    /// The IIW curve FAT `fat` (MPa at 2·10⁶ cycles), slope 3 to 10⁷, then `m2`.
    pub fn iiw(fat: f64, m2: f64) -> SnCurve {
        let log_a1 = (2e6f64).log10() + 3.0 * fat.log10();
        let s_knee_log = (log_a1 - 7.0) / 3.0;
        SnCurve {
            name: format!("FAT{fat}"),
            segments: vec![
                Segment {
                    m: 3.0,
                    log_a: log_a1,
                    n_end: 1e7,
                },
                Segment {
                    m: m2,
                    log_a: 7.0 + m2 * s_knee_log,
                    n_end: f64::INFINITY,
                },
            ],
            reference_thickness_mm: 25.0,
            thickness_exponent: 0.0,
        }
    }

    /// A user curve of one to three slopes: `slopes[i]`, `log_a[i]` and the knees (cycle numbers
    /// between segments, increasing).
    pub fn user(
        name: &str,
        slopes: &[f64],
        log_a: &[f64],
        knees_n: &[f64],
    ) -> Result<SnCurve, FatigueError> {
        let bad = |m: String| FatigueError::Curve {
            name: name.to_string(),
            message: m,
        };
        if slopes.is_empty()
            || slopes.len() > 3
            || log_a.len() != slopes.len()
            || knees_n.len() + 1 != slopes.len()
        {
            return Err(bad(format!(
                "needs 1 to 3 slopes, as many log_a, and one knee fewer (got {} slopes, {} log_a, {} knees)",
                slopes.len(),
                log_a.len(),
                knees_n.len()
            )));
        }
        if slopes
            .iter()
            .chain(log_a)
            .chain(knees_n)
            .any(|v| !v.is_finite() || *v <= 0.0)
        {
            return Err(bad("slopes, log_a and knees must be finite and > 0".into()));
        }
        if knees_n.windows(2).any(|w| w[1] <= w[0]) {
            return Err(bad("knees must increase".into()));
        }
        let segments = (0..slopes.len())
            .map(|i| Segment {
                m: slopes[i],
                log_a: log_a[i],
                n_end: knees_n.get(i).copied().unwrap_or(f64::INFINITY),
            })
            .collect();
        Ok(SnCurve {
            name: name.to_string(),
            segments,
            reference_thickness_mm: 25.0,
            thickness_exponent: 0.0,
        })
    }

    /// Stress range at the end of segment `i` (its knee), MPa.
    pub fn knee_stress_mpa(&self, i: usize) -> f64 {
        let s = self.segments[i];
        10f64.powf((s.log_a - s.n_end.log10()) / s.m)
    }

    /// Cycles to failure at stress range `range_mpa` (MPa). Infinite for a zero range.
    pub fn cycles_to_failure(&self, range_mpa: f64) -> f64 {
        if range_mpa <= 0.0 {
            return f64::INFINITY;
        }
        let last = self.segments.len() - 1;
        let i = (0..last)
            .find(|&i| range_mpa >= self.knee_stress_mpa(i))
            .unwrap_or(last);
        let s = self.segments[i];
        10f64.powf(s.log_a - s.m * range_mpa.log10())
    }

    /// Factor on stress ranges for plate thickness `t_mm`: (t/t_ref)^k above the reference.
    pub fn thickness_factor(&self, t_mm: f64) -> f64 {
        if t_mm > self.reference_thickness_mm {
            (t_mm / self.reference_thickness_mm).powf(self.thickness_exponent)
        } else {
            1.0
        }
    }

    /// Every tabulated curve name.
    pub fn names() -> Vec<String> {
        let mut v = Vec::new();
        for env in ["air", "seawater-cp", "free-corrosion"] {
            v.extend(DNV_AIR.iter().map(|c| format!("{}-{env}", c.0)));
        }
        v.push("FAT<class>, e.g. FAT90".into());
        v
    }
}

fn unknown(name: &str) -> FatigueError {
    FatigueError::UnknownCurve { name: name.to_string(), known: "DNV B1 … W3 as CLASS-air, CLASS-seawater-cp, CLASS-free-corrosion (e.g. D-air); IIW as FAT90".into() }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dnv_d_in_air_follows_its_table_on_both_slopes() {
        let d = SnCurve::by_name("D-air", KneeConvention::Tabulated).unwrap();
        // First slope: N = 10^12.164 S^-3.
        let s = 100.0;
        assert!((d.cycles_to_failure(s) / 10f64.powf(12.164 - 3.0 * 2.0) - 1.0).abs() < 1e-12);
        // Knee stress: 10^((12.164 - 7)/3) = 52.63 MPa.
        assert!((d.knee_stress_mpa(0) - 10f64.powf(5.164 / 3.0)).abs() < 1e-9);
        // Second slope uses the tabulated 15.606.
        let s = 30.0;
        assert!(
            (d.cycles_to_failure(s) / 10f64.powf(15.606 - 5.0 * s.log10()) - 1.0).abs() < 1e-12
        );
    }

    #[test]
    fn knee_conventions_differ_as_documented() {
        let tab = SnCurve::by_name("D-air", KneeConvention::Tabulated).unwrap();
        let con = SnCurve::by_name("D-air", KneeConvention::Continuous).unwrap();
        let expected = 7.0 + 5.0 * (12.164 - 7.0) / 3.0; // 15.6067
        assert!((con.segments[1].log_a - expected).abs() < 1e-12);
        assert!((tab.segments[1].log_a - 15.606).abs() < 1e-12);
        // Continuous: N just below and above the knee agree; tabulated: a small jump.
        let k = con.knee_stress_mpa(0);
        let below = con.cycles_to_failure(k * (1.0 + 1e-12));
        let above = con.cycles_to_failure(k * (1.0 - 1e-12));
        assert!((below / above - 1.0).abs() < 1e-9);
        let jump =
            tab.cycles_to_failure(k * (1.0 - 1e-12)) / tab.cycles_to_failure(k * (1.0 + 1e-12));
        assert!((jump - 10f64.powf(15.606 - expected)).abs() < 1e-6);
    }

    #[test]
    fn seawater_cp_is_lower_by_0_4_with_the_knee_at_1e6() {
        let cp = SnCurve::by_name("F-seawater-cp", KneeConvention::Tabulated).unwrap();
        assert!((cp.segments[0].log_a - (11.855 - 0.4)).abs() < 1e-12);
        assert_eq!(cp.segments[0].n_end, 1e6);
        assert!((cp.cycles_to_failure(cp.knee_stress_mpa(0)) / 1e6 - 1.0).abs() < 1e-9);
    }

    #[test]
    fn thickness_correction_applies_above_25_mm() {
        let d = SnCurve::by_name("D-air", KneeConvention::Tabulated).unwrap();
        assert_eq!(d.thickness_factor(20.0), 1.0);
        assert!((d.thickness_factor(50.0) - 2f64.powf(0.2)).abs() < 1e-12);
    }

    #[test]
    fn iiw_fat_class_is_its_stress_at_two_million_cycles() {
        let fat = SnCurve::by_name("FAT90", KneeConvention::Tabulated).unwrap();
        assert!((fat.cycles_to_failure(90.0) / 2e6 - 1.0).abs() < 1e-12);
        assert!((fat.cycles_to_failure(fat.knee_stress_mpa(0)) / 1e7 - 1.0).abs() < 1e-9);
    }

    #[test]
    fn unknown_curve_is_named() {
        let e = SnCurve::by_name("D-water", KneeConvention::Tabulated)
            .unwrap_err()
            .to_string();
        assert!(e.contains("'D-water'"), "{e}");
        assert!(SnCurve::by_name("Q-air", KneeConvention::Tabulated).is_err());
    }

    #[test]
    fn user_curves_are_checked() {
        assert!(SnCurve::user("lt", &[3.0, 5.0], &[12.5, 16.0], &[1e7]).is_ok());
        assert!(SnCurve::user("lt", &[3.0, 5.0], &[12.5], &[1e7]).is_err());
        assert!(SnCurve::user("lt", &[3.0, 5.0, 7.0], &[12.5, 16.0, 18.0], &[1e8, 1e7]).is_err());
    }
}
