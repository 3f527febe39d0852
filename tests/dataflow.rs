//! Multi-process tests of the dataflow: live runs, backpressure, determinism, replay, crashes,
//! and the recordings read by an independent MCAP reader.

mod common;

use std::io::{BufRead, BufReader};
use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use brash_fixtures::{SplitMix64, fixture_stress};
use common::*;

#[test]
fn live_run_records_every_message_of_every_recorded_channel() {
    let dir = scratch();
    let scene = Scene {
        messages: 800,
        ..Default::default()
    }
    .write(dir.path());
    let err = assert_ok(&run_brash(dir.path(), &["run", scene.to_str().unwrap()]));
    assert!(err.contains("run 'transport' finished"), "{err}");
    let rec = dir.path().join("out/run.mcap");
    assert_eq!(payloads(&rec, "/hot_spot_stress").len(), 800);
    assert_eq!(payloads(&rec, "/stress_envelope").len(), 800);
}

#[test]
fn a_consumer_slowed_down_10x_slows_its_producer_and_loses_nothing() {
    // The source sends a message every 1 ms; the sink takes 10 ms for each, with a buffer of 8:
    // without backpressure it would miss most of them (the sink itself fails on any gap).
    let dir = scratch();
    let scene = Scene {
        messages: 150,
        source_delay_ms: 1,
        sink_delay_us: 10_000,
        ..Default::default()
    }
    .write(dir.path());
    let t0 = Instant::now();
    assert_ok(&run_brash(dir.path(), &["run", scene.to_str().unwrap()]));
    let wall = t0.elapsed();
    let rec = dir.path().join("out/run.mcap");
    assert_eq!(payloads(&rec, "/hot_spot_stress").len(), 150);
    assert_eq!(payloads(&rec, "/stress_envelope").len(), 150);
    // The run took at least as long as the slow consumer needs: the producer was held back.
    assert!(wall >= Duration::from_millis(1400), "run took {wall:?}");
}

#[test]
fn two_runs_with_the_same_seed_give_byte_identical_payloads() {
    let (a, b, c) = (scratch(), scratch(), scratch());
    for (dir, seed) in [(&a, 5), (&b, 5), (&c, 6)] {
        let scene = Scene {
            seed,
            ..Default::default()
        }
        .write(dir.path());
        assert_ok(&run_brash(dir.path(), &["run", scene.to_str().unwrap()]));
    }
    let rec = |d: &tempfile::TempDir| d.path().join("out/run.mcap");
    for topic in ["/hot_spot_stress", "/stress_envelope"] {
        let (pa, pb, pc) = (
            payloads(&rec(&a), topic),
            payloads(&rec(&b), topic),
            payloads(&rec(&c), topic),
        );
        assert_eq!(pa.len(), 500);
        assert!(pa == pb, "{topic}: same seed, different payloads");
        assert!(pa != pc, "{topic}: another seed gave the same payloads");
    }
}

#[test]
fn replay_check_reproduces_the_recorded_outputs_bit_exactly() {
    let dir = scratch();
    let scene = Scene::default().write(dir.path());
    assert_ok(&run_brash(dir.path(), &["run", scene.to_str().unwrap()]));
    let out = run_brash(
        dir.path(),
        &["replay", "out/run.mcap", "--into", "relay", "--check"],
    );
    assert_ok(&out);
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        stdout.contains("replay check: identical: 500 messages on 1 channels"),
        "{stdout}"
    );
}

#[test]
fn replay_check_finds_a_one_ulp_difference() {
    // Record, then forge a copy of the recording in which one recorded output value is off by one
    // unit in the last place: the check must name that channel, step and field.
    let dir = scratch();
    let scene = Scene::default().write(dir.path());
    assert_ok(&run_brash(dir.path(), &["run", scene.to_str().unwrap()]));
    let original = dir.path().join("out/run.mcap");
    let forged = dir.path().join("forged.mcap");
    forge_one_ulp(&original, &forged, "/stress_envelope", 123);
    let out = run_brash(
        dir.path(),
        &[
            "replay",
            forged.to_str().unwrap(),
            "--into",
            "relay",
            "--check",
        ],
    );
    assert_eq!(
        out.status.code(),
        Some(1),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        stdout.contains("DIVERGED: channel 'stress_envelope', step 123, field items[0].stress_pa"),
        "{stdout}"
    );
}

