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

    /// Feeds consecutive samples (the first at `first_index`) and appends the turning points they
    /// complete to `out` — the same points as [`TurningPoints::push`] one by one. Without a gate
    /// the loop is written without data-dependent branches (conditional moves and an always-taken
    /// store), which matters on noisy series where a reversal is a coin toss.
    pub fn push_slice(&mut self, values: &[f64], first_index: u64, out: &mut Vec<TurningPoint>) {
        let mut k = 0;
        // Until the first direction is known (start of the series), one at a time.
        while k < values.len() && self.direction == 0 {
            out.extend(self.push(values[k], first_index + k as u64));
            k += 1;
        }
        if self.gate > 0.0 {
            for (j, &v) in values[k..].iter().enumerate() {
                out.extend(self.push(v, first_index + (k + j) as u64));
            }
            return;
        }
        let rest = &values[k..];
        let start = out.len();
        out.resize(
            start + rest.len() + 1,
            TurningPoint {
                value: 0.0,
                index: 0,
            },
        );
        let buf = &mut out[start..];
        let mut n = 0usize;
        let (mut cv, mut ci) = (self.candidate.value, self.candidate.index);
        let mut rising = self.direction > 0;
        for (j, &v) in rest.iter().enumerate() {
            let index = first_index + (k + j) as u64;
            let further = if rising { v > cv } else { v < cv };
            let reverse = if rising { v < cv } else { v > cv };
            buf[n] = TurningPoint {
                value: cv,
                index: ci,
            };
            n += reverse as usize;
            let take = further | reverse;
            cv = if take { v } else { cv };
            ci = if take { index } else { ci };
            rising ^= reverse;
        }
        out.truncate(start + n);
        if n > 0 {
            self.anchor = out[out.len() - 1].value;
        }
        self.candidate = TurningPoint {
            value: cv,
            index: ci,
        };
        self.direction = if rising { 1 } else { -1 };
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
    fn slices_give_the_points_of_one_by_one() {
        let mut x = 7u64;
        let series: Vec<f64> = (0..5000)
            .map(|_| {
                x ^= x << 13;
                x ^= x >> 7;
                x ^= x << 17;
                ((x >> 60) as f64) - 7.0 // small integers: many plateaus
            })
            .collect();
        for gate in [0.0, 1.5] {
            let one_by_one = turning_points(&series, gate);
            let mut tp = TurningPoints::new(gate);
            let mut sliced = Vec::new();
            for (c, chunk) in series.chunks(37).enumerate() {
                tp.push_slice(chunk, (c * 37) as u64, &mut sliced);
            }
            sliced.extend(tp.finish());
            assert_eq!(one_by_one, sliced, "gate {gate}");
        }
    }

    #[test]
    fn the_gate_filters_small_reversals() {
        let s = [0.0, 5.0, 4.5, 5.5, 0.0, 0.4, -1.0];
        assert_eq!(values(&s, 0.0), vec![0.0, 5.0, 4.5, 5.5, 0.0, 0.4, -1.0]);
        assert_eq!(values(&s, 1.0), vec![0.0, 5.5, -1.0]);
    }
}
