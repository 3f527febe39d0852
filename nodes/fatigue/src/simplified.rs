//! A simplified, rule-style ice fatigue assessment, in the spirit of Lloyd's Register ShipRight
//! FDA ICE, for the comparison of the paper's Fig. 12.
//!
//! **The LR procedure itself is not public; this is not it.** What is implemented, and every
//! assumption it makes:
//!
//! 1. Ice impact load amplitudes F are Weibull distributed; shape and scale are inputs (e.g. the
//!    fit of the DEM ice-load peaks, or an empirical distribution).
//! 2. The number of impacts over the life is an empirical rate per nautical mile times the life
//!    distance — independent of ice concentration and of ship–ice relative speed, which is the
//!    simplification the paper names as the main reason the rule method is conservative.
//! 3. The hot-spot stress of one impact comes from beam theory: a frame of span l, fixed at both
//!    ends, loaded at mid-span, has its largest moment F·l/8 at the supports, so
//!    σ = SCF · F·l / (8 Z) with Z the section modulus of frame and effective plating and SCF a
//!    structural stress concentration factor.
//! 4. Each impact is one stress cycle from zero to σ (range σ, R = 0); no mean-stress correction.
//! 5. The damage is the closed form of [`crate::weibull::weibull_damage`] on the chosen S–N curve:
//!    stress ranges are Weibull with the load's shape and the load's scale times l·SCF/(8 Z).

use brash_schemas::ParamError;
use serde::{Deserialize, Serialize};

use crate::FatigueError;
use crate::sn_curve::SnCurve;
use crate::weibull::{Weibull, weibull_damage};

/// Inputs of the simplified assessment.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SimplifiedInputs {
    /// Ice impact load amplitude distribution, N.
    pub load_amplitude_n: Weibull,
    /// Impacts per nautical mile sailed in ice.
    pub impacts_per_nmile: f64,
    /// Distance sailed in ice over the life, nmile.
    pub life_distance_nmile: f64,
    /// Frame span l, m.
    pub frame_span_m: f64,
    /// Section modulus Z of frame with effective plating, m³.
    pub section_modulus_m3: f64,
    /// Structural stress concentration factor at the hot spot.
    pub stress_concentration: f64,
}

/// Result of the simplified assessment.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SimplifiedResult {
    /// Stress range distribution, MPa.
    pub stress_range_mpa: Weibull,
    /// Number of impacts (cycles) over the life.
    pub cycles: f64,
    /// Life damage.
    pub damage: f64,
}

/// Hot-spot stress per newton of impact load, Pa/N (assumption 3).
pub fn stress_per_newton(i: &SimplifiedInputs) -> f64 {
    i.stress_concentration * i.frame_span_m / (8.0 * i.section_modulus_m3)
}

/// Runs the simplified assessment on `curve`.
pub fn simplified_damage(
    i: &SimplifiedInputs,
    curve: &SnCurve,
) -> Result<SimplifiedResult, FatigueError> {
    let positive = [
        ("load_amplitude_n.shape", i.load_amplitude_n.shape),
        ("load_amplitude_n.scale", i.load_amplitude_n.scale),
        ("frame_span_m", i.frame_span_m),
        ("section_modulus_m3", i.section_modulus_m3),
        ("stress_concentration", i.stress_concentration),
    ];
    for (k, v) in positive {
        if !(v.is_finite() && v > 0.0) {
            return Err(ParamError::value(k, v, "must be > 0").into());
        }
    }
    if !(i.impacts_per_nmile >= 0.0 && i.life_distance_nmile >= 0.0) {
        let (k, v) = if i.impacts_per_nmile >= 0.0 {
            ("life_distance_nmile", i.life_distance_nmile)
        } else {
            ("impacts_per_nmile", i.impacts_per_nmile)
        };
        return Err(ParamError::value(k, v, "must be >= 0").into());
    }
    let stress_range_mpa = Weibull {
        shape: i.load_amplitude_n.shape,
        scale: i.load_amplitude_n.scale * stress_per_newton(i) * 1e-6,
    };
    let cycles = i.impacts_per_nmile * i.life_distance_nmile;
    Ok(SimplifiedResult {
        stress_range_mpa,
        cycles,
        damage: weibull_damage(stress_range_mpa, cycles, curve),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sn_curve::KneeConvention;

    fn inputs() -> SimplifiedInputs {
        SimplifiedInputs {
            load_amplitude_n: Weibull {
                shape: 3.636,
                scale: 98.296e3,
            },
            impacts_per_nmile: 100.0,
            life_distance_nmile: 21_130.0,
            frame_span_m: 2.4,
            section_modulus_m3: 1.2e-3,
            stress_concentration: 1.5,
        }
    }

    #[test]
    fn beam_theory_stress_is_f_l_over_8_z() {
        // 98.296 kN × 2.4 m / (8 × 1.2e-3 m³) × 1.5 = 36.86 MPa.
        let r = simplified_damage(
            &inputs(),
            &SnCurve::by_name("D-air", KneeConvention::Tabulated).unwrap(),
        )
        .unwrap();
        assert!(
            (r.stress_range_mpa.scale - 98.296e3 * 2.4 / (8.0 * 1.2e-3) * 1.5 * 1e-6).abs() < 1e-9
        );
        assert_eq!(r.cycles, 2_113_000.0);
    }

    #[test]
    fn damage_grows_with_the_impact_rate_linearly_and_with_the_load_steeply() {
        let curve = SnCurve::by_name("D-air", KneeConvention::Tabulated).unwrap();
        let base = simplified_damage(&inputs(), &curve).unwrap().damage;
        let twice = simplified_damage(
            &SimplifiedInputs {
                impacts_per_nmile: 200.0,
                ..inputs()
            },
            &curve,
        )
        .unwrap()
        .damage;
        assert!((twice / base - 2.0).abs() < 1e-12);
        let mut heavier = inputs();
        heavier.load_amplitude_n.scale *= 2.0;
        let ratio = simplified_damage(&heavier, &curve).unwrap().damage / base;
        assert!(
            ratio > 8.0 && ratio < 32.0,
            "between the slopes' 2^3 and 2^5: {ratio}"
        );
    }

    #[test]
    fn bad_inputs_are_named() {
        let e = simplified_damage(
            &SimplifiedInputs {
                section_modulus_m3: 0.0,
                ..inputs()
            },
            &SnCurve::by_name("D-air", KneeConvention::Tabulated).unwrap(),
        );
        assert!(
            e.unwrap_err()
                .to_string()
                .contains("section_modulus_m3 = 0")
        );
    }
}