/// Copies `from` to `to` (records, schemas, channels, metadata), changing `items[0].stress_pa` of
/// message `step` of `topic` by one ulp.
fn forge_one_ulp(from: &std::path::Path, to: &std::path::Path, topic: &str, step: u64) {
    let bytes = std::fs::read(from).unwrap();
    let summary = mcap::Summary::read(&bytes).unwrap().unwrap();
    let mut w =
        mcap::Writer::new(std::io::BufWriter::new(std::fs::File::create(to).unwrap())).unwrap();
    for index in &summary.metadata_indexes {
        w.write_metadata(&mcap::read::metadata(&bytes, index).unwrap())
            .unwrap();
    }
    for m in mcap::MessageStream::new(&bytes).unwrap() {
        let mut m = m.unwrap();
        if m.channel.topic == topic {
            let mut v: serde_json::Value = serde_json::from_slice(&m.data).unwrap();
            if v["header"]["step"] == step {
                let x = v["items"][0]["stress_pa"].as_f64().unwrap();
                v["items"][0]["stress_pa"] = f64::from_bits(x.to_bits() + 1).into();
                m.data = serde_json::to_vec(&v).unwrap().into();
            }
        }
        w.write(&m).unwrap();
    }
    w.finish().unwrap();
}

/// Starts `brash run --verbose` of the long test scene (100 000 messages at 1 kHz) in `dir` and
/// reads the nodes' "started (pid …)" lines until `enough` says so: the run, its standard error
/// from there, and (node, pid) of those read.
fn start_long_run(
    dir: &Path,
    enough: impl Fn(&[(String, i32)]) -> bool,
) -> (
    std::process::Child,
    BufReader<std::process::ChildStderr>,
    Vec<(String, i32)>,
) {
    start_run(dir, 100_000, enough)
}

/// [`start_long_run`] with `messages` messages (at 1 kHz).
fn start_run(
    dir: &Path,
    messages: u64,
    enough: impl Fn(&[(String, i32)]) -> bool,
) -> (
    std::process::Child,
    BufReader<std::process::ChildStderr>,
    Vec<(String, i32)>,
) {
    let scene = Scene {
        messages,
        source_delay_ms: 1,
        ..Default::default()
    }
    .write(dir);
    start_scene(dir, &scene, enough)
}

/// `brash run --verbose LAUNCH` in `dir`, its nodes' "started (pid …)" lines read until
/// `enough` says so: the run, its standard error from there, and (node, pid) of those read.
fn start_scene(
    dir: &Path,
    scene: &Path,
    enough: impl Fn(&[(String, i32)]) -> bool,
) -> (
    std::process::Child,
    BufReader<std::process::ChildStderr>,
    Vec<(String, i32)>,
) {
    let mut child = Command::new(brash())
        .args(["run", scene.to_str().unwrap(), "--verbose"])
        .current_dir(dir)
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut stderr = BufReader::new(child.stderr.take().unwrap());
    let (mut pids, mut line) = (Vec::new(), String::new());
    while !enough(&pids) {
        line.clear();
        assert!(
            stderr.read_line(&mut line).unwrap() > 0,
            "brash ended early"
        );
        if let Some((name, pid)) = line
            .strip_prefix("brash: node '")
            .and_then(|rest| rest.split_once("' started (pid "))
        {
            pids.push((
                name.to_string(),
                pid.trim_end().trim_end_matches(')').parse().unwrap(),
            ));
        }
    }
    (child, stderr, pids)
}

