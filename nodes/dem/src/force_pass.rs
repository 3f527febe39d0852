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
//! a spill can reach (the start of each later block) are finished only after all walks are
//! done, in pieces by whichever thread is free, the spills added in block order.
//!
//! A thread done with its block steals chunks from the back of a block still being walked
//! ([`crate::chunk_claims`]): it computes their pairs' contacts (and updates their histories)
//! into a buffer, and the owner, reaching such a chunk, sums the buffered contacts in its own
//! order and finishes the spheres. So a thread slowed down by the shared machine is helped
//! instead of holding the pass up (on the 2-core test machine one thread's block often took
//! 15–40 % longer than the other's with the same work).
//!
//! So nothing depends on scheduling: the same inputs and thread count give the same bits
//! (another thread count cuts the blocks elsewhere and sums the boundary spheres in another
//! order: rounding differs). (More blocks than threads were tried — 2, 4, 8 per thread on the
//! settling benchmark — and were no faster: the boundaries' deferred spheres and spills grow
//! with them.)

use std::ops::Range;
use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};

use crate::chunk_claims::ChunkClaims;
use crate::team::Team;

use crate::first_half::FirstHalf;
use crate::hertz_mindlin::{ContactLaw, contact};
use crate::particles::{ExternalLoads, FREE, Vec3};
use crate::system::{SceneSettings, SphereMotion, rolling_torque, with_added_mass};
use crate::tangential::TangentialHistory;
use crate::vec3::{add, add_to, cross, dot, scale, sub};

/// Sums of a pass over one step (energies in J): the force pass's, and the own loads' of a first
/// half (walls and external loads; no pairs or kinematic work there).
#[derive(Debug, Clone, Copy, Default)]
pub struct ForceSums {
    /// Elastic energy stored in the normal contacts.
    pub elastic_j: f64,
    /// Dissipated by the normal and tangential dashpots (and the sticking springs' work).
    pub damping_j: f64,
    /// Dissipated by sliding friction and rolling resistance.
    pub friction_j: f64,
    /// Work of the external loads and of the added mass's reaction.
    pub external_j: f64,
    /// Work of kinematic spheres on the others.
    pub kinematic_j: f64,
    /// Largest overlap over radius.
    pub max_overlap: f64,
    /// Sphere pairs in contact.
    pub touching_pairs: usize,
    /// Largest squared displacement of a sphere from the pair list's reference after its
    /// drift, m² (infinite without a reference; 0 over no spheres).
    pub moved2_m2: f64,
    /// Translational kinetic energy of the free spheres (when the energies are due).
    pub kinetic_j: f64,
    /// Rotational kinetic energy of the free spheres (when due).
    pub rotational_j: f64,
    /// Gravitational potential energy of the free spheres (when due).
    pub potential_j: f64,
}

impl ForceSums {
    /// Adds `o` to these.
    pub fn add(&mut self, o: &ForceSums) {
        self.elastic_j += o.elastic_j;
        self.damping_j += o.damping_j;
        self.friction_j += o.friction_j;
        self.external_j += o.external_j;
        self.kinematic_j += o.kinematic_j;
        self.max_overlap = self.max_overlap.max(o.max_overlap);
        self.touching_pairs += o.touching_pairs;
        self.moved2_m2 = self.moved2_m2.max(o.moved2_m2);
        self.kinetic_j += o.kinetic_j;
        self.rotational_j += o.rotational_j;
        self.potential_j += o.potential_j;
    }
}

/// What the pass reads and does not change.
pub struct ForceInputs<'a> {
    /// Radii, m.
    pub radius_m: &'a [f64],
    /// Prescribed-motion flags.
    pub kinematic: &'a [bool],
    /// Clump of each sphere ([`FREE`] for a free sphere).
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

/// One block of the partition.
#[derive(Debug, Clone)]
struct Block {
    spheres: Range<usize>,
    /// One past the largest second sphere of the block's pairs (at least `spheres.end`).
    reach_end: usize,
    /// Spheres from `spheres.start` up to this one may get spills from earlier blocks: they
    /// are finished after the spills are added.
    deferred_end: usize,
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
    /// Chunks whose contacts a thief computed, so far.
    pub stolen_chunks: u64,
    /// Let every thread first steal from another block, then walk its own (for the tests:
    /// stealing must not change a bit).
    pub steal_first: bool,
}

