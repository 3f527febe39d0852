//! Rainflow counting of turning points, one point at a time.
//!
//! * **Three-point** counting is ASTM E1049-85 §5.4.4: a range Y that contains the starting point
//!   is counted as a half cycle, the others as full cycles; what is left at the end counts as half
//!   cycles.
//! * **Four-point** counting closes a cycle when an inner range is enclosed by both neighbouring
//!   ranges; what is left (the residue) is then counted as half cycles, discarded, or closed fully
//!   by counting the residue joined to itself (Amzallag et al. 1994; ISO 12110-2) — which closes
//!   every cycle, the paper's "improved rain-flow counting".
//!
//! The counter holds only the open turning points (the residue), so a stream is counted in
//! bounded memory, and it gives exactly the cycles of a batch count whatever the chunk sizes: a
//! batch count *is* the same stream with one chunk.

use crate::turning_points::{TurningPoint, TurningPoints};

/// A counted cycle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Cycle {
    /// Range |from − to|.
    pub range: f64,
    /// Mean (from + to)/2.
    pub mean: f64,
    /// 1.0 for a full cycle, 0.5 for a half cycle.
    pub count: f64,
    /// Sample index of the cycle's first turning point.
    pub start: u64,
    /// Sample index of its second turning point.
    pub end: u64,
    /// Value at `start` (for from–to matrices).
    pub from: f64,
    /// Value at `end`.
    pub to: f64,
}

impl Cycle {
    fn between(a: TurningPoint, b: TurningPoint, count: f64) -> Cycle {
        let (first, second) = if a.index <= b.index { (a, b) } else { (b, a) };
        Cycle {
            range: (a.value - b.value).abs(),
            mean: 0.5 * (a.value + b.value),
            count,
            start: first.index,
            end: second.index,
            from: first.value,
            to: second.value,
        }
    }
}

/// Counting method.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Deserialize, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Method {
    /// ASTM E1049-85 three-point counting.
    ThreePoint,
    /// Four-point counting.
    FourPoint,
}

/// What to do with the residue at the end of the series.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Deserialize, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Residue {
    /// Count each residue range as a half cycle (ASTM).
    Half,
    /// Drop it.
    Discard,
    /// Close it fully by counting the residue joined to itself (four-point only).
    Repeat,
}

/// Settings of a count.
#[derive(Debug, Clone, Copy, PartialEq, serde::Deserialize, serde::Serialize)]
#[serde(deny_unknown_fields)]
pub struct CountSettings {
    /// Counting method.
    pub method: Method,
    /// Residue treatment.
    pub residue: Residue,
    /// Hysteresis gate (same unit as the series; 0 = none).
    pub gate: f64,
}

impl Default for CountSettings {
    /// Four-point counting with the residue closed: every cycle counted (the paper's method).
    fn default() -> Self {
        CountSettings {
            method: Method::FourPoint,
            residue: Residue::Repeat,
            gate: 0.0,
        }
    }
}

/// A streaming rainflow counter. Push samples, take cycles as they close, finish at the end.
#[derive(Debug, Clone)]
pub struct RainflowCounter {
    settings: CountSettings,
    turning: TurningPoints,
    stack: Vec<TurningPoint>,
    /// Turning points of the block being read by `push_slice`.
    scratch: Vec<TurningPoint>,
}

/// The settings cannot be used together.
#[derive(Debug, Clone, thiserror::Error)]
#[error(
    "residue = \"repeat\" needs method = \"four-point\" (three-point counting already counts its residue as half cycles)"
)]
pub struct InvalidSettings;

impl RainflowCounter {
    /// A counter with `settings`.
    pub fn new(settings: CountSettings) -> Result<RainflowCounter, InvalidSettings> {
        if settings.method == Method::ThreePoint && settings.residue == Residue::Repeat {
            return Err(InvalidSettings);
        }
        Ok(RainflowCounter {
            settings,
            turning: TurningPoints::new(settings.gate),
            stack: Vec::with_capacity(64),
            scratch: Vec::new(),
        })
    }

