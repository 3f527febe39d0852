//! The force pass of a step: the sphere–sphere contacts added onto both spheres (Newton's third
//! law: each pair once) and every free sphere's second half kick — and, unless the step is the
//! last of a call, the next step's first half — in one walk over the spheres and their pairs.
//!
//! On entry each sphere's force and torque hold its other loads (gravity, external loads,
//! walls — its own loads ([`crate::first_half`]) — then bonds and hull). For each sphere in
//! index order the contacts of its pairs with later spheres are computed
//! ([`crate::hertz_mindlin`]) and added to both; its loads are then complete (a pair (a, i)
//! has a < i and was met earlier), so the sphere is finished: the work of a kinematic sphere
//! booked, the added mass of a free one applied (Eq. 16) and its velocities kicked
//! (v += F Δt/2m, ω += τ Δt/2I), its energies summed when due. No pair of this step reads the
//! sphere again, so when another step follows its first half is done right there: kick, drift
//! and its own loads at the new place (the force and torque then hold those). A sphere's data
//! are read from memory once per step instead of twice. Every sphere sums in one fixed order:
//! its own loads, bonds and hull, then its pairs in pair order.
//!
//! On T threads (a [`Team`]) the spheres are cut into T contiguous blocks of about equal work,
//! anew each step at chunk boundaries from what the last step's walk counted (the work moves as
//! a pile settles). The threads take the blocks as they come free. A block's walk covers the
//! pairs whose first sphere is in it; a pair reaching a sphere of a later block adds that
//! sphere's share into the block's spill buffer (a dense range just past the block). The spheres
//! a spill can reach (the start of each later block) are deferred: finished, in pieces of a
//! chunk by whichever thread is free, once the earlier blocks are walked and their own block's
//! owner has passed them, the spills added in block order.
//!
//! A thread done with its block steals chunks from the back of a block still being walked
//! ([`crate::chunk_claims`]): it computes their pairs' contacts (and updates their histories)
//! into a buffer, and the owner, reaching such a chunk, sums the buffered contacts in its own
//! order and publishes the chunk; its spheres are then finished by whichever thread is free
//! (the owner, going on, or the thief, done stealing). So a thread slowed down by the shared
//! machine is helped instead of holding the pass up (on the 2-core test machine one thread's
//! block often took 15–40 % longer than the other's with the same work, and which one changed
//! from step to step).
//!
//! Each chunk's sums — its pairs' (in pair order) and its spheres' finishing (in sphere order)
//! — are kept apart and added in chunk order at the end, so they do not depend on which thread
//! walked or finished the chunk. So nothing depends on scheduling: the same inputs and thread
//! count give the same bits (another thread count cuts the blocks elsewhere and sums the
//! boundary spheres in another order: rounding differs). (More blocks than threads were tried —
//! 2, 4, 8 per thread on the settling benchmark — and were no faster: the boundaries' deferred
//! spheres and spills grow with them.)

mod blocks;
mod walk;

use std::ops::Range;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Mutex, OnceLock};

use blocks::{Block, CHUNK};
use walk::{BlockOwner, BlockShared, PairContact, finish};

use std::marker::PhantomData;

use crate::chunk_claims::ChunkClaims;
use crate::first_half::FirstHalf;
use crate::hertz_mindlin::ContactLaw;
use crate::particles::{ExternalLoads, Vec3};
use crate::step_common::SceneSettings;
use crate::tangential::TangentialHistory;
use crate::team::{Backoff, Team};
use crate::vec3::add_to;

pub use crate::step_common::ForceSums;

/// What the pass reads and does not change.
pub struct ForceInputs<'a> {
    /// Radii, m.
    pub radius_m: &'a [f64],
    /// Prescribed-motion flags.
    pub kinematic: &'a [bool],
    /// Clump of each sphere ([`FREE`](crate::particles::FREE) for a free sphere).
    pub clump_of: &'a [u32],
    /// Contact mass of each sphere (its clump's for a member), kg.
    pub mass: &'a [f64],
    /// External loads (hydrodynamics) and added masses.
    pub external: &'a ExternalLoads,
    /// The Hertz–Mindlin law of two ice spheres (the same for every pair).
    pub law: ContactLaw,
    /// The scene.
    pub settings: &'a SceneSettings,
    /// Sum the free spheres' kinetic and potential energies at the step's end.
    pub energy_due: bool,
    /// When another step follows: its first half, given to each free sphere once finished.
    pub next: Option<FirstHalf<'a>>,
}

