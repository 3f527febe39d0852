//! Rainflow counting throughput and streaming memory (`cargo bench -p brash-fatigue --bench
//! rainflow`), side by side in one run with pyLife's FourPointDetector and the Python `rainflow`
//! package when a Python with them is given in BRASH_BENCH_PYTHON (see BENCHMARKS.md).
//!
//! Series: 10⁷ samples of white noise, and of a realistic stress history (the reference
//! synthetic hot-spot stress HS4 of recordings/reference, tiled). Single thread. Medians.

use std::process::Command;
use std::time::Instant;

use brash_fatigue::rainflow::{CountSettings, Method, RainflowCounter, Residue};

fn white_noise(n: usize) -> Vec<f64> {
    let mut x = 0x2545_f491_4f6c_dd1d_u64;
    (0..n)
        .map(|_| {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            (x >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        })
        .collect()
}

fn realistic(n: usize) -> Vec<f64> {
    let csv = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../recordings/reference/synthetic-hs-stress.csv"
    ))
    .expect("recordings/reference/synthetic-hs-stress.csv");
    let hs4: Vec<f64> = csv
        .lines()
        .skip(1)
        .map(|l| l.rsplit(',').next().unwrap().parse().unwrap())
        .collect();
    hs4.iter().cycle().take(n).copied().collect()
}

fn count_rate(series: &[f64], settings: CountSettings, runs: usize) -> (f64, usize) {
    let mut times = Vec::new();
    let mut cycles = 0;
    for _ in 0..runs {
        let t = Instant::now();
        let mut counter = RainflowCounter::new(settings).unwrap();
        let mut n = 0usize;
        counter.push_slice(series, 0, &mut |_| n += 1);
        counter.finish(&mut |_| n += 1);
        times.push(t.elapsed().as_secs_f64());
        cycles = n;
    }
    times.sort_by(f64::total_cmp);
    (series.len() as f64 / times[runs / 2], cycles)
}

fn peak_rss_kib() -> u64 {
    let status = std::fs::read_to_string("/proc/self/status").unwrap_or_default();
    status
        .lines()
        .find_map(|l| l.strip_prefix("VmHWM:"))
        .and_then(|v| v.trim().trim_end_matches(" kB").trim().parse().ok())
        .unwrap_or(0)
}

/// Child mode: stream `n` generated samples through the counter, never storing them; print the
/// peak resident memory.
fn memory_child(n: u64) {
    let mut counter = RainflowCounter::new(CountSettings::default()).unwrap();
    let mut x = 0x9e37_79b9_7f4a_7c15_u64;
    let mut cycles = 0u64;
    let mut held = 0;
    for i in 0..n {
        x ^= x << 13;
        x ^= x >> 7;
        x ^= x << 17;
        counter.push((x >> 11) as f64, i, &mut |_| cycles += 1);
        held = held.max(counter.residue_len());
    }
    counter.finish(&mut |_| cycles += 1);
    println!("{} {} {}", peak_rss_kib(), held, cycles);
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    if let Some(i) = args.iter().position(|a| a == "--memory") {
        memory_child(args[i + 1].parse().unwrap());
        return;
    }
    if args.iter().any(|a| a == "--list") {
        return;
    }
    let quick = std::env::var("BRASH_BENCH_QUICK").is_ok();
    let n = if quick { 1_000_000 } else { 10_000_000 };
    let runs = if quick { 1 } else { 5 };
    let python = std::env::var("BRASH_BENCH_PYTHON").ok();
    println!(
        "| series ({n} samples) | counter | samples/s | ratio to pyLife | ratio to rainflow |"
    );
    println!("|---|---|---|---|---|");
    for (name, series) in [
        ("white noise", white_noise(n)),
        ("realistic stress (HS4, tiled)", realistic(n)),
    ] {
        let peers = python.as_ref().map(|py| {
            let path =
                std::env::temp_dir().join(format!("brash-rainflow-{}.f64", std::process::id()));
            let bytes: Vec<u8> = series.iter().flat_map(|v| v.to_ne_bytes()).collect();
            std::fs::write(&path, bytes).unwrap();
            let out = Command::new(py)
                .arg(concat!(
                    env!("CARGO_MANIFEST_DIR"),
                    "/benches/rainflow_peers.py"
                ))
                .arg(&path)
                .arg(runs.to_string())
                .output()
                .expect("python runs");
            let _ = std::fs::remove_file(&path);
            assert!(
                out.status.success(),
                "{}",
                String::from_utf8_lossy(&out.stderr)
            );
            let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
            (
                v["pylife_samples_per_s"].as_f64().unwrap(),
                v["rainflow_samples_per_s"].as_f64().unwrap(),
            )
        });
        for (label, settings) in [
            (
                "brash four-point, residue repeated",
                CountSettings {
                    method: Method::FourPoint,
                    residue: Residue::Repeat,
                    gate: 0.0,
                },
            ),
            (
                "brash three-point (ASTM)",
                CountSettings {
                    method: Method::ThreePoint,
                    residue: Residue::Half,
                    gate: 0.0,
                },
            ),
        ] {
            let (rate, _) = count_rate(&series, settings, runs);
            let (rp, rr) = peers
                .map(|(p, r)| (format!("{:.2}x", rate / p), format!("{:.0}x", rate / r)))
                .unwrap_or(("-".into(), "-".into()));
            println!("| {name} | {label} | {rate:.3e} | {rp} | {rr} |");
        }
        if let Some((p, r)) = peers {
            println!("| {name} | pyLife 2 FourPointDetector | {p:.3e} | 1 | |");
            println!("| {name} | rainflow 3 extract_cycles | {r:.3e} | | 1 |");
        }
    }
    println!();
    println!(
        "| streamed samples | peak RSS of the process, KiB | most turning points held | cycles |"
    );
    println!("|---|---|---|---|");
    let exe = std::env::current_exe().unwrap();
    for n in if quick {
        vec![1_000_000u64, 10_000_000]
    } else {
        vec![1_000_000u64, 100_000_000]
    } {
        let out = Command::new(&exe)
            .args(["--memory", &n.to_string()])
            .output()
            .unwrap();
        let text = String::from_utf8_lossy(&out.stdout);
        let v: Vec<&str> = text.split_whitespace().collect();
        println!("| {n} | {} | {} | {} |", v[0], v[1], v[2]);
    }
}
