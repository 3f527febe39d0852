//! The force pass's blocks: the spheres in chunks of [`CHUNK`], each chunk's pairs, how far
//! they reach and how many touched in the last step; the blocks of about equal work cut from
//! them each step.

use std::ops::Range;

use super::ForcePass;
use crate::tangential::TangentialHistory;
use crate::team::Team;

/// One block of the partition.
#[derive(Debug, Clone)]
pub(super) struct Block {
    /// Its spheres (whole chunks).
    pub(super) spheres: Range<usize>,
    /// One past the largest second sphere of the block's pairs (at least `spheres.end`).
    pub(super) reach_end: usize,
    /// Spheres from `spheres.start` up to this one may get spills from earlier blocks: they
    /// are finished after the spills are added.
    pub(super) deferred_end: usize,
}

impl ForcePass {
    /// The chunks' pair ranges and reaches for the pair list `pairs` over `n` spheres; their
    /// touching pairs too if the spheres changed (else those of the last step are kept: the
    /// same chunks).
    pub(super) fn find_chunks(
        &mut self,
        pairs: &[(u32, u32)],
        history: &[TangentialHistory],
        n: usize,
        team: &Team,
    ) {
        let chunks = n.div_ceil(CHUNK);
        let recount = self.chunks_for.is_none_or(|(_, m)| m != n);
        // Where each chunk's pairs start (the pairs are sorted by their first sphere).
        self.chunk_pairs.clear();
        self.chunk_pairs.extend(
            (0..=chunks).map(|c| pairs.partition_point(|p| (p.0 as usize) < (c * CHUNK).min(n))),
        );
        // Each chunk's reach and (if the spheres changed) touching pairs, chunks shared out.
        let starts = &self.chunk_pairs;
        let found = team.run_queue((0..chunks).collect(), |c| {
            let own = &pairs[starts[c]..starts[c + 1]];
            let reach = own
                .iter()
                .map(|p| p.1 as usize + 1)
                .max()
                .unwrap_or(0)
                .max(((c + 1) * CHUNK).min(n));
            let touching = if recount {
                history[starts[c]..starts[c + 1]]
                    .iter()
                    .filter(|h| **h != TangentialHistory::default())
                    .count() as u32
            } else {
                0
            };
            (reach, touching)
        });
        self.chunk_reach.clear();
        self.chunk_reach.extend(found.iter().map(|f| f.0));
        if recount {
            self.chunk_touching.clear();
            self.chunk_touching.extend(found.iter().map(|f| f.1));
        }
    }

    /// Cuts the `n` spheres into `threads` blocks of whole chunks of about equal work, each
    /// chunk's counted from its spheres ([`SPHERE_COST`]), its candidate pairs ([`PAIR_COST`])
    /// and those that touched in the last step ([`TOUCH_COST`] more): a settling pile has its
    /// contacts at the bottom, its free flight on top, and moves the work between them as it
    /// settles — so the blocks are cut anew each step, from what the last step counted.
    pub(super) fn cut(&mut self, n: usize, threads: usize) {
        let chunks = self.chunk_reach.len();
        let cost = |c: usize| {
            let spheres = ((c + 1) * CHUNK).min(n) - c * CHUNK;
            SPHERE_COST * spheres
                + PAIR_COST * (self.chunk_pairs[c + 1] - self.chunk_pairs[c])
                + TOUCH_COST * self.chunk_touching[c] as usize
        };
        let total: usize = (0..chunks).map(cost).sum();
        // Block ends (in chunks): the first chunk at which the running cost reaches each share.
        let mut ends = Vec::with_capacity(threads);
        let mut acc = 0usize;
        for c in 0..chunks {
            if ends.len() + 1 < threads && acc * threads >= total * (ends.len() + 1) {
                ends.push(c);
            }
            acc += cost(c);
        }
        while ends.len() < threads {
            ends.push(chunks);
        }
        *ends.last_mut().expect("one block at least") = chunks;
        self.blocks.clear();
        let (mut start, mut reach) = (0usize, 0usize);
        for end in ends {
            let spheres = (start * CHUNK).min(n)..(end * CHUNK).min(n);
            let reach_end = self.chunk_reach[start..end]
                .iter()
                .copied()
                .max()
                .unwrap_or(spheres.end)
                .max(spheres.end);
            self.blocks.push(Block {
                reach_end,
                deferred_end: reach.clamp(spheres.start, spheres.end),
                spheres,
            });
            reach = reach.max(reach_end);
            start = end;
        }
        self.spill.resize_with(self.blocks.len(), Vec::new);
    }
}

/// Spheres per chunk: the blocks are cut at chunk boundaries, the touching pairs counted per
/// chunk, the deferred spheres finished a chunk's worth at a time. (Under Miri 16, so that a
/// lattice small enough for the interpreter still has chunks to steal.)
pub(super) const CHUNK: usize = if cfg!(miri) { 16 } else { 256 };

/// The work of a sphere — its finish (second half kick, the next step's first half) — in the
/// cost units of the blocks' cut (about nanoseconds: fitted to the two blocks' times per step on
/// the settling benchmark, 3000 steps on 2 threads: a sphere with its three candidate pairs
/// 25 ns, a touching pair 38 ns more).
const SPHERE_COST: usize = 16;

/// The work of a candidate pair that does not touch (the distance test), as [`SPHERE_COST`].
const PAIR_COST: usize = 3;

/// The work a touching pair adds (the contact law, the loads onto both spheres), as
/// [`SPHERE_COST`].
const TOUCH_COST: usize = 38;
