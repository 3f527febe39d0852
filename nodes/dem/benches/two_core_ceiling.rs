//! What two threads can gain on this machine at best, for the settling benchmark's 2-thread goal
//! (issue 4: ≥ 1.8×): two kinds of perfectly parallel work, each thread on its own data, no
//! sharing and no synchronisation but the final join, timed on 1 and on 2 threads.
//!
//! * `compute`: a chain of dependent floating-point operations on registers (no memory
//!   traffic) — what the cores themselves give;
//! * `stream`: y += a x over 24 MB of arrays per thread, 200 sweeps (the settling scene's spheres and pairs
//!   are about 20 MB) — what the memory system gives.
//!
//! `cargo bench -p brash-dem --bench two_core_ceiling [-- ROUNDS]` (default 5); prints every
//! round and the medians of the 2-thread/1-thread throughput ratios.

use std::hint::black_box;
use std::sync::{Arc, Barrier};
use std::time::Instant;

/// Seconds for `threads` threads to each run `work` once: `work` sets up its data, waits at
/// the barrier and returns how long its timed part took; the slowest thread counts.
fn timed(threads: usize, work: fn(&Barrier) -> f64) -> f64 {
    let barrier = Arc::new(Barrier::new(threads));
    let handles: Vec<_> = (0..threads)
        .map(|_| {
            let b = Arc::clone(&barrier);
            std::thread::spawn(move || work(&b))
        })
        .collect();
    handles
        .into_iter()
        .map(|h| h.join().expect("worker"))
        .fold(0.0, f64::max)
}

/// 4·10⁸ dependent multiply-adds and square roots in four independent chains.
fn compute(start: &Barrier) -> f64 {
    start.wait();
    let t0 = Instant::now();
    let mut x = [1.0f64, 1.1, 1.2, 1.3];
    for _ in 0..100_000_000u64 {
        for v in x.iter_mut() {
            *v = (*v * 0.999_999 + 1e-9).sqrt() + 0.5;
        }
    }
    black_box(x);
    t0.elapsed().as_secs_f64()
}

/// 200 sweeps of y += a x over two 12 MB arrays (touched before the clock starts).
fn stream(start: &Barrier) -> f64 {
    let n = 1_500_000;
    let x = vec![1.0f64; n];
    let mut y = vec![0.0f64; n];
    start.wait();
    let t0 = Instant::now();
    for sweep in 0..200 {
        let a = black_box(1e-3 * sweep as f64);
        for (y, x) in y.iter_mut().zip(&x) {
            *y += a * x;
        }
        black_box(&mut y);
    }
    t0.elapsed().as_secs_f64()
}

/// The median of `v` (not empty).
fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn main() {
    let rounds: usize = std::env::args()
        .skip(1)
        .find_map(|a| a.parse().ok())
        .unwrap_or(5);
    for (name, work) in [
        ("compute", compute as fn(&Barrier) -> f64),
        ("stream", stream),
    ] {
        let mut ratios = Vec::new();
        for round in 1..=rounds {
            let one = timed(1, work);
            let two = timed(2, work);
            // Throughput on 2 threads over 1: twice the work in `two` seconds against `one`.
            let ratio = 2.0 * one / two;
            println!(
                "round {round}: {name:8} 1 thread {one:.3} s, 2 threads {two:.3} s: {ratio:.2}x"
            );
            ratios.push(ratio);
        }
        println!(
            "{name}: 2-thread speed-up {:.2}x (median of {rounds})",
            median(ratios)
        );
    }
}
