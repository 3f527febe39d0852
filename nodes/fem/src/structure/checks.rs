//! The checks [`super::Model::new`] runs before anything is built, each problem named by
//! element or node: element nodes that exist and differ, no two nodes at one place, every
//! connected part held against all six rigid-body motions.

use nalgebra::{SMatrix, SymmetricEigen, Vector3};

use super::{Element, Structure, StructureError};

pub(super) fn check_nodes(
    s: &Structure,
    e: usize,
    nodes: &[usize],
    used: &mut [bool],
) -> Result<(), StructureError> {
    for (k, &i) in nodes.iter().enumerate() {
        if i >= s.nodes.len() {
            return Err(StructureError::NoSuchNode {
                element: s.element_name(e),
                node: i,
                count: s.nodes.len(),
            });
        }
        if nodes[..k].contains(&i) {
            return Err(StructureError::RepeatedNode {
                element: s.element_name(e),
                node: s.node_name(i),
            });
        }
        used[i] = true;
    }
    Ok(())
}

/// Nodes closer than 1e-9 of the model's size are the same place.
pub(super) fn check_coincident(s: &Structure) -> Result<(), StructureError> {
    let n = s.nodes.len();
    if n < 2 {
        return Ok(());
    }
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    for p in &s.nodes {
        for d in 0..3 {
            lo[d] = lo[d].min(p[d]);
            hi[d] = hi[d].max(p[d]);
        }
    }
    let size = (0..3).map(|d| (hi[d] - lo[d]).powi(2)).sum::<f64>().sqrt();
    let tol = 1e-9 * size.max(f64::MIN_POSITIVE);
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by(|&a, &b| s.nodes[a][0].total_cmp(&s.nodes[b][0]));
    for (k, &a) in order.iter().enumerate() {
        for &b in &order[k + 1..] {
            if s.nodes[b][0] - s.nodes[a][0] > tol {
                break;
            }
            let d2: f64 = (0..3)
                .map(|d| (s.nodes[a][d] - s.nodes[b][d]).powi(2))
                .sum();
            if d2.sqrt() <= tol {
                let (a, b) = (a.min(b), a.max(b));
                return Err(StructureError::CoincidentNodes {
                    a: s.node_name(a),
                    b: s.node_name(b),
                    at: s.nodes[a],
                });
            }
        }
    }
    Ok(())
}

/// Every connected part must be held against all six rigid-body motions: the supports of a part
/// must not all vanish on some rigid motion (translation t, rotation ω about its centroid c:
/// u = t + ω × (x − c), θ = ω).
pub(super) fn check_held(
    s: &Structure,
    elements: &[Element],
    fixed: &[bool],
) -> Result<(), StructureError> {
    let n = s.nodes.len();
    let mut parent: Vec<usize> = (0..n).collect();
    fn root(p: &mut [usize], mut i: usize) -> usize {
        while p[i] != i {
            p[i] = p[p[i]];
            i = p[i];
        }
        i
    }
    for e in elements {
        let nodes = e.nodes();
        for w in nodes.windows(2) {
            let (a, b) = (root(&mut parent, w[0]), root(&mut parent, w[1]));
            if a != b {
                parent[a.max(b)] = a.min(b);
            }
        }
    }
    let mut parts: std::collections::BTreeMap<usize, Vec<usize>> = Default::default();
    for i in 0..n {
        let r = root(&mut parent, i);
        parts.entry(r).or_default().push(i);
    }
    for nodes in parts.values() {
        let centre = nodes
            .iter()
            .map(|&i| Vector3::from(s.nodes[i]))
            .sum::<Vector3<f64>>()
            / nodes.len() as f64;
        let size = nodes
            .iter()
            .map(|&i| (Vector3::from(s.nodes[i]) - centre).norm())
            .fold(0.0, f64::max)
            .max(1e-12);
        // Rows of the rigid motions (t = eₖ; ω = eₖ scaled by the part's size) at the fixed dofs.
        let mut g = SMatrix::<f64, 6, 6>::zeros();
        for &i in nodes {
            let r = (Vector3::from(s.nodes[i]) - centre) / size;
            for d in 0..6 {
                if !fixed[6 * i + d] {
                    continue;
                }
                let mut row = [0.0; 6];
                for k in 0..3 {
                    let mut axis = Vector3::zeros();
                    axis[k] = 1.0;
                    row[k] = if d < 3 { axis[d] } else { 0.0 };
                    row[3 + k] = if d < 3 {
                        axis.cross(&r)[d]
                    } else {
                        axis[d - 3]
                    };
                }
                for a in 0..6 {
                    for b in 0..6 {
                        g[(a, b)] += row[a] * row[b];
                    }
                }
            }
        }
        let eig = SymmetricEigen::new(g);
        let (k, &min) = eig
            .eigenvalues
            .iter()
            .enumerate()
            .min_by(|a, b| a.1.total_cmp(b.1))
            .expect("six eigenvalues");
        if min < 1e-9 {
            let v = eig.eigenvectors.column(k);
            let translation = Vector3::new(v[0], v[1], v[2]);
            let rotation = Vector3::new(v[3], v[4], v[5]);
            let axis = |w: &Vector3<f64>| {
                let names = ["x", "y", "z"];
                let m = (0..3)
                    .max_by(|&a, &b| w[a].abs().total_cmp(&w[b].abs()))
                    .unwrap();
                names[m]
            };
            let motion = if translation.norm() >= rotation.norm() {
                format!("translate along {}", axis(&translation))
            } else {
                let c = centre;
                format!(
                    "rotate about an axis along {} through ({:.3}, {:.3}, {:.3}) m",
                    axis(&rotation),
                    c[0],
                    c[1],
                    c[2]
                )
            };
            return Err(StructureError::Unconstrained {
                node: s.node_name(nodes[0]),
                nodes: nodes.len(),
                motion,
            });
        }
    }
    Ok(())
}
