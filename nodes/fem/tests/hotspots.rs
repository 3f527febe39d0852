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
