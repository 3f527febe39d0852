//! One block's walk in the force pass — its chunks' pair contacts added onto both spheres, each
//! sphere finished as soon as its loads are complete — the stealing of a block's chunks by a
//! thread done with its own, and the finishing of the stolen chunks' spheres by whoever is free.

use std::ops::Range;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Mutex, OnceLock};

use super::blocks::{Block, CHUNK};
use super::{
    ChunkSums, ForceInputs, ForceSums, OneSphereLoads, PassSums, SharedLoads, SharedMotion,
};
use crate::chunk_claims::ChunkClaims;
use crate::hertz_mindlin::contact;
use crate::particles::{FREE, Vec3};
use crate::step_common::{SphereMotion, rolling_torque, with_added_mass};
use crate::tangential::TangentialHistory;
use crate::vec3::{add, add_to, cross, dot, scale, sub};

/// What the owner of a block alone changes in its walk.
pub(super) struct BlockOwner<'a> {
    /// The force and torque added to the spheres past the block.
    pub(super) spill: &'a mut Vec<[Vec3; 2]>,
    /// The touching pairs per chunk of the block (counted here for the next step's cut).
    pub(super) chunk_touching: &'a mut [u32],
}

/// The pair histories and touching flags of one chunk's pairs.
pub(super) type ChunkPairs<'a> = (&'a mut [TangentialHistory], &'a mut [bool]);

/// What the owner of a block and the thieves share.
pub(super) struct BlockShared<'a> {
    pub(super) block: &'a Block,
    /// The block's first chunk (global index).
    pub(super) first_chunk: usize,
    /// Where each chunk's pairs start (global).
    pub(super) chunk_pairs: &'a [usize],
    /// All the pairs.
    pub(super) pairs: &'a [(u32, u32)],
    /// Who computes each chunk's contacts.
    pub(super) claims: ChunkClaims,
    /// Per chunk of the block, its pairs' histories and touching flags, taken by whoever
    /// claims the chunk.
    pub(super) histories: Vec<Mutex<Option<ChunkPairs<'a>>>>,
    /// Per chunk of the block, the contacts of the touching pairs a thief computed, with
    /// their places in the chunk.
    pub(super) stolen: &'a [Mutex<Vec<(u32, PairContact)>>],
    /// Per chunk of the block, its sums (written by whoever walks or finishes it).
    pub(super) sums: &'a [Mutex<ChunkSums>],
    /// The loads of all spheres (the block's written by its owner, a stolen chunk's spheres
    /// by whoever finishes them once published).
    pub(super) loads: SharedLoads<'a>,
    /// The block's chunks its owner has walked so far (summed, when stolen).
    pub(super) walked: AtomicUsize,
    /// The block's spill buffer once its owner is done walking (so its spills are complete).
    pub(super) spill_done: OnceLock<&'a [[Vec3; 2]]>,
}