    /// Feeds one sample; calls `emit` for every cycle it closes.
    #[inline]
    pub fn push(&mut self, value: f64, index: u64, emit: &mut impl FnMut(Cycle)) {
        if let Some(p) = self.turning.push(value, index) {
            self.push_turning_point(p, emit);
        }
    }

    /// Feeds consecutive samples, the first at index `first_index` (same result as pushing them
    /// one by one; the loop over samples stays tight).
    pub fn push_slice(&mut self, values: &[f64], first_index: u64, emit: &mut impl FnMut(Cycle)) {
        // Blocks keep the scratch buffer of turning points small (allocated once, reused).
        const BLOCK: usize = 4096;
        let mut points = std::mem::take(&mut self.scratch);
        for (b, block) in values.chunks(BLOCK).enumerate() {
            points.clear();
            self.turning
                .push_slice(block, first_index + (b * BLOCK) as u64, &mut points);
            for &p in &points {
                self.push_turning_point(p, emit);
            }
        }
        self.scratch = points;
    }

    fn push_turning_point(&mut self, p: TurningPoint, emit: &mut impl FnMut(Cycle)) {
        self.stack.push(p);
        match self.settings.method {
            Method::ThreePoint => {
                let discard_half = self.settings.residue == Residue::Discard;
                three_point(&mut self.stack, emit, discard_half);
            }
            Method::FourPoint => four_point(&mut self.stack, emit),
        }
    }

    /// Ends the series: counts the residue as the settings say.
    pub fn finish(&mut self, emit: &mut impl FnMut(Cycle)) {
        if let Some(p) = self.turning.finish() {
            self.push_turning_point(p, emit);
        }
        let residue = std::mem::take(&mut self.stack);
        match self.settings.residue {
            Residue::Half => {
                for w in residue.windows(2) {
                    emit(Cycle::between(w[0], w[1], 0.5));
                }
            }
            Residue::Discard => {}
            Residue::Repeat => close_residue(&residue, emit),
        }
    }

    /// Number of open turning points held (the memory in use).
    pub fn residue_len(&self) -> usize {
        self.stack.len()
    }
}

/// Removes the two points before the last one (a closed cycle), keeping the last.
#[inline(always)]
fn remove_pair_before_last(stack: &mut Vec<TurningPoint>) {
    let n = stack.len();
    stack[n - 3] = stack[n - 1];
    stack.truncate(n - 2);
}

/// ASTM E1049-85 §5.4.4, applied after each new point.
fn three_point(stack: &mut Vec<TurningPoint>, emit: &mut impl FnMut(Cycle), discard_half: bool) {
    while stack.len() >= 3 {
        let n = stack.len();
        let x = (stack[n - 1].value - stack[n - 2].value).abs();
        let y = (stack[n - 2].value - stack[n - 3].value).abs();
        if x < y {
            break;
        }
        if n == 3 {
            // Y contains the starting point: half a cycle, and the start moves on.
            if !discard_half {
                emit(Cycle::between(stack[0], stack[1], 0.5));
            }
            stack.remove(0);
        } else {
            emit(Cycle::between(stack[n - 3], stack[n - 2], 1.0));
            remove_pair_before_last(stack);
        }
    }
}

/// Four-point rule, applied after each new point.
fn four_point(stack: &mut Vec<TurningPoint>, emit: &mut impl FnMut(Cycle)) {
    while stack.len() >= 4 {
        let n = stack.len();
        let (a, b, c, d) = (stack[n - 4], stack[n - 3], stack[n - 2], stack[n - 1]);
        let inner = (c.value - b.value).abs();
        if inner <= (b.value - a.value).abs() && inner <= (d.value - c.value).abs() {
            emit(Cycle::between(b, c, 1.0));
            remove_pair_before_last(stack);
        } else {
            break;
        }
    }
}