/// A run of the long test scene in `dir` whose node `victim` is sent `signal` 1.5 s into it:
/// (the run's exit status, how long the launcher took to stop after the signal, its standard
/// error after it, the launcher's pid).
fn signal_mid_run(
    dir: &Path,
    victim: &str,
    signal: i32,
) -> (std::process::ExitStatus, Duration, String, u32) {
    let (mut child, mut stderr, pids) =
        start_long_run(dir, |pids| pids.iter().any(|(name, _)| name == victim));
    let launcher_pid = child.id();
    let pid = pids.iter().find(|(name, _)| name == victim).map(|p| p.1);
    std::thread::sleep(Duration::from_millis(1500));
    let killed_at = Instant::now();
    unsafe { libc::kill(pid.unwrap(), signal) };
    let status = child.wait().unwrap();
    let took = killed_at.elapsed();
    let mut rest = String::new();
    std::io::Read::read_to_string(&mut stderr, &mut rest).unwrap();
    (status, took, rest, launcher_pid)
}

/// Sends `kill -9` to `pid` `delay_ms` from now and waits for the run `child`: (its exit status,
/// how long it took to stop after the kill, the rest of its standard error).
fn kill_after(
    child: &mut std::process::Child,
    stderr: &mut BufReader<std::process::ChildStderr>,
    pid: i32,
    delay_ms: u64,
) -> (std::process::ExitStatus, Duration, String) {
    std::thread::sleep(Duration::from_millis(delay_ms));
    let killed_at = Instant::now();
    unsafe { libc::kill(pid, libc::SIGKILL) };
    // Bounded: a launcher that never returns (as one did, asleep in iceoryx2's clean-up of the
    // killed node's half-made segment) fails the test instead of stalling it.
    let status = loop {
        if let Some(status) = child.try_wait().unwrap() {
            break status;
        }
        if killed_at.elapsed() > Duration::from_secs(20) {
            let _ = child.kill();
            panic!("brash run had not ended 20 s after the kill of pid {pid} ({delay_ms} ms in)");
        }
        std::thread::sleep(Duration::from_millis(5));
    };
    let took = killed_at.elapsed();
    let mut rest = String::new();
    std::io::Read::read_to_string(stderr, &mut rest).unwrap();
    (status, took, rest)
}

/// A run in `dir` ended by killing its node `victim`: the message names the node, whatever was
/// recorded (`topic`) reads, and no finished recording is claimed.
fn assert_killed_run_claims_nothing(dir: &Path, case: &str, victim: &str, rest: &str, topic: &str) {
    assert!(rest.contains(&format!("node '{victim}'")), "{case}: {rest}");
    let incomplete = dir.join("out/run.incomplete.mcap");
    if incomplete.exists() {
        // Whatever was recorded reads (payloads panics on a damaged file).
        let _ = payloads(&incomplete, topic);
    }
    assert!(!dir.join("out/run.mcap").exists(), "{case}");
}

/// Nothing of the launcher's run is left in shared memory (its files carry the run's prefix).
fn assert_no_shared_memory_left(launcher_pid: u32) {
    let prefix = format!("brash_b{launcher_pid}x");
    let left: Vec<_> = std::fs::read_dir("/dev/shm")
        .unwrap()
        .flatten()
        .filter(|e| e.file_name().to_string_lossy().starts_with(&prefix))
        .collect();
    assert!(left.is_empty(), "left in /dev/shm: {left:?}");
}