impl BlockShared<'_> {
    /// Chunk `c` of the block: its spheres and its pairs (global indices).
    fn chunk(&self, c: usize) -> (Range<usize>, Range<usize>) {
        let g = self.first_chunk + c;
        let b = &self.block.spheres;
        (
            (g * CHUNK).max(b.start)..((g + 1) * CHUNK).min(b.end),
            self.chunk_pairs[g]..self.chunk_pairs[g + 1],
        )
    }

    /// Chunk `c`'s histories and touching flags (its claimer's alone).
    fn take_pairs(&self, c: usize) -> ChunkPairs<'_> {
        self.histories[c]
            .lock()
            .expect("chunk pairs")
            .take()
            .expect("each chunk claimed once")
    }

    /// Steals chunks from the back of the block while the owner has not reached them:
    /// computes their contacts into [`BlockShared::stolen`]. Returns how many it took.
    pub(super) fn steal(
        &self,
        input: &ForceInputs,
        motion: SharedMotion<'_>,
        fresh: bool,
    ) -> usize {
        let mut got = 0;
        while let Some(c) = self.claims.thief_claims() {
            let (_, pairs) = self.chunk(c);
            let (history, touching) = self.take_pairs(c);
            let mut out = self.stolen[c].lock().expect("stolen contacts");
            out.clear();
            for (k, &(i, j)) in self.pairs[pairs].iter().enumerate() {
                // SAFETY: the owner has not reached this chunk (it waits for it to be done),
                // so i and j (j > i, in a later chunk or deferred) are not finished yet.
                let c = unsafe {
                    chunk_pair_contact(
                        input,
                        motion,
                        fresh,
                        (&mut *history, &mut *touching),
                        k,
                        i as usize,
                        j as usize,
                    )
                };
                if let Some(c) = c {
                    out.push((k as u32, c));
                }
            }
            drop(out);
            self.claims.thief_done(c);
            got += 1;
        }
        got
    }

    /// Finishes the spheres of the block's stolen chunks that the owner has summed and no one
    /// has taken yet — waiting, chunk by chunk, for the owner to publish them (call this when
    /// nothing is left to steal from the block). Returns how many chunks it finished.
    pub(super) fn help_finish(&self, input: &ForceInputs, motion: SharedMotion<'_>) -> usize {
        let mut got = 0;
        for c in 0..self.histories.len() {
            if !self.claims.finish_claim(c) {
                continue;
            }
            let (spheres, _) = self.chunk(c);
            let mut sums = PassSums::default();
            for i in spheres.start.max(self.block.deferred_end)..spheres.end {
                // SAFETY: the chunk is published: its spheres' loads are complete and no pair
                // reads them again; this thread alone claimed them.
                unsafe { finish(input, motion, i, self.loads.sphere(i), &mut sums) };
            }
            self.sums[c].lock().expect("chunk sums").finish = sums;
            got += 1;
        }
        got
    }
}

impl<'a> BlockOwner<'a> {
    /// Walks the block: for each chunk in order its pairs' contacts — computed here, or by a
    /// thief when it has the chunk — added onto both spheres in pair order, and each sphere
    /// finished once its loads are complete (unless deferred); a stolen chunk is published
    /// instead, for whoever is free to finish ([`BlockShared::help_finish`]). Each chunk's sums
    /// go into [`BlockShared::sums`].
    pub(super) fn walk(
        mut self,
        shared: &BlockShared<'a>,
        input: &ForceInputs,
        motion: SharedMotion<'_>,
        fresh: bool,
    ) {
        for c in 0..shared.histories.len() {
            let mut pairs = ForceSums::default();
            self.chunk_touching[c] = if shared.claims.owner_claims(c) {
                let (history, touching) = shared.take_pairs(c);
                let mut finished = PassSums::default();
                let t = self.walk_chunk::<true>(
                    shared,
                    c,
                    input,
                    motion,
                    &mut pairs,
                    &mut finished,
                    |k, i, j| {
                        // SAFETY: i and j are not finished yet (i is finished after its pairs, j > i
                        // later or deferred), so no thread writes them now.
                        unsafe {
                            chunk_pair_contact(
                                input,
                                motion,
                                fresh,
                                (&mut *history, &mut *touching),
                                k,
                                i,
                                j,
                            )
                        }
                    },
                );
                *shared.sums[c].lock().expect("chunk sums") = ChunkSums {
                    pairs,
                    finish: finished,
                };
                t
            } else {
                shared.claims.wait_done(c);
                let stolen = shared.stolen[c].lock().expect("stolen contacts");
                let mut next = stolen.iter().peekable();
                // (Nothing is finished here: the sums stay empty.)
                let t = self.walk_chunk::<false>(
                    shared,
                    c,
                    input,
                    motion,
                    &mut pairs,
                    &mut PassSums::default(),
                    |k, _, _| next.next_if(|(at, _)| *at as usize == k).map(|(_, c)| *c),
                );
                shared.sums[c].lock().expect("chunk sums").pairs = pairs;
                shared.claims.publish(c);
                t
            };
            shared.walked.store(c + 1, Ordering::Release);
        }
        let spill: &'a Vec<[Vec3; 2]> = self.spill;
        shared
            .spill_done
            .set(spill)
            .expect("each block walked once");
    }

