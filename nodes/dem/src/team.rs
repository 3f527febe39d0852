//! A small team of threads for the stepper's two per-step passes, kept spinning between them.
//!
//! A rayon fork-join wakes a parked worker through the kernel: on the 2-core test machine (a
//! virtual machine) that costs 50–190 µs per join, a tenth of a 50 000-sphere step on two
//! threads. The team's helpers instead spin on an epoch counter for a while after each job
//! ([`SPIN`]) and park only when no job came: a job handed over mid-run starts within a
//! microsecond. Work is cut into fixed pieces, each run once, by its member ([`Team::run_each`])
//! or by whichever member is free ([`Team::run_queue`]), its result kept in its place: the
//! results do not depend on which thread was quicker.

use std::panic::{AssertUnwindSafe, catch_unwind};
use std::sync::atomic::{AtomicBool, AtomicU64, AtomicUsize, Ordering};
use std::sync::{Arc, Condvar, Mutex};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

/// A wait for another thread of the team: spin, then — if it lasts — give the core away at
/// each check (on a machine with fewer cores than threads the awaited one may need it).
pub(crate) struct Backoff {
    spins: u32,
    spin_limit: u32,
}

impl Backoff {
    /// A wait that spins `spin_limit` times before it starts yielding. (Under Miri it yields
    /// at once: the interpreter runs one thread at a time, so a spin only delays the others.)
    pub(crate) fn new(spin_limit: u32) -> Backoff {
        Backoff {
            spins: 0,
            spin_limit: if cfg!(miri) { 0 } else { spin_limit },
        }
    }

    /// Waits a moment before the next check.
    #[inline]
    pub(crate) fn snooze(&mut self) {
        if self.spins < self.spin_limit {
            self.spins += 1;
            std::hint::spin_loop();
        } else {
            std::thread::yield_now();
        }
    }
}

/// How long a helper spins for the next job before it parks.
pub const SPIN: Duration = Duration::from_micros(500);

/// A job as the helpers see it: a type-erased `&(dyn Fn(usize) + Sync)` valid while the epoch
/// it was published under is current and [`Team::run`] waits for the helpers.
type JobRef = *const (dyn Fn(usize) + Sync + 'static);

struct Shared {
    /// Incremented once per job.
    epoch: AtomicU64,
    /// The current job (set before the epoch is bumped).
    job: Mutex<Option<SendJob>>,
    /// Helpers done with the current job.
    done: AtomicUsize,
    /// A helper's job panicked.
    panicked: AtomicBool,
    /// Set when the team is dropped.
    stop: AtomicBool,
    /// Parked helpers wait here.
    parked: Mutex<usize>,
    wake: Condvar,
}

#[derive(Clone, Copy)]
struct SendJob(JobRef);
// SAFETY: the job is `Sync` and outlives its use (see `Team::run`).
unsafe impl Send for SendJob {}

/// A team of `size` members: the calling thread and `size − 1` helpers.
pub struct Team {
    shared: Arc<Shared>,
    helpers: Vec<JoinHandle<()>>,
}

impl std::fmt::Debug for Team {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "Team({})", self.size())
    }
}

impl Team {
    /// A team of `size` (at least 1) members.
    pub fn new(size: usize) -> Team {
        let shared = Arc::new(Shared {
            epoch: AtomicU64::new(0),
            job: Mutex::new(None),
            done: AtomicUsize::new(0),
            panicked: AtomicBool::new(false),
            stop: AtomicBool::new(false),
            parked: Mutex::new(0),
            wake: Condvar::new(),
        });
        let helpers = (1..size.max(1))
            .map(|index| {
                let shared = Arc::clone(&shared);
                std::thread::Builder::new()
                    .name(format!("brash-dem-team-{index}"))
                    .spawn(move || helper(&shared, index))
                    .expect("a DEM team thread could not be started")
            })
            .collect();
        Team { shared, helpers }
    }

    /// Members, the caller included.
    pub fn size(&self) -> usize {
        self.helpers.len() + 1
    }

