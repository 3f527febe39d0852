//! Shell elements (issue 5) on the standard verification problems (MacNeal & Harder 1985), each against its published
//! answer within 2 % on a moderate mesh and converging under refinement; the membrane and bending
//! patch tests; a stiffener with offset on a plate strip against the composite section; bad input
//! named.

use brash_fem::beam::BeamSection;
use brash_fem::problems::{self, Problem};
use brash_fem::shell::ShellSection;
use brash_fem::shell::quad::Mitc4;
use brash_fem::shell::tri::Mitc3;
use brash_fem::structure::{Beam, Model, Shell, ShellNodes, Structure, StructureError};

/// The probe displacement of a problem divided by the published value.
fn ratio(p: Problem) -> f64 {
    let model = Model::new(p.structure.clone()).expect("a valid model");
    let u = model.solve_static(&p.loads).expect("solvable");
    u[p.probe.0][p.probe.1] / p.expected
}

/// The error on a sequence of meshes must fall, and the last must be within `tol`.
fn converges(name: &str, ratios: &[f64], tol: f64) {
    let errors: Vec<f64> = ratios.iter().map(|r| (r - 1.0).abs()).collect();
    println!("{name}: ratios {ratios:.4?}");
    assert!(
        errors.windows(2).all(|w| w[1] < w[0] + 1e-4),
        "{name}: the error must fall under refinement: {ratios:.4?}"
    );
    let last = *errors.last().unwrap();
    assert!(
        last < tol,
        "{name}: {:.4} of the answer, tolerance {tol}",
        ratios.last().unwrap()
    );
}

#[test]
fn scordelis_lo_roof() {
    // 0.3024 at the middle of the free edge; 16 × 16 on the quarter within 2 %.
    let r: Vec<f64> = [4, 8, 16]
        .map(|n| ratio(problems::scordelis_lo(n)))
        .to_vec();
    converges("Scordelis-Lo 4, 8, 16", &r, 0.02);
}

#[test]
fn pinched_cylinder() {
    // 1.8248e-5 under the load; the classic slow one: 32 × 32 on the octant within 2 %.
    let r: Vec<f64> = [8, 16, 32]
        .map(|n| ratio(problems::pinched_cylinder(n)))
        .to_vec();
    converges("pinched cylinder 8, 16, 32", &r, 0.02);
}

#[test]
fn pinched_hemisphere() {
    // 0.094 under the load; 16 × 16 on the quarter within 2 %.
    let r: Vec<f64> = [8, 16]
        .map(|n| ratio(problems::pinched_hemisphere(n)))
        .to_vec();
    converges("pinched hemisphere 8, 16", &r, 0.02);
}

#[test]
fn twisted_beam() {
    // 5.424e-3 (in-plane) and 1.754e-3 (out-of-plane) on the reference 12 × 2 mesh within 2 %;
    // both also by beam theory with rotating principal axes: P L³ (0.268/EI_weak + 0.065/EI_strong).
    for in_plane in [true, false] {
        let r = [(6, 1), (12, 2)].map(|(a, b)| ratio(problems::twisted_beam(a, b, in_plane)));
        converges(
            if in_plane {
                "twisted beam in-plane"
            } else {
                "twisted beam out-of-plane"
            },
            &r,
            0.02,
        );
    }
}

#[test]
fn navier_plate_with_quads_and_with_triangles() {
    // Simply supported square plate, a/t = 100: w = 0.0040624 q a⁴/D at the centre.
    let quads = [4, 8, 16].map(|n| {
        ratio(problems::square_plate(
            n,
            1.0,
            ShellSection::steel(0.01),
            1e3,
            false,
        ))
    });
    converges("Navier plate, quads 4, 8, 16", &quads, 0.02);
    let tris = [8, 16, 32].map(|n| {
        ratio(problems::square_plate(
            n,
            1.0,
            ShellSection::steel(0.01),
            1e3,
            true,
        ))
    });
    converges("Navier plate, triangles 8, 16, 32", &tris, 0.02);
}