/// The spheres' positions and velocities during the pass, shared by the blocks' threads.
///
/// Safety argument: a sphere's motion is written only when it is finished, once, by the thread
/// walking its block; before that every pair touching it has been computed by that walk,
/// except pairs from earlier blocks — and a sphere reachable from an earlier block is deferred,
/// finished only after all walks are done (by one thread per piece, which then touches only
/// that piece's spheres). A walk never reads an earlier block's spheres but through such pairs,
/// and no pair reads a sphere after it is finished. A thief computing a chunk's contacts reads
/// only the spheres of that chunk and those its pairs reach — none finished: the owner has not
/// reached the chunk (it waits for the thief there), and the spheres reached are later in the
/// block or deferred. So no motion is written while
/// another thread may read it, and no `&` or `&mut` to the arrays is used while the pass runs.
#[derive(Clone, Copy)]
struct SharedMotion {
    x: *mut Vec3,
    v: *mut Vec3,
    w: *mut Vec3,
    len: usize,
}

// SAFETY: see the type's safety argument; the pointers come from `&mut` slices held for the
// whole pass.
unsafe impl Send for SharedMotion {}
// SAFETY: as above.
unsafe impl Sync for SharedMotion {}

impl SharedMotion {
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
            self.find_chunks(state.pairs, state.history, n);
            self.chunks_for = Some((state.rebuilds, n));
        }
        self.cut(n, blocks);
        assert_eq!(state.position_m.len(), n);
        assert_eq!(state.velocity_m_s.len(), n);
        assert_eq!(state.angular_velocity_rad_s.len(), n);
        let motion = SharedMotion {
            x: state.position_m.as_mut_ptr(),
            v: state.velocity_m_s.as_mut_ptr(),
            w: state.angular_velocity_rad_s.as_mut_ptr(),
            len: n,
        };
        let fresh = state.fresh;
        let mut loads = SphereLoads {
            force: state.force,
            torque: state.torque,
            wall_history: state.wall_history,
            wall_touching: state.wall_touching,
            stride: state.wall_stride,
        };
        let chunks = self.chunk_reach.len();
        if self.stolen.len() < chunks {
            self.stolen.resize_with(chunks, Default::default);
        }
        // Per block: what its owner alone changes, and what the owner and thieves share (the
        // claims on its chunks; each chunk's pair histories and touching flags, taken by
        // whoever claims the chunk).
        let mut owners = Vec::with_capacity(self.blocks.len());
        let mut shared = Vec::with_capacity(self.blocks.len());
        {
            let mut rest = loads.reborrow();
            let (mut h_rest, mut k_rest) = (state.history, state.touching);
            let mut c_rest = &mut self.chunk_touching[..];
            for (b, spill) in self.blocks.iter().zip(self.spill.iter_mut()) {
                let (block_loads, r) = rest.split_at(b.spheres.len());
                let chunk_range = b.spheres.start / CHUNK..b.spheres.end.div_ceil(CHUNK);
                let (c, cr) = c_rest.split_at_mut(chunk_range.len());
                (rest, c_rest) = (r, cr);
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
                    loads: block_loads,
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
                    stolen: &self.stolen[chunk_range],
                });
            }
        }
        // The walks: each thread takes the next block not taken yet, then steals chunks from
        // the blocks still being walked.
        let next_block = AtomicUsize::new(0);
        let stolen = AtomicUsize::new(0);
        let results: Vec<Mutex<PassSums>> = shared.iter().map(|_| Default::default()).collect();
        let steal_first = self.steal_first;
        let walks = |member: usize| {
            let steal = |from: usize| {
                let got = shared[from].steal(input, motion, fresh);
                stolen.fetch_add(got, Ordering::Relaxed);
            };
            if steal_first && shared.len() > 1 {
                steal((member + 1) % shared.len());
            }
            loop {
                let k = next_block.fetch_add(1, Ordering::Relaxed);
                let Some(owner) = owners.get(k) else { break };
                let owner = owner.lock().expect("block owner").take();
                let owner = owner.expect("each block walked once");
                *results[k].lock().expect("block sums") =
                    owner.walk(&shared[k], input, motion, fresh);
            }
            for from in 0..shared.len() {
                steal(from);
            }
        };
        if shared.len() > 1 {
            team.run(walks);
        } else {
            walks(0);
        }
        self.stolen_chunks += stolen.into_inner() as u64;
        let sums: Vec<PassSums> = results
            .into_iter()
            .map(|m| m.into_inner().expect("block sums"))
            .collect();
        drop(shared);
        // Each block's deferred spheres: the spills into them added in block order, then
        // finished — one job per block, whichever thread is free taking it.
        // (In pieces of a chunk: the deferred spheres are independent of each other.)
        let mut deferred = Vec::new();
        {
            let mut rest = loads.reborrow();
            for (k, b) in self.blocks.iter().enumerate() {
                let (mut block_loads, r) = rest.split_at(b.spheres.len());
                rest = r;
                let mut start = b.spheres.start;
                while start < b.deferred_end {
                    let end = (start + CHUNK).min(b.deferred_end);
                    let (piece, r) = block_loads.split_at(end - start);
                    block_loads = r;
                    deferred.push((k, start..end, piece));
                    start = end;
                }
            }
        }
        let (blocks, spills) = (&self.blocks, &self.spill);
        let late = team.run_queue(deferred, |(k, spheres, mut piece_loads)| {
            let mut sums = PassSums::default();
            for i in spheres.clone() {
                let one = piece_loads.sphere(i - spheres.start);
                for (a, spill) in blocks[..k].iter().zip(spills) {
                    if let Some([f, t]) = i.checked_sub(a.spheres.end).and_then(|o| spill.get(o))
                        && (*f != [0.0; 3] || *t != [0.0; 3])
                    {
                        add_to(one.force, *f);
                        add_to(one.torque, *t);
                    }
                }
                // SAFETY: the walks are done; sphere i is this piece's, done by this thread only.
                unsafe { finish(input, motion, i, one, &mut sums) };
            }
            sums
        });
        let mut total = PassSums::default();
        for s in sums.iter().chain(&late) {
            total.add(s);
        }
        total
    }

    /// The chunks' pair ranges and reaches for the pair list `pairs` over `n` spheres; their
    /// touching pairs too if the spheres changed (else those of the last step are kept: the
    /// same chunks).
    fn find_chunks(&mut self, pairs: &[(u32, u32)], history: &[TangentialHistory], n: usize) {
        let chunks = n.div_ceil(CHUNK);
        let recount = self.chunks_for.is_none_or(|(_, m)| m != n);
        self.chunk_pairs.clear();
        self.chunk_reach.clear();
        if recount {
            self.chunk_touching.clear();
            self.chunk_touching.resize(chunks, 0);
        }
        let mut p = 0;
        for c in 0..chunks {
            let end = ((c + 1) * CHUNK).min(n);
            self.chunk_pairs.push(p);
            let mut reach = end;
            while p < pairs.len() && (pairs[p].0 as usize) < end {
                reach = reach.max(pairs[p].1 as usize + 1);
                if recount && history[p] != TangentialHistory::default() {
                    self.chunk_touching[c] += 1;
                }
                p += 1;
            }
            self.chunk_reach.push(reach);
        }
        self.chunk_pairs.push(p);
    }

    /// Cuts the `n` spheres into `threads` blocks of whole chunks of about equal work, each
    /// chunk's counted from its spheres ([`SPHERE_COST`]), its candidate pairs ([`PAIR_COST`])
    /// and those that touched in the last step ([`TOUCH_COST`] more): a settling pile has its
    /// contacts at the bottom, its free flight on top, and moves the work between them as it
    /// settles — so the blocks are cut anew each step, from what the last step counted.
    fn cut(&mut self, n: usize, threads: usize) {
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
/// chunk, the deferred spheres finished a chunk's worth at a time.
const CHUNK: usize = 256;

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

/// The loads and wall histories of a range of spheres (all, or one block's).
struct SphereLoads<'a> {
    force: &'a mut [Vec3],
    torque: &'a mut [Vec3],
    wall_history: &'a mut [TangentialHistory],
    wall_touching: &'a mut [u32],
    stride: usize,
}

