//! Who computes the pair contacts of each chunk of a block in the force pass: the block's
//! owner, walking its chunks from the front, or a thief — a thread done with its own block —
//! taking them from the back.
//!
//! The owner claims its chunks one by one in order; a thief claims the last chunk not yet
//! claimed, computes its contacts into a buffer and marks it done; the owner, reaching a chunk a
//! thief has, waits until it is done and sums the thief's contacts in its own order. The two
//! meet once: every chunk before the meeting point is the owner's, every one after it a
//! thief's. So whoever computes a contact, the same sums come out (see [`crate::force_pass`]).
//!
//! A stolen chunk's spheres are then finished by whoever is free: the owner, having summed the
//! thief's contacts, publishes the chunk ([`ChunkClaims::publish`]) and goes on to the next;
//! the owner or any thread done with its own work takes it ([`ChunkClaims::finish_claim`]).
//! (The owner finishes the spheres of its own chunks as it walks them.)

use std::sync::atomic::{AtomicU8, AtomicUsize, Ordering};

use crate::team::Backoff;

/// Spins of a wait for another thread before it starts yielding.
const SPINS: u32 = 1 << 12;

/// Where a chunk stands, kept as one atomic byte per chunk. The only moves are Free → Owner
/// (the owner's walk) or Free → Stolen → Done → Ready → Taken (a thief's, then the finishing).
#[repr(u8)]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Claim {
    /// Not claimed yet.
    Free = 0,
    /// The owner walks it.
    Owner = 1,
    /// A thief is computing its contacts.
    Stolen = 2,
    /// A thief has computed its contacts.
    Done = 3,
    /// The owner has summed a thief's contacts: the chunk's spheres may be finished.
    Ready = 4,
    /// A thread is finishing (or has finished) a stolen chunk's spheres.
    Taken = 5,
}

impl Claim {
    /// The state a byte holds (only [`Claim`]s are ever stored).
    fn from_byte(b: u8) -> Claim {
        match b {
            0 => Claim::Free,
            1 => Claim::Owner,
            2 => Claim::Stolen,
            3 => Claim::Done,
            4 => Claim::Ready,
            5 => Claim::Taken,
            _ => unreachable!("chunk claim byte {b}"),
        }
    }
}

/// One chunk's claim: a [`Claim`] in an atomic byte.
#[derive(Debug)]
struct ClaimCell(AtomicU8);

impl ClaimCell {
    fn load(&self, order: Ordering) -> Claim {
        Claim::from_byte(self.0.load(order))
    }

    fn store(&self, claim: Claim, order: Ordering) {
        self.0.store(claim as u8, order);
    }

    /// Moves `from` → `to`; false (and nothing changed) if it is not `from`.
    fn moves(&self, from: Claim, to: Claim, success: Ordering, failure: Ordering) -> bool {
        self.0
            .compare_exchange(from as u8, to as u8, success, failure)
            .is_ok()
    }
}

/// The claims on the chunks of one block.
#[derive(Debug, Default)]
pub struct ChunkClaims {
    state: Vec<ClaimCell>,
    /// Chunks a thief has not tried yet: it tries `back − 1` next.
    back: AtomicUsize,
}

impl ChunkClaims {
    /// Claims on `chunks` chunks, none claimed.
    pub fn new(chunks: usize) -> ChunkClaims {
        ChunkClaims {
            state: (0..chunks)
                .map(|_| ClaimCell(AtomicU8::new(Claim::Free as u8)))
                .collect(),
            back: AtomicUsize::new(chunks),
        }
    }

    /// The owner claims chunk `c` (the chunks in order): true if it is its to walk, false if
    /// a thief has it (then every later chunk is a thief's too: wait with
    /// [`ChunkClaims::wait_done`]).
    #[inline]
    pub fn owner_claims(&self, c: usize) -> bool {
        self.state[c].moves(
            Claim::Free,
            Claim::Owner,
            Ordering::Acquire,
            Ordering::Acquire,
        )
    }

