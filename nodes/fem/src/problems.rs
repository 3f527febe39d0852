//! The standard shell verification problems (MacNeal & Harder 1985; Timoshenko &
//! Woinowsky-Krieger's plates) as [`Structure`]s with their loads: the tests check them
//! against the published answers and the benchmarks time them.
//!
//! Each builder takes the mesh density and returns the structure, the nodal loads and the node
//! and degree of freedom whose displacement has the published value.

use std::f64::consts::PI;

use crate::shell::ShellSection;
use crate::structure::{Shell, ShellNodes, Structure};

/// A verification problem: structure, loads, and where to read the answer.
#[derive(Debug, Clone)]
pub struct Problem {
    /// The structure.
    pub structure: Structure,
    /// Nodal loads (node, [Fx, Fy, Fz, Mx, My, Mz]).
    pub loads: Vec<(usize, [f64; 6])>,
    /// The node and degree of freedom of the published displacement.
    pub probe: (usize, usize),
    /// The published value (same sign convention as the model's axes).
    pub expected: f64,
}

/// A structured quad mesh over (a, b) ∈ [0, 1]² mapped by `place`; node (i, j) has index
/// i (nb + 1) + j... returned row-major in a (i along a).
fn grid(
    na: usize,
    nb: usize,
    place: impl Fn(f64, f64) -> [f64; 3],
) -> (Vec<[f64; 3]>, Vec<[usize; 4]>) {
    let id = |i: usize, j: usize| i * (nb + 1) + j;
    let mut nodes = Vec::with_capacity((na + 1) * (nb + 1));
    for i in 0..=na {
        for j in 0..=nb {
            nodes.push(place(i as f64 / na as f64, j as f64 / nb as f64));
        }
    }
    let mut quads = Vec::with_capacity(na * nb);
    for i in 0..na {
        for j in 0..nb {
            quads.push([id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1)]);
        }
    }
    (nodes, quads)
}

fn quads(q: Vec<[usize; 4]>) -> Vec<Shell> {
    q.into_iter()
        .map(|n| Shell {
            nodes: ShellNodes::Quad(n),
            section: 0,
        })
        .collect()
}

/// Nodal loads of a uniform pressure `q` (Pa, along `dir`) on the shells: ∫ Nᵢ q dA per node
/// (a quarter of the area on each corner of a parallelogram, a third on each corner of a
/// triangle — what bilinear and linear shape functions give for these shapes).
pub fn uniform_load(structure: &Structure, q: f64, dir: [f64; 3]) -> Vec<(usize, [f64; 6])> {
    let mut load = vec![[0.0; 6]; structure.nodes.len()];
    for s in &structure.shells {
        let p: Vec<nalgebra::Vector3<f64>> = s
            .nodes
            .as_slice()
            .iter()
            .map(|&i| nalgebra::Vector3::from(structure.nodes[i]))
            .collect();
        let area = match s.nodes {
            ShellNodes::Quad(_) => 0.5 * (p[2] - p[0]).cross(&(p[3] - p[1])).norm(),
            ShellNodes::Tri(_) => 0.5 * (p[1] - p[0]).cross(&(p[2] - p[0])).norm(),
        };
        let share = area / p.len() as f64;
        for &i in s.nodes.as_slice() {
            for d in 0..3 {
                load[i][d] += q * share * dir[d];
            }
        }
    }
    load.into_iter()
        .enumerate()
        .filter(|(_, l)| l.iter().any(|&v| v != 0.0))
        .collect()
}

/// The Scordelis–Lo roof (quarter, n × n): R = 25, L = 50, 40°, t = 0.25, E = 4.32e8, ν = 0,
/// self-weight 90 per unit area, rigid diaphragm ends; the vertical displacement at the middle of
/// the free edge is −0.3024.
pub fn scordelis_lo(n: usize) -> Problem {
    let (r, l, phi) = (25.0, 50.0, 40f64.to_radians());
    let (nodes, q) = grid(n, n, |a, b| {
        let x = a * l / 2.0;
        let p = b * phi;
        [x, r * p.sin(), r * p.cos()]
    });
    let mut s = Structure {
        nodes,
        shells: quads(q),
        shell_sections: vec![ShellSection {
            thickness_m: 0.25,
            young_pa: 4.32e8,
            poisson: 0.0,
            density_kg_m3: 0.0,
        }],
        ..Default::default()
    };
    let id = |i: usize, j: usize| i * (n + 1) + j;
    for k in 0..=n {
        // Diaphragm at x = 0: uy = uz = θx = 0.
        s.fixed
            .extend([(id(0, k), 1), (id(0, k), 2), (id(0, k), 3)]);
        // Symmetry x = L/2: ux = θy = θz = 0.
        s.fixed
            .extend([(id(n, k), 0), (id(n, k), 4), (id(n, k), 5)]);
        // Symmetry at the crown (y = 0): uy = θx = θz = 0.
        s.fixed
            .extend([(id(k, 0), 1), (id(k, 0), 3), (id(k, 0), 5)]);
    }
    dedup(&mut s.fixed);
    let loads = uniform_load(&s, 90.0, [0.0, 0.0, -1.0]);
    Problem {
        structure: s,
        loads,
        probe: (id(n, n), 2),
        expected: -0.3024,
    }
}