/// What the pass updates: contact histories, the loads and the velocities.
pub struct ForceState<'a> {
    /// Candidate pairs (i < j), sorted.
    pub pairs: &'a [(u32, u32)],
    /// Tangential history of each pair.
    pub history: &'a mut [TangentialHistory],
    /// Whether each pair touched in the last step (updated here).
    pub touching: &'a mut [bool],
    /// The pair list was rebuilt since the last step: any history may be in use.
    pub fresh: bool,
    /// Rebuilds of the pair list so far (a new value: the chunks' pair ranges are found again).
    pub rebuilds: u64,
    /// Force on each sphere: its other loads on entry, all of them on exit, N.
    pub force: &'a mut [Vec3],
    /// Torque on each sphere, as the force, N·m.
    pub torque: &'a mut [Vec3],
    /// Wall contact histories, sphere-major (`wall_stride` per sphere; used by the next
    /// step's first half).
    pub wall_history: &'a mut [TangentialHistory],
    /// Per sphere, bit w set while its history with wall w is in use.
    pub wall_touching: &'a mut [u32],
    /// Wall histories per sphere (at least 1).
    pub wall_stride: usize,
    /// Sphere centres after this step's drift, m; after the next one's on exit when it
    /// follows (free spheres).
    pub position_m: &'a mut [Vec3],
    /// Velocities: half-step on entry, kicked for free spheres on exit (and kicked again,
    /// half-step of the next step, when it follows), m/s.
    pub velocity_m_s: &'a mut [Vec3],
    /// Angular velocities, as the velocities, rad/s.
    pub angular_velocity_rad_s: &'a mut [Vec3],
}

/// The force pass: the spheres' chunks (their pairs, how far those reach and how many touched
/// in the last step), the blocks cut from them for this step, and the spill buffers.
#[derive(Debug, Default)]
pub struct ForcePass {
    blocks: Vec<Block>,
    /// (pair-list rebuilds, spheres) the chunks' pair ranges and reaches were found for.
    chunks_for: Option<(u64, usize)>,
    /// Per chunk of [`CHUNK`] spheres, where its pairs start (one more entry: the end).
    chunk_pairs: Vec<usize>,
    /// Per chunk, one past the largest second sphere of its pairs (at least the chunk's end).
    chunk_reach: Vec<usize>,
    /// Per chunk, its pairs that touched in the last step.
    chunk_touching: Vec<u32>,
    /// Per block, the force and torque added to the spheres past it.
    spill: Vec<Vec<[Vec3; 2]>>,
    /// Per chunk, the contacts of its touching pairs (with the pair's place in the chunk) when
    /// a thief computed them (kept for their room).
    stolen: Vec<Mutex<Vec<(u32, PairContact)>>>,
    /// Per chunk, the sums of its pairs and of its spheres' finishing in this step.
    chunk_sums: Vec<Mutex<ChunkSums>>,
    /// Chunks whose contacts a thief computed, so far.
    pub stolen_chunks: u64,
    /// Stolen chunks whose spheres a thread other than the owner finished, so far.
    pub handed_chunks: u64,
    /// In steal-first mode, stolen chunks the others missed and the owner finished last, so
    /// far (with `handed_chunks`: every stolen chunk, once).
    pub late_chunks: u64,
    /// Let every thread first steal from another block, then walk its own, and leave the
    /// finishing of its stolen chunks to the others (for the tests: neither may change a bit).
    pub steal_first: bool,
}

/// The sums of one chunk in a step: its pairs' and its spheres' finishing, each in its own
/// order, whoever computed them.
#[derive(Debug, Clone, Copy, Default)]
pub(super) struct ChunkSums {
    /// Of its pairs' contacts, in pair order.
    pub(super) pairs: ForceSums,
    /// Of its spheres' finishing (this step's second half, the next one's first), in sphere
    /// order.
    pub(super) finish: PassSums,
}