/// One sphere's share of [`SphereLoads`].
struct OneSphereLoads<'a> {
    force: &'a mut Vec3,
    torque: &'a mut Vec3,
    wall_history: &'a mut [TangentialHistory],
    wall_touching: &'a mut u32,
}

impl<'a> SphereLoads<'a> {
    /// The same spheres, borrowed for a shorter time.
    fn reborrow(&mut self) -> SphereLoads<'_> {
        SphereLoads {
            force: self.force,
            torque: self.torque,
            wall_history: self.wall_history,
            wall_touching: self.wall_touching,
            stride: self.stride,
        }
    }

    /// The first `n` spheres and the rest.
    fn split_at(self, n: usize) -> (SphereLoads<'a>, SphereLoads<'a>) {
        let (f, fr) = self.force.split_at_mut(n);
        let (t, tr) = self.torque.split_at_mut(n);
        let (h, hr) = self.wall_history.split_at_mut(n * self.stride);
        let (b, br) = self.wall_touching.split_at_mut(n);
        let stride = self.stride;
        (
            SphereLoads {
                force: f,
                torque: t,
                wall_history: h,
                wall_touching: b,
                stride,
            },
            SphereLoads {
                force: fr,
                torque: tr,
                wall_history: hr,
                wall_touching: br,
                stride,
            },
        )
    }

    /// Sphere `k` of the range.
    #[inline]
    fn sphere(&mut self, k: usize) -> OneSphereLoads<'_> {
        OneSphereLoads {
            force: &mut self.force[k],
            torque: &mut self.torque[k],
            wall_history: &mut self.wall_history[k * self.stride..(k + 1) * self.stride],
            wall_touching: &mut self.wall_touching[k],
        }
    }
}