/// The pinched cylinder (octant, n × n): R = 300, L = 600, t = 3, E = 3e6, ν = 0.3, P = 1, rigid
/// diaphragm ends; the displacement under the load is −1.8248e-5.
pub fn pinched_cylinder(n: usize) -> Problem {
    let (r, l) = (300.0, 600.0);
    let (nodes, q) = grid(n, n, |a, b| {
        let p = b * PI / 2.0;
        [a * l / 2.0, r * p.sin(), r * p.cos()]
    });
    let mut s = Structure {
        nodes,
        shells: quads(q),
        shell_sections: vec![ShellSection {
            thickness_m: 3.0,
            young_pa: 3e6,
            poisson: 0.3,
            density_kg_m3: 0.0,
        }],
        ..Default::default()
    };
    let id = |i: usize, j: usize| i * (n + 1) + j;
    for k in 0..=n {
        s.fixed
            .extend([(id(0, k), 1), (id(0, k), 2), (id(0, k), 3)]);
        s.fixed
            .extend([(id(n, k), 0), (id(n, k), 4), (id(n, k), 5)]);
        s.fixed
            .extend([(id(k, 0), 1), (id(k, 0), 3), (id(k, 0), 5)]);
        // Symmetry z = 0: uz = θx = θy = 0.
        s.fixed
            .extend([(id(k, n), 2), (id(k, n), 3), (id(k, n), 4)]);
    }
    dedup(&mut s.fixed);
    Problem {
        loads: vec![(id(n, 0), [0.0, 0.0, -0.25, 0.0, 0.0, 0.0])],
        structure: s,
        probe: (id(n, 0), 2),
        expected: -1.8248e-5,
    }
}

/// The pinched hemisphere with an 18° hole (quarter, n × n): R = 10, t = 0.04, E = 6.825e7,
/// ν = 0.3, loads ±2 at the equator 90° apart; the displacement under the outward load is 0.094.
pub fn pinched_hemisphere(n: usize) -> Problem {
    let r = 10.0;
    let hole = 18f64.to_radians();
    // a: from the equator (polar angle 90°) up to the hole (18°); b: azimuth 0 → 90°.
    let (nodes, q) = grid(n, n, |a, b| {
        let polar = PI / 2.0 - a * (PI / 2.0 - hole);
        let az = b * PI / 2.0;
        [
            r * polar.sin() * az.cos(),
            r * polar.sin() * az.sin(),
            r * polar.cos(),
        ]
    });
    let mut s = Structure {
        nodes,
        shells: quads(q),
        shell_sections: vec![ShellSection {
            thickness_m: 0.04,
            young_pa: 6.825e7,
            poisson: 0.3,
            density_kg_m3: 0.0,
        }],
        ..Default::default()
    };
    let id = |i: usize, j: usize| i * (n + 1) + j;
    for k in 0..=n {
        // Symmetry y = 0 (azimuth 0): uy = θx = θz = 0.
        s.fixed
            .extend([(id(k, 0), 1), (id(k, 0), 3), (id(k, 0), 5)]);
        // Symmetry x = 0 (azimuth 90°): ux = θy = θz = 0.
        s.fixed
            .extend([(id(k, n), 0), (id(k, n), 4), (id(k, n), 5)]);
    }
    // Rigid translation along z.
    s.fixed.push((id(0, 0), 2));
    dedup(&mut s.fixed);
    Problem {
        loads: vec![
            (id(0, 0), [1.0, 0.0, 0.0, 0.0, 0.0, 0.0]),
            (id(0, n), [0.0, -1.0, 0.0, 0.0, 0.0, 0.0]),
        ],
        structure: s,
        probe: (id(0, 0), 0),
        expected: 0.094,
    }
}

/// The twisted beam (`n_long` × `n_wide`; the reference mesh is 12 × 2): L = 12, W = 1.1,
/// t = 0.32, E = 29e6, ν = 0.22, 90° pretwist, clamped; a unit tip load in the tip's plane
/// (`in_plane`, along z: 5.424e-3) or across it (along y: 1.754e-3).
pub fn twisted_beam(n_long: usize, n_wide: usize, in_plane: bool) -> Problem {
    twisted_strip(n_long, n_wide, in_plane, PI / 2.0)
}