/// Closes a four-point residue: counts the residue followed by itself; the full cycles found are
/// those of the residue closed on itself, and what is left again is the residue.
fn close_residue(residue: &[TurningPoint], emit: &mut impl FnMut(Cycle)) {
    if residue.len() < 2 {
        return;
    }
    let mut joined: Vec<TurningPoint> = Vec::with_capacity(2 * residue.len());
    for &p in residue.iter().chain(residue.iter()) {
        // Keep only reversals where the two copies meet.
        if let [.., a, b] = joined[..]
            && (b.value - a.value) * (p.value - b.value) >= 0.0
        {
            joined.pop();
        }
        if joined.last().is_some_and(|l| l.value == p.value) {
            continue;
        }
        joined.push(p);
    }
    let mut stack = Vec::with_capacity(joined.len());
    for p in joined {
        stack.push(p);
        four_point(&mut stack, emit);
    }
}

/// Counts a whole series and returns its cycles (the streaming counter with one chunk, read by
/// [`RainflowCounter::push_slice`]; the property tests check it against sample-by-sample pushes).
pub fn count(series: &[f64], settings: CountSettings) -> Result<Vec<Cycle>, InvalidSettings> {
    let mut counter = RainflowCounter::new(settings)?;
    let mut cycles = Vec::new();
    let mut emit = |c| cycles.push(c);
    counter.push_slice(series, 0, &mut emit);
    counter.finish(&mut emit);
    Ok(cycles)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn astm() -> CountSettings {
        CountSettings {
            method: Method::ThreePoint,
            residue: Residue::Half,
            gate: 0.0,
        }
    }

    /// Sums counts per range.
    fn by_range(cycles: &[Cycle]) -> Vec<(f64, f64)> {
        let mut out: Vec<(f64, f64)> = Vec::new();
        for c in cycles {
            match out.iter_mut().find(|(r, _)| *r == c.range) {
                Some(e) => e.1 += c.count,
                None => out.push((c.range, c.count)),
            }
        }
        out.sort_by(|a, b| a.0.total_cmp(&b.0));
        out
    }

    #[test]
    fn astm_e1049_example_5_4_4_is_counted_exactly() {
        // ASTM E1049-85 §5.4.4, Fig. 6: ranges (counts) 3 (0.5), 4 (1.5), 6 (0.5),
        // 8 (1.0), 9 (0.5).
        let series = [-2.0, 1.0, -3.0, 5.0, -1.0, 3.0, -4.0, 4.0, -2.0];
        let cycles = count(&series, astm()).unwrap();
        assert_eq!(
            by_range(&cycles),
            vec![(3.0, 0.5), (4.0, 1.5), (6.0, 0.5), (8.0, 1.0), (9.0, 0.5)]
        );
        // The full cycle of range 4 is -1 → 3, samples 4 and 5.
        let full4 = cycles
            .iter()
            .find(|c| c.range == 4.0 && c.count == 1.0)
            .unwrap();
        assert_eq!((full4.start, full4.end, full4.mean), (4, 5, 1.0));
    }

    #[test]
    fn four_point_with_residue_repeated_closes_every_cycle() {
        let series = [-2.0, 1.0, -3.0, 5.0, -1.0, 3.0, -4.0, 4.0, -2.0];
        let s = CountSettings {
            method: Method::FourPoint,
            residue: Residue::Repeat,
            gate: 0.0,
        };
        let cycles = count(&series, s).unwrap();
        assert!(cycles.iter().all(|c| c.count == 1.0));
        // Largest range is always max − min.
        assert_eq!(cycles.iter().map(|c| c.range).fold(0.0, f64::max), 9.0);
        // In the stream: 4 (-1 → 3). The residue -2 1 -3 5 -4 4 -2 closed on itself (worked by
        // hand): 3 (-2 → 1), 7 (4 → -3), 9 (-4 → 5).
        let mut ranges: Vec<f64> = cycles.iter().map(|c| c.range).collect();
        ranges.sort_by(f64::total_cmp);
        assert_eq!(ranges, vec![3.0, 4.0, 7.0, 9.0]);
        let total: f64 = cycles.iter().map(|c| c.count).sum();
        assert_eq!(total, 4.0, "{cycles:?}");
    }

    #[test]
    fn repeat_residue_with_three_point_is_refused() {
        let s = CountSettings {
            method: Method::ThreePoint,
            residue: Residue::Repeat,
            gate: 0.0,
        };
        assert!(RainflowCounter::new(s).is_err());
    }
}