#[test]
fn a_node_killed_mid_run_is_named_within_2_s_and_leaves_a_readable_recording_and_no_shared_memory()
{
    let dir = scratch();
    let good = dir.path().join("out/run.mcap");
    std::fs::create_dir_all(good.parent().unwrap()).unwrap();
    std::fs::write(&good, b"an earlier good result").unwrap();
    let (status, took, rest, launcher_pid) = signal_mid_run(dir.path(), "relay", libc::SIGKILL);
    assert!(!status.success());
    assert!(
        took < Duration::from_secs(2),
        "brash took {took:?} to stop after the kill"
    );
    assert!(
        rest.contains("node 'relay' was killed by signal 9 (SIGKILL)"),
        "{rest}"
    );
    assert!(rest.contains("the recording so far is in"), "{rest}");
    // The good result is untouched; the crashed run's recording opens and holds what was recorded.
    assert_eq!(std::fs::read(&good).unwrap(), b"an earlier good result");
    let incomplete = dir.path().join("out/run.incomplete.mcap");
    let n = payloads(&incomplete, "/hot_spot_stress").len();
    assert!(n > 100, "only {n} messages recorded before the crash");
    let relayed = payloads(&incomplete, "/stress_envelope").len();
    assert!(relayed > 0 && relayed <= n);
    assert_no_shared_memory_left(launcher_pid);
}

/// Issue 18: `kill -9` of each process at seeded moments of the start-up and handshake (right
/// after it is started), the run, and the finish (around the last message): the run ends
/// within 2 s of the kill — with exit 1 naming the node, or 0 where the node had already done
/// its part —, whatever was recorded opens, nothing is left in shared memory, and the next run
/// starts cleanly.
#[test]
fn kills_at_seeded_moments_of_every_phase_end_the_run_cleanly() {
    // 1 500 messages at 1 kHz: the run takes about 1.5 s after the handshake.
    let mut state: u64 = 0x9e37_79b9_7f4a_7c15;
    let mut next = |below: u64| {
        state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (state >> 33) % below
    };
    let mut outcomes = Vec::new();
    for victim in ["source", "relay", "recorder"] {
        for (phase, from_ms, span_ms) in [
            ("start-up", 0, 40),
            ("run", 300, 900),
            ("finish", 1400, 250),
        ] {
            let delay_ms = from_ms + next(span_ms);
            let dir = scratch();
            let (mut child, mut stderr, pids) = start_run(dir.path(), 1500, |pids| {
                pids.iter().any(|(n, _)| n == victim)
            });
            let launcher_pid = child.id();
            let pid = pids.iter().find(|(n, _)| n == victim).unwrap().1;
            let (status, took, rest) = kill_after(&mut child, &mut stderr, pid, delay_ms);
            let case = format!("{victim} killed {delay_ms} ms after its start ({phase})");
            assert!(
                took < Duration::from_secs(2),
                "{case}: stopped after {took:?}\n{rest}"
            );
            match status.code() {
                Some(0) => {
                    // It had done its part: the recording is whole.
                    let n = payloads(&dir.path().join("out/run.mcap"), "/hot_spot_stress").len();
                    assert_eq!(n, 1500, "{case}");
                }
                _ => {
                    assert_killed_run_claims_nothing(
                        dir.path(),
                        &case,
                        victim,
                        &rest,
                        "/hot_spot_stress",
                    );
                }
            }
            assert_no_shared_memory_left(launcher_pid);
            outcomes.push(format!("{case}: exit {:?} after {took:?}", status.code()));
        }
    }
    eprintln!("{}", outcomes.join("\n"));
    // The next run starts cleanly and is whole.
    let dir = scratch();
    let scene = Scene {
        messages: 50,
        ..Default::default()
    }
    .write(dir.path());
    assert_ok(&run_brash(dir.path(), &["run", scene.to_str().unwrap()]));
}