/// The twisted beam's strip with another pretwist (rad); zero gives a straight cantilever strip.
pub fn twisted_strip(n_long: usize, n_wide: usize, in_plane: bool, twist: f64) -> Problem {
    let (l, w) = (12.0, 1.1);
    let (nodes, q) = grid(n_long, n_wide, |a, b| {
        let beta = a * twist;
        let s = (b - 0.5) * w;
        [a * l, s * beta.cos(), s * beta.sin()]
    });
    let mut s = Structure {
        nodes,
        shells: quads(q),
        shell_sections: vec![ShellSection {
            thickness_m: 0.32,
            young_pa: 29e6,
            poisson: 0.22,
            density_kg_m3: 0.0,
        }],
        ..Default::default()
    };
    let id = |i: usize, j: usize| i * (n_wide + 1) + j;
    for j in 0..=n_wide {
        s.fixed.extend((0..6).map(|d| (id(0, j), d)));
    }
    let dir = if in_plane { 2 } else { 1 };
    let mut unit = [0.0; 3];
    unit[dir] = 1.0;
    let loads = line_load((0..=n_wide).map(|j| id(n_long, j)).collect(), unit);
    Problem {
        structure: s,
        loads,
        probe: (id(n_long, n_wide / 2), dir),
        expected: if in_plane { 5.424e-3 } else { 1.754e-3 },
    }
}

/// A simply supported square plate (side `a`, n × n; `triangles` splits every quad into two
/// triangles along alternating diagonals) under uniform pressure `q` along −z: w = 0 on the edges
/// (rotations free), in-plane motion held at two corners.
pub fn square_plate(n: usize, a: f64, section: ShellSection, q: f64, triangles: bool) -> Problem {
    let (nodes, quad_list) = grid(n, n, |x, y| [x * a, y * a, 0.0]);
    let shells = if triangles {
        quad_list
            .iter()
            .enumerate()
            .flat_map(|(k, &[p0, p1, p2, p3])| {
                let tris = if (k / n + k % n).is_multiple_of(2) {
                    [[p0, p1, p2], [p0, p2, p3]]
                } else {
                    [[p0, p1, p3], [p1, p2, p3]]
                };
                tris.map(|t| Shell {
                    nodes: ShellNodes::Tri(t),
                    section: 0,
                })
            })
            .collect()
    } else {
        quads(quad_list)
    };
    let mut s = Structure {
        nodes,
        shells,
        shell_sections: vec![section],
        ..Default::default()
    };
    let id = |i: usize, j: usize| i * (n + 1) + j;
    for k in 0..=n {
        for node in [id(0, k), id(n, k), id(k, 0), id(k, n)] {
            s.fixed.push((node, 2));
        }
    }
    s.fixed
        .extend([(id(0, 0), 0), (id(0, 0), 1), (id(n, 0), 1)]);
    dedup(&mut s.fixed);
    let loads = uniform_load(&s, q, [0.0, 0.0, -1.0]);
    let c = section;
    let d = c.young_pa * c.thickness_m.powi(3) / (12.0 * (1.0 - c.poisson * c.poisson));
    Problem {
        structure: s,
        loads,
        probe: (id(n / 2, n / 2), 2),
        expected: -crate::reference::navier_square_plate_center(q, a, d, 401),
    }
}

/// A cantilever plate strip along x (length `l`, width `b` centred on y = 0, in the plane z = 0)
/// of `nl` × `nw` quads, clamped at x = 0, with a tip force (N, global) shared over the tip nodes
/// as a uniform line load would be. Node (i, j) — i along the length — has index i (nw + 1) + j.
pub fn cantilever_strip(
    l: f64,
    b: f64,
    nl: usize,
    nw: usize,
    section: ShellSection,
    tip_force_n: [f64; 3],
) -> (Structure, Vec<(usize, [f64; 6])>) {
    let (nodes, q) = grid(nl, nw, |x, y| [x * l, b * (y - 0.5), 0.0]);
    let mut s = Structure {
        nodes,
        shells: quads(q),
        shell_sections: vec![section],
        ..Default::default()
    };
    let id = |i: usize, j: usize| i * (nw + 1) + j;
    for j in 0..=nw {
        s.fixed.extend((0..6).map(|d| (id(0, j), d)));
    }
    let loads = line_load((0..=nw).map(|j| id(nl, j)).collect(), tip_force_n);
    (s, loads)
}

/// A total force (N) shared over a row of equally spaced nodes as a uniform line load would be:
/// half shares at the two ends.
fn line_load(nodes: Vec<usize>, total_n: [f64; 3]) -> Vec<(usize, [f64; 6])> {
    let intervals = (nodes.len() - 1) as f64;
    let last = nodes.len() - 1;
    nodes
        .into_iter()
        .enumerate()
        .map(|(k, node)| {
            let share = if k == 0 || k == last { 0.5 } else { 1.0 } / intervals;
            let f = total_n.map(|c| c * share);
            (node, [f[0], f[1], f[2], 0.0, 0.0, 0.0])
        })
        .collect()
}

fn dedup(v: &mut Vec<(usize, usize)>) {
    v.sort_unstable();
    v.dedup();
}
