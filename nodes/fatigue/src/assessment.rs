//! A hot spot's assessment, fed one sample at a time: validation, rainflow counting, damage and
//! the matrices, in bounded memory. The node and the `brash fatigue` command both run this.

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
        let counter =
            RainflowCounter::new(count).map_err(|e| FatigueError::Settings(e.to_string()))?;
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sn_curve::{KneeConvention, SnCurve};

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
