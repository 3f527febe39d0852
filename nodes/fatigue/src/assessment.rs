//! A hot spot's assessment, fed one sample at a time: validation, rainflow counting, damage and
//! the matrices, in bounded memory. The node and the `brash fatigue` command both run this.

use brash_schemas::ParamError;
use serde::{Deserialize, Serialize};

use crate::FatigueError;
use crate::damage::{DamageModel, MinerSum};
use crate::matrix::{Bins, Histogram, Matrix, add_range_mean};
use crate::rainflow::{CountSettings, Cycle, RainflowCounter};

/// Optional matrices to accumulate.
#[derive(Debug, Clone, Default)]
pub struct MatrixSettings {
    /// Range bins (Pa) of the range–mean matrix and the histogram.
    pub range: Option<Bins>,
    /// Mean bins (Pa) of the range–mean matrix.
    pub mean: Option<Bins>,
}

/// The result of one hot spot's assessment over its window.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Assessment {
    /// Samples read.
    pub samples: u64,
    /// Time of the first and last sample, s.
    pub window_s: (f64, f64),
    /// The Miner sum over the window (Eq. 21).
    pub miner: MinerSum,
    /// Range–mean matrix, if bins were given.
    pub range_mean: Option<Matrix>,
    /// Range histogram, if range bins were given.
    pub histogram: Option<Histogram>,
}

impl Assessment {
    /// Length of the counted window, s.
    pub fn window_length_s(&self) -> f64 {
        self.window_s.1 - self.window_s.0
    }
}

/// Streaming assessment of one hot spot.
pub struct HotSpotAssessment {
    counter: RainflowCounter,
    model: DamageModel,
    miner: MinerSum,
    range_mean: Option<Matrix>,
    histogram: Option<Histogram>,
    first_time: Option<f64>,
    last_time: f64,
    samples: u64,
    failure: Option<FatigueError>,
    /// Cycles closed by the current sample (reused: no allocation per sample).
    scratch: Vec<Cycle>,
}

impl HotSpotAssessment {
    /// A new assessment.
    pub fn new(
        count: CountSettings,
        model: DamageModel,
        matrices: &MatrixSettings,
    ) -> Result<HotSpotAssessment, FatigueError> {
        let counter = RainflowCounter::new(count)
            .map_err(|e| FatigueError::from(ParamError::new("counting", e.to_string())))?;
        model.correction.validate()?;
        Ok(HotSpotAssessment {
            counter,
            model,
            miner: MinerSum::default(),
            range_mean: match (&matrices.range, &matrices.mean) {
                (Some(r), Some(m)) => Some(Matrix::new(r.clone(), m.clone())),
                _ => None,
            },
            histogram: matrices.range.clone().map(Histogram::new),
            first_time: None,
            last_time: f64::NEG_INFINITY,
            samples: 0,
            failure: None,
            scratch: Vec::with_capacity(16),
        })
    }

    /// Feeds the sample `value` (Pa) at `time_s`.
    pub fn push(&mut self, time_s: f64, value: f64) -> Result<(), FatigueError> {
        let index = self.samples;
        if !value.is_finite() || !time_s.is_finite() {
            return Err(FatigueError::NonFinite {
                index,
                time_s,
                value,
            });
        }
        if self.first_time.is_some() && time_s <= self.last_time {
            return Err(FatigueError::TimeBackwards {
                index,
                time_s,
                previous_s: self.last_time,
            });
        }
        self.first_time.get_or_insert(time_s);
        self.last_time = time_s;
        self.samples += 1;
        let mut closed = std::mem::take(&mut self.scratch);
        self.counter.push(value, index, &mut |c| closed.push(c));
        for c in closed.drain(..) {
            self.take(c);
        }
        self.scratch = closed;
        self.failure.take().map_or(Ok(()), Err)
    }

    fn take(&mut self, c: Cycle) {
        if self.failure.is_some() {
            return;
        }
        if let Err(e) = self.model.add(&mut self.miner, &c) {
            self.failure = Some(e);
            return;
        }
        if let Some(m) = self.range_mean.as_mut() {
            add_range_mean(m, &c);
        }
        if let Some(h) = self.histogram.as_mut() {
            h.add(&c);
        }
    }

    /// Ends the window: closes the residue and returns the result.
    pub fn finish(mut self) -> Result<Assessment, FatigueError> {
        let first = self.first_time.ok_or(FatigueError::Empty)?;
        let mut cycles = Vec::new();
        self.counter.finish(&mut |c| cycles.push(c));
        for c in cycles {
            self.take(c);
        }
        if let Some(e) = self.failure {
            return Err(e);
        }
        Ok(Assessment {
            samples: self.samples,
            window_s: (first, self.last_time),
            miner: self.miner,
            range_mean: self.range_mean,
            histogram: self.histogram,
        })
    }
}

