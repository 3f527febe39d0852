//! The sphere–sphere pair list between broad-phase rebuilds (a Verlet list): every pair closer
//! than the sum of radii plus a skin, sorted, with each pair's tangential history in its slot.
//!
//! The list is rebuilt when a sphere has moved more than half the skin since the last build
//! (then no pair can have come into contact unseen), when spheres were added or removed, or when
//! asked. Histories of touching pairs are carried over a rebuild by pair.

use crate::broad_phase::CellGrid;
use crate::particles::Vec3;
use crate::tangential::TangentialHistory;
use crate::team::Team;
use crate::vec3::{dot, sub};

/// A rebuild's passes over the pairs and the spheres run in pieces of this many, shared out
/// over the stepper's team (the result is the same either way).
const PARALLEL_PAIRS: usize = 16384;

/// The squared displacement of a sphere now at `x_m` from where it was at the build, m² (one
/// formula for the first half's measure and the pair list's, so that they decide alike).
#[inline(always)]
pub fn displacement2_m2(x_m: Vec3, at_build_m: Vec3) -> f64 {
    let d = sub(x_m, at_build_m);
    dot(d, d)
}

/// The pairs of `pairs` with a non-default history (the touching ones), with their histories,
/// in pair order, into `out` (cleared first).
fn touching_of(
    pairs: &[(u32, u32)],
    history: &[TangentialHistory],
    out: &mut Vec<((u32, u32), TangentialHistory)>,
) {
    out.clear();
    out.extend(
        pairs
            .iter()
            .zip(history)
            .filter(|(_, h)| **h != TangentialHistory::default())
            .map(|(p, h)| (*p, *h)),
    );
}

/// A Verlet pair list with per-pair contact histories.
#[derive(Debug, Default)]
pub struct PairList {
    grid: CellGrid,
    /// Tangential history of each pair (default while not touching).
    pub history: Vec<TangentialHistory>,
    reference: Vec<Vec3>,
    carried: Option<Vec<((u32, u32), TangentialHistory)>>,
    /// Room for the touching pairs found at a rebuild: per piece, and all of them (kept
    /// between rebuilds, so that a rebuild allocates nothing once they have grown).
    touching_parts: Vec<Vec<((u32, u32), TangentialHistory)>>,
    touching_room: Vec<((u32, u32), TangentialHistory)>,
    /// Number of rebuilds so far.
    pub rebuilds: u64,
    skin_m: f64,
    /// How far any sphere may have moved since the build, m (after the last update).
    moved_bound_m: f64,
}

impl PairList {
    /// The candidate pairs (i < j), sorted.
    pub fn pairs(&self) -> &[(u32, u32)] {
        &self.grid.pairs
    }

    /// The pairs, their histories to update in place, and the positions at the last build.
    pub fn pairs_history_and_reference(
        &mut self,
    ) -> (&[(u32, u32)], &mut [TangentialHistory], &[Vec3]) {
        (&self.grid.pairs, &mut self.history, &self.reference)
    }

    /// Pairs with a non-default history (the touching ones), with their histories, in pair
    /// order.
    pub fn touching(&self) -> Vec<((u32, u32), TangentialHistory)> {
        let mut all = Vec::new();
        touching_of(&self.grid.pairs, &self.history, &mut all);
        all
    }

    /// [`PairList::touching`], in pieces shared out over `team`, into the list's own room.
    fn touching_on(&mut self, team: &Team) -> Vec<((u32, u32), TangentialHistory)> {
        let mut parts = std::mem::take(&mut self.touching_parts);
        parts.resize_with(self.grid.pairs.len().div_ceil(PARALLEL_PAIRS), Vec::new);
        let pieces = self
            .grid
            .pairs
            .chunks(PARALLEL_PAIRS)
            .zip(self.history.chunks(PARALLEL_PAIRS))
            .zip(parts.drain(..))
            .collect();
        let found = team.run_queue(pieces, |((pairs, history), mut out)| {
            touching_of(pairs, history, &mut out);
            out
        });
        let mut all = std::mem::take(&mut self.touching_room);
        team.concat(&found, &mut all);
        self.touching_parts = found;
        all
    }

    /// The largest squared displacement of a sphere at `positions` from the reference, m².
    fn largest_displacement2_m2(&self, positions: &[Vec3], team: &Team) -> f64 {
        let pieces = positions
            .chunks(PARALLEL_PAIRS)
            .zip(self.reference.chunks(PARALLEL_PAIRS))
            .collect();
        let largest = team.run_queue(pieces, |(x, r)| {
            x.iter()
                .zip(r)
                .fold(0.0f64, |m, (x, r)| m.max(displacement2_m2(*x, *r)))
        });
        largest.into_iter().fold(0.0, f64::max)
    }

    /// Forces a rebuild at the next update, carrying over `histories` (sorted by pair; sphere
    /// indices as they will be then).
    pub fn invalidate(&mut self, histories: Vec<((u32, u32), TangentialHistory)>) {
        self.carried = Some(histories);
        self.reference.clear();
    }

    /// The skin of the last build, m.
    pub fn skin_m(&self) -> f64 {
        self.skin_m
    }