/// The spheres' positions and velocities during the pass, shared by the blocks' threads.
///
/// Safety argument: a sphere's motion is written only when it is finished, once, by the thread
/// walking its block (or, for a stolen chunk, by the thread that claims it once its owner has
/// summed and published it: every pair reading its spheres has been computed by then, and no later
/// chunk's pair reads them); before that every pair touching it has been computed by that walk,
/// except pairs from earlier blocks — and a sphere reachable from an earlier block is deferred,
/// finished only after those blocks' walks are done and its own block's walk has passed it (by one
/// thread per piece, which then touches only that piece's spheres). A walk never reads an earlier
/// block's spheres but through such pairs, and no pair reads a sphere after it is finished. A thief
/// computing a chunk's contacts reads only the spheres of that chunk and those its pairs reach —
/// none finished: the owner has not reached the chunk (it waits for the thief there), and the
/// spheres reached are later in the block or deferred. So no motion is written while another thread
/// may read it, and no `&` or `&mut` to the arrays is used while the pass runs.
#[derive(Clone, Copy)]
struct SharedMotion<'a> {
    x: *mut Vec3,
    v: *mut Vec3,
    w: *mut Vec3,
    len: usize,
    /// The slices it was made from stay mutably borrowed for as long as it lives.
    _borrow: PhantomData<&'a mut [Vec3]>,
}

// SAFETY: see the type's safety argument; the pointers come from `&mut` slices held for the
// whole pass.
unsafe impl Send for SharedMotion<'_> {}
// SAFETY: as above.
unsafe impl Sync for SharedMotion<'_> {}

impl<'a> SharedMotion<'a> {
    /// Shares the positions, velocities and angular velocities (of equal length) for the pass.
    fn new(x: &'a mut [Vec3], v: &'a mut [Vec3], w: &'a mut [Vec3]) -> SharedMotion<'a> {
        assert!(x.len() == v.len() && x.len() == w.len());
        SharedMotion {
            len: x.len(),
            x: x.as_mut_ptr(),
            v: v.as_mut_ptr(),
            w: w.as_mut_ptr(),
            _borrow: PhantomData,
        }
    }

    /// Position of sphere `i`.
    ///
    /// # Safety
    /// No other thread writes sphere `i` meanwhile (the type's argument).
    #[inline]
    unsafe fn position(&self, i: usize) -> Vec3 {
        assert!(i < self.len);
        // SAFETY: in bounds; no concurrent write by the caller's contract.
        unsafe { *self.x.add(i) }
    }

    /// Velocity and angular velocity of sphere `i`.
    ///
    /// # Safety
    /// As [`SharedMotion::position`].
    #[inline]
    unsafe fn velocities(&self, i: usize) -> (Vec3, Vec3) {
        assert!(i < self.len);
        // SAFETY: in bounds; no concurrent write by the caller's contract.
        unsafe { (*self.v.add(i), *self.w.add(i)) }
    }

    /// Sets the position and velocities of sphere `i`.
    ///
    /// # Safety
    /// Only the thread finishing sphere `i` calls this, and no other thread reads it meanwhile.
    #[inline]
    unsafe fn set(&self, i: usize, x: Vec3, v: Vec3, w: Vec3) {
        assert!(i < self.len);
        // SAFETY: in bounds; exclusive by the caller's contract.
        unsafe {
            *self.x.add(i) = x;
            *self.v.add(i) = v;
            *self.w.add(i) = w;
        }
    }
}

/// The spheres' loads and wall histories during the pass, shared by the blocks' threads.
///
/// Safety argument: sphere i's loads are written by the owner of its block while it walks the pairs
/// reaching i (pairs from earlier blocks go to spill buffers instead) and, once they are complete,
/// by the one thread that finishes i: the owner in its walk, or — for a stolen chunk, after the
/// owner has summed it and published it ([`crate::chunk_claims`]) — the thread that claims it, when
/// the owner no longer touches the chunk; a deferred sphere once the walks that reach it are done,
/// by the thread that takes its piece. So no two threads access one sphere's loads at once.
#[derive(Clone, Copy)]
pub(super) struct SharedLoads<'a> {
    force: *mut Vec3,
    torque: *mut Vec3,
    wall_history: *mut TangentialHistory,
    wall_touching: *mut u32,
    stride: usize,
    len: usize,
    /// The slices it was made from stay mutably borrowed for as long as it lives.
    _borrow: PhantomData<&'a mut [Vec3]>,
}