/// Student's t at 97.5 % for `dof` degrees of freedom (1 … 30; the normal 1.96 beyond).
pub fn t_975(dof: usize) -> f64 {
    const T: [f64; 30] = [
        12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306, 2.262, 2.228, 2.201, 2.179, 2.160,
        2.145, 2.131, 2.120, 2.110, 2.101, 2.093, 2.086, 2.080, 2.074, 2.069, 2.064, 2.060, 2.056,
        2.052, 2.048, 2.045, 2.042,
    ];
    T.get(dof.wrapping_sub(1)).copied().unwrap_or(1.96)
}

/// How well a window pins its damage down, from equal sub-windows each assessed alone.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct WindowUncertainty {
    /// Sub-windows.
    pub blocks: usize,
    /// Half-width of the 95 % confidence interval of the damage rate (the sub-windows' life
    /// damages' standard error times Student's t), relative to the whole window's damage.
    pub ci95_relative: f64,
    /// The window that would give a ±10 % interval, s, the spread scaling as 1/√T (sub-windows
    /// taken as independent: where the load has memory longer than a sub-window this is
    /// optimistic).
    pub window_for_10_percent_s: f64,
}

/// The uncertainty of `whole_life_damage` (over a window of `window_s`) from the life damages
/// `block_life_damage` that its sub-windows give alone (each with its own S/L); `None` with
/// fewer than three sub-windows or no damage.
pub fn window_uncertainty(
    whole_life_damage: f64,
    window_s: f64,
    block_life_damage: &[f64],
) -> Option<WindowUncertainty> {
    let b = block_life_damage.len();
    if b < 3 || whole_life_damage.partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater) {
        return None;
    }
    let mean = block_life_damage.iter().sum::<f64>() / b as f64;
    let var = block_life_damage
        .iter()
        .map(|d| (d - mean).powi(2))
        .sum::<f64>()
        / (b - 1) as f64;
    let rel = t_975(b - 1) * (var / b as f64).sqrt() / whole_life_damage;
    Some(WindowUncertainty {
        blocks: b,
        ci95_relative: rel,
        window_for_10_percent_s: window_s * (rel / 0.10).powi(2),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sn_curve::{KneeConvention, SnCurve};

    #[test]
    fn a_window_of_equal_blocks_is_certain_and_a_spread_one_is_not() {
        assert_eq!(
            window_uncertainty(1.0, 10.0, &[1.0; 4])
                .unwrap()
                .ci95_relative,
            0.0
        );
        // Blocks 0.5, 1, 1.5 around 1: s = 0.5, standard error 0.5/√3, t(2) = 4.303 → ±124 %;
        // ±10 % needs (12.4)² times the window.
        let u = window_uncertainty(1.0, 10.0, &[0.5, 1.0, 1.5]).unwrap();
        let expected = 4.303 * 0.5 / 3f64.sqrt();
        assert!((u.ci95_relative - expected).abs() < 1e-12, "{u:?}");
        assert!((u.window_for_10_percent_s - 10.0 * (expected / 0.1).powi(2)).abs() < 1e-9);
        assert!(window_uncertainty(1.0, 10.0, &[1.0, 2.0]).is_none());
        assert!(window_uncertainty(0.0, 10.0, &[0.0; 4]).is_none());
    }

    fn assessment() -> HotSpotAssessment {
        let model =
            DamageModel::uncorrected(SnCurve::by_name("D-air", KneeConvention::Tabulated).unwrap());
        HotSpotAssessment::new(CountSettings::default(), model, &MatrixSettings::default()).unwrap()
    }

    #[test]
    fn bad_samples_are_named() {
        let mut a = assessment();
        a.push(0.0, 1.0).unwrap();
        a.push(0.1, 2.0).unwrap();
        let e = a.push(0.1, 3.0).unwrap_err().to_string();
        assert_eq!(
            e,
            "sample 2: time 0.1 s does not increase (previous sample: 0.1 s)"
        );
        let e = a.push(0.2, f64::NAN).unwrap_err().to_string();
        assert!(
            e.starts_with("sample 2 (t = 0.2 s): value NaN is not finite"),
            "{e}"
        );
        let e = a.push(0.3, f64::INFINITY).unwrap_err().to_string();
        assert!(e.contains("value inf is not finite"), "{e}");
    }

    #[test]
    fn an_empty_series_is_an_error() {
        assert!(matches!(assessment().finish(), Err(FatigueError::Empty)));
    }
}
