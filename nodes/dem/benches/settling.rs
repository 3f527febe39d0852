//! DEM benchmark (issue 4): 50 000 spheres settling in a 20 m box (R = 0.25 m, ρ = 910 kg/m³,
//! E = 5e7 Pa, ν = 0.3, e = 0.3, μ = 0.2, dt = 2e-4 s, Hertz with tangential history), on 1 and
//! 2 threads, side by side with LIGGGHTS running the same scene (`settling.liggghts`) when the
//! Debian `liggghts` is installed.
//!
//! `cargo bench -p brash-dem --bench settling [-- STEPS [--rounds R]]` (default 2000 steps,
//! one round; the spheres fall from a simple-cubic lattice of 37³ sites spaced 0.54 m and pile
//! on the floor). Each round runs brash on 1 thread, LIGGGHTS on 1 process, brash on 2 threads,
//! LIGGGHTS on 2 processes; prints every run and the medians of the rates and of the rounds'
//! ratios; record them in BENCHMARKS.md. `-- STEPS THREADS [--per-step]`: brash alone (the
//! steps in one stepper call, or one call each). `--skin S`: both codes' Verlet skin, m (0.05 by
//! default; it changes only the speed).

use std::process::Command;
use std::time::Instant;

use brash_dem::material::Material;
use brash_dem::particles::Ice;
use brash_dem::system::{SceneSettings, Spheres, Stepper, Wall};

const SIDE: usize = 37;
const SPACING: f64 = 0.54;
const RADIUS: f64 = 0.25;
const BOX: f64 = 20.0;

fn scene() -> (Spheres, SceneSettings) {
    let mut s = Spheres::default();
    for k in 0..SIDE {
        for j in 0..SIDE {
            for i in 0..SIDE {
                let c = |n: usize| 0.27 + SPACING * n as f64;
                s.push([c(i), c(j), c(k)], RADIUS);
            }
        }
    }
    let wall = |p: [f64; 3], n: [f64; 3]| Wall {
        point_m: p,
        normal: n,
    };
    let settings = SceneSettings {
        material: Material {
            young_pa: 5e7,
            poisson: 0.3,
            density_kg_m3: 910.0,
        },
        // LIGGGHTS walls take the particle material (one atom type): the same here.
        wall: Material {
            young_pa: 5e7,
            poisson: 0.3,
            density_kg_m3: 910.0,
        },
        restitution: 0.3,
        friction: 0.2,
        rolling_friction: 0.0,
        gravity_m_s2: [0.0, 0.0, -9.81],
        walls: vec![
            wall([0.0; 3], [1.0, 0.0, 0.0]),
            wall([BOX, 0.0, 0.0], [-1.0, 0.0, 0.0]),
            wall([0.0; 3], [0.0, 1.0, 0.0]),
            wall([0.0, BOX, 0.0], [0.0, -1.0, 0.0]),
            wall([0.0; 3], [0.0, 0.0, 1.0]),
            wall([0.0, 0.0, BOX], [0.0, 0.0, -1.0]),
        ],
        dt_s: 2e-4,
    };
    (s, settings)
}

/// Particle-steps per second of `steps` steps on `threads` threads, and the final kinetic energy
/// (a cross-check that both codes did the same thing). The steps are taken in one call
/// ([`Stepper::advance_steps`]), or one call each if `per_step` (the same states, each free
/// sphere read twice a step: to measure what taking them in one call gains).
fn brash(threads: usize, steps: usize, skin_m: f64, per_step: bool) -> (f64, f64, usize) {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap();
    pool.install(|| {
        let (s, settings) = scene();
        let mut ice = Ice::from_spheres(s);
        let mut stepper = Stepper::new(&settings);
        stepper.skin_ratio = skin_m / RADIUS;
        // Energies at the rate LIGGGHTS prints them (thermo 500), and at the end.
        stepper.energy_interval = 500;
        let t0 = Instant::now();
        if per_step {
            for _ in 0..steps - 1 {
                stepper.advance(&mut ice, None, &settings);
            }
        } else {
            stepper.advance_steps(&mut ice, None, &settings, steps - 1, |_| {});
        }
        stepper.energy_interval = 1;
        stepper.advance(&mut ice, None, &settings);
        let wall = t0.elapsed().as_secs_f64();
        let s = &ice.spheres;
        let contacts = stepper.contact_count();
        eprintln!(
            "  ({} pair-list rebuilds, {} chunks stolen, {} of them finished by the thief)",
            stepper.pair_list_rebuilds(),
            stepper.stolen_chunks(),
            stepper.handed_chunks()
        );
        (
            (s.len() * steps) as f64 / wall,
            stepper.energy.kinetic,
            contacts,
        )
    })
}

