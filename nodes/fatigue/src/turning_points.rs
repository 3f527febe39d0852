//! Turning points (reversals) of a sampled series, found one sample at a time.
//!
//! Plateaus (repeated equal values) count once, at their first sample. With a hysteresis gate
//! `h > 0`, a reversal is only accepted once the series has come back from the extreme by more
//! than `h`: smaller wiggles are filtered out (the classic hysteresis filter before rainflow).

/// A turning point: value and the index of its sample in the series.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TurningPoint {
    /// Value (e.g. stress, Pa).
    pub value: f64,
    /// Index of the sample in the series.
    pub index: u64,
}

/// Streaming turning-point detector. Memory: two points, no `Option`s in the per-sample path.
#[derive(Debug, Clone)]
pub struct TurningPoints {
    gate: f64,
    started: bool,
    anchor: f64,
    candidate: TurningPoint,
    /// +1 rising, −1 falling, 0 not yet known.
    direction: i8,
}

impl TurningPoints {
    /// A detector with hysteresis gate `gate` (same unit as the values; 0 = none).
    pub fn new(gate: f64) -> TurningPoints {
        TurningPoints {
            gate: gate.max(0.0),
            started: false,
            anchor: 0.0,
            candidate: TurningPoint {
                value: 0.0,
                index: 0,
            },
            direction: 0,
        }
    }

    /// Feeds sample `value` at `index`; returns the turning point it completes, if any.
    #[inline(always)]
    pub fn push(&mut self, value: f64, index: u64) -> Option<TurningPoint> {
        let c = self.candidate;
        if self.direction > 0 {
            if value > c.value {
                self.candidate = TurningPoint { value, index };
            } else if c.value - value > self.gate && c.value != value {
                return Some(self.reverse(value, index, -1));
            }
            None
        } else if self.direction < 0 {
            if value < c.value {
                self.candidate = TurningPoint { value, index };
            } else if value - c.value > self.gate && c.value != value {
                return Some(self.reverse(value, index, 1));
            }
            None
        } else {
            self.push_first(value, index)
        }
    }

    #[inline(always)]
    fn reverse(&mut self, value: f64, index: u64, direction: i8) -> TurningPoint {
        let turn = self.candidate;
        self.anchor = turn.value;
        self.candidate = TurningPoint { value, index };
        self.direction = direction;
        turn
    }

    #[cold]
    fn push_first(&mut self, value: f64, index: u64) -> Option<TurningPoint> {
        if !self.started {
            // The first sample starts the series: it is a turning point.
            self.started = true;
            self.anchor = value;
            return Some(TurningPoint { value, index });
        }
        if (value - self.anchor).abs() > self.gate && value != self.anchor {
            self.direction = if value > self.anchor { 1 } else { -1 };
            self.candidate = TurningPoint { value, index };
        }
        None
    }

    /// Ends the series: the last extreme reached is its final turning point.
    pub fn finish(&mut self) -> Option<TurningPoint> {
        if self.direction == 0 {
            return None;
        }
        self.direction = 0;
        self.anchor = self.candidate.value;
        Some(self.candidate)
    }
}

/// The turning points of a whole series.
pub fn turning_points(series: &[f64], gate: f64) -> Vec<TurningPoint> {
    let mut tp = TurningPoints::new(gate);
    let mut out: Vec<TurningPoint> = series
        .iter()
        .enumerate()
        .filter_map(|(i, &x)| tp.push(x, i as u64))
        .collect();
    out.extend(tp.finish());
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn values(s: &[f64], gate: f64) -> Vec<f64> {
        turning_points(s, gate).iter().map(|p| p.value).collect()
    }

    #[test]
    fn monotone_runs_and_plateaus_reduce_to_their_extremes() {
        assert_eq!(
            values(&[0.0, 1.0, 2.0, 2.0, 2.0, 1.0, -1.0, 0.5], 0.0),
            vec![0.0, 2.0, -1.0, 0.5]
        );
        let tp = turning_points(&[0.0, 1.0, 2.0, 2.0, 2.0, 1.0], 0.0);
        assert_eq!(tp[1].index, 2, "a plateau counts at its first sample");
    }

    #[test]
    fn the_gate_filters_small_reversals() {
        let s = [0.0, 5.0, 4.5, 5.5, 0.0, 0.4, -1.0];
        assert_eq!(values(&s, 0.0), vec![0.0, 5.0, 4.5, 5.5, 0.0, 0.4, -1.0]);
        assert_eq!(values(&s, 1.0), vec![0.0, 5.5, -1.0]);
    }
}