    /// The walk over chunk `c`'s spheres and their pairs, the contact of the chunk's pair k
    /// (i, j) given by `contact(k, i, j)`, the pairs' sums into `pair_sums`; with `FINISH`
    /// each sphere is finished once its pairs are done (unless deferred), its sums into
    /// `finish_sums`. Returns the chunk's touching pairs.
    #[allow(clippy::too_many_arguments)]
    #[inline]
    fn walk_chunk<const FINISH: bool>(
        &mut self,
        shared: &BlockShared,
        c: usize,
        input: &ForceInputs,
        motion: SharedMotion<'_>,
        pair_sums: &mut ForceSums,
        finish_sums: &mut PassSums,
        mut contact: impl FnMut(usize, usize, usize) -> Option<PairContact>,
    ) -> u32 {
        let block = shared.block;
        let (spheres, pairs) = shared.chunk(c);
        let pairs = &shared.pairs[pairs];
        let end = block.spheres.end;
        let loads = shared.loads;
        let mut touching = 0;
        let mut p = 0;
        for i in spheres {
            while p < pairs.len() && pairs[p].0 as usize == i {
                let j = pairs[p].1 as usize;
                let c = contact(p, i, j);
                p += 1;
                let Some(c) = c else { continue };
                let force_j = [-c.force_i[0], -c.force_i[1], -c.force_i[2]];
                if j < end {
                    // SAFETY: j is in this block (the owner's) and not finished yet.
                    unsafe { loads.add(j, force_j, c.torque_j) };
                } else {
                    let s = &mut self.spill[j - end];
                    add_to(&mut s[0], force_j);
                    add_to(&mut s[1], c.torque_j);
                }
                // SAFETY: as j.
                unsafe { loads.add(i, c.force_i, c.torque_i) };
                let step = &mut *pair_sums;
                step.elastic_j += c.elastic_j;
                step.damping_j += c.damping_j;
                step.friction_j += c.friction_j;
                step.max_overlap = step.max_overlap.max(c.overlap_ratio);
                step.touching_pairs += 1;
                touching += 1;
            }
            if FINISH && i >= block.deferred_end {
                // SAFETY: i is in this block and not deferred: no other walk reads it.
                unsafe { finish(input, motion, i, loads.sphere(i), finish_sums) };
            }
        }
        touching
    }
}

/// Finishes sphere `i` whose loads are complete: a kinematic sphere's work is booked; a free
/// sphere gets its added mass (Eq. 16; its force is left scaled by it) and its second half kick,
/// and its energies are summed when due. When another step follows ([`ForceInputs::next`]) the
/// sphere gets that step's first half at once: kick with the same loads, drift, and its own
/// loads at the new place in place of this step's loads (the next step's sums in `sums.next`).
/// (Clump members are finished with their clump.)
///
/// # Safety
/// Only this thread accesses sphere `i`'s motion meanwhile, and no pair of this step reads it
/// afterwards.
#[inline]
pub(super) unsafe fn finish(
    input: &ForceInputs,
    motion: SharedMotion<'_>,
    i: usize,
    loads: OneSphereLoads,
    sums: &mut PassSums,
) {
    if input.clump_of[i] != FREE {
        return;
    }
    let dt = input.settings.dt_s;
    // SAFETY: the caller's contract.
    let ((mut v, mut w), mut x) = unsafe { (motion.velocities(i), motion.position(i)) };
    let (m, r, kinematic) = (input.mass[i], input.radius_m[i], input.kinematic[i]);
    if kinematic {
        // (Taken with the sign of the work done *on* the other particles.)
        sums.step.kinematic_j -= dot(*loads.force, v) * dt;
        let peak = &mut sums.step.max_kinematic_load_n;
        for (p, f) in peak.iter_mut().zip(loads.force.iter()) {
            *p = p.max(f.abs());
        }
    } else {
        if let Some(&added) = input.external.sphere_added_mass_kg.get(i) {
            // (The scaled force is kept: the next step's first half kick uses it too.)
            sums.step.external_j += with_added_mass(loads.force, m, added, v, dt);
        }
        let inertia = 0.4 * m * r * r;
        add_to(&mut v, scale(*loads.force, 0.5 * dt / m));
        add_to(&mut w, scale(*loads.torque, 0.5 * dt / inertia));
        if input.energy_due {
            sums.step.kinetic_j += 0.5 * m * dot(v, v);
            sums.step.rotational_j += 0.5 * inertia * dot(w, w);
            sums.step.potential_j -= m * dot(input.settings.gravity_m_s2, x);
        }
    }
    if let Some(next) = &input.next {
        next.kick_and_drift(
            m,
            r,
            kinematic,
            *loads.force,
            *loads.torque,
            &mut x,
            &mut v,
            &mut w,
        );
        let now = SphereMotion {
            radius_m: r,
            velocity_m_s: v,
            angular_velocity_rad_s: w,
        };
        (*loads.force, *loads.torque) = next.own_loads(
            i,
            x,
            &now,
            m,
            true,
            kinematic,
            loads.wall_history,
            loads.wall_touching,
            &mut sums.next,
        );
    }
    // SAFETY: the caller's contract.
    unsafe { motion.set(i, x, v, w) };
}