// SAFETY: see the type's safety argument; the pointers come from `&mut` slices held for the
// whole pass.
unsafe impl Send for SharedLoads<'_> {}
// SAFETY: as above.
unsafe impl Sync for SharedLoads<'_> {}

impl<'a> SharedLoads<'a> {
    /// Shares the loads and the wall histories (`stride` per sphere) for the pass.
    fn new(
        force: &'a mut [Vec3],
        torque: &'a mut [Vec3],
        wall_history: &'a mut [TangentialHistory],
        wall_touching: &'a mut [u32],
        stride: usize,
    ) -> SharedLoads<'a> {
        let len = force.len();
        assert!(torque.len() == len && wall_touching.len() == len);
        assert_eq!(wall_history.len(), len * stride);
        SharedLoads {
            force: force.as_mut_ptr(),
            torque: torque.as_mut_ptr(),
            wall_history: wall_history.as_mut_ptr(),
            wall_touching: wall_touching.as_mut_ptr(),
            stride,
            len,
            _borrow: PhantomData,
        }
    }

    /// Adds force `f` and torque `t` to sphere `i`'s.
    ///
    /// # Safety
    /// No other thread accesses sphere `i`'s loads meanwhile (the type's argument).
    #[inline]
    unsafe fn add(&self, i: usize, f: Vec3, t: Vec3) {
        assert!(i < self.len);
        // SAFETY: in bounds; exclusive by the caller's contract.
        unsafe {
            add_to(&mut *self.force.add(i), f);
            add_to(&mut *self.torque.add(i), t);
        }
    }

    /// Sphere `i`'s loads and wall histories.
    ///
    /// # Safety
    /// As [`SharedLoads::add`], for as long as the result lives.
    #[inline]
    unsafe fn sphere(&self, i: usize) -> OneSphereLoads<'a> {
        assert!(i < self.len);
        // SAFETY: in bounds (the wall histories are `stride` per sphere); exclusive by the
        // caller's contract.
        unsafe {
            OneSphereLoads {
                force: &mut *self.force.add(i),
                torque: &mut *self.torque.add(i),
                wall_history: std::slice::from_raw_parts_mut(
                    self.wall_history.add(i * self.stride),
                    self.stride,
                ),
                wall_touching: &mut *self.wall_touching.add(i),
            }
        }
    }
}

