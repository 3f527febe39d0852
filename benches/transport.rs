//! Transport benchmarks (a bench binary, `cargo bench --bench transport`):
//!
//! 1. Channel throughput and latency for 1 KiB and 5 MiB messages between two processes over
//!    brash's iceoryx2 channels (lossless, backpressure), side by side with a crossbeam channel
//!    between two threads of one process.
//! 2. Recorder overhead: the same source → sink run with recording on and off (goal ≤ 1.10).
//!
//! Results are printed as a Markdown table for BENCHMARKS.md. Medians of repeated runs; the
//! machine is shared, so compare ratios from one run.
//!
//! The binary is also its own node program: the launcher starts it with `--plan … --node …`.

use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::{Duration, Instant};

use brash_launch::{ChannelPlan, NodeLaunch, NodePlan, Overflow, Plan, RecordMode, RecordPlan};
use brash_runtime::{NodeContext, RuntimeError, Wake, run_node};
use brash_schemas::MessageType;
use brash_schemas::messages::ParticleState;
use serde::Deserialize;

const ITEM: usize = std::mem::size_of::<ParticleState>();

fn monotonic_ns() -> f64 {
    let mut ts = libc::timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: a valid clock id and a valid pointer.
    unsafe { libc::clock_gettime(libc::CLOCK_MONOTONIC, &mut ts) };
    ts.tv_sec as f64 * 1e9 + ts.tv_nsec as f64
}

#[derive(Deserialize)]
struct BenchParams {
    messages: u64,
    items: usize,
    #[serde(default)]
    report: Option<PathBuf>,
    /// Wall time between two messages, µs (0 = as fast as possible).
    #[serde(default)]
    period_us: u64,
}

fn producer(ctx: &mut NodeContext) -> Result<(), RuntimeError> {
    let p: BenchParams = ctx.params()?;
    let mut out = ctx.output::<ParticleState>("bench")?;
    if ctx.start()? == Wake::Stop {
        return Ok(());
    }
    let t0 = Instant::now();
    for step in 0..p.messages {
        if p.period_us > 0 {
            let due = Duration::from_micros(p.period_us * step);
            if let Some(w) = due.checked_sub(t0.elapsed()) {
                std::thread::sleep(w);
            }
        }
        let stamp = monotonic_ns();
        out.send_from_fn(step, step as f64 * 1e-3, p.items, |i| ParticleState {
            particle_id: i as u64,
            position_m: [stamp, 0.0, 0.0],
            ..Default::default()
        })?;
    }
    out.end_of_stream()
}

fn consumer(ctx: &mut NodeContext) -> Result<(), RuntimeError> {
    let p: BenchParams = ctx.params()?;
    let mut input = ctx.input::<ParticleState>("bench")?;
    if ctx.start()? == Wake::Stop {
        return Ok(());
    }
    let mut latencies = Vec::with_capacity(p.messages as usize);
    let (mut first, mut last) = (None, Instant::now());
    while !input.is_finished() {
        if ctx.wait()? == Wake::Stop {
            return Ok(());
        }
        while let Some(m) = input.try_recv()? {
            if m.is_end_of_stream() {
                break;
            }
            let now = monotonic_ns();
            latencies.push(now - m.items()[0].position_m[0]);
            first.get_or_insert_with(Instant::now);
            last = Instant::now();
        }
    }
    if let Some(path) = p.report {
        let secs = first.map(|f| (last - f).as_secs_f64()).unwrap_or(0.0);
        latencies.sort_by(f64::total_cmp);
        let q = |f: f64| latencies[((latencies.len() - 1) as f64 * f) as usize] * 1e-3;
        std::fs::write(
            path,
            format!("{} {} {} {}", latencies.len(), secs, q(0.5), q(0.99)),
        )
        .unwrap();
    }
    Ok(())
}

fn bench_plan(dir: &Path, messages: u64, items: usize, period_us: u64, record: bool) -> Plan {
    let exe = std::env::current_exe().unwrap();
    let report = dir.join("report.txt");
    let params = serde_json::json!({ "messages": messages, "items": items, "report": report, "period_us": period_us });
    let node = |name: &str, inputs: Vec<String>, outputs: Vec<String>| NodePlan {
        name: name.into(),
        launch: NodeLaunch::Program(exe.clone()),
        inputs,
        outputs,
        params: params.clone(),
    };
    let mut consumers = vec!["bench_sub".to_string()];
    let mut nodes = vec![
        node("bench_pub", vec![], vec!["bench".into()]),
        node("bench_sub", vec!["bench".into()], vec![]),
    ];
    let mode = if record {
        RecordMode::Exact
    } else {
        RecordMode::Off
    };
    if record {
        consumers.push("recorder".into());
        nodes.push(NodePlan {
            name: "recorder".into(),
            launch: NodeLaunch::Builtin("recorder".into()),
            inputs: vec!["bench".into()],
            outputs: vec![],
            params: serde_json::json!({}),
        });
    }
    Plan {
        launch_path: dir.join("bench.toml"),
        launch_text: String::new(),
        name: "bench".into(),
        seed: 0,
        duration_s: messages as f64 * 1e-3,
        output: record.then(|| dir.join("bench.mcap")),
        run_id: 1,
        scene: None,
        base_dir: Default::default(),
        nodes,
        channels: vec![ChannelPlan {
            name: "bench".into(),
            message: MessageType::ParticleState,
            producer: "bench_pub".into(),
            consumers,
            buffer: 16,
            history: 0,
            overflow: Overflow::Block,
            record: RecordPlan {
                mode,
                decimate: 1,
                view_max_objects: 1,
                view_decimate: 1,
            },
            max_items: items as u32,
        }],
    }
}