/// The chain's own player and fatigue nodes (a measured series played at real time into the
/// fatigue node) killed at seeded moments of start-up and run: the same outcome as the test
/// scene's processes.
#[test]
fn the_player_and_the_fatigue_node_killed_at_seeded_moments_end_the_run_cleanly() {
    let mut state: u64 = 0x2545_f491_4f6c_dd1d;
    let mut next = |below: u64| {
        state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (state >> 33) % below
    };
    let series: String = std::iter::once("time,HS1,HS2\n".to_string())
        .chain((0..2000).map(|i| {
            let t = i as f64 * 1e-3;
            format!(
                "{t},{},{}\n",
                40.0 * (37.0 * t).sin(),
                25.0 * (53.0 * t).cos()
            )
        }))
        .collect();
    for victim in ["feed", "fatigue"] {
        for (phase, from_ms, span_ms) in [("start-up", 0, 40), ("run", 300, 1200)] {
            let delay_ms = from_ms + next(span_ms);
            let dir = scratch();
            std::fs::write(dir.path().join("g.csv"), &series).unwrap();
            assert_ok(&run_brash(
                dir.path(),
                &["import", "g.csv", "--output", "m.mcap"],
            ));
            std::fs::write(
                dir.path().join("assess.toml"),
                "[run]\nname = \"assess\"\nduration_s = 2.0\noutput = \"out/run.mcap\"\n\n\
                 [nodes.feed]\nkind = \"player\"\nparams = { recording = \"m.mcap\", speed = 1.0 }\n\n\
                 [nodes.fatigue]\nkind = \"fatigue\"\nparams = { sub_condition = 5 }\n\n\
                 [channels.hot_spot_stress]\nfrom = \"feed\"\nto = [\"fatigue\"]\n\n\
                 [channels.damage]\nfrom = \"fatigue\"\n",
            )
            .unwrap();
            let (mut child, mut stderr, pids) =
                start_scene(dir.path(), &dir.path().join("assess.toml"), |pids| {
                    pids.iter().any(|(n, _)| n == victim)
                });
            let pid = pids.iter().find(|(n, _)| n == victim).unwrap().1;
            let launcher_pid = child.id();
            let (status, took, rest) = kill_after(&mut child, &mut stderr, pid, delay_ms);
            let case = format!("{victim} killed {delay_ms} ms after its start ({phase})");
            assert!(took < Duration::from_secs(2), "{case}: {took:?}\n{rest}");
            assert_eq!(status.code(), Some(1), "{case}: {rest}");
            assert_killed_run_claims_nothing(dir.path(), &case, victim, &rest, "/hot_spot_stress");
            assert_no_shared_memory_left(launcher_pid);
            eprintln!("{case}: exit 1 after {took:?}");
        }
    }
}

/// Issue 18: the physics nodes — DEM, fluid and coupler (the small potential-flow channel
/// scene) and the FEM (the small chain) — killed with `kill -9` at seeded moments of their
/// start-up and their run: the run ends within 2 s with exit 1 naming the node (or 0 where the
/// node had already done its part, the recording then whole), what was recorded opens, no
/// finished recording is claimed, nothing is left in shared memory.
#[test]
fn the_dem_fluid_coupler_and_fem_killed_at_seeded_moments_end_the_run_cleanly() {
    let mut state: u64 = 0x6a09_e667_f3bc_c909;
    let mut next = |below: u64| {
        state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (state >> 33) % below
    };
    // (victim, launch file, the run phase's window after the node's start, ms)
    let cases = [
        ("dem", "channel-small-potential", (500, 2500)),
        ("fluid", "channel-small-potential", (200, 1500)),
        ("coupler", "channel-small-potential", (500, 2500)),
        ("fem", "chain-small", (1000, 8000)),
    ];
    let mut outcomes = Vec::new();
    for (victim, launch, (run_from_ms, run_span_ms)) in cases {
        let text = std::fs::read_to_string(repo().join(format!("launch/{launch}.toml"))).unwrap();
        for (phase, from_ms, span_ms) in [("start-up", 0, 40), ("run", run_from_ms, run_span_ms)] {
            let delay_ms = from_ms + next(span_ms);
            let dir = scratch();
            let scene = dir.path().join("scene.toml");
            std::fs::write(
                &scene,
                text.replace(
                    &format!("output = \"../recordings/out/{launch}.mcap\""),
                    "output = \"out/run.mcap\"",
                ),
            )
            .unwrap();
            let (mut child, mut stderr, pids) = start_scene(dir.path(), &scene, |pids| {
                pids.iter().any(|(n, _)| n == victim)
            });
            let launcher_pid = child.id();
            let pid = pids.iter().find(|(n, _)| n == victim).unwrap().1;
            let (status, took, rest) = kill_after(&mut child, &mut stderr, pid, delay_ms);
            let case =
                format!("{victim} ({launch}) killed {delay_ms} ms after its start ({phase})");
            assert!(
                took < Duration::from_secs(2),
                "{case}: stopped after {took:?}\n{rest}"
            );
            match status.code() {
                Some(0) => {
                    // It had done its part (the fluid publishes its flow once): the run finished
                    // and its recording is whole.
                    let loads = payloads(&dir.path().join("out/run.mcap"), "/ice_load").len();
                    assert!(loads > 0, "{case}: a whole run without ice loads");
                }
                _ => {
                    assert_eq!(status.code(), Some(1), "{case}: {rest}");
                    assert_killed_run_claims_nothing(dir.path(), &case, victim, &rest, "/ice_load");
                }
            }
            assert_no_shared_memory_left(launcher_pid);
            outcomes.push(format!("{case}: exit {:?} after {took:?}", status.code()));
        }
    }
    eprintln!("{}", outcomes.join("\n"));
}