impl ForcePass {
    /// Runs the pass on `team` (one block per member when there are at least `parallel_min`
    /// pairs) and returns its sums.
    pub fn run(
        &mut self,
        input: &ForceInputs,
        state: ForceState,
        team: &Team,
        parallel_min: usize,
    ) -> PassSums {
        let n = state.force.len();
        let blocks = if state.pairs.len() >= parallel_min && team.size() > 1 {
            team.size()
        } else {
            1
        };
        if self.chunks_for != Some((state.rebuilds, n)) {
            self.find_chunks(state.pairs, state.history, n, team);
            self.chunks_for = Some((state.rebuilds, n));
        }
        self.cut(n, blocks);
        assert_eq!(state.position_m.len(), n);
        assert_eq!(state.velocity_m_s.len(), n);
        assert_eq!(state.angular_velocity_rad_s.len(), n);
        let motion = SharedMotion::new(
            state.position_m,
            state.velocity_m_s,
            state.angular_velocity_rad_s,
        );
        let fresh = state.fresh;
        assert_eq!(state.torque.len(), n);
        assert_eq!(state.wall_touching.len(), n);
        assert_eq!(state.wall_history.len(), n * state.wall_stride);
        let loads = SharedLoads::new(
            state.force,
            state.torque,
            state.wall_history,
            state.wall_touching,
            state.wall_stride,
        );
        let chunks = self.chunk_reach.len();
        if self.stolen.len() < chunks {
            self.stolen.resize_with(chunks, Default::default);
        }
        if self.chunk_sums.len() < chunks {
            self.chunk_sums.resize_with(chunks, Default::default);
        }
        // Per block: what its owner alone changes, and what the owner and thieves share (the
        // claims on its chunks; each chunk's pair histories and touching flags, taken by
        // whoever claims the chunk).
        let mut owners = Vec::with_capacity(self.blocks.len());
        let mut shared = Vec::with_capacity(self.blocks.len());
        {
            let (mut h_rest, mut k_rest) = (state.history, state.touching);
            let mut c_rest = &mut self.chunk_touching[..];
            for (b, spill) in self.blocks.iter().zip(self.spill.iter_mut()) {
                let chunk_range = b.spheres.start / CHUNK..b.spheres.end.div_ceil(CHUNK);
                let (c, cr) = c_rest.split_at_mut(chunk_range.len());
                c_rest = cr;
                let mut chunk_pairs = Vec::with_capacity(chunk_range.len());
                for g in chunk_range.clone() {
                    let count = self.chunk_pairs[g + 1] - self.chunk_pairs[g];
                    let (h, hr) = h_rest.split_at_mut(count);
                    let (k, kr) = k_rest.split_at_mut(count);
                    (h_rest, k_rest) = (hr, kr);
                    chunk_pairs.push(Mutex::new(Some((h, k))));
                }
                spill.clear();
                spill.resize(b.reach_end - b.spheres.end, [[0.0; 3]; 2]);
                owners.push(Mutex::new(Some(BlockOwner {
                    spill,
                    chunk_touching: c,
                })));
                shared.push(BlockShared {
                    block: b,
                    first_chunk: chunk_range.start,
                    chunk_pairs: &self.chunk_pairs,
                    pairs: state.pairs,
                    claims: ChunkClaims::new(chunk_range.len()),
                    histories: chunk_pairs,
                    stolen: &self.stolen[chunk_range.clone()],
                    sums: &self.chunk_sums[chunk_range],
                    loads,
                    walked: AtomicUsize::new(0),
                    spill_done: OnceLock::new(),
                });
            }
        }
        // Each block's deferred spheres, in pieces of a chunk (independent of each other).
        let mut deferred = Vec::new();
        for (k, b) in self.blocks.iter().enumerate() {
            let mut start = b.spheres.start;
            while start < b.deferred_end {
                let end = (start + CHUNK).min(b.deferred_end);
                deferred.push((k, start..end));
                start = end;
            }
        }
        let deferred_sums: Vec<Mutex<PassSums>> =
            deferred.iter().map(|_| Default::default()).collect();
        let next_piece = AtomicUsize::new(0);
        // The walks: each thread takes the next block not taken yet, then steals chunks from
        // the blocks still being walked, then finishes the stolen chunks' spheres not yet
        // taken (its own blocks' first), then the deferred spheres.
        let next_block = AtomicUsize::new(0);
        let stolen = AtomicUsize::new(0);
        let handed = AtomicUsize::new(0);
        let helped = AtomicUsize::new(0);
        let late = AtomicUsize::new(0);
        let steal_first = self.steal_first && shared.len() > 1;
        let walks = |member: usize| {
            let steal = |from: usize| {
                let got = shared[from].steal(input, motion, fresh);
                stolen.fetch_add(got, Ordering::Relaxed);
            };
            if steal_first {
                steal((member + 1) % shared.len());
            }
            let mut own = Vec::with_capacity(1);
            loop {
                let k = next_block.fetch_add(1, Ordering::Relaxed);
                let Some(owner) = owners.get(k) else { break };
                let owner = owner.lock().expect("block owner").take();
                let owner = owner.expect("each block walked once");
                owner.walk(&shared[k], input, motion, fresh);
                if !steal_first {
                    shared[k].help_finish(input, motion);
                }
                own.push(k);
            }
            for from in 0..shared.len() {
                steal(from);
            }
            for from in (0..shared.len()).filter(|k| !own.contains(k)) {
                let got = shared[from].help_finish(input, motion);
                handed.fetch_add(got, Ordering::Relaxed);
            }
            if steal_first {
                // The owner's call is the one that finds every stolen chunk published (its walk
                // has passed them all): the others' may miss a chunk whose thief was between
                // taking its place and claiming it when they looked
                // ([`ChunkClaims::finish_claim`]). It comes once every member has helped, so
                // that the others finish what they can.
                helped.fetch_add(1, Ordering::AcqRel);
                let mut wait = Backoff::new(1 << 12);
                while helped.load(Ordering::Acquire) < team.size() {
                    wait.snooze();
                }
                for &k in &own {
                    let got = shared[k].help_finish(input, motion);
                    late.fetch_add(got, Ordering::Relaxed);
                }
            }
            loop {
                let p = next_piece.fetch_add(1, Ordering::Relaxed);
                let Some((k, spheres)) = deferred.get(p) else {
                    break;
                };
                *deferred_sums[p].lock().expect("deferred sums") =
                    finish_deferred(&shared, *k, spheres, input, motion);
            }
        };
        if shared.len() > 1 {
            team.run(walks);
        } else {
            walks(0);
        }
        self.stolen_chunks += stolen.into_inner() as u64;
        self.handed_chunks += handed.into_inner() as u64;
        self.late_chunks += late.into_inner() as u64;
        drop(shared);
        // The chunks' sums in chunk order, then the deferred pieces' in block order.
        let mut total = PassSums::default();
        for c in &self.chunk_sums[..chunks] {
            let c = c.lock().expect("chunk sums");
            total.step.add(&c.pairs);
            total.add(&c.finish);
        }
        for s in &deferred_sums {
            total.add(&s.lock().expect("deferred sums"));
        }
        if let Some(next) = &input.next {
            total.next.moved2_m2 = next.moved2_m2(&total.next);
            total.next.fastest_speed2_m2_s2 = None;
        }
        total
    }
}

