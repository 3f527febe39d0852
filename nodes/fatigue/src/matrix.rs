//! Rainflow matrices and histograms on fixed, user-set bins, so that the matrices of different
//! runs can be compared cell by cell.

use brash_schemas::ParamError;
use serde::{Deserialize, Serialize};

use crate::FatigueError;
use crate::rainflow::Cycle;

/// Bin edges, increasing; bin i is `[edges[i], edges[i+1])` and the last bin includes its upper edge.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Bins {
    /// The edges.
    pub edges: Vec<f64>,
}

impl Bins {
    /// `n` equal bins from `lo` to `hi`.
    pub fn uniform(lo: f64, hi: f64, n: usize) -> Result<Bins, FatigueError> {
        if !(lo.is_finite() && hi.is_finite() && hi > lo && n > 0) {
            return Err(ParamError::value(
                "bins",
                format!("({lo}, {hi}, {n})"),
                "need lo < hi and n > 0",
            )
            .into());
        }
        Ok(Bins {
            edges: (0..=n)
                .map(|i| lo + (hi - lo) * i as f64 / n as f64)
                .collect(),
        })
    }

    /// Number of bins.
    pub fn len(&self) -> usize {
        self.edges.len().saturating_sub(1)
    }

    /// True with no bins.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The bin holding `x`, if inside.
    pub fn index(&self, x: f64) -> Option<usize> {
        let n = self.len();
        if n == 0 || x < self.edges[0] || x > self.edges[n] {
            return None;
        }
        let i = self.edges.partition_point(|&e| e <= x).saturating_sub(1);
        Some(i.min(n - 1))
    }
}

/// A 2-D count matrix: rows × columns, with what fell outside the bins kept apart.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Matrix {
    /// Row bins.
    pub rows: Bins,
    /// Column bins.
    pub cols: Bins,
    /// Counts, row-major.
    pub counts: Vec<f64>,
    /// Count of cycles outside the bins.
    pub outside: f64,
}

impl Matrix {
    /// An empty matrix.
    pub fn new(rows: Bins, cols: Bins) -> Matrix {
        let n = rows.len() * cols.len();
        Matrix {
            rows,
            cols,
            counts: vec![0.0; n],
            outside: 0.0,
        }
    }

    /// Adds `count` at (`r`, `c`).
    pub fn add(&mut self, r: f64, c: f64, count: f64) {
        match (self.rows.index(r), self.cols.index(c)) {
            (Some(i), Some(j)) => self.counts[i * self.cols.len() + j] += count,
            _ => self.outside += count,
        }
    }

    /// The count in cell (i, j).
    pub fn at(&self, i: usize, j: usize) -> f64 {
        self.counts[i * self.cols.len() + j]
    }
}

/// Range–mean matrix (rows: range, columns: mean).
pub fn add_range_mean(m: &mut Matrix, c: &Cycle) {
    m.add(c.range, c.mean, c.count);
}

/// From–to matrix (rows: from value, columns: to value).
pub fn add_from_to(m: &mut Matrix, c: &Cycle) {
    m.add(c.from, c.to, c.count);
}

/// A range histogram.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Histogram {
    /// Range bins.
    pub bins: Bins,
    /// Counts.
    pub counts: Vec<f64>,
    /// Outside the bins.
    pub outside: f64,
}

impl Histogram {
    /// An empty histogram.
    pub fn new(bins: Bins) -> Histogram {
        let n = bins.len();
        Histogram {
            bins,
            counts: vec![0.0; n],
            outside: 0.0,
        }
    }

    /// Adds a cycle.
    pub fn add(&mut self, c: &Cycle) {
        match self.bins.index(c.range) {
            Some(i) => self.counts[i] += c.count,
            None => self.outside += c.count,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn values_fall_in_their_bins_and_the_top_edge_is_inside() {
        let b = Bins::uniform(0.0, 10.0, 5).unwrap();
        assert_eq!(b.index(0.0), Some(0));
        assert_eq!(b.index(1.99), Some(0));
        assert_eq!(b.index(2.0), Some(1));
        assert_eq!(b.index(10.0), Some(4));
        assert_eq!(b.index(10.01), None);
        assert_eq!(b.index(-0.01), None);
    }

    #[test]
    fn matrix_keeps_counts_and_outside_apart() {
        let mut m = Matrix::new(
            Bins::uniform(0.0, 10.0, 2).unwrap(),
            Bins::uniform(-5.0, 5.0, 2).unwrap(),
        );
        m.add(7.0, -1.0, 1.0);
        m.add(7.0, -1.0, 0.5);
        m.add(70.0, 0.0, 1.0);
        assert_eq!(m.at(1, 0), 1.5);
        assert_eq!(m.outside, 1.0);
    }
}