#[test]
fn the_recorder_killed_mid_run_leaves_what_it_had_written_salvaged_into_the_incomplete_recording() {
    // The recorder cannot finish its file: the launcher salvages its unfinished
    // NAME.mcap.partial (as `brash recover` does) into NAME.incomplete.mcap.
    let dir = scratch();
    let good = dir.path().join("out/run.mcap");
    std::fs::create_dir_all(good.parent().unwrap()).unwrap();
    std::fs::write(&good, b"an earlier good result").unwrap();
    let (status, took, rest, launcher_pid) = signal_mid_run(dir.path(), "recorder", libc::SIGKILL);
    assert!(!status.success());
    assert!(
        took < Duration::from_secs(3),
        "brash took {took:?} to stop after the kill"
    );
    assert!(
        rest.contains("node 'recorder' was killed by signal 9 (SIGKILL)"),
        "{rest}"
    );
    assert!(rest.contains("messages salvaged from it into"), "{rest}");
    assert_eq!(std::fs::read(&good).unwrap(), b"an earlier good result");
    assert!(!dir.path().join("out/run.mcap.partial").exists());
    // What the recorder had written in whole chunks (512 KiB each) before the kill is there.
    let incomplete = dir.path().join("out/run.incomplete.mcap");
    let n = payloads(&incomplete, "/hot_spot_stress").len();
    assert!(n > 0, "nothing salvaged: {rest}");
    assert_no_shared_memory_left(launcher_pid);
}