    /// A thief claims the last chunk not claimed yet; `None` once the owner has reached it
    /// (nothing is left to steal).
    #[inline]
    pub fn thief_claims(&self) -> Option<usize> {
        // (Decremented only while positive, so it never wraps.)
        let c = self
            .back
            .fetch_update(Ordering::AcqRel, Ordering::Acquire, |b| b.checked_sub(1))
            .ok()?
            - 1;
        self.state[c]
            .moves(
                Claim::Free,
                Claim::Stolen,
                Ordering::Acquire,
                Ordering::Acquire,
            )
            .then_some(c)
    }

    /// The thief is done with chunk `c`: its buffer is complete.
    #[inline]
    pub fn thief_done(&self, c: usize) {
        self.state[c].store(Claim::Done, Ordering::Release);
    }

    /// Waits until the thief that has chunk `c` is done with it.
    pub fn wait_done(&self, c: usize) {
        let mut wait = Backoff::new(SPINS);
        while self.state[c].load(Ordering::Acquire) != Claim::Done {
            wait.snooze();
        }
    }
}

impl ChunkClaims {
    /// The owner has summed the contacts of stolen chunk `c` (after [`ChunkClaims::wait_done`]):
    /// its spheres' loads are complete, and it does not touch them again.
    #[inline]
    pub fn publish(&self, c: usize) {
        debug_assert_eq!(self.state[c].load(Ordering::Relaxed), Claim::Done);
        self.state[c].store(Claim::Ready, Ordering::Release);
    }

    /// Claims the finishing of chunk `c` once nothing is left to steal from the block: true if
    /// it is the caller's to finish — a stolen chunk, waited for until the owner publishes it;
    /// false for a chunk the owner walks itself, another thread finishes, or no thief has
    /// claimed yet. (A thief takes a chunk's place first and claims it after, so a chunk can
    /// still be stolen after a caller that found nothing left to steal has passed it: only
    /// the owner's call, once its walk has passed every chunk, is sure to see every stolen
    /// chunk — the force pass relies on that one.)
    pub fn finish_claim(&self, c: usize) -> bool {
        let mut wait = Backoff::new(SPINS);
        loop {
            match self.state[c].load(Ordering::Acquire) {
                Claim::Ready => {
                    if self.state[c].moves(
                        Claim::Ready,
                        Claim::Taken,
                        Ordering::AcqRel,
                        Ordering::Acquire,
                    ) {
                        return true;
                    }
                }
                Claim::Stolen | Claim::Done => wait.snooze(),
                Claim::Free | Claim::Owner | Claim::Taken => return false,
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::Arc;

    #[test]
    fn owner_and_thieves_share_the_chunks_once_the_owner_in_front_and_finish_the_stolen_once() {
        // (A few rounds under Miri, which checks each for undefined behaviour, not timing.)
        for _ in 0..if cfg!(miri) { 3 } else { 200 } {
            let chunks = 64;
            let claims = Arc::new(ChunkClaims::new(chunks));
            let thieves: Vec<_> = (0..2)
                .map(|_| {
                    let claims = Arc::clone(&claims);
                    std::thread::spawn(move || {
                        let mut got = Vec::new();
                        while let Some(c) = claims.thief_claims() {
                            got.push(c);
                            claims.thief_done(c);
                        }
                        let finished: Vec<usize> =
                            (0..chunks).filter(|&c| claims.finish_claim(c)).collect();
                        (got, finished)
                    })
                })
                .collect();
            let mut owner = Vec::new();
            let mut waited = Vec::new();
            for c in 0..chunks {
                if claims.owner_claims(c) {
                    owner.push(c);
                } else {
                    claims.wait_done(c);
                    waited.push(c);
                    claims.publish(c);
                }
            }
            let mut finished: Vec<usize> =
                (0..chunks).filter(|&c| claims.finish_claim(c)).collect();
            let mut stolen = Vec::new();
            for t in thieves {
                let (got, fin) = t.join().unwrap();
                stolen.extend(got);
                finished.extend(fin);
            }
            stolen.sort_unstable();
            finished.sort_unstable();
            // The owner's chunks come first, the thieves' after, each chunk once; each stolen
            // chunk is finished once, by the owner or a thief.
            assert_eq!(stolen, waited);
            assert_eq!(finished, waited);
            assert!(owner.iter().all(|&o| waited.iter().all(|&w| o < w)));
            assert_eq!(owner.len() + waited.len(), chunks);
        }
    }
}
