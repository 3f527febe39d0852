//! A run's output is claimed before anything starts (issue 18, in part): an output that is a
//! directory, or the very recording a player node plays, is refused with exit 2; a second run
//! writing the same output while the first runs is refused, and the first's recording comes out
//! whole.

mod common;

use common::*;

fn refused(out: &std::process::Output, expected: &str) {
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains(expected), "expected {expected:?} in:\n{err}");
}

#[test]
fn an_output_that_is_a_directory_is_refused_before_anything_starts() {
    let dir = scratch();
    std::fs::create_dir_all(dir.path().join("taken.mcap")).unwrap();
    let scene = repo().join("launch/dem-dry-small.toml");
    let out = run_brash(
        dir.path(),
        &["run", scene.to_str().unwrap(), "--output", "taken.mcap"],
    );
    refused(&out, "taken.mcap is a directory");
    assert!(dir.path().join("taken.mcap").is_dir());
}

#[test]
fn an_output_that_is_the_players_own_input_is_refused() {
    let dir = scratch();
    let input = dir.path().join("m.mcap");
    std::fs::copy(
        repo().join("recordings/reference/synthetic-hs-stress.mcap"),
        &input,
    )
    .unwrap();
    let before = std::fs::read(&input).unwrap();
    let scene = r#"
[run]
name = "loop"
duration_s = 1.0
output = "m.mcap"

[nodes.feed]
kind = "player"
params = { recording = "m.mcap" }

[nodes.fatigue]
kind = "fatigue"

[channels.hot_spot_stress]
from = "feed"
to = ["fatigue"]

[channels.damage]
from = "fatigue"
"#;
    std::fs::write(dir.path().join("loop.toml"), scene).unwrap();
    let out = run_brash(dir.path(), &["run", "loop.toml"]);
    refused(&out, "is the recording node 'feed' plays");
    assert_eq!(
        std::fs::read(&input).unwrap(),
        before,
        "the input was touched"
    );
}

#[test]
fn a_second_run_on_the_same_output_is_refused_and_the_first_recording_is_whole() {
    let dir = scratch();
    let scene = repo().join("launch/dem-dry-small.toml");
    let output = dir.path().join("same.mcap");
    let args = ["run", scene.to_str().unwrap(), "--output", "same.mcap"];
    let first = std::process::Command::new(brash())
        .args(args)
        .current_dir(dir.path())
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    // Once the first run has claimed the output, the second is refused.
    let lock = dir.path().join("same.mcap.lock");
    let t0 = std::time::Instant::now();
    while !lock.exists() {
        assert!(
            t0.elapsed().as_secs() < 30,
            "the first run never claimed its output"
        );
        std::thread::sleep(std::time::Duration::from_millis(5));
    }
    let second = run_brash(dir.path(), &args);
    refused(&second, "is being written by another brash run");
    let first = first.wait_with_output().unwrap();
    assert!(
        first.status.success(),
        "{}",
        String::from_utf8_lossy(&first.stderr)
    );
    assert!(!lock.exists(), "the claim outlived the run");
    // The first run's recording is whole: every panel-load message of its 2 s is there.
    let loads = payloads(&output, "/hull_panel_loads");
    assert_eq!(loads.len(), 400, "{} panel-load messages", loads.len());
    // A claim left by a run that died (a pid that is gone) is taken over.
    std::fs::write(&lock, "999999999").unwrap();
    assert_ok(&run_brash(dir.path(), &args));
    assert!(!lock.exists());
}

#[test]
fn replays_and_failed_runs_leave_nothing_in_the_temporary_folder() {
    let dir = scratch();
    let tmp = dir.path().join("tmp");
    std::fs::create_dir_all(&tmp).unwrap();
    let brash_in_tmp = |args: &[&str]| {
        std::process::Command::new(brash())
            .args(args)
            .current_dir(dir.path())
            .env("TMPDIR", &tmp)
            .output()
            .unwrap()
    };
    let rec = repo().join("recordings/reference/synthetic-hs-stress.mcap");
    let out = brash_in_tmp(&[
        "replay",
        rec.to_str().unwrap(),
        "--into",
        "fatigue",
        "--check",
    ]);
    assert_ok(&out);
    // A run whose node fails: the failure is reported, and its run folder goes too.
    let scene = std::fs::read_to_string(repo().join("launch/dem-dry-small.toml"))
        .unwrap()
        .replace("duration_s = 2.0", "duration_s = 0.5");
    let bad = scene.replace(
        "[nodes.dem.params]",
        "[nodes.dem.params]\nmax_overlap_ratio = 1e-9\noverlap_validity_ratio = 1e-9",
    );
    assert_ne!(bad, scene);
    std::fs::write(dir.path().join("bad.toml"), bad).unwrap();
    let failed = brash_in_tmp(&["run", "bad.toml", "--output", "bad.mcap"]);
    assert_eq!(
        failed.status.code(),
        Some(1),
        "{}",
        String::from_utf8_lossy(&failed.stderr)
    );
    let left: Vec<_> = walk(&tmp);
    assert!(left.is_empty(), "left behind: {left:?}");
}

