//! A short fuzz pass over every parser that reads a user's bytes (issue 18): each target of
//! `fuzz/` (the launch file, the study file, the recording reader and `brash recover`'s salvage, the CSV series,
//! the Nastran and Gmsh readers) run by libFuzzer for a bounded time from the repo's own seed
//! corpus (`fuzz/seeds/TARGET`) and the inputs of the crashes found so far (`fuzz/regressions`).
//! The test fails on any panic, abort, out-of-memory (`-rss_limit_mb`), slow input
//! (`-timeout`) or leak libFuzzer reports, and names the input it saved.
//!
//! The targets are built once with `cargo +nightly fuzz build -O --sanitizer none` (coverage
//! guidance and libFuzzer's checks without AddressSanitizer: the parsers are safe Rust, and the
//! sanitizer build of faer and nalgebra would cost CI minutes it does not have; the longer runs
//! in BENCHMARKS.md's "Fuzzing" use AddressSanitizer) into their own target folder, then run three
//! at a time on the two cores. `BRASH_FUZZ_SECONDS` sets each target's time (default 30 s, which
//! keeps CI under its 30 minutes: the build alone is 3.5 of them).
//! Without the nightly toolchain's `cargo fuzz` (`cargo install cargo-fuzz`) the test says so
//! and is skipped; `.ci/run` installs it.

use std::path::{Path, PathBuf};
use std::process::{Command, ExitStatus, Stdio};

/// Every target in `fuzz/Cargo.toml`, and the regression inputs that belong to it.
const TARGETS: [(&str, &[&str]); 6] = [
    ("launch_file", &[]),
    ("study_file", &[]),
    (
        "recording",
        &["recording-oom-chunk-compression-length.mcap"],
    ),
    ("csv_series", &[]),
    ("nastran", &["nastran-oom-spc1-thru-range.bdf"]),
    ("gmsh", &["gmsh-entity-physical-count-overflow.msh"]),
];

/// Memory any one input may take, MB (libFuzzer's `-rss_limit_mb`, also the largest single
/// allocation, `-malloc_limit_mb`).
const RSS_LIMIT_MB: u32 = 1024;

/// Targets fuzzed at once: three on two cores, each for its whole time (two thirds of a core
/// each).
const AT_ONCE: usize = 3;

/// Longest any one input may take, s (libFuzzer's `-timeout`).
const INPUT_TIMEOUT_S: u32 = 10;

#[test]
fn every_parser_of_a_users_bytes_survives_a_short_fuzz_pass() {
    let available = Command::new("cargo")
        .args(["+nightly", "fuzz", "--version"])
        .output()
        .is_ok_and(|o| o.status.success());
    if !available {
        eprintln!(
            "skipped: cargo-fuzz is not installed for the nightly toolchain (cargo install cargo-fuzz)"
        );
        return;
    }
    let seconds: u32 = std::env::var("BRASH_FUZZ_SECONDS")
        .ok()
        .map(|s| {
            s.parse()
                .expect("BRASH_FUZZ_SECONDS: a whole number of seconds")
        })
        .unwrap_or(30);
    let fuzz = Path::new(env!("CARGO_MANIFEST_DIR")).join("fuzz");
    // Its own target folder: the outer `cargo test` holds the build folder's lock.
    let target = Path::new(env!("CARGO_MANIFEST_DIR")).join("target/fuzz-ci");
    let build = cargo_fuzz(&fuzz, &target)
        .args(["build", "-O", "--sanitizer", "none"])
        .output()
        .expect("cargo fuzz build runs");
    assert!(
        build.status.success(),
        "cargo +nightly fuzz build failed:\n{}",
        String::from_utf8_lossy(&build.stderr)
    );
    let work = target.join("runs");
    let _ = std::fs::remove_dir_all(&work);
    for group in TARGETS.chunks(AT_ONCE) {
        let runs: Vec<_> = group
            .iter()
            .map(|&(name, regressions)| {
                let run = FuzzRun::new(&fuzz, &work, name, regressions);
                let child = run
                    .command(&fuzz, &target, seconds)
                    .stdout(Stdio::null())
                    .stderr(std::fs::File::create(&run.log).unwrap())
                    .spawn()
                    .expect("cargo fuzz run starts");
                (run, child)
            })
            .collect();
        for (run, mut child) in runs {
            let status = child.wait().expect("cargo fuzz run ends");
            run.check(status);
        }
    }
}

