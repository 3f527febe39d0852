//! Helpers shared by the DEM's integration tests.

/// Runs `f` on a rayon pool of `threads` threads (the stepper sizes its thread team from it).
pub fn on_threads<R: Send>(threads: usize, f: impl FnOnce() -> R + Send) -> R {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .expect("a rayon pool for the test")
        .install(f)
}