    /// Runs `job(index)` once on every member (index 0 on the calling thread) and returns when
    /// all are done. A panic in any member is raised here.
    pub fn run<F: Fn(usize) + Sync>(&self, job: F) {
        if self.helpers.is_empty() {
            job(0);
            return;
        }
        let s = &*self.shared;
        let erased: &(dyn Fn(usize) + Sync) = &job;
        // SAFETY: the lifetime is erased only while this call runs: the helpers use the
        // pointer for the epoch published below, and this function does not return (not even
        // by unwinding: see `WaitForHelpers`) before every helper has reported done.
        let erased: JobRef = unsafe { std::mem::transmute(erased) };
        *s.job.lock().expect("team job lock") = Some(SendJob(erased));
        s.done.store(0, Ordering::Relaxed);
        s.epoch.fetch_add(1, Ordering::Release);
        if *s.parked.lock().expect("team park lock") > 0 {
            s.wake.notify_all();
        }
        let _wait = WaitForHelpers {
            shared: s,
            helpers: self.helpers.len(),
        };
        job(0);
        drop(_wait);
        if s.panicked.swap(false, Ordering::Relaxed) {
            panic!("a DEM team thread panicked (its message is above)");
        }
    }
}

impl Team {
    /// Runs `f` on each of `work` (at most [`Team::size`] items: item k on member k) and
    /// returns the results in the order of `work`.
    pub fn run_each<W: Send, R: Send>(&self, work: Vec<W>, f: impl Fn(W) -> R + Sync) -> Vec<R> {
        assert!(
            work.len() <= self.size(),
            "{} work items for a team of {}",
            work.len(),
            self.size()
        );
        if work.len() <= 1 {
            return work.into_iter().map(f).collect();
        }
        let slots: Vec<Mutex<Option<W>>> = work.into_iter().map(|w| Mutex::new(Some(w))).collect();
        let results: Vec<Mutex<Option<R>>> = slots.iter().map(|_| Mutex::new(None)).collect();
        self.run(|k| {
            run_item(&slots, &results, k, &f);
        });
        every_result(results)
    }
}

impl Team {
    /// Runs `f` on each of `work` (any number of items), each member taking the next item not
    /// yet taken until none is left, and returns the results in the order of `work`. Which
    /// member runs an item depends on timing; so nothing an item computes may depend on it.
    pub fn run_queue<W: Send, R: Send>(&self, work: Vec<W>, f: impl Fn(W) -> R + Sync) -> Vec<R> {
        if self.helpers.is_empty() || work.len() <= 1 {
            return work.into_iter().map(f).collect();
        }
        let slots: Vec<Mutex<Option<W>>> = work.into_iter().map(|w| Mutex::new(Some(w))).collect();
        let results: Vec<Mutex<Option<R>>> = slots.iter().map(|_| Mutex::new(None)).collect();
        let next = AtomicUsize::new(0);
        self.run(|_| while run_item(&slots, &results, next.fetch_add(1, Ordering::Relaxed), &f) {});
        every_result(results)
    }
}

impl Team {
    /// `parts` one after the other into `out` (resized to their total), copied in parallel.
    pub fn concat<T: Copy + Default + Send + Sync>(&self, parts: &[Vec<T>], out: &mut Vec<T>) {
        out.clear();
        out.resize(parts.iter().map(Vec::len).sum(), T::default());
        let mut rest = &mut out[..];
        let mut pieces = Vec::with_capacity(parts.len());
        for part in parts {
            let (to, r) = rest.split_at_mut(part.len());
            rest = r;
            pieces.push((to, part));
        }
        self.run_queue(pieces, |(to, from)| to.copy_from_slice(from));
    }
}

/// Runs work item `k` (if it is one and not taken yet) into its result slot; false past the
/// last item.
fn run_item<W, R>(
    slots: &[Mutex<Option<W>>],
    results: &[Mutex<Option<R>>],
    k: usize,
    f: &impl Fn(W) -> R,
) -> bool {
    let Some(slot) = slots.get(k) else {
        return false;
    };
    let w = slot.lock().expect("team work slot").take();
    if let Some(w) = w {
        let r = f(w);
        *results[k].lock().expect("team result slot") = Some(r);
    }
    true
}

/// The results of a run, in work order (every item ran: a panic would have been raised).
fn every_result<R>(results: Vec<Mutex<Option<R>>>) -> Vec<R> {
    results
        .into_iter()
        .map(|r| {
            r.into_inner()
                .expect("team result slot")
                .expect("every work item ran")
        })
        .collect()
}

/// Waits, also while unwinding, until every helper is done with the current job.
struct WaitForHelpers<'a> {
    shared: &'a Shared,
    helpers: usize,
}

impl Drop for WaitForHelpers<'_> {
    fn drop(&mut self) {
        let mut wait = Backoff::new(1 << 16);
        while self.shared.done.load(Ordering::Acquire) < self.helpers {
            wait.snooze();
        }
        *self.shared.job.lock().expect("team job lock") = None;
    }
}