/// The MacNeal–Harder patch: a 0.24 × 0.12 rectangle cut into five distorted quads (or ten
/// triangles), the boundary nodes given the exact field.
fn patch(triangles: bool) -> Structure {
    let nodes = vec![
        [0.0, 0.0, 0.0],
        [0.24, 0.0, 0.0],
        [0.24, 0.12, 0.0],
        [0.0, 0.12, 0.0],
        [0.04, 0.02, 0.0],
        [0.18, 0.03, 0.0],
        [0.16, 0.08, 0.0],
        [0.08, 0.08, 0.0],
    ];
    let quads = [
        [0, 1, 5, 4],
        [1, 2, 6, 5],
        [2, 3, 7, 6],
        [3, 0, 4, 7],
        [4, 5, 6, 7],
    ];
    let shells = if triangles {
        quads
            .iter()
            .flat_map(|&[a, b, c, d]| [[a, b, c], [a, c, d]])
            .map(|t| Shell {
                nodes: ShellNodes::Tri(t),
                section: 0,
            })
            .collect()
    } else {
        quads
            .iter()
            .map(|&q| Shell {
                nodes: ShellNodes::Quad(q),
                section: 0,
            })
            .collect()
    };
    let mut s = Structure {
        nodes,
        shells,
        shell_sections: vec![ShellSection {
            thickness_m: 0.001,
            young_pa: 1e6,
            poisson: 0.25,
            density_kg_m3: 0.0,
        }],
        ..Default::default()
    };
    for node in 0..4 {
        s.fixed.extend((0..6).map(|d| (node, d)));
    }
    s
}

#[test]
fn the_patch_tests_pass() {
    // Membrane: u = 1e-3 (x + y/2), v = 1e-3 (y + x/2) → σx = σy = 1333.3, τxy = 400 (θz = ω = 0).
    // Bending: w = 1e-3 (x² + xy + y²)/2, θx = ∂w/∂y, θy = −∂w/∂x → surface σx = σy = ∓0.6667,
    // τxy = ∓0.2 at top and bottom (t = 0.001, E = 1e6, ν = 0.25).
    for triangles in [false, true] {
        let s = patch(triangles);
        let model = Model::new(s.clone()).unwrap();
        let field = |p: [f64; 3]| {
            let (x, y) = (p[0], p[1]);
            [
                1e-3 * (x + y / 2.0),
                1e-3 * (y + x / 2.0),
                1e-3 * (x * x + x * y + y * y) / 2.0,
                1e-3 * (y + x / 2.0),
                -1e-3 * (x + y / 2.0),
                0.0,
            ]
        };
        let prescribed: Vec<(usize, usize, f64)> = (0..4)
            .flat_map(|n| (0..6).map(move |d| (n, d)))
            .map(|(n, d)| (n, d, field(s.nodes[n])[d]))
            .collect();
        let u = model.solve_static_prescribed(&[], &prescribed).unwrap();
        for (n, p) in s.nodes.iter().enumerate().skip(4) {
            let exact = field(*p);
            for d in 0..5 {
                assert!(
                    (u[n][d] - exact[d]).abs() < 1e-9,
                    "triangles {triangles}: node {n} dof {d}: {} vs {}",
                    u[n][d],
                    exact[d]
                );
            }
        }
        for (e, shell) in s.shells.iter().enumerate() {
            let nodes = shell.nodes.as_slice();
            let ue: Vec<f64> = nodes.iter().flat_map(|&n| u[n]).collect();
            // Normal stresses along x, y and the diagonal, bottom then top.
            let dirs = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [1.0, 1.0, 0.0]];
            let readings: Vec<[f64; 6]> = match shell.nodes {
                ShellNodes::Quad(q) => {
                    let el = Mitc4::new(&q.map(|i| s.nodes[i]), s.shell_sections[0]).unwrap();
                    [(-0.6, 0.3), (0.5, -0.7), (0.0, 0.0)]
                        .iter()
                        .map(|&(xi, eta)| {
                            let sig = el.stress_operator(xi, eta)
                                * nalgebra::SVector::<f64, 24>::from_column_slice(&ue);
                            let bottom = [sig[0], sig[1], sig[2]];
                            let top = [sig[3], sig[4], sig[5]];
                            std::array::from_fn(|k| {
                                let side = if k < 3 { bottom } else { top };
                                el.facet.normal_stress_along(side, dirs[k % 3])
                            })
                        })
                        .collect()
                }
                ShellNodes::Tri(t) => {
                    let el = Mitc3::new(&t.map(|i| s.nodes[i]), s.shell_sections[0]).unwrap();
                    let sig =
                        el.stress_operator() * nalgebra::SVector::<f64, 18>::from_column_slice(&ue);
                    let bottom = [sig[0], sig[1], sig[2]];
                    let top = [sig[3], sig[4], sig[5]];
                    vec![std::array::from_fn(|k| {
                        let side = if k < 3 { bottom } else { top };
                        el.facet.normal_stress_along(side, dirs[k % 3])
                    })]
                }
            };
            // w curving up (∂²w/∂x² > 0) compresses the top (z = +t/2): bottom = membrane +
            // bending, top = membrane − bending. Along the diagonal: (σx + σy)/2 + τxy.
            let (m, b) = ([1333.333, 1333.333, 1733.333], [0.6667, 0.6667, 0.8667]);
            let expected = [
                m[0] + b[0],
                m[1] + b[1],
                m[2] + b[2],
                m[0] - b[0],
                m[1] - b[1],
                m[2] - b[2],
            ];
            for sig in readings {
                for k in 0..6 {
                    assert!(
                        (sig[k] - expected[k]).abs() < 1e-3,
                        "triangles {triangles}, element {e}, reading {k}: {} vs {}",
                        sig[k],
                        expected[k]
                    );
                }
            }
        }
    }
}