fn walk(dir: &std::path::Path) -> Vec<std::path::PathBuf> {
    let mut out = Vec::new();
    for e in std::fs::read_dir(dir).unwrap().flatten() {
        let p = e.path();
        if p.is_dir() {
            out.extend(walk(&p));
        } else {
            out.push(p);
        }
    }
    out
}

/// Unmounts its folder when dropped.
struct Unmount(std::path::PathBuf);

impl Drop for Unmount {
    fn drop(&mut self) {
        let _ = std::process::Command::new("umount").arg(&self.0).status();
    }
}

/// A tmpfs mounted with `options` on `dir` (created), or `None` where mounting is not allowed
/// (it needs root).
fn mount_tmpfs(dir: &std::path::Path, options: &str) -> Option<Unmount> {
    std::fs::create_dir_all(dir).unwrap();
    std::process::Command::new("mount")
        .args(["-t", "tmpfs", "-o", options, "tmpfs"])
        .arg(dir)
        .output()
        .is_ok_and(|o| o.status.success())
        .then(|| Unmount(dir.to_path_buf()))
}

#[test]
fn a_full_disk_stops_the_run_naming_the_recorder_and_the_cause_and_keeps_what_was_there() {
    // A 300 kB tmpfs as the output's disk (mounting needs root: else the test says it is
    // skipped). The synthetic-stress scene records about 800 kB.
    let dir = scratch();
    let disk = dir.path().join("disk");
    let Some(_unmount) = mount_tmpfs(&disk, "size=300k") else {
        eprintln!("skipped: mounting a small tmpfs for the full disk needs root");
        return;
    };
    let earlier = disk.join("earlier.mcap");
    std::fs::write(&earlier, b"an earlier good result").unwrap();
    let scene = repo().join("launch/synthetic-stress.toml");
    let out = disk.join("x.mcap");
    let started = std::time::Instant::now();
    let run = run_brash(
        dir.path(),
        &[
            "run",
            scene.to_str().unwrap(),
            "--output",
            out.to_str().unwrap(),
        ],
    );
    let err = String::from_utf8_lossy(&run.stderr);
    assert_eq!(run.status.code(), Some(1), "{err}");
    assert!(
        started.elapsed() < std::time::Duration::from_secs(20),
        "{err}"
    );
    assert!(err.contains("node 'recorder'"), "{err}");
    assert!(err.contains("No space left on device"), "{err}");
    // Nothing lost: the earlier file as it was, the unfinished recording kept for `recover`.
    assert_eq!(std::fs::read(&earlier).unwrap(), b"an earlier good result");
    assert!(!out.exists());
    assert!(disk.join("x.mcap.partial").is_file(), "{err}");
    assert!(err.contains("brash recover"), "{err}");
}

#[test]
fn an_unwritable_output_folder_is_refused_before_anything_starts() {
    // A read-only tmpfs as the output's folder (mounting needs root: else the test says it is
    // skipped; root writes through permission bits, so a read-only mount stands for them).
    let dir = scratch();
    let disk = dir.path().join("ro");
    let Some(_unmount) = mount_tmpfs(&disk, "ro,size=64k") else {
        eprintln!("skipped: mounting a read-only tmpfs needs root");
        return;
    };
    let scene = repo().join("launch/synthetic-stress.toml");
    let out = disk.join("x.mcap");
    let started = std::time::Instant::now();
    let run = run_brash(
        dir.path(),
        &[
            "run",
            scene.to_str().unwrap(),
            "--output",
            out.to_str().unwrap(),
        ],
    );
    refused(&run, "its folder is not writable");
    refused(&run, "Read-only file system");
    // Refused before any node started: well under a run's start-up, and no node named.
    assert!(started.elapsed() < std::time::Duration::from_secs(2));
    assert!(!String::from_utf8_lossy(&run.stderr).contains("node '"));
}