    /// The squared displacement from [`PairList::reference`] past which the list is stale:
    /// (half the skin of the last build)², m². Until then no pair can have come into contact
    /// unseen, nor a sphere reached a wall farther than the skin at the build.
    pub fn stale_beyond_m2(&self) -> f64 {
        0.25 * self.skin_m * self.skin_m
    }

    /// How far any sphere may have moved since the last build, as of the last update, m: a
    /// bound the caller may grow by each sphere's next drift instead of measuring from
    /// [`PairList::reference`] (the update then measures when the bound passes half the skin).
    pub fn moved_bound_m(&self) -> f64 {
        self.moved_bound_m
    }

    /// The positions at the last build (empty after [`PairList::invalidate`]), m: the caller
    /// measures from them how far the spheres have moved.
    pub fn reference(&self) -> &[Vec3] {
        &self.reference
    }

    /// Brings the list up to date for spheres at `positions`, `moved2_m2` being the largest
    /// squared displacement of a sphere from [`PairList::reference`] or a bound on it: rebuilt
    /// (skin `skin_m`, pairs of one `group` left out) if a sphere moved more than half the last
    /// build's skin ([`PairList::stale_beyond_m2`]) — measured from the reference whenever
    /// `moved2_m2` passes it, so a bound rebuilds exactly when a measure would — or the spheres
    /// are not those of the last build. The work is shared out over `team`.
    pub fn update(
        &mut self,
        positions: &[Vec3],
        radii: &[f64],
        group: &[u32],
        skin_m: f64,
        moved2_m2: f64,
        team: &Team,
    ) {
        let same = self.reference.len() == positions.len();
        let mut moved2_m2 = moved2_m2;
        if same && moved2_m2 > self.stale_beyond_m2() {
            moved2_m2 = self.largest_displacement2_m2(positions, team);
        }
        if same && moved2_m2 <= self.stale_beyond_m2() {
            self.moved_bound_m = moved2_m2.sqrt();
            return;
        }
        self.moved_bound_m = 0.0;
        let carried = self
            .carried
            .take()
            .unwrap_or_else(|| self.touching_on(team));
        self.grid
            .build_grouped(positions, radii, skin_m, Some(group), team);
        // Carry the histories over (both lists sorted by pair), by ranges of pairs: each
        // finds where it starts in the carried list and merges from there, writing every
        // history (carried, or none) — so the old ones need not be cleared first.
        let pairs = &self.grid.pairs;
        self.history
            .resize(pairs.len(), TangentialHistory::default());
        let carry = |(pairs, history): (&[(u32, u32)], &mut [TangentialHistory])| {
            let mut c = carried.partition_point(|e| e.0 < pairs[0]);
            for (p, h) in pairs.iter().zip(history) {
                while c < carried.len() && carried[c].0 < *p {
                    c += 1;
                }
                *h = if c < carried.len() && carried[c].0 == *p {
                    carried[c].1
                } else {
                    TangentialHistory::default()
                };
            }
        };
        let pieces = pairs
            .chunks(PARALLEL_PAIRS)
            .zip(self.history.chunks_mut(PARALLEL_PAIRS))
            .collect();
        team.run_queue(pieces, carry);
        self.touching_room = carried;
        self.reference.resize(positions.len(), [0.0; 3]);
        let pieces = self
            .reference
            .chunks_mut(PARALLEL_PAIRS)
            .zip(positions.chunks(PARALLEL_PAIRS))
            .collect();
        team.run_queue(pieces, |(to, from)| to.copy_from_slice(from));
        self.skin_m = skin_m;
        self.rebuilds += 1;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_bound_past_half_the_skin_rebuilds_only_when_a_sphere_moved_that_far() {
        let team = Team::new(2);
        let mut list = PairList::default();
        let mut x = vec![[0.0, 0.0, 0.0], [0.5, 0.0, 0.0], [3.0, 0.0, 0.0]];
        let (r, group, skin) = (vec![0.2; 3], vec![u32::MAX; 3], 0.2);
        list.update(&x, &r, &group, skin, f64::INFINITY, &team);
        assert_eq!(list.rebuilds, 1);
        assert_eq!(list.pairs(), &[(0, 1)]);
        // Half the skin is 0.1 m. A bound of 0.15 m, but the farthest sphere moved 0.05 m:
        // measured, kept, and the measure is the bound now.
        x[0][0] += 0.05;
        list.update(&x, &r, &group, skin, 0.15f64.powi(2), &team);
        assert_eq!(list.rebuilds, 1);
        assert!((list.moved_bound_m() - 0.05).abs() < 1e-12);
        // A bound under half the skin: kept as it is.
        list.update(&x, &r, &group, skin, 0.08f64.powi(2), &team);
        assert_eq!(list.rebuilds, 1);
        assert!((list.moved_bound_m() - 0.08).abs() < 1e-12);
        // A sphere past half the skin: rebuilt, nothing moved since.
        x[2][0] -= 0.11;
        list.update(&x, &r, &group, skin, 0.2f64.powi(2), &team);
        assert_eq!(list.rebuilds, 2);
        assert_eq!(list.moved_bound_m(), 0.0);
    }
}
