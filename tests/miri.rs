//! The DEM's unsafe code under Miri (issue 17): the thread team's type-erased jobs (a job's
//! lifetime erased while the helpers run it, their parking and wake-up) and the chunk claims'
//! atomics (owner and thieves on real threads) run in Miri's interpreter, which fails on any
//! undefined behaviour it sees (Stacked Borrows, data races, uninitialised reads, leaks).
//!
//! Miri runs on the nightly toolchain (`.ci/run` installs its component); sized so that the
//! interpreter finishes in seconds (a few rounds of the claims and team tests). Without the
//! nightly Miri the test says so and is skipped.
//!
//! And the force pass's own Miri-sized test (`nodes/dem/tests/system.rs`,
//! `a_few_parallel_steps_with_stolen_chunks_are_sound_under_miri`: 4³ spheres in chunks of 16 on
//! 2 threads, stolen chunks finished by the other thread) under three of Miri's schedules
//! (`-Zmiri-many-seeds=37..40`; eight, 36..44, and 0–9 and 54–63 passed when the bug below was
//! fixed — the range is cut to three to keep CI under its 30 minutes). Seed 38 is the schedule on which it once failed — no undefined
//! behaviour, but a stolen chunk's finishing lost in the test-only steal-first mode, whose
//! thieves could look for a chunk still being claimed (`ChunkClaims::finish_claim`); it is kept
//! in the range as that bug's regression test.

use std::process::Command;

#[test]
fn the_dem_threads_and_shared_pointers_are_sound_under_miri() {
    let available = Command::new("cargo")
        .args(["+nightly", "miri", "--version"])
        .output()
        .is_ok_and(|o| o.status.success());
    if !available {
        eprintln!(
            "skipped: Miri is not installed for the nightly toolchain (rustup component add --toolchain nightly miri rust-src)"
        );
        return;
    }
    miri_test(&["--lib", "--", "team::", "chunk_claims::"], "");
    miri_test(
        &["--test", "system", "under_miri"],
        " -Zmiri-many-seeds=37..40",
    );
}

/// Runs `cargo +nightly miri test -p brash-dem ARGS` with `MIRIFLAGS` (deterministic floats and
/// `flags`) and checks that its tests ran and passed.
fn miri_test(args: &[&str], flags: &str) {
    let root = env!("CARGO_MANIFEST_DIR");
    // Its own target folder: the outer `cargo test` holds the build folder's lock.
    let target = std::path::Path::new(root).join("target/miri-ci");
    let out = Command::new("cargo")
        .current_dir(root)
        .env("CARGO_TARGET_DIR", &target)
        .env("MIRIFLAGS", format!("-Zmiri-deterministic-floats{flags}"))
        .args([
            "+nightly",
            "miri",
            "test",
            "-p",
            "brash-dem",
            "--no-default-features",
        ])
        .args(args)
        .output()
        .expect("cargo miri runs");
    let (stdout, stderr) = (
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr),
    );
    assert!(
        out.status.success() && stdout.contains("test result: ok"),
        "cargo miri test {args:?} failed:\n{stdout}\n{stderr}"
    );
    assert!(
        !stdout.contains(" 0 passed"),
        "cargo miri test {args:?} ran nothing:\n{stdout}"
    );
}
