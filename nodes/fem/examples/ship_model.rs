//! Builds the ship structure on the 120 m hull and reports its size, first modes and the
//! hot-spot stresses under a 1 MN ice force at the bow waterline:
//! `cargo run --release -p brash-fem --example ship_model [element_size_m]`.

use std::time::Instant;

use brash_fem::dynamics::Rayleigh;
use brash_fem::dynamics::lanczos::lowest_modes;
use brash_fem::ship::ShipStructureParams;
use brash_fem::structure::{Model, ShellNodes};
use brash_hull::HullParams;

fn main() {
    let hull = HullParams::ice_class_cargo_120m();
    let mut params = ShipStructureParams::default();
    if let Some(size) = std::env::args().nth(1).and_then(|a| a.parse().ok()) {
        params.element_size_m = size;
    }
    if std::env::args().nth(2).as_deref() == Some("small") {
        params.aft_end_m = 75.0;
        params.stiffener_spacing_m = 1.4;
        params.frame_spacing_m = 5.6;
        params.growth_ratio = 2.0;
        params.side_hot_spots.truncate(1);
        params.side_hot_spots[0].x_m = 110.0;
        params.side_hot_spots[0].z_m = 7.0;
        params.hatch.x_from_m = 77.0;
        params.hatch.x_to_m = 83.0;
    }
    let t = Instant::now();
    let ship = params.build(&hull).unwrap();
    let s = &ship.structure;
    let quads = s
        .shells
        .iter()
        .filter(|e| matches!(e.nodes, ShellNodes::Quad(_)))
        .count();
    println!(
        "{} nodes, {} quads, {} triangles, {} beams ({:.2} s to generate)",
        s.nodes.len(),
        quads,
        s.shells.len() - quads,
        s.beams.len(),
        t.elapsed().as_secs_f64()
    );
    let t = Instant::now();
    let model = Model::new(ship.structure.clone()).unwrap();
    println!(
        "{} free dofs ({:.2} s to check and build elements)",
        model.free_dofs,
        t.elapsed().as_secs_f64()
    );
    let t = Instant::now();
    let sys = model.linear_system(true, Rayleigh::NONE);
    let mass = model.free_mass_along(&sys.mass, 0);
    println!(
        "assembled in {:.2} s; free mass along x {:.1} t",
        t.elapsed().as_secs_f64(),
        mass / 1e3
    );
    let t = Instant::now();
    let modes = lowest_modes(&sys, 6, 0.0, 1e-8).unwrap();
    println!(
        "first modes (Hz): {:?} ({:.2} s, {} steps)",
        modes
            .omega_rad_s
            .iter()
            .map(|w| (w / (2.0 * std::f64::consts::PI) * 100.0).round() / 100.0)
            .collect::<Vec<_>>(),
        t.elapsed().as_secs_f64(),
        modes.steps
    );
    // 1 MN inward on the port bow at the waterline, 10 m aft of the stem.
    let x = 110.0;
    let p = [
        x - 60.0,
        hull.half_breadth_m(x, hull.draught_m),
        hull.draught_m,
    ];
    let loads = model.point_force(p, [0.0, -1.0e6, 0.0], 0.5).unwrap();
    let t = Instant::now();
    let u = model.solve_static(&loads).unwrap();
    println!("static solve {:.2} s", t.elapsed().as_secs_f64());
    let free = model.restrict(&u);
    let at = model.locate(p, 0.5).unwrap();
    let (_, nodes) = model.shape_at(&at);
    println!(
        "displacement at the load: {:?} m",
        u[nodes[0]].map(|v| (v * 1e6).round() / 1e6)
    );
    let corner = ship.hot_spots[0].toe_m;
    let k = (0..s.nodes.len())
        .min_by(|&a, &b| {
            let d = |i: usize| {
                (0..3)
                    .map(|c| (s.nodes[i][c] - corner[c]).powi(2))
                    .sum::<f64>()
            };
            d(a).total_cmp(&d(b))
        })
        .unwrap();
    println!(
        "displacement at the hatch corner: {:?} m",
        u[k].map(|v| (v * 1e6).round() / 1e6)
    );
    for hs in &ship.hot_spots {
        let (row, t) = model.hot_spot_row(hs).unwrap();
        let sigma: f64 = row.iter().map(|&(i, v)| v * free[i]).sum();
        println!(
            "{}: toe {:?}, t = {} mm: {:.2} MPa",
            hs.name,
            hs.toe_m.map(|c| (c * 100.0).round() / 100.0),
            t * 1e3,
            sigma / 1e6
        );
    }
}