#[test]
fn elements_have_exactly_six_rigid_body_modes_even_when_warped() {
    let section = ShellSection::steel(0.02);
    let warped = [
        [0.0, 0.0, 0.0],
        [1.0, 0.1, 0.03],
        [1.1, 0.9, -0.02],
        [0.05, 1.0, 0.04],
    ];
    let k = Mitc4::new(&warped, section).unwrap().stiffness();
    let eig = nalgebra::SymmetricEigen::new(k);
    let scale = eig.eigenvalues.amax();
    let zero = eig
        .eigenvalues
        .iter()
        .filter(|v| v.abs() < 1e-9 * scale)
        .count();
    assert_eq!(zero, 6, "{:?}", eig.eigenvalues.as_slice());
    // A rigid rotation about an oblique axis through an arbitrary point costs nothing.
    let w = nalgebra::Vector3::new(0.3, -0.5, 0.8);
    let c = nalgebra::Vector3::new(0.2, 0.4, -0.3);
    let mut u = nalgebra::SVector::<f64, 24>::zeros();
    for (i, p) in warped.iter().enumerate() {
        let d = w.cross(&(nalgebra::Vector3::from(*p) - c));
        for a in 0..3 {
            u[6 * i + a] = d[a];
            u[6 * i + 3 + a] = w[a];
        }
    }
    assert!((k * u).norm() < 1e-9 * scale * u.norm());
    let tri = [[0.0, 0.0, 0.0], [1.0, 0.2, 0.3], [0.1, 0.9, -0.2]];
    let k = Mitc3::new(&tri, section).unwrap().stiffness();
    let eig = nalgebra::SymmetricEigen::new(k);
    let scale = eig.eigenvalues.amax();
    assert_eq!(
        eig.eigenvalues
            .iter()
            .filter(|v| v.abs() < 1e-9 * scale)
            .count(),
        6
    );
}

