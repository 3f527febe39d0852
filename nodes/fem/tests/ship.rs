//! The generated ship structure (issue 5): it builds on the shared hull with its shells facing
//! outward and its mass accounted for; bad parameters are named; and for an ice-load history on
//! the bow panels, modal superposition with static correction agrees with direct Newmark at the
//! hot spots within 1 % (with 400 modes, to about 46 Hz: the bow hot spot needs the local plate
//! modes; measured 6 %/18 % at 40 modes, 0.06 %/0.8 % at 240, 0.03 %/0.3 % at 400 for HS1/HS4).

use brash_fem::dynamics::history::{DirectResponse, ModalResponse};
use brash_fem::dynamics::lanczos::{Modes, lowest_modes};
use brash_fem::dynamics::{LoadBasis, LoadHistory, OutputMap, Rayleigh};
use brash_fem::ship::{ShipStructure, ShipStructureParams, SideHotSpot};
use brash_fem::structure::{Element, Model};
use brash_hull::HullParams;
use nalgebra::Vector3;

/// A short, coarse version of the default structure (for test time): the last 45 m of the 120 m
/// ship, stiffeners at 1.4 m, frames at 5.6 m, HS1 and one bow hot spot, sizes growing ×2 from t.
fn small_ship() -> (HullParams, ShipStructureParams, ShipStructure) {
    let hull = HullParams::ice_class_cargo_120m();
    let mut p = ShipStructureParams {
        aft_end_m: 75.0,
        stiffener_spacing_m: 1.4,
        frame_spacing_m: 5.6,
        element_size_m: 2.0,
        growth_ratio: 2.0,
        side_hot_spots: vec![SideHotSpot {
            name: "HS4".into(),
            x_m: 110.0,
            z_m: 7.0,
        }],
        ..Default::default()
    };
    p.hatch.x_from_m = 77.0;
    p.hatch.x_to_m = 83.0;
    let ship = p.build(&hull).unwrap();
    (hull, p, ship)
}

#[test]
fn the_structure_builds_faces_outward_and_holds_its_mass() {
    let (hull, p, ship) = small_ship();
    let model = Model::new(ship.structure.clone()).expect("a valid model");
    println!(
        "{} nodes, {} shells, {} beams, {} free dofs",
        ship.structure.nodes.len(),
        ship.structure.shells.len(),
        ship.structure.beams.len(),
        model.free_dofs
    );
    // Side, bottom and deck normals point away from the hull's centre line (the coaming's
    // either way).
    let mut area = [0.0; 4];
    for (e, sh) in model.elements.iter().zip(&ship.structure.shells) {
        let (facet_centre, normal, a) = match e {
            Element::Quad(q, _) => (q.facet.centre, q.facet.axes.row(2).transpose(), q.area_m2()),
            Element::Tri(t, _) => (t.facet.centre, t.facet.axes.row(2).transpose(), t.area_m2()),
            Element::Beam(..) => unreachable!(),
        };
        area[sh.section] += a;
        let out = match sh.section {
            0 => Vector3::new(0.0, facet_centre[1], 0.0),
            1 => Vector3::new(0.0, 0.0, -1.0),
            2 => Vector3::new(0.0, 0.0, 1.0),
            _ => continue,
        };
        if out.norm() > 1e-6 {
            assert!(
                normal.dot(&out.normalize()) > 0.2,
                "section {} element faces inward",
                sh.section
            );
        }
    }
    // Deck area: the modelled length times the breadth, less the bow's taper and the opening.
    let length = hull.length_m - p.aft_end_m;
    let opening = (p.hatch.x_to_m - p.hatch.x_from_m) * 2.0 * p.hatch.half_width_m;
    assert!(area[2] < length * hull.breadth_m - opening && area[2] > 0.5 * length * hull.breadth_m);
    let coaming = 2.0
        * (p.hatch.x_to_m - p.hatch.x_from_m + 2.0 * p.hatch.half_width_m)
        * p.hatch.coaming_height_m;
    assert!(
        (area[3] / coaming - 1.0).abs() < 0.02,
        "coaming {} vs {coaming}",
        area[3]
    );
    // The translational mass (lumped) is the plating plus the beams.
    let sys = model.linear_system(true, Rayleigh::NONE);
    let free_mass = model.free_mass_along(&sys.mass, 0);
    let plating: f64 = area
        .iter()
        .zip(&ship.structure.shell_sections)
        .map(|(a, s)| a * s.thickness_m * s.density_kg_m3)
        .sum();
    assert!(
        free_mass > 0.8 * plating,
        "free mass {free_mass} kg, plating {plating} kg"
    );
    assert_eq!(ship.hot_spots.len(), 2);
    for hs in &ship.hot_spots {
        let (_, t) = model.hot_spot_row(hs).unwrap();
        assert!(
            t == p.deck_thickness_m || t == p.side_thickness_m,
            "{}: {t}",
            hs.name
        );
    }
}

