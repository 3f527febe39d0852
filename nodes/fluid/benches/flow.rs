//! Fluid benchmark (issue 6), a bench binary: `cargo bench -p brash-fluid --bench flow`.
//!
//! The 120 m ship (`cargo-120m`) at 10 kn (Fr 0.15, waves on) and 6 kn (Fr 0.09, waves off):
//!
//! 1. the panel solve against the number of panels, with the bow's surface rise and the water
//!    speed beside the shoulder against the finest panelling (speed against error);
//! 2. the grid: build time and interpolation error against direct evaluation as the spacing is
//!    halved, and the cost of one flow evaluation, direct against the grid.
//!
//! Medians of 3 where a time is short. Prints Markdown tables for BENCHMARKS.md.

use std::time::Instant;

use brash_fluid::body::HullPanelling;
use brash_fluid::node::{FluidParams, GridParams, KNOT_M_S, grid_box, ship_flow};
use brash_fluid::ship::ShipFlow;
use brash_hull::HullParams;

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn main() {
    let hull = HullParams::ice_class_cargo_120m();
    let stem = hull.stem_x_m(hull.draught_m) - 0.5 * hull.length_m;
    let bow = [stem + 1.0, 0.0, 0.0];
    let shoulder = [20.0, 0.5 * hull.breadth_m + 2.0, -1.0];
    println!("## Panel solve (double body, waves off), 10 kn\n");
    println!(
        "| panels (stations × levels, across) | solve s | bow rise ζ (m) | speed beside the shoulder / U | Δ bow rise vs finest | Δ speed vs finest |"
    );
    println!("|---|---|---|---|---|---|");
    let speed = 10.0 * KNOT_M_S;
    let mut rows = Vec::new();
    for (stations, levels, across) in [(30, 3, 4), (60, 6, 8), (120, 12, 16)] {
        let panels = HullPanelling {
            stations,
            levels,
            across,
        };
        let t0 = Instant::now();
        let flow = ShipFlow::new(&hull, speed, 9.81, panels, None).expect("flow");
        let solve = t0.elapsed().as_secs_f64();
        let rise = flow.at(bow).elevation_m;
        let v = flow.at(shoulder).velocity_m_s;
        let beside = ((v[0] - speed).powi(2) + v[1].powi(2) + v[2].powi(2)).sqrt() / speed;
        rows.push((
            flow.potential().body().panels.len(),
            panels,
            solve,
            rise,
            beside,
        ));
    }
    let (_, _, _, rise_f, beside_f) = *rows.last().unwrap();
    for (n, p, solve, rise, beside) in &rows {
        println!(
            "| {n} ({} × {}, {}) | {solve:.2} | {rise:.4} | {beside:.4} | {:.2e} | {:.2e} |",
            p.stations,
            p.levels,
            p.across,
            (rise - rise_f).abs(),
            (beside - beside_f).abs()
        );
    }
    for knots in [10.0, 6.0] {
        let speed = knots * KNOT_M_S;
        println!(
            "\n## The grid at {knots} kn (Fr {:.3})\n",
            speed / (9.81 * hull.length_m).sqrt()
        );
        println!(
            "| spacing (m) | nodes | build s | where | max |Δu|/U | rms |Δu|/U | max |Δζ| (m) | direct µs/point | grid µs/point |"
        );
        println!("|---|---|---|---|---|---|---|---|---|");
        let params = FluidParams::default();
        for factor in [2.0, 1.0, 0.5] {
            let base = [
                hull.length_m / 120.0,
                hull.breadth_m / 20.0,
                hull.draught_m / 8.0,
            ];
            let spacing = base.map(|s| s * factor);
            let grid = grid_box(
                &hull,
                &GridParams {
                    spacing_m: Some(spacing),
                    ..GridParams::default()
                },
            )
            .expect("grid");
            let flow = ship_flow(&params, &hull, speed, &grid).expect("flow");
            let t0 = Instant::now();
            let sampled = flow.sample_grid(grid);
            let build = t0.elapsed().as_secs_f64();
            let accuracy = flow.interpolation_error(&sampled, 200);
            // The cost of one evaluation, timed over many (the error sample's timings are
            // too short to trust): direct at 200 points, the grid at 10⁶.
            let points: Vec<[f64; 3]> = (0..200)
                .map(|k| {
                    let f = k as f64 / 200.0;
                    [-60.0 + 130.0 * f, 11.0 + 8.0 * f, -0.3 - 2.0 * f]
                })
                .collect();
            let direct = median(
                (0..3)
                    .map(|_| {
                        let t0 = Instant::now();
                        let s: f64 = points.iter().map(|&p| flow.at(p).velocity_m_s[0]).sum();
                        std::hint::black_box(s);
                        t0.elapsed().as_secs_f64() / points.len() as f64
                    })
                    .collect(),
            );
            let interpolated = median(
                (0..3)
                    .map(|_| {
                        let t0 = Instant::now();
                        let mut s = 0.0;
                        for k in 0..1_000_000 {
                            s += sampled.sample(points[k % points.len()]).velocity_m_s[0];
                        }
                        std::hint::black_box(s);
                        t0.elapsed().as_secs_f64() / 1e6
                    })
                    .collect(),
            );
            for (place, e) in [("away", accuracy.away), ("next to the hull", accuracy.near)] {
                println!(
                    "| {:.3} × {:.3} × {:.3} | {} | {build:.2} | {place} | {:.4} | {:.4} | {:.4} | {:.0} | {:.3} |",
                    spacing[0],
                    spacing[1],
                    spacing[2],
                    grid.len(),
                    e.max_velocity_over_speed,
                    e.rms_velocity_over_speed,
                    e.max_elevation_m,
                    direct * 1e6,
                    interpolated * 1e6
                );
            }
        }
    }
}
