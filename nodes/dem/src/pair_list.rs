//! The sphere–sphere pair list between broad-phase rebuilds (a Verlet list): every pair closer
//! than the sum of radii plus a skin, with each pair's tangential history in its slot and, per
//! sphere, the list of its pairs (so that forces are gathered per sphere, in parallel, in a
//! fixed order).
//!
//! The list is rebuilt when a sphere has moved more than half the skin since the last build
//! (then no pair can have come into contact unseen), when spheres were added or removed, or when
//! asked. Histories of touching pairs are carried over a rebuild by pair.

use rayon::prelude::*;

use crate::broad_phase::CellGrid;
use crate::particles::Vec3;
use crate::tangential::TangentialHistory;

/// A Verlet pair list with per-pair contact histories.
#[derive(Debug, Default)]
pub struct PairList {
    grid: CellGrid,
    /// Tangential history of each pair (default while not touching).
    pub history: Vec<TangentialHistory>,
    starts: Vec<u32>,
    entries: Vec<u32>,
    reference: Vec<Vec3>,
    carried: Option<Vec<((u32, u32), TangentialHistory)>>,
    /// Number of rebuilds so far.
    pub rebuilds: u64,
}

impl PairList {
    /// The candidate pairs (i < j), sorted.
    pub fn pairs(&self) -> &[(u32, u32)] {
        &self.grid.pairs
    }

    /// The pairs and their histories, the histories to update in place.
    pub fn pairs_and_history_mut(&mut self) -> (&[(u32, u32)], &mut [TangentialHistory]) {
        (&self.grid.pairs, &mut self.history)
    }

    /// Pairs with a non-default history (the touching ones), with their histories.
    pub fn touching(&self) -> Vec<((u32, u32), TangentialHistory)> {
        self.grid
            .pairs
            .iter()
            .zip(&self.history)
            .filter(|(_, h)| **h != TangentialHistory::default())
            .map(|(&p, &h)| (p, h))
            .collect()
    }

    /// Forces a rebuild at the next update, carrying over `histories` (sorted by pair; sphere
    /// indices as they will be then).
    pub fn invalidate(&mut self, histories: Vec<((u32, u32), TangentialHistory)>) {
        self.carried = Some(histories);
        self.reference.clear();
    }

    /// Brings the list up to date for spheres at `positions`: rebuilt (skin `skin_m`, pairs of
    /// one `group` left out) if a sphere moved more than half the skin since the last build.
    pub fn update(&mut self, positions: &[Vec3], radii: &[f64], group: &[u32], skin_m: f64) {
        let stale = self.reference.len() != positions.len() || {
            let limit = 0.25 * skin_m * skin_m;
            positions.par_iter().zip(&self.reference).any(|(p, q)| {
                let d = [p[0] - q[0], p[1] - q[1], p[2] - q[2]];
                d[0] * d[0] + d[1] * d[1] + d[2] * d[2] > limit
            })
        };
        if !stale {
            return;
        }
        let carried = self.carried.take().unwrap_or_else(|| self.touching());
        self.grid
            .build_grouped(positions, radii, skin_m, Some(group));
        // Carry the histories over (both lists sorted by pair).
        self.history.clear();
        let mut c = 0;
        for p in &self.grid.pairs {
            while c < carried.len() && carried[c].0 < *p {
                c += 1;
            }
            self.history
                .push(if c < carried.len() && carried[c].0 == *p {
                    carried[c].1
                } else {
                    TangentialHistory::default()
                });
        }
        // Per-sphere pair lists (pair index × 2 + which side), in pair order.
        let n = positions.len();
        self.starts.clear();
        self.starts.resize(n + 1, 0);
        for &(i, j) in &self.grid.pairs {
            self.starts[i as usize + 1] += 1;
            self.starts[j as usize + 1] += 1;
        }
        for k in 0..n {
            self.starts[k + 1] += self.starts[k];
        }
        self.entries.clear();
        self.entries.resize(self.starts[n] as usize, 0);
        let mut fill: Vec<u32> = self.starts[..n].to_vec();
        for (k, &(i, j)) in self.grid.pairs.iter().enumerate() {
            for (sphere, side) in [(i, 0u32), (j, 1)] {
                let f = &mut fill[sphere as usize];
                self.entries[*f as usize] = (k as u32) << 1 | side;
                *f += 1;
            }
        }
        self.reference.clear();
        self.reference.extend_from_slice(positions);
        self.rebuilds += 1;
    }

    /// The pairs of sphere `i`: entries `pair index << 1 | side` (side 0: i is the pair's
    /// first sphere), in pair order.
    pub fn of_sphere(&self, i: usize) -> &[u32] {
        &self.entries[self.starts[i] as usize..self.starts[i + 1] as usize]
    }
}