#[test]
fn bad_parameters_are_named() {
    let hull = HullParams::ice_class_cargo_120m();
    let mut p = ShipStructureParams::default();
    p.hatch.x_to_m = 95.0;
    let msg = p.build(&hull).unwrap_err().to_string();
    assert!(msg.contains("hatch") && msg.contains("mid-body"), "{msg}");
    let p = ShipStructureParams {
        side_thickness_m: 0.0,
        ..Default::default()
    };
    let msg = p.build(&hull).unwrap_err().to_string();
    assert!(
        msg.contains("side_thickness_m") && msg.contains("> 0"),
        "{msg}"
    );
    let mut p = ShipStructureParams::default();
    p.side_hot_spots[0].z_m = 30.0;
    let msg = p.build(&hull).unwrap_err().to_string();
    assert!(msg.contains("side_hot_spots.HS2"), "{msg}");
}

#[test]
fn modal_superposition_matches_direct_newmark_at_the_hot_spots() {
    let (hull, _, ship) = small_ship();
    let model = Model::new(ship.structure.clone()).unwrap();
    // The bow panels of the shared hull mesh below the deck, forward of x = 95 m, port side:
    // each a load pattern (normal force inward at its centroid).
    let mesh = hull.mesh(96, 10, 4, 2).unwrap();
    let x0 = 0.5 * hull.length_m;
    let panels: Vec<_> = mesh
        .panels
        .iter()
        .filter(|p| {
            p.surface == 0
                && p.centroid_m[0] + x0 > 95.0
                && p.centroid_m[2] > 4.0
                && p.centroid_m[2] < 9.0
        })
        .collect();
    assert!(panels.len() >= 4, "{} bow panels", panels.len());
    let mut columns = Vec::new();
    for p in &panels {
        let inward = p.normal.map(|c| -c);
        let nodal = model.point_force(p.centroid_m, inward, 1.0).unwrap();
        let f = model.load_vector(&nodal);
        columns.push(
            f.iter()
                .enumerate()
                .filter(|(_, v)| **v != 0.0)
                .map(|(i, v)| (i, *v))
                .collect(),
        );
    }
    let loads = LoadBasis { columns };
    let outputs = OutputMap {
        rows: ship
            .hot_spots
            .iter()
            .map(|hs| model.hot_spot_row(hs).unwrap().0)
            .collect(),
    };
    // Ice impacts: half-sine pulses of 50–200 ms on the panels, 200 Hz, 1.5 s.
    let dt = 0.005;
    let values: Vec<Vec<f64>> = (0..=300)
        .map(|n| {
            let t = n as f64 * dt;
            (0..panels.len())
                .map(|k| {
                    let start = 0.1 + 0.23 * k as f64 % 1.1;
                    let duration = 0.1 + 0.04 * (k % 5) as f64;
                    if t > start && t < start + duration {
                        let phase = 2.0 * std::f64::consts::PI * (t - start) / duration;
                        1e5 * (1.0 - phase.cos())
                    } else {
                        0.0
                    }
                })
                .collect()
        })
        .collect();
    let history = LoadHistory { dt_s: dt, values };
    let mut sys = model.linear_system(true, Rayleigh::NONE);
    let all = lowest_modes(&sys, 400, 0.0, 1e-8).unwrap();
    sys.damping = Rayleigh::from_two_frequencies(0.02, all.omega_rad_s[0], all.omega_rad_s[39]);
    let reference = DirectResponse::respond(&sys, &loads, &history, &outputs).unwrap();
    // The error against direct Newmark as modes are added: the hatch corner (global response)
    // converges by a hundred modes; the bow hot spot, loaded locally, needs the local plate
    // modes too.
    let mut last = Vec::new();
    for count in [40, 80, 160, 240, 320, 400] {
        let modes = Modes {
            omega_rad_s: all.omega_rad_s[..count].to_vec(),
            shapes: all.shapes[..count].to_vec(),
            steps: all.steps,
        };
        let modal = ModalResponse::respond(&sys, &modes, &loads, &outputs, &history, true).unwrap();
        last.clear();
        for (k, hs) in ship.hot_spots.iter().enumerate() {
            let peak = reference.iter().map(|y| y[k].abs()).fold(0.0, f64::max);
            let worst = reference
                .iter()
                .zip(&modal)
                .map(|(a, b)| (a[k] - b[k]).abs())
                .fold(0.0, f64::max);
            println!(
                "{count} modes (to {:.1} Hz) + static correction: {}: peak {:.2} MPa, worst error {:.3} % of it",
                modes.omega_rad_s[count - 1] / (2.0 * std::f64::consts::PI),
                hs.name,
                peak / 1e6,
                100.0 * worst / peak
            );
            assert!(peak > 1e6, "{}: the load reaches it", hs.name);
            last.push((hs.name.clone(), worst / peak));
        }
    }
    for (name, error) in last {
        assert!(error < 0.01, "{name}: {error}");
    }
}
