//! Who computes the pair contacts of each chunk of a block in the force pass: the block's
//! owner, walking its chunks from the front, or a thief — a thread done with its own block —
//! taking them from the back.
//!
//! The owner claims its chunks one by one in order; a thief claims the last chunk not yet
//! claimed, computes its contacts into a buffer and marks it done; the owner, reaching a chunk a
//! thief has, waits until it is done and sums the thief's contacts in its own order. The two
//! meet once: every chunk before the meeting point is the owner's, every one after it a
//! thief's. So whoever computes a contact, the same sums come out (see [`crate::force_pass`]).

use std::sync::atomic::{AtomicU8, AtomicUsize, Ordering};

/// Not claimed yet.
const FREE: u8 = 0;
/// The owner walks it.
const OWNER: u8 = 1;
/// A thief is computing its contacts.
const STOLEN: u8 = 2;
/// A thief has computed its contacts.
const DONE: u8 = 3;

/// The claims on the chunks of one block.
#[derive(Debug, Default)]
pub struct ChunkClaims {
    state: Vec<AtomicU8>,
    /// Chunks a thief has not tried yet: it tries `back − 1` next.
    back: AtomicUsize,
}

impl ChunkClaims {
    /// Claims on `chunks` chunks, none claimed.
    pub fn new(chunks: usize) -> ChunkClaims {
        ChunkClaims {
            state: (0..chunks).map(|_| AtomicU8::new(FREE)).collect(),
            back: AtomicUsize::new(chunks),
        }
    }

    /// The owner claims chunk `c` (the chunks in order): true if it is its to walk, false if
    /// a thief has it (then every later chunk is a thief's too: wait with
    /// [`ChunkClaims::wait_done`]).
    #[inline]
    pub fn owner_claims(&self, c: usize) -> bool {
        self.state[c]
            .compare_exchange(FREE, OWNER, Ordering::Acquire, Ordering::Acquire)
            .is_ok()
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
            .compare_exchange(FREE, STOLEN, Ordering::Acquire, Ordering::Acquire)
            .is_ok()
            .then_some(c)
    }

    /// The thief is done with chunk `c`: its buffer is complete.
    #[inline]
    pub fn thief_done(&self, c: usize) {
        self.state[c].store(DONE, Ordering::Release);
    }

    /// Waits until the thief that has chunk `c` is done with it.
    pub fn wait_done(&self, c: usize) {
        let mut spins = 0u32;
        while self.state[c].load(Ordering::Acquire) != DONE {
            spins += 1;
            if spins < 1 << 12 {
                std::hint::spin_loop();
            } else {
                std::thread::yield_now();
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::Arc;

    #[test]
    fn owner_and_thieves_share_the_chunks_once_the_owner_in_front() {
        for _ in 0..200 {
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
                        got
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
                }
            }
            let mut stolen: Vec<usize> = thieves
                .into_iter()
                .flat_map(|t| t.join().unwrap())
                .collect();
            stolen.sort_unstable();
            // The owner's chunks come first, the thieves' after, each chunk once.
            assert_eq!(stolen, waited);
            assert!(owner.iter().all(|&o| waited.iter().all(|&w| o < w)));
            assert_eq!(owner.len() + waited.len(), chunks);
        }
    }
}