#[test]
fn every_recorded_channel_is_decoded_by_an_independent_reader_as_its_declared_schema() {
    let dir = scratch();
    let scene = Scene {
        messages: 60,
        seed: 99,
        views: true,
        ..Default::default()
    }
    .write(dir.path());
    assert_ok(&run_brash(dir.path(), &["run", scene.to_str().unwrap()]));
    let rec = dir.path().join("out/run.mcap");
    let v = independent_read(&rec, "/hot_spot_stress", 5);

    assert_eq!(v["counts"]["/hot_spot_stress"], 60);
    assert_eq!(v["counts"]["/stress_envelope"], 60);
    assert_eq!(
        v["counts"]["/view/ice"], 12,
        "particle states decimated 1 in 5"
    );
    assert_eq!(v["counts"]["/tf"], 60);
    assert_eq!(v["counts"]["/view/hull_mesh"], 1);
    // The hull mesh exactly too (its catalogue default: exact and a view).
    assert_eq!(v["counts"]["/hull_mesh"], 1);
    assert_eq!(v["schemas"]["/hot_spot_stress"], "brash.HotSpotStress");
    assert_eq!(v["schemas"]["/view/ice"], "foxglove.SceneUpdate");
    assert_eq!(v["schemas"]["/tf"], "foxglove.FrameTransform");
    assert_eq!(v["statistics_message_count"], 60 + 60 + 12 + 60 + 1 + 1);
    assert_eq!(v["chunk_compression"], serde_json::json!(["zstd"]));
    for key in [
        "plan",
        "launch_file",
        "seed",
        "git_revision",
        "crate_versions",
        "run_id",
    ] {
        assert!(
            v["run_metadata_keys"]
                .as_array()
                .unwrap()
                .iter()
                .any(|k| k == key),
            "metadata lacks {key}"
        );
    }

    // Values decoded by Python are bit-identical to what the source computed.
    let mut rng = SplitMix64(99);
    for (step, sample) in v["samples"].as_array().unwrap().iter().enumerate() {
        assert_eq!(sample["sequence"], step as u64);
        assert_eq!(
            sample["log_time"],
            (step as f64 * 0.01 * 1e9).round() as u64
        );
        for h in 0..3u32 {
            let expected = fixture_stress(&mut rng, step as u64, h + 1);
            let got = sample["doc"]["items"][h as usize]["stress_pa"]
                .as_str()
                .unwrap();
            assert_eq!(got, python_hex(expected), "step {step}, hot spot {}", h + 1);
        }
    }
}

/// `float.hex()` of Python, for a finite, normal f64.
fn python_hex(x: f64) -> String {
    if x == 0.0 {
        return if x.is_sign_negative() {
            "-0x0.0p+0".into()
        } else {
            "0x0.0p+0".into()
        };
    }
    let bits = x.to_bits();
    let sign = if bits >> 63 == 1 { "-" } else { "" };
    let exp = ((bits >> 52) & 0x7ff) as i64 - 1023;
    let mantissa = bits & ((1u64 << 52) - 1);
    format!("{sign}0x1.{mantissa:013x}p{exp:+}")
}

#[test]
fn ctrl_c_sigterm_and_a_hang_up_stop_every_node_keep_the_recording_and_clean_up() {
    // SIGINT (Ctrl-C), SIGTERM and SIGHUP to brash run, and SIGHUP to its whole process group
    // (a closed terminal: every node gets it too).
    for (signal, group) in [
        (libc::SIGINT, false),
        (libc::SIGTERM, false),
        (libc::SIGHUP, false),
        (libc::SIGHUP, true),
    ] {
        let dir = scratch();
        let scene = Scene {
            messages: 100_000,
            source_delay_ms: 1,
            ..Default::default()
        }
        .write(dir.path());
        use std::os::unix::process::CommandExt;
        let child = Command::new(brash())
            .args(["run", scene.to_str().unwrap()])
            .current_dir(dir.path())
            .stderr(Stdio::piped())
            .process_group(0)
            .spawn()
            .unwrap();
        let launcher_pid = child.id();
        std::thread::sleep(Duration::from_millis(1500));
        let t0 = Instant::now();
        let target = if group {
            -(launcher_pid as i32)
        } else {
            launcher_pid as i32
        };
        unsafe { libc::kill(target, signal) };
        let out = child.wait_with_output().unwrap();
        let took = t0.elapsed();
        let err = String::from_utf8_lossy(&out.stderr);
        let case = format!(
            "signal {signal}{}",
            if group { " to the group" } else { "" }
        );
        assert_eq!(out.status.code(), Some(1), "{case}: {err}");
        assert!(
            err.contains("interrupted; stopped every node"),
            "{case}: {err}"
        );
        assert!(took < Duration::from_secs(3), "{case}: took {took:?}");
        let n = payloads(
            &dir.path().join("out/run.incomplete.mcap"),
            "/hot_spot_stress",
        )
        .len();
        assert!(n > 100, "{case}: {n}");
        assert_no_shared_memory_left(launcher_pid);
    }
}

