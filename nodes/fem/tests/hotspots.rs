//! Load mapping and hot-spot stress (issue 5): point forces mapped onto the shell nodes keep
//! their total force and moment; the surface extrapolation σ_hs = 1.5 σ(0.5t) − 0.5 σ(1.5t) on a
//! t × t mesh recovers a linearly varying bending stress at the weld toe; points off the mesh
//! are named.

use brash_fem::hotspot::{HotSpot, Surface};
use brash_fem::problems;
use brash_fem::shell::ShellSection;
use brash_fem::structure::Model;
use nalgebra::Vector3;

#[test]
fn point_forces_keep_their_force_and_moment() {
    let model = Model::new(problems::scordelis_lo(8).structure).unwrap();
    // Points on the roof (R = 25, up to 40°), a few centimetres off its surface.
    for (k, (x, phi, off)) in [(3.0, 0.1, 0.02), (11.7, 0.45, -0.03), (20.0, 0.62, 0.0)]
        .iter()
        .enumerate()
    {
        let r = 25.0 + off;
        let p = [*x, r * f64::sin(*phi), r * f64::cos(*phi)];
        let f = [1.0e3 * (k as f64 + 1.0), -2.0e3, 5.0e2];
        let nodal = model.point_force(p, f, 0.1).unwrap();
        let (mut total_f, mut total_m) = (Vector3::zeros(), Vector3::zeros());
        for (node, load) in &nodal {
            let x = Vector3::from(model.structure.nodes[*node]);
            let fi = Vector3::new(load[0], load[1], load[2]);
            total_f += fi;
            total_m += x.cross(&fi) + Vector3::new(load[3], load[4], load[5]);
        }
        let want_m = Vector3::from(p).cross(&Vector3::from(f));
        assert!((total_f - Vector3::from(f)).norm() < 1e-9 * Vector3::from(f).norm());
        assert!(
            (total_m - want_m).norm() < 1e-9 * want_m.norm(),
            "{total_m} vs {want_m}"
        );
    }
    let msg = model
        .point_force([0.0, 0.0, 40.0], [1.0, 0.0, 0.0], 0.1)
        .unwrap_err()
        .to_string();
    assert!(
        msg.contains("(0.000, 0.000, 40.000)") && msg.contains("no shell element"),
        "{msg}"
    );
}

#[test]
fn surface_extrapolation_recovers_the_stress_at_the_toe() {
    // A cantilever strip (L = 1, b = 0.2, t = 0.02, ν = 0) meshed t × t, tip load P down: the top
    // surface stress σx = 6 P (L − x)/(b t²) is linear, so the extrapolation from 0.5t and 1.5t
    // gives its value at the toe (x₀ = 0.3): 5.25 MPa.
    let (l, b, t, p) = (1.0, 0.2, 0.02, 100.0);
    let (nl, nw) = ((l / t) as usize, (b / t) as usize);
    let section = ShellSection {
        poisson: 0.0,
        ..ShellSection::steel(t)
    };
    let (s, loads) = problems::cantilever_strip(l, b, nl, nw, section, [0.0, 0.0, -p]);
    let model = Model::new(s).unwrap();
    let u = model.solve_static(&loads).unwrap();
    let free: Vec<f64> = {
        let mut v = vec![0.0; model.free_dofs];
        for (d, &g) in model.dof_index.iter().enumerate() {
            if g != brash_fem::structure::FIXED {
                v[g] = u[d / 6][d % 6];
            }
        }
        v
    };
    let x0 = 0.3;
    let exact = 6.0 * p * (l - x0) / (b * t * t);
    for (surface, sign) in [(Surface::Top, 1.0), (Surface::Bottom, -1.0)] {
        let hs = HotSpot {
            name: "toe".into(),
            toe_m: [x0, 0.01, 0.0],
            direction: [1.0, 0.0, 0.0],
            surface,
        };
        let (row, thickness) = model.hot_spot_row(&hs).unwrap();
        assert_eq!(thickness, t);
        let sigma: f64 = row.iter().map(|&(i, v)| v * free[i]).sum();
        println!(
            "{surface:?}: hot-spot stress {sigma:.1} Pa, beam theory {:.1} Pa",
            sign * exact
        );
        assert!(
            (sigma / (sign * exact) - 1.0).abs() < 0.01,
            "{sigma} vs {}",
            sign * exact
        );
    }
    // Read-out points beyond the free end are named.
    let hs = HotSpot {
        name: "HS9".into(),
        toe_m: [0.99, 0.01, 0.0],
        direction: [1.0, 0.0, 0.0],
        surface: Surface::Top,
    };
    let msg = model.hot_spot_row(&hs).unwrap_err().to_string();
    assert!(
        msg.contains("hot spot HS9") && msg.contains("1.5t"),
        "{msg}"
    );
}

/// Two triangles covering [x0, x1] × [y0, y1] at height z (outward +z).
fn rectangle(x0: f64, x1: f64, y0: f64, y1: f64, z: f64) -> Vec<[[f64; 3]; 3]> {
    vec![
        [[x0, y0, z], [x1, y0, z], [x1, y1, z]],
        [[x0, y0, z], [x1, y1, z], [x0, y1, z]],
    ]
}