/// One multi-process run; returns (messages/s, p50 µs, p99 µs, wall s).
fn iceoryx_run(items: usize, messages: u64, period_us: u64) -> (f64, f64, f64) {
    let dir = tempfile::tempdir().unwrap();
    let plan = bench_plan(dir.path(), messages, items, period_us, false);
    brash::launcher::run_plan(&plan, &brash::launcher::Options::default()).unwrap();
    let text = std::fs::read_to_string(dir.path().join("report.txt")).unwrap();
    let v: Vec<f64> = text.split(' ').map(|x| x.parse().unwrap()).collect();
    assert_eq!(v[0] as u64, messages, "lost messages");
    ((messages - 1) as f64 / v[1], v[2], v[3])
}

/// The same in one process over a bounded crossbeam channel (buffer 16), payload built in place
/// in a fresh Vec per message (a move, no copy, through the channel).
fn crossbeam_run(items: usize, messages: u64, period_us: u64) -> (f64, f64, f64) {
    let (tx, rx) = crossbeam_channel::bounded::<Vec<ParticleState>>(16);
    let consumer = std::thread::spawn(move || {
        let mut lat = Vec::new();
        let (mut first, mut last) = (None, Instant::now());
        for m in rx {
            lat.push(monotonic_ns() - m[0].position_m[0]);
            first.get_or_insert_with(Instant::now);
            last = Instant::now();
        }
        lat.sort_by(f64::total_cmp);
        (lat, first.map(|f| (last - f).as_secs_f64()).unwrap_or(0.0))
    });
    let t0 = Instant::now();
    for step in 0..messages {
        if period_us > 0
            && let Some(w) = Duration::from_micros(period_us * step).checked_sub(t0.elapsed())
        {
            std::thread::sleep(w);
        }
        let stamp = monotonic_ns();
        let v: Vec<ParticleState> = (0..items)
            .map(|i| ParticleState {
                particle_id: i as u64,
                position_m: [stamp, 0.0, 0.0],
                ..Default::default()
            })
            .collect();
        tx.send(v).unwrap();
    }
    drop(tx);
    let (lat, secs) = consumer.join().unwrap();
    let q = |f: f64| lat[((lat.len() - 1) as f64 * f) as usize] * 1e-3;
    ((messages - 1) as f64 / secs, q(0.5), q(0.99))
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn recorder_overhead(repeats: usize, messages: u64, period_us: u64) -> (f64, f64) {
    let mut on = Vec::new();
    let mut off = Vec::new();
    for _ in 0..repeats {
        for record in [false, true] {
            let dir = tempfile::tempdir().unwrap();
            let plan = bench_plan(dir.path(), messages, 10, period_us, record);
            let t0 = Instant::now();
            brash::launcher::run_plan(&plan, &brash::launcher::Options::default()).unwrap();
            let wall = t0.elapsed().as_secs_f64();
            if record {
                on.push(wall)
            } else {
                off.push(wall)
            }
        }
    }
    (median(off), median(on))
}

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    if args.iter().any(|a| a == "--plan") {
        let node = args
            .iter()
            .skip_while(|a| *a != "--node")
            .nth(1)
            .cloned()
            .unwrap_or_default();
        return match node.as_str() {
            "bench_pub" => run_node(args, producer),
            _ => run_node(args, consumer),
        };
    }
    if args.iter().any(|a| a == "--list") {
        return ExitCode::SUCCESS;
    }
    let quick = std::env::var("BRASH_BENCH_QUICK").is_ok();
    let repeats = if quick { 1 } else { 5 };
    println!("| message | transport | messages/s | GB/s | p50 latency µs | p99 latency µs |");
    println!("|---|---|---|---|---|---|");
    for (label, bytes, messages) in [("1 KiB", 1024, 20_000u64), ("5 MiB", 5 << 20, 400u64)] {
        let items = bytes / ITEM;
        let messages = if quick { messages / 10 } else { messages };
        // Throughput: as fast as possible. Latency: paced at 1 kHz / 50 Hz so queues stay empty.
        let period = if bytes > 1 << 20 { 20_000 } else { 1_000 };
        for (name, f) in [
            (
                "iceoryx2, 2 processes",
                iceoryx_run as fn(usize, u64, u64) -> (f64, f64, f64),
            ),
            ("crossbeam, 2 threads", crossbeam_run),
        ] {
            let thr = median((0..repeats).map(|_| f(items, messages, 0).0).collect());
            let paced: Vec<_> = (0..repeats)
                .map(|_| f(items, messages.min(2000), period))
                .collect();
            let p50 = median(paced.iter().map(|r| r.1).collect());
            let p99 = median(paced.iter().map(|r| r.2).collect());
            let gbs = thr * (items * ITEM) as f64 / 1e9;
            println!(
                "| {label} ({items} × {ITEM} B) | {name} | {thr:.0} | {gbs:.2} | {p50:.1} | {p99:.1} |"
            );
        }
    }
    // SAFETY: single-threaded at this point; the launcher reads it when starting built-in nodes.
    unsafe { std::env::set_var("BRASH_EXE", env!("CARGO_BIN_EXE_brash")) };
    println!();
    println!(
        "| recorder overhead (source → sink, 10 items = 1.0 KiB per message) | recording off, s | on, s | ratio |"
    );
    println!("|---|---|---|---|");
    let n = if quick { 500 } else { 3000 };
    for (label, period) in [
        ("paced at 1 kHz (a coupling-rate channel)", 1000),
        ("as fast as possible (worst case)", 0),
    ] {
        let (off, on) = recorder_overhead(repeats, n, period);
        println!(
            "| {n} messages, {label} | {off:.3} | {on:.3} | {:.3} |",
            on / off
        );
    }
    ExitCode::SUCCESS
}