#[test]
fn replay_at_a_given_speed_is_paced_by_simulated_time() {
    // 100 messages 0.01 s apart = 0.99 s simulated; at --speed 2 the feed takes about 0.5 s.
    let dir = scratch();
    let scene = Scene {
        messages: 100,
        ..Default::default()
    }
    .write(dir.path());
    assert_ok(&run_brash(dir.path(), &["run", scene.to_str().unwrap()]));
    let t0 = Instant::now();
    let out = run_brash(
        dir.path(),
        &[
            "replay",
            "out/run.mcap",
            "--into",
            "relay",
            "--speed",
            "2",
            "--check",
        ],
    );
    let took = t0.elapsed();
    assert_ok(&out);
    assert!(took >= Duration::from_millis(480), "took {took:?}");
    assert!(String::from_utf8_lossy(&out.stdout).contains("identical: 100 messages"));
}

#[test]
fn a_stopped_node_is_named_and_the_run_stopped_within_2_s() {
    // SIGSTOP on a node mid-run (a hung node): the launcher sees it stopped, names it, stops
    // the run (waking it so that it can stop too) and keeps the recording.
    let dir = scratch();
    let (status, took, rest, launcher_pid) = signal_mid_run(dir.path(), "relay", libc::SIGSTOP);
    assert!(!status.success());
    assert!(
        took < Duration::from_secs(2),
        "brash took {took:?} to stop after SIGSTOP: {rest}"
    );
    assert!(
        rest.contains("node 'relay'") && rest.contains("is stopped"),
        "{rest}"
    );
    let incomplete = dir.path().join("out/run.incomplete.mcap");
    assert!(
        payloads(&incomplete, "/hot_spot_stress").len() > 100,
        "{rest}"
    );
    assert_no_shared_memory_left(launcher_pid);
}

#[test]
fn brash_run_killed_takes_its_nodes_with_it_and_the_next_run_cleans_what_it_left() {
    // SIGKILL to the launcher: the kernel tells each node (parent-death signal), which stops
    // as on Ctrl-C — the recorder keeping what it had as NAME.incomplete.mcap.
    let dir = scratch();
    let (mut child, _stderr, pids) = start_long_run(dir.path(), |pids| pids.len() == 4);
    let launcher_pid = child.id();
    let pids: Vec<i32> = pids.into_iter().map(|p| p.1).collect();
    std::thread::sleep(Duration::from_millis(1500));
    let killed_at = Instant::now();
    unsafe { libc::kill(launcher_pid as i32, libc::SIGKILL) };
    child.wait().unwrap();
    let alive = |p: i32| Path::new(&format!("/proc/{p}")).exists() && !is_zombie(p);
    while pids.iter().any(|&p| alive(p)) {
        assert!(
            killed_at.elapsed() < Duration::from_secs(2),
            "nodes outlived their launcher by 2 s: {:?}",
            pids.iter().filter(|&&p| alive(p)).collect::<Vec<_>>()
        );
        std::thread::sleep(Duration::from_millis(20));
    }
    let incomplete = dir.path().join("out/run.incomplete.mcap");
    let n = payloads(&incomplete, "/hot_spot_stress").len();
    assert!(n > 100, "only {n} messages kept");
    // The next run removes what the killed one left in shared memory.
    let next = dir.path().join("again");
    std::fs::create_dir_all(&next).unwrap();
    let again = Scene {
        messages: 10,
        ..Default::default()
    }
    .write(&next);
    assert_ok(&run_brash(dir.path(), &["run", again.to_str().unwrap()]));
    assert_no_shared_memory_left(launcher_pid);
}

/// A process that has exited but not been reaped by its (new) parent yet.
fn is_zombie(pid: i32) -> bool {
    std::fs::read_to_string(format!("/proc/{pid}/stat"))
        .map(|s| {
            s.rsplit(')')
                .next()
                .is_some_and(|rest| rest.trim_start().starts_with('Z'))
        })
        .unwrap_or(true)
}
