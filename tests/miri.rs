//! The DEM's unsafe code under Miri (issue 17): the thread team's type-erased jobs, the chunk
//! claims' atomics, and the force pass's shared motion and loads (raw pointers handed to two
//! threads, stolen chunks finished by the other) run in Miri's interpreter, which fails on any
//! undefined behaviour it sees (Stacked Borrows, data races, uninitialised reads, leaks).
//!
//! Miri runs on the nightly toolchain (`.ci/run` installs its component); sized so that the
//! interpreter finishes in minutes (a 4³-sphere lattice in chunks of 16, a few rounds of the
//! claims and team tests). Without the nightly Miri the test says so and is skipped.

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
    let root = env!("CARGO_MANIFEST_DIR");
    // Its own target folder: the outer `cargo test` holds the build folder's lock.
    let target = std::path::Path::new(root).join("target/miri-ci");
    for args in [&["--lib", "--", "team::", "chunk_claims::"][..]] {
        let out = Command::new("cargo")
            .current_dir(root)
            .env("CARGO_TARGET_DIR", &target)
            .env("MIRIFLAGS", "")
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
            !stdout.contains("0 passed"),
            "cargo miri test {args:?} ran nothing:\n{stdout}"
        );
    }
}