/// The contact of pair `k` (spheres `i` < `j`) of a chunk whose histories and touching flags
/// are `pairs`, both updated (a history in use is cleared when the spheres part; `fresh`: the
/// pair list was just rebuilt, so any history may be in use).
///
/// # Safety
/// As [`pair_contact`].
#[inline(always)]
unsafe fn chunk_pair_contact(
    input: &ForceInputs,
    motion: SharedMotion<'_>,
    fresh: bool,
    (history, touching): (&mut [TangentialHistory], &mut [bool]),
    k: usize,
    i: usize,
    j: usize,
) -> Option<PairContact> {
    let was = touching[k] || fresh;
    // SAFETY: the caller's contract.
    let c = unsafe { pair_contact(input, motion, &mut history[k], was, i, j) };
    touching[k] = c.is_some();
    c
}

/// What one sphere–sphere contact contributes in a step.
#[derive(Debug, Clone, Copy)]
pub(super) struct PairContact {
    force_i: Vec3,
    torque_i: Vec3,
    torque_j: Vec3,
    elastic_j: f64,
    damping_j: f64,
    friction_j: f64,
    overlap_ratio: f64,
}

/// The contact of spheres i and j, if they touch (Eq. 9–13). A history that was in use
/// (`was_touching`) is cleared when they no longer do.
///
/// # Safety
/// No thread writes the motion of i or j meanwhile.
#[inline(always)]
unsafe fn pair_contact(
    input: &ForceInputs,
    motion: SharedMotion<'_>,
    hist: &mut TangentialHistory,
    was_touching: bool,
    i: usize,
    j: usize,
) -> Option<PairContact> {
    // (The pair list never holds two spheres of one clump.)
    let (mass, settings) = (input.mass, input.settings);
    let (ri, rj) = (input.radius_m[i], input.radius_m[j]);
    // SAFETY: the caller's contract.
    let d = unsafe { sub(motion.position(j), motion.position(i)) };
    let dist2 = dot(d, d);
    let reach = ri + rj;
    if dist2 >= reach * reach || dist2 == 0.0 || (input.kinematic[i] && input.kinematic[j]) {
        if was_touching {
            *hist = TangentialHistory::default();
        }
        return None;
    }
    // SAFETY: the caller's contract.
    let ((vi, wi), (vj, wj)) = unsafe { (motion.velocities(i), motion.velocities(j)) };
    let dist = dist2.sqrt();
    let delta = reach - dist;
    let nrm = scale(d, 1.0 / dist); // from i to j
    let radius_star = ri * rj / (ri + rj);
    let mass_star = mass[i] * mass[j] / (mass[i] + mass[j]);
    // Contact-point velocities: v + ω × (±r n).
    let ci = add(vi, cross(wi, scale(nrm, ri)));
    let cj = add(vj, cross(wj, scale(nrm, -rj)));
    let rel = sub(ci, cj);
    let c = contact(&input.law, radius_star, mass_star, delta, nrm, rel, hist);
    let (fn_, ft) = (c.normal_force_n, c.tangential_force_n);
    // Force on i: −fn n + ft; on j the opposite.
    let force_i = add(scale(nrm, -fn_), ft);
    let inertia_i = 0.4 * mass[i] * ri * ri;
    let (rolling, rolling_j) = rolling_torque(settings, radius_star, fn_, sub(wi, wj), inertia_i);
    Some(PairContact {
        force_i,
        torque_i: add(cross(scale(nrm, ri), ft), rolling),
        torque_j: sub(cross(scale(nrm, -rj), scale(ft, -1.0)), rolling),
        elastic_j: c.elastic_j,
        damping_j: c.damping_j,
        friction_j: c.friction_j + rolling_j,
        overlap_ratio: delta / ri.min(rj),
    })
}