/// `cargo +nightly fuzz` in `fuzz/` with its build in `target`.
fn cargo_fuzz(fuzz: &Path, target: &Path) -> Command {
    let mut c = Command::new("cargo");
    c.current_dir(fuzz)
        .env("CARGO_TARGET_DIR", target)
        .args(["+nightly", "fuzz"]);
    c
}

/// One target's run: its working corpus (a copy the fuzzer may grow), where its crash inputs go,
/// libFuzzer's log.
struct FuzzRun {
    name: &'static str,
    corpus: PathBuf,
    artifacts: PathBuf,
    log: PathBuf,
}

impl FuzzRun {
    /// Copies the target's seeds and regression inputs into `work/NAME/corpus`.
    fn new(fuzz: &Path, work: &Path, name: &'static str, regressions: &[&str]) -> FuzzRun {
        let corpus = work.join(name).join("corpus");
        let artifacts = work.join(name).join("artifacts");
        std::fs::create_dir_all(&corpus).unwrap();
        std::fs::create_dir_all(&artifacts).unwrap();
        let seeds = fuzz.join("seeds").join(name);
        let mut copied = 0;
        for entry in std::fs::read_dir(&seeds).unwrap().flatten() {
            std::fs::copy(entry.path(), corpus.join(entry.file_name())).unwrap();
            copied += 1;
        }
        for file in regressions {
            std::fs::copy(fuzz.join("regressions").join(file), corpus.join(file)).unwrap();
            copied += 1;
        }
        assert!(copied > 0, "{name}: no seeds in {}", seeds.display());
        FuzzRun {
            name,
            corpus,
            artifacts,
            log: work.join(name).join("fuzz.log"),
        }
    }

    /// `cargo fuzz run NAME CORPUS -- -max_total_time=SECONDS …`.
    fn command(&self, fuzz: &Path, target: &Path, seconds: u32) -> Command {
        let mut c = cargo_fuzz(fuzz, target);
        c.args(["run", "-O", "--sanitizer", "none", self.name])
            .arg(&self.corpus)
            .arg("--")
            .arg(format!("-max_total_time={seconds}"))
            .arg(format!("-rss_limit_mb={RSS_LIMIT_MB}"))
            .arg(format!("-malloc_limit_mb={RSS_LIMIT_MB}"))
            .arg(format!("-timeout={INPUT_TIMEOUT_S}"))
            .arg(format!("-artifact_prefix={}/", self.artifacts.display()))
            .arg("-print_final_stats=1");
        c
    }

    /// The run ended by its time limit, having run inputs, with no crash saved.
    fn check(&self, status: ExitStatus) {
        let log = std::fs::read_to_string(&self.log).unwrap_or_default();
        let crashes: Vec<_> = std::fs::read_dir(&self.artifacts)
            .unwrap()
            .flatten()
            .map(|e| e.path())
            .collect();
        let tail: String = {
            let lines: Vec<&str> = log.lines().collect();
            lines[lines.len().saturating_sub(40)..].join("\n")
        };
        assert!(
            status.success() && crashes.is_empty(),
            "fuzz target {}: libFuzzer found a failing input {crashes:?} (replay it with \
             `cargo +nightly fuzz run {} FILE` in fuzz/, then add it to fuzz/regressions and a \
             regression test named after it; the whole log: {}):\n{tail}",
            self.name,
            self.name,
            self.log.display()
        );
        let runs: u64 = log
            .lines()
            .find_map(|l| l.strip_prefix("stat::number_of_executed_units:"))
            .and_then(|n| n.trim().parse().ok())
            .unwrap_or(0);
        assert!(
            runs > 0,
            "fuzz target {}: ran no inputs:\n{tail}",
            self.name
        );
        eprintln!("fuzz target {}: {runs} inputs, no failure", self.name);
    }
}