#[test]
fn panel_tractions_carry_their_force_and_moment() {
    // A panel on the curved Scordelis–Lo roof (R = 25), its triangles chords of the cylinder a
    // few centimetres off the elements: each of the six patterns sums to a unit force or a unit
    // moment about the panel's centroid, exactly.
    let model = Model::new(problems::scordelis_lo(12).structure).unwrap();
    let on_roof = |x: f64, phi: f64| [x, 25.0 * f64::sin(phi), 25.0 * f64::cos(phi)];
    let (a, b, c, d) = (
        on_roof(8.0, 0.2),
        on_roof(13.0, 0.2),
        on_roof(13.0, 0.32),
        on_roof(8.0, 0.32),
    );
    let triangles = vec![[a, b, c], [a, c, d]];
    let centre = [10.5, 25.0 * f64::sin(0.26), 25.0 * f64::cos(0.26) - 0.02];
    let patterns = model.panel_traction(&triangles, centre, 0.2).unwrap();
    for (j, nodal) in patterns.iter().enumerate() {
        let (mut f, mut m) = (Vector3::zeros(), Vector3::zeros());
        for (node, load) in nodal {
            let x = Vector3::from(model.structure.nodes[*node]) - Vector3::from(centre);
            let fi = Vector3::new(load[0], load[1], load[2]);
            assert_eq!(&load[3..], &[0.0; 3], "tractions give nodal forces only");
            f += fi;
            m += x.cross(&fi);
        }
        let mut want = [0.0; 6];
        want[j] = 1.0;
        let got = [f[0], f[1], f[2], m[0], m[1], m[2]];
        for k in 0..6 {
            assert!((got[k] - want[k]).abs() < 1e-9, "pattern {j}: {got:?}");
        }
        assert!(
            nodal.len() > 8,
            "pattern {j} spreads over the panel: {} nodes",
            nodal.len()
        );
    }
    // A panel off the structure is named.
    let far = rectangle(0.0, 1.0, 0.0, 1.0, 40.0);
    let msg = model
        .panel_traction(&far, [0.5, 0.5, 40.0], 0.2)
        .unwrap_err()
        .to_string();
    assert!(
        msg.contains("0 integration point") && msg.contains("(0.500, 0.500, 40.000)"),
        "{msg}"
    );
}

#[test]
fn a_panel_force_is_the_uniform_pressure_it_stands_for() {
    // The whole simply supported square plate as one panel: its unit normal force is a pressure
    // 1/a² — the centre deflection is Navier's 0.0040624 q a⁴/D (series to 401 terms) within the
    // mesh's error.
    let a = 1.0;
    let section = ShellSection::steel(0.01);
    let p = problems::square_plate(24, a, section, 1.0, false);
    let model = Model::new(p.structure.clone()).unwrap();
    let patterns = model
        .panel_traction(&rectangle(0.0, a, 0.0, a, 0.0), [0.5, 0.5, 0.0], 0.01)
        .unwrap();
    let load: Vec<(usize, [f64; 6])> = patterns[2]
        .iter()
        .map(|(n, l)| (*n, l.map(|v| -v * a * a)))
        .collect();
    let u = model.solve_static(&load).unwrap();
    let got = u[p.probe.0][p.probe.1];
    println!("centre deflection {got:.6e} m vs Navier {:.6e}", p.expected);
    assert!(
        (got / p.expected - 1.0).abs() < 0.01,
        "{got} vs {}",
        p.expected
    );
}

#[test]
fn a_point_moment_concentrates_what_a_traction_spreads() {
    // A moment of 1 kN·m about y on a 0.3 m panel at the centre of a simply supported plate: as
    // a point moment at the centroid the largest bending stress (next to it) doubles each time
    // the mesh is refined (a concentrated couple on a plate is singular: σ ~ 1/r); as the
    // panel's traction (a linearly varying pressure) it converges.
    let a = 1.0;
    let section = ShellSection::steel(0.01);
    let panel = rectangle(0.35, 0.65, 0.35, 0.65, 0.0);
    let centre = [0.5, 0.5, 0.0];
    let stress_near_centre = |n: usize, traction: bool| -> f64 {
        let p = problems::square_plate(n, a, section, 0.0, false);
        let model = Model::new(p.structure).unwrap();
        let load: Vec<(usize, [f64; 6])> = if traction {
            model.panel_traction(&panel, centre, 0.01).unwrap()[4]
                .iter()
                .map(|(k, l)| (*k, l.map(|v| 1e3 * v)))
                .collect()
        } else {
            model.point_moment(centre, [0.0, 1e3, 0.0], 0.01).unwrap()
        };
        let u = model.restrict(&model.solve_static(&load).unwrap());
        // The largest bottom σx over the element centres.
        (0..n * n)
            .map(|e| {
                let row = &model.stress_rows(e, 0.0, 0.0).unwrap()[0];
                row.iter().map(|&(i, v)| v * u[i]).sum::<f64>().abs()
            })
            .fold(0.0, f64::max)
    };
    let (point, spread): (Vec<f64>, Vec<f64>) = [16, 32, 64]
        .iter()
        .map(|&n| (stress_near_centre(n, false), stress_near_centre(n, true)))
        .unzip();
    println!("point moment: {point:?} Pa; traction: {spread:?} Pa");
    assert!(
        point[2] / point[1] > 1.5 && point[1] / point[0] > 1.5,
        "point: {point:?}"
    );
    assert!(
        (spread[2] / spread[1] - 1.0).abs() < 0.05,
        "traction: {spread:?}"
    );
}
