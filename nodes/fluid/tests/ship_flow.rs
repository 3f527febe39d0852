//! The flow around the small hull of `launch/channel-small-potential.toml` (12 m × 3 m × 1 m at 6 kn,
//! Fr 0.28): the double-body flow, its waves, and the grid the coupler reads — its
//! interpolation error against direct evaluation as the grid is refined (a table).

use std::time::Instant;

use brash_fluid::body::HullPanelling;
use brash_fluid::node::{GridParams, KNOT_M_S, grid_box};
use brash_fluid::ship::{ShipFlow, WaveSettings};
use brash_hull::HullParams;

/// The hull of the small potential-flow scene, read from its launch file (the DEM node's
/// `scene.hull_params`), so the test and the scene see the same ship.
fn small_hull() -> HullParams {
    let launch = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../launch/channel-small-potential.toml");
    let plan = brash_launch::load(&launch).expect("launch file loads");
    let dem = plan
        .nodes
        .iter()
        .find(|n| n.name == "dem")
        .expect("a dem node");
    serde_json::from_value(dem.params["scene"]["hull_params"].clone()).expect("hull_params")
}

/// Waves down to half the transverse wavelength (6.1 m at 6 kn), from the forebody.
fn waves(reach_m: f64) -> WaveSettings {
    WaveSettings {
        shortest_wavelength_m: 3.05,
        reach_m,
        forebody_only: true,
    }
}

#[test]
fn the_hull_flow_stagnates_at_the_bow_speeds_up_alongside_and_makes_waves() {
    let hull = small_hull();
    let u = 6.0 * KNOT_M_S;
    let flow = ShipFlow::new(&hull, u, 9.81, HullPanelling::default(), Some(waves(20.0))).unwrap();
    assert!(flow.froude() > 0.25);
    // Just ahead of the stem at the waterline: the water is pushed ahead (moves with the ship)
    // and the surface rises, towards the stagnation height U²/2g (the stem is a 30° wedge, so
    // it does not reach it).
    let stem = hull.stem_x_m(hull.draught_m) - 0.5 * hull.length_m;
    let ahead = flow.at([stem + 0.05, 0.0, -0.1]);
    assert!(ahead.velocity_m_s[0] > 0.1 * u, "{ahead:?}");
    let rise = flow.at([stem + 0.05, 0.0, 0.0]).elevation_m;
    assert!(
        rise > 0.3 * u * u / 19.62 && rise < 1.2 * u * u / 19.62,
        "{rise}"
    );
    // Beside the parallel mid-body the water streams aft (relative to the earth) and the
    // surface dips.
    let side = flow.at([0.0, 0.5 * hull.breadth_m + 0.1, -0.2]);
    assert!(
        side.velocity_m_s[0] < 0.0 && side.elevation_m < 0.0,
        "{side:?}"
    );
    // The double body's flow is divergence free (velocity gradient traceless) off the hull.
    let g = side.gradient_1_s;
    assert!((g[0][0] + g[1][1] + g[2][2]).abs() < 1e-4, "{g:?}");
    // Behind the ship, the waves.
    let wake = flow.at([-0.5 * hull.length_m - 10.0, 2.0, 0.0]);
    assert!(wake.elevation_m.abs() > 1e-3, "{wake:?}");
}

#[test]
fn the_grid_interpolation_error_falls_as_the_grid_is_refined() {
    let hull = small_hull();
    let u = 6.0 * KNOT_M_S;
    let flow = ShipFlow::new(&hull, u, 9.81, HullPanelling::default(), Some(waves(25.0))).unwrap();
    println!(
        "| spacing (m) | nodes | build (s) | where | max |Δu|/U | rms |Δu|/U | max |Δζ| (m) | peak |ζ| (m) | direct (µs/point) | grid (µs/point) |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|");
    let mut rms = Vec::new();
    for spacing in [[0.4, 0.3, 0.25], [0.2, 0.15, 0.125]] {
        let params = GridParams {
            ahead_m: Some(2.0),
            behind_m: Some(2.0),
            beside_m: Some(3.0),
            depth_m: Some(1.0),
            above_m: Some(0.0),
            spacing_m: Some(spacing),
        };
        let b = grid_box(&hull, &params).unwrap();
        let t0 = Instant::now();
        let grid = flow.sample_grid(b);
        let build = t0.elapsed().as_secs_f64();
        let accuracy = flow.interpolation_error(&grid, 60);
        for (place, e) in [("away", accuracy.away), ("next to the hull", accuracy.near)] {
            println!(
                "| {spacing:?} | {} | {build:.2} | {place} | {:.4} | {:.4} | {:.4} | {:.4} | {:.0} | {:.2} |",
                b.len(),
                e.max_velocity_over_speed,
                e.rms_velocity_over_speed,
                e.max_elevation_m,
                e.peak_elevation_m,
                e.direct_s_per_point * 1e6,
                e.grid_s_per_point * 1e6
            );
        }
        rms.push(accuracy.away.rms_velocity_over_speed);
    }
    assert!(rms[1] < 0.6 * rms[0], "{rms:?}");
    assert!(rms[1] < 0.015, "{rms:?}");
}

/// The same hull, speed, grid and thread count give the same bits (every node is computed on
/// its own, the panel rows too; faer's parallel LU blocks by the thread count, so one thread and
/// two agree to rounding only — that difference is bounded here).
#[test]
fn the_flow_grid_is_deterministic_for_a_thread_count() {
    let hull = small_hull();
    let build = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            let flow = ShipFlow::new(
                &hull,
                6.0 * KNOT_M_S,
                9.81,
                HullPanelling::default(),
                Some(waves(20.0)),
            )
            .unwrap();
            let params = GridParams {
                spacing_m: Some([0.5, 0.4, 0.3]),
                ..GridParams::default()
            };
            flow.sample_grid(grid_box(&hull, &params).unwrap())
                .nodes()
                .to_vec()
        })
    };
    let (a, b, c) = (build(1), build(2), build(2));
    assert!(b == c, "two runs on two threads differ");
    let worst = a
        .iter()
        .zip(&b)
        .flat_map(|(p, q)| (0..3).map(move |k| (p.velocity_m_s[k] - q.velocity_m_s[k]).abs()))
        .fold(0.0, f64::max);
    println!("one thread against two: largest velocity difference {worst:.2e} m/s");
    assert!(worst < 1e-9, "{worst}");
}