/// What the owner of a block alone changes in its walk.
struct BlockOwner<'a> {
    loads: SphereLoads<'a>,
    spill: &'a mut Vec<[Vec3; 2]>,
    /// The touching pairs per chunk of the block (counted here for the next step's cut).
    chunk_touching: &'a mut [u32],
}

/// The pair histories and touching flags of one chunk's pairs.
type ChunkPairs<'a> = (&'a mut [TangentialHistory], &'a mut [bool]);

/// What the owner of a block and the thieves share.
struct BlockShared<'a> {
    block: &'a Block,
    /// The block's first chunk (global index).
    first_chunk: usize,
    /// Where each chunk's pairs start (global).
    chunk_pairs: &'a [usize],
    /// All the pairs.
    pairs: &'a [(u32, u32)],
    /// Who computes each chunk's contacts.
    claims: ChunkClaims,
    /// Per chunk of the block, its pairs' histories and touching flags, taken by whoever
    /// claims the chunk.
    histories: Vec<Mutex<Option<ChunkPairs<'a>>>>,
    /// Per chunk of the block, the contacts of the touching pairs a thief computed, with
    /// their places in the chunk.
    stolen: &'a [Mutex<Vec<(u32, PairContact)>>],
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
    fn steal(&self, input: &ForceInputs, motion: SharedMotion, fresh: bool) -> usize {
        let mut got = 0;
        while let Some(c) = self.claims.thief_claims() {
            let (_, pairs) = self.chunk(c);
            let (history, touching) = self.take_pairs(c);
            let mut out = self.stolen[c].lock().expect("stolen contacts");
            out.clear();
            for (k, &(i, j)) in self.pairs[pairs].iter().enumerate() {
                let was = touching[k] || fresh;
                // SAFETY: the owner has not reached this chunk (it waits for it to be done),
                // so i and j (j > i, in a later chunk or deferred) are not finished yet.
                let c = unsafe {
                    pair_contact(input, motion, &mut history[k], was, i as usize, j as usize)
                };
                touching[k] = c.is_some();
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
}

impl BlockOwner<'_> {
    /// Walks the block: for each chunk in order its pairs' contacts — computed here, or by a
    /// thief when it has the chunk — added onto both spheres in pair order, and each sphere
    /// finished once its loads are complete (unless deferred).
    fn walk(
        mut self,
        shared: &BlockShared,
        input: &ForceInputs,
        motion: SharedMotion,
        fresh: bool,
    ) -> PassSums {
        let mut sums = PassSums::default();
        for c in 0..shared.histories.len() {
            let (spheres, pairs) = shared.chunk(c);
            let pairs_here = &shared.pairs[pairs];
            self.chunk_touching[c] = if shared.claims.owner_claims(c) {
                let (history, touching) = shared.take_pairs(c);
                self.walk_chunk(
                    shared.block,
                    spheres,
                    pairs_here,
                    input,
                    motion,
                    &mut sums,
                    |k, i, j| {
                        let was = touching[k] || fresh;
                        // SAFETY: i and j are not finished yet (i is finished after its pairs, j > i
                        // later or deferred), so no thread writes them now.
                        let c = unsafe { pair_contact(input, motion, &mut history[k], was, i, j) };
                        touching[k] = c.is_some();
                        c
                    },
                )
            } else {
                shared.claims.wait_done(c);
                let stolen = shared.stolen[c].lock().expect("stolen contacts");
                let mut next = stolen.iter().peekable();
                self.walk_chunk(
                    shared.block,
                    spheres,
                    pairs_here,
                    input,
                    motion,
                    &mut sums,
                    |k, _, _| next.next_if(|(at, _)| *at as usize == k).map(|(_, c)| *c),
                )
            };
        }
        sums
    }

    /// The walk over one chunk's `spheres` and their `pairs`, the contact of pair k (i, j)
    /// given by `contact(k, i, j)`. Returns the chunk's touching pairs.
    #[allow(clippy::too_many_arguments)]
    #[inline]
    fn walk_chunk(
        &mut self,
        block: &Block,
        spheres: Range<usize>,
        pairs: &[(u32, u32)],
        input: &ForceInputs,
        motion: SharedMotion,
        sums: &mut PassSums,
        mut contact: impl FnMut(usize, usize, usize) -> Option<PairContact>,
    ) -> u32 {
        let (first, end) = (block.spheres.start, block.spheres.end);
        let mut touching = 0;
        let mut p = 0;
        for i in spheres {
            while p < pairs.len() && pairs[p].0 as usize == i {
                let j = pairs[p].1 as usize;
                let c = contact(p, i, j);
                p += 1;
                let Some(c) = c else { continue };
                let force_j = [-c.force_i[0], -c.force_i[1], -c.force_i[2]];
                let loads = &mut self.loads;
                if j < end {
                    add_to(&mut loads.force[j - first], force_j);
                    add_to(&mut loads.torque[j - first], c.torque_j);
                } else {
                    let s = &mut self.spill[j - end];
                    add_to(&mut s[0], force_j);
                    add_to(&mut s[1], c.torque_j);
                }
                add_to(&mut loads.force[i - first], c.force_i);
                add_to(&mut loads.torque[i - first], c.torque_i);
                let step = &mut sums.step;
                step.elastic_j += c.elastic_j;
                step.damping_j += c.damping_j;
                step.friction_j += c.friction_j;
                step.max_overlap = step.max_overlap.max(c.overlap_ratio);
                step.touching_pairs += 1;
                touching += 1;
            }
            if i >= block.deferred_end {
                // SAFETY: i is in this block and not deferred: no other walk reads it.
                unsafe { finish(input, motion, i, self.loads.sphere(i - first), sums) };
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
unsafe fn finish(
    input: &ForceInputs,
    motion: SharedMotion,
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

/// What one sphere–sphere contact contributes in a step.
#[derive(Debug, Clone, Copy)]
struct PairContact {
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
    motion: SharedMotion,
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