#[test]
fn a_stiffener_with_offset_gives_the_composite_section() {
    // A cantilever plate strip (b = 0.6, t = 0.02) with a flat bar 0.3 × 0.02 below it, the bar's
    // axis offset 0.16 m from the plate mid-plane; ν = 0 so the strip is a beam flange. Tip
    // deflection against P L³/(3 E I_composite) + P L/(κ G A_web), I about the shifted neutral
    // axis; without the offset the section would be 3.3 times softer.
    let (l, b, tp, hw, tw) = (10.0, 0.6, 0.02, 0.3, 0.02);
    let (nl, nw) = (40, 4);
    let e = 2.06e11;
    let plate = ShellSection {
        thickness_m: tp,
        young_pa: e,
        poisson: 0.0,
        density_kg_m3: 7850.0,
    };
    let web = BeamSection::rectangle(tw, hw, e, 0.0, 7850.0);
    let p = 1e4;
    let (mut s, loads) = problems::cantilever_strip(l, b, nl, nw, plate, [0.0, 0.0, -p]);
    s.beam_sections.push(web);
    let id = |i: usize, j: usize| i * (nw + 1) + j;
    for i in 0..nl {
        s.beams.push(Beam {
            nodes: [id(i, nw / 2), id(i + 1, nw / 2)],
            section: 0,
            up: [0.0, 1.0, 0.0],
            offset_m: [0.0, 0.0, -(tp + hw) / 2.0],
        });
    }
    let model = Model::new(s).unwrap();
    let u = model.solve_static(&loads).unwrap();
    let w = -u[id(nl, nw / 2)][2];
    let (ap, aw) = (b * tp, hw * tw);
    let zw = -(tp + hw) / 2.0;
    let zbar = aw * zw / (ap + aw);
    let i = b * tp.powi(3) / 12.0
        + ap * zbar * zbar
        + tw * hw.powi(3) / 12.0
        + aw * (zw - zbar).powi(2);
    let expected = p * l.powi(3) / (3.0 * e * i) + p * l / (web.shear_factor_z * web.shear_pa * aw);
    let without_offset = p * l.powi(3) / (3.0 * e * (b * tp.powi(3) / 12.0 + web.iy_m4));
    println!("tip {w:e} m, composite {expected:e} m, no offset {without_offset:e} m");
    assert!((w / expected - 1.0).abs() < 0.01, "{w:e} vs {expected:e}");
}

#[test]
fn bad_structures_are_named() {
    let good = problems::scordelis_lo(2).structure;
    // Unconstrained: drop the diaphragm.
    let mut s = good.clone();
    s.fixed.retain(|&(n, _)| n > 2);
    s.fixed.retain(|&(_, d)| d != 2);
    let e = Model::new(s).unwrap_err();
    assert!(matches!(e, StructureError::Unconstrained { .. }), "{e}");
    let msg = e.to_string();
    assert!(
        msg.contains("translate along z") && msg.contains("add supports"),
        "{msg}"
    );
    // Zero and negative thickness.
    for t in [0.0, -0.1] {
        let mut s = good.clone();
        s.shell_sections[0].thickness_m = t;
        let msg = Model::new(s).unwrap_err().to_string();
        assert!(
            msg.contains("shell element 0") && msg.contains("thickness"),
            "{msg}"
        );
    }
    // A duplicate node: element 3 uses a copy of node 4 → the mesh is not merged.
    let mut s = good.clone();
    s.nodes.push(s.nodes[4]);
    let copy = s.nodes.len() - 1;
    if let ShellNodes::Quad(q) = &mut s.shells[3].nodes {
        for n in q.iter_mut().filter(|n| **n == 4) {
            *n = copy;
        }
    }
    let msg = Model::new(s).unwrap_err().to_string();
    assert!(
        msg.contains("node 4 and node 9 coincide") && msg.contains("merge"),
        "{msg}"
    );
    // A dangling node.
    let mut s = good.clone();
    s.nodes.push([100.0, 0.0, 0.0]);
    let msg = Model::new(s).unwrap_err().to_string();
    assert!(msg.contains("node 9 is not attached"), "{msg}");
    // A node index beyond the list, with the user's element numbers.
    let mut s = good.clone();
    s.element_labels = vec![101, 102, 103, 104];
    s.shells[2].nodes = ShellNodes::Quad([0, 1, 50, 3]);
    let msg = Model::new(s).unwrap_err().to_string();
    assert!(
        msg.contains("shell element 103") && msg.contains("node index 50"),
        "{msg}"
    );
    // A degenerate quad.
    let mut s = good.clone();
    s.nodes[4] = s.nodes[3];
    s.nodes[4][0] += 1e-13;
    let msg = Model::new(s).unwrap_err().to_string();
    assert!(msg.contains("element"), "{msg}");
}