/// Finishes the deferred spheres `spheres` of block `k` (once the walks reaching them are
/// done): the earlier blocks' spills into them added in block order, then each finished.
/// Returns their sums.
fn finish_deferred(
    shared: &[BlockShared],
    k: usize,
    spheres: &Range<usize>,
    input: &ForceInputs,
    motion: SharedMotion<'_>,
) -> PassSums {
    let spills = wait_for_deferred(shared, k, spheres);
    let mut sums = PassSums::default();
    for i in spheres.clone() {
        // SAFETY: the walks reaching sphere i are done (waited for above); it is this piece's,
        // done by this thread only.
        let one = unsafe { shared[k].loads.sphere(i) };
        for (a, spill) in shared[..k].iter().zip(&spills) {
            let at = i.checked_sub(a.block.spheres.end);
            if let Some([f, t]) = at.and_then(|o| spill.get(o))
                && (*f != [0.0; 3] || *t != [0.0; 3])
            {
                add_to(one.force, *f);
                add_to(one.torque, *t);
            }
        }
        // SAFETY: as above.
        unsafe { finish(input, motion, i, one, &mut sums) };
    }
    sums
}

/// Waits until the deferred spheres `spheres` of block `k` may be finished: every earlier
/// block walked (its spills complete: returned in block order) and block `k`'s owner past
/// their chunks (their pairs in the block summed).
fn wait_for_deferred<'a>(
    shared: &[BlockShared<'a>],
    k: usize,
    spheres: &Range<usize>,
) -> Vec<&'a [[Vec3; 2]]> {
    let own = &shared[k];
    let last_chunk = (spheres.end - 1) / CHUNK - own.first_chunk;
    let mut wait = Backoff::new(1 << 12);
    while own.walked.load(Ordering::Acquire) <= last_chunk {
        wait.snooze();
    }
    shared[..k]
        .iter()
        .map(|a| {
            loop {
                if let Some(spill) = a.spill_done.get() {
                    break *spill;
                }
                wait.snooze();
            }
        })
        .collect()
}

/// The sums of a force pass.
#[derive(Debug, Clone, Copy, Default)]
pub struct PassSums {
    /// This step's: pairs, kinematic work, added masses, the free spheres' energies when due.
    pub step: ForceSums,
    /// The next step's first half (when it follows): own loads and displacements.
    pub next: ForceSums,
}

impl PassSums {
    /// Adds `o` to these.
    fn add(&mut self, o: &PassSums) {
        self.step.add(&o.step);
        self.next.add(&o.next);
    }
}

/// One sphere's loads and wall histories during the pass.
struct OneSphereLoads<'a> {
    force: &'a mut Vec3,
    torque: &'a mut Vec3,
    wall_history: &'a mut [TangentialHistory],
    wall_touching: &'a mut u32,
}