/// LIGGGHTS on `procs` MPI processes: particle-steps per second from its "Loop time", and the
/// kinetic energy of its last thermo line.
fn liggghts(procs: usize, steps: usize, skin_m: f64) -> Option<(f64, f64)> {
    let dir = std::env::temp_dir().join(format!("brash-liggghts-{}", std::process::id()));
    std::fs::create_dir_all(&dir).ok()?;
    let script = include_str!("settling.liggghts")
        .replace("STEPS", &steps.to_string())
        .replace("SKIN", &skin_m.to_string());
    std::fs::write(dir.join("in.settling"), script).ok()?;
    let out = if procs == 1 {
        Command::new("liggghts")
            .args(["-in", "in.settling"])
            .current_dir(&dir)
            .output()
            .ok()?
    } else {
        Command::new("mpirun")
            .args(["--allow-run-as-root", "--oversubscribe", "-np"])
            .arg(procs.to_string())
            .args(["liggghts", "-in", "in.settling"])
            .current_dir(&dir)
            .output()
            .ok()?
    };
    let text = String::from_utf8_lossy(&out.stdout);
    let lines: Vec<&str> = text.lines().collect();
    let at = lines.iter().position(|l| l.starts_with("Loop time of"))?;
    let ke: f64 = lines[..at]
        .iter()
        .rev()
        .find_map(|l| l.split_whitespace().nth(2)?.parse().ok())?;
    let line = lines[at];
    // "Loop time of T on P procs for N steps with M atoms"
    let w: Vec<&str> = line.split_whitespace().collect();
    let t: f64 = w.get(3)?.parse().ok()?;
    let n: f64 = w.get(8)?.parse().ok()?;
    let atoms: f64 = w.get(11)?.parse().ok()?;
    Some((atoms * n / t, ke))
}

/// The median of `v` (not empty).
fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    // `--rounds R`: R rounds, each brash and LIGGGHTS side by side (the machine is shared and
    // its speed drifts: medians over alternating runs).
    let option = |name: &str| {
        let k = args.iter().position(|a| a == name)?;
        args.get(k + 1)?.parse::<f64>().ok()
    };
    let rounds = option("--rounds").map_or(1, |r| r as usize);
    // `--skin S`: the Verlet skin of both codes, m (0.05 by default).
    let skin = option("--skin").unwrap_or(0.05);
    let plain: Vec<usize> = args
        .iter()
        .enumerate()
        .filter(|(k, _)| *k == 0 || !args[*k - 1].starts_with("--"))
        .filter_map(|(_, a)| a.parse().ok())
        .collect();
    let steps = plain.first().copied().unwrap_or(2000);
    println!(
        "settling: {} spheres, {steps} steps of 2e-4 s, Verlet skin {skin} m",
        SIDE * SIDE * SIDE
    );
    // `-- 1` (or `-- 2`) after the step count: brash alone on that many threads, no peer (for
    // comparing two builds side by side); with `--per-step`, one stepper call per step.
    if let Some(&threads) = plain.get(1) {
        let per_step = args.iter().any(|a| a == "--per-step");
        let (rate, ke, _) = brash(threads, steps, skin, per_step);
        let how = if per_step {
            "one call per step"
        } else {
            "one call"
        };
        println!(
            "brash     {threads} thread(s), {how}: {rate:.4e} particle-steps/s (kinetic energy at the end {ke:.6e} J)"
        );
        return;
    }
    // Per round: brash on 1 thread, LIGGGHTS on 1 process, brash on 2, LIGGGHTS on 2.
    let mut rows: Vec<[Option<f64>; 4]> = Vec::new();
    for round in 1..=rounds {
        let mut row = [None; 4];
        for (k, threads) in [1usize, 2].into_iter().enumerate() {
            let (rate, ke, contacts) = brash(threads, steps, skin, false);
            println!(
                "round {round}: brash     {threads} thread(s):   {rate:.4e} particle-steps/s (kinetic energy at the end {ke:.6e} J, {contacts} contacts)"
            );
            row[2 * k] = Some(rate);
            match liggghts(threads, steps, skin) {
                Some((rate, ke)) => {
                    println!(
                        "round {round}: LIGGGHTS  {threads} process(es): {rate:.4e} particle-steps/s (kinetic energy at the end {ke:.6e} J)"
                    );
                    row[2 * k + 1] = Some(rate);
                }
                None => println!(
                    "LIGGGHTS: not found or failed (apt-get install liggghts); brash figures only"
                ),
            }
        }
        rows.push(row);
    }
    let column = |c: usize| -> Option<f64> {
        let v: Option<Vec<f64>> = rows.iter().map(|r| r[c]).collect();
        v.map(median)
    };
    let ratio = |a: usize, b: usize| -> Option<f64> {
        let v: Option<Vec<f64>> = rows.iter().map(|r| Some(r[a]? / r[b]?)).collect();
        v.map(median)
    };
    println!("medians over {rounds} round(s):");
    let (b1, b2) = (column(0).unwrap_or(0.0), column(2).unwrap_or(0.0));
    println!("  brash 1 thread {b1:.4e}, 2 threads {b2:.4e} particle-steps/s");
    if let Some(s) = ratio(2, 0) {
        println!("  brash 2-thread speed-up: {s:.2}x (median of the rounds' ratios)");
    }
    if let (Some(l1), Some(l2)) = (column(1), column(3)) {
        println!("  LIGGGHTS 1 process {l1:.4e}, 2 processes {l2:.4e} particle-steps/s");
        println!(
            "  LIGGGHTS 2-process speed-up: {:.2}x",
            ratio(3, 1).unwrap_or(f64::NAN)
        );
        println!(
            "  brash / LIGGGHTS: {:.2}x on 1 core, {:.2}x on 2 (medians of the rounds' ratios)",
            ratio(0, 1).unwrap_or(f64::NAN),
            ratio(2, 3).unwrap_or(f64::NAN)
        );
    }
}
