//! The load history the convolution reads.

/// The load history the convolution reads: the last L samples of every pattern, stored twice
/// over so that the window of any sample is one contiguous slice (oldest first).
#[derive(Debug, Clone, Default)]
pub(super) struct LoadWindow {
    /// 2 L slots of P amplitudes.
    slots: Vec<f64>,
    lags: usize,
    patterns: usize,
    /// The slot the next sample goes to (and, L further, its copy).
    next: usize,
}

impl LoadWindow {
    pub(super) fn new(lags: usize, patterns: usize) -> LoadWindow {
        LoadWindow {
            slots: vec![0.0; 2 * lags * patterns],
            lags,
            patterns,
            next: 0,
        }
    }

    /// Adds the newest sample; returns the window, oldest sample first, newest last.
    pub(super) fn push(&mut self, amplitudes: impl Fn(usize) -> f64) -> &[f64] {
        let (l, np) = (self.lags, self.patterns);
        for j in 0..np {
            let a = amplitudes(j);
            self.slots[self.next * np + j] = a;
            self.slots[(self.next + l) * np + j] = a;
        }
        let from = (self.next + 1) * np;
        self.next = (self.next + 1) % l;
        &self.slots[from..from + l * np]
    }

    /// The samples held, newest first.
    fn newest_first(&self) -> Vec<&[f64]> {
        let (l, np) = (self.lags, self.patterns);
        (0..l)
            .map(|k| {
                let slot = (self.next + l - 1 - k) % l;
                &self.slots[slot * np..(slot + 1) * np]
            })
            .collect()
    }

    /// The same history in a window of `lags` × `patterns` (new patterns at zero, samples
    /// older than the new window dropped).
    pub(super) fn resized(&self, lags: usize, patterns: usize) -> LoadWindow {
        let mut new = LoadWindow::new(lags, patterns);
        if self.lags == 0 {
            return new;
        }
        let held = self.newest_first();
        for sample in held.iter().take(lags).rev() {
            new.push(|j| sample.get(j).copied().unwrap_or(0.0));
        }
        new
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_window_holds_the_last_samples_oldest_first() {
        let mut w = LoadWindow::new(3, 2);
        let mut last = Vec::new();
        for n in 0..7 {
            last = w.push(|j| (10 * n + j) as f64).to_vec();
        }
        assert_eq!(last, vec![40.0, 41.0, 50.0, 51.0, 60.0, 61.0]);
        let wider = w.resized(4, 3);
        let held: Vec<Vec<f64>> = wider.newest_first().iter().map(|s| s.to_vec()).collect();
        assert_eq!(held[0], vec![60.0, 61.0, 0.0]);
        assert_eq!(held[2], vec![40.0, 41.0, 0.0]);
        assert_eq!(held[3], vec![0.0, 0.0, 0.0]);
    }
}