fn helper(s: &Shared, index: usize) {
    let mut seen = 0u64;
    loop {
        // Spin for the next job, then park.
        let since = Instant::now();
        let mut spins = 0u32;
        let epoch = loop {
            let e = s.epoch.load(Ordering::Acquire);
            if e != seen || s.stop.load(Ordering::Relaxed) {
                break e;
            }
            spins += 1;
            // (Under Miri park at once: see `Backoff::new`.)
            if cfg!(miri) || (spins.is_multiple_of(64) && since.elapsed() > SPIN) {
                let mut parked = s.parked.lock().expect("team park lock");
                *parked += 1;
                while s.epoch.load(Ordering::Acquire) == seen && !s.stop.load(Ordering::Relaxed) {
                    parked = s.wake.wait(parked).expect("team park lock");
                }
                *parked -= 1;
            } else {
                std::hint::spin_loop();
            }
        };
        if s.stop.load(Ordering::Relaxed) {
            return;
        }
        seen = epoch;
        let job = s
            .job
            .lock()
            .expect("team job lock")
            .expect("a job is published with its epoch");
        // SAFETY: `Team::run` keeps the job alive until this helper reports done below.
        let f = unsafe { &*job.0 };
        if catch_unwind(AssertUnwindSafe(|| f(index))).is_err() {
            s.panicked.store(true, Ordering::Relaxed);
        }
        s.done.fetch_add(1, Ordering::Release);
    }
}

impl Drop for Team {
    fn drop(&mut self) {
        self.shared.stop.store(true, Ordering::Relaxed);
        {
            let _parked = self.shared.parked.lock().expect("team park lock");
            self.shared.wake.notify_all();
        }
        for h in self.helpers.drain(..) {
            let _ = h.join();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_member_runs_each_job_once() {
        let team = Team::new(3);
        for round in 0..if cfg!(miri) { 5 } else { 1000usize } {
            let hits: Vec<AtomicUsize> = (0..3).map(|_| AtomicUsize::new(0)).collect();
            team.run(|i| {
                hits[i].fetch_add(round + 1, Ordering::Relaxed);
            });
            for h in &hits {
                assert_eq!(h.load(Ordering::Relaxed), round + 1);
            }
        }
    }

    #[test]
    fn run_each_gives_the_results_in_work_order() {
        let team = Team::new(4);
        let out = team.run_each(vec![1, 2, 3], |w| w * 10);
        assert_eq!(out, vec![10, 20, 30]);
    }

    #[test]
    fn run_queue_runs_every_item_once_and_gives_the_results_in_work_order() {
        let team = Team::new(2);
        let ran = AtomicUsize::new(0);
        let out = team.run_queue((0..37u64).collect(), |k| {
            ran.fetch_add(1, Ordering::Relaxed);
            // Uneven items, so that the members take different numbers of them.
            std::thread::sleep(Duration::from_micros(if k % 5 == 0 { 300 } else { 20 }));
            k * k
        });
        assert_eq!(ran.load(Ordering::Relaxed), 37);
        assert_eq!(out, (0..37u64).map(|k| k * k).collect::<Vec<_>>());
    }

    #[test]
    fn concat_puts_the_parts_one_after_the_other() {
        let team = Team::new(2);
        let parts: Vec<Vec<u32>> = (0..9).map(|k| (0..k * 100).collect()).collect();
        let mut out = vec![7; 3];
        team.concat(&parts, &mut out);
        assert_eq!(out, parts.concat());
    }

    #[test]
    fn parked_helpers_wake_for_the_next_job() {
        let team = Team::new(2);
        let count = AtomicUsize::new(0);
        team.run(|_| {
            count.fetch_add(1, Ordering::Relaxed);
        });
        std::thread::sleep(SPIN * 4);
        team.run(|_| {
            count.fetch_add(1, Ordering::Relaxed);
        });
        assert_eq!(count.load(Ordering::Relaxed), 4);
    }

    #[test]
    fn a_panic_in_a_helper_reaches_the_caller() {
        let team = Team::new(2);
        let r = catch_unwind(AssertUnwindSafe(|| {
            team.run(|i| {
                if i == 1 {
                    panic!("helper fails");
                }
            })
        }));
        assert!(r.is_err());
        // The team still works.
        let count = AtomicUsize::new(0);
        team.run(|_| {
            count.fetch_add(1, Ordering::Relaxed);
        });
        assert_eq!(count.load(Ordering::Relaxed), 2);
    }
}
