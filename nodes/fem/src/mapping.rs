//! Where a point lies on the shell mesh, and point forces mapped onto nodes conserving force
//! and moment — the ice load's per-panel forces (at the hull panels' centroids) become FE nodal
//! loads.
//!
//! A force F at p is found on the nearest shell element (p projected on its plane at natural
//! coordinates ξ, η) and shared as Nᵢ(ξ, η) F over its nodes xᵢ, plus nodal moments
//! Nᵢ (p − Σ Nⱼ xⱼ) × F: the total force is F and the total moment about any point is p × F.

use nalgebra::Vector3;

use crate::shell::quad::Mitc4;
use crate::structure::{Element, Model};

/// A point found on a shell element.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SurfacePoint {
    /// The element (index into [`Model::elements`]).
    pub element: usize,
    /// Natural coordinates (ξ, η for a quad; r, s for a triangle).
    pub natural: (f64, f64),
    /// Distance of the point from the element's plane, m.
    pub off_plane_m: f64,
}

/// The point could not be put on the mesh.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error(
    "point ({:.3}, {:.3}, {:.3}) m lies on no shell element within {max_distance_m} m of it: check the positions against the structural model",
    point[0], point[1], point[2]
)]
pub struct NotOnMesh {
    /// The point, m.
    pub point: [f64; 3],
    /// The search distance, m.
    pub max_distance_m: f64,
}

impl Model {
    /// The shell element whose plane is nearest `point` among those containing its projection
    /// (edges included), within `max_distance_m` of the plane.
    pub fn locate(&self, point: [f64; 3], max_distance_m: f64) -> Result<SurfacePoint, NotOnMesh> {
        let p = Vector3::from(point);
        let mut best: Option<SurfacePoint> = None;
        for (e, element) in self.elements.iter().enumerate() {
            let (natural, facet_centre, normal) = match element {
                Element::Quad(q, _) => (
                    q.natural_coordinates(point, 1e-9),
                    q.facet.centre,
                    q.facet.axes.row(2).transpose(),
                ),
                Element::Tri(t, _) => (
                    t.natural_coordinates(point, 1e-9),
                    t.facet.centre,
                    t.facet.axes.row(2).transpose(),
                ),
                Element::Beam(..) => continue,
            };
            let Some(natural) = natural else { continue };
            let off = (p - facet_centre).dot(&normal).abs();
            if off <= max_distance_m && best.is_none_or(|b| off < b.off_plane_m) {
                best = Some(SurfacePoint {
                    element: e,
                    natural,
                    off_plane_m: off,
                });
            }
        }
        best.ok_or(NotOnMesh {
            point,
            max_distance_m,
        })
    }

    /// The shape functions of a located point and the element's nodes.
    pub fn shape_at(&self, at: &SurfacePoint) -> (Vec<f64>, &[usize]) {
        let (xi, eta) = at.natural;
        match &self.elements[at.element] {
            Element::Quad(_, n) => (Mitc4::shape_functions(xi, eta).to_vec(), n),
            Element::Tri(_, n) => (vec![1.0 - xi - eta, xi, eta], n),
            Element::Beam(_, n) => (vec![0.5, 0.5], n),
        }
    }

    /// Nodal loads (node, [F, M]) equivalent to a force `force_n` at `point` (see the module).
    pub fn point_force(
        &self,
        point: [f64; 3],
        force_n: [f64; 3],
        max_distance_m: f64,
    ) -> Result<Vec<(usize, [f64; 6])>, NotOnMesh> {
        let at = self.locate(point, max_distance_m)?;
        let (n, nodes) = self.shape_at(&at);
        let f = Vector3::from(force_n);
        let interpolated: Vector3<f64> = n
            .iter()
            .zip(nodes)
            .map(|(ni, &i)| Vector3::from(self.structure.nodes[i]) * *ni)
            .sum();
        let moment = (Vector3::from(point) - interpolated).cross(&f);
        Ok(n.iter()
            .zip(nodes)
            .map(|(ni, &i)| {
                let (fi, mi) = (f * *ni, moment * *ni);
                (i, [fi[0], fi[1], fi[2], mi[0], mi[1], mi[2]])
            })
            .collect())
    }

    /// Nodal moments equivalent to a moment `moment_nm` (a free vector) about `point`: shared as
    /// Nᵢ M over the nodes of the element it lies on.
    pub fn point_moment(
        &self,
        point: [f64; 3],
        moment_nm: [f64; 3],
        max_distance_m: f64,
    ) -> Result<Vec<(usize, [f64; 6])>, NotOnMesh> {
        let at = self.locate(point, max_distance_m)?;
        let (n, nodes) = self.shape_at(&at);
        Ok(n.iter()
            .zip(nodes)
            .map(|(ni, &i)| {
                let m = moment_nm.map(|c| c * ni);
                (i, [0.0, 0.0, 0.0, m[0], m[1], m[2]])
            })
            .collect())
    }
}

/// A hull panel the ice load was measured on could not be put on the shell.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error(
    "panel with centroid ({:.3}, {:.3}, {:.3}) m covers {points} integration point(s) of shell elements within {max_distance_m} m of it (at least 3 not on one line are needed): check the panel positions against the structural model",
    centroid_m[0], centroid_m[1], centroid_m[2]
)]
pub struct PanelNotOnMesh {
    /// The panel's centroid, m.
    pub centroid_m: [f64; 3],
    /// The search distance, m.
    pub max_distance_m: f64,
    /// Integration points found on the panel.
    pub points: usize,
}

/// The six load patterns of a panel: nodal (node, [F, M]) lists for unit Fx, Fy, Fz, Mx, My, Mz.
pub type PanelPatterns = [Vec<(usize, [f64; 6])>; 6];

/// A triangle of a panel with its unit normal: (a, b, c, n).
type Face = (Vector3<f64>, Vector3<f64>, Vector3<f64>, Vector3<f64>);

/// One integration point of a shell element found on a panel.
struct PanelPoint {
    /// The point on the shell (Σ Nᵢ xᵢ), m.
    at: Vector3<f64>,
    /// Area weight, m².
    weight_m2: f64,
    /// Shape function values and the element's nodes.
    shape: [f64; 4],
    nodes: [usize; 4],
    count: usize,
}

/// Gauss points and weights on [−1, 1] (three points: exact to degree 5).
const GAUSS3: [(f64, f64); 3] = [
    (-0.774_596_669_241_483_4, 5.0 / 9.0),
    (0.0, 8.0 / 9.0),
    (0.774_596_669_241_483_4, 5.0 / 9.0),
];

impl Model {
    /// The six load patterns of a panel's force and moment (about `centroid_m`) as a traction
    /// over the panel's area, mapped onto the shell it lies on: pattern k < 3 carries a unit
    /// force along axis k, pattern 3 + k a unit moment about axis k, each as consistent nodal
    /// forces Σ_gp w Nᵢ t(r).
    ///
    /// The traction is the smallest (least-squares over the area) field that carries the given
    /// force and moment exactly, t(r) = α + β × (r − c): a uniform traction for a force, a
    /// linearly varying normal pressure for a moment about an in-plane axis, a rotational shear
    /// for a moment about the normal. Unlike a point force and a point moment at the centroid —
    /// a concentrated load on a shell, whose local bending stress grows without bound as the
    /// mesh is refined — it spreads the load over the area it was measured on, as the ice's
    /// contacts spread it.
    ///
    /// The panel is `triangles` (the hull mesh's, in the model's frame); the shell elements
    /// counted are those whose integration points (3 × 3 Gauss on quads, a collapsed 3 × 3 on
    /// triangles) project into one of them within `max_distance_m` of its plane, on an element
    /// facing the same way (|n_e · n_panel| ≥ 0.5: the deck or a frame next to a side panel is
    /// not loaded).
    pub fn panel_traction(
        &self,
        triangles: &[[[f64; 3]; 3]],
        centroid_m: [f64; 3],
        max_distance_m: f64,
    ) -> Result<PanelPatterns, PanelNotOnMesh> {
        let points = self.panel_points(triangles, max_distance_m);
        let c = Vector3::from(centroid_m);
        let not_on_mesh = |n: usize| PanelNotOnMesh {
            centroid_m,
            max_distance_m,
            points: n,
        };
        // Kernels φ_a(r): e_a (a < 3) and e_a × (r − c); the Gram matrix G_ab = Σ w φ_a · φ_b.
        let kernels = |r: &Vector3<f64>| -> [Vector3<f64>; 6] {
            let d = r - c;
            [
                Vector3::x(),
                Vector3::y(),
                Vector3::z(),
                Vector3::x().cross(&d),
                Vector3::y().cross(&d),
                Vector3::z().cross(&d),
            ]
        };
        let mut gram = nalgebra::Matrix6::<f64>::zeros();
        for p in &points {
            let phi = kernels(&p.at);
            for a in 0..6 {
                for b in 0..6 {
                    gram[(a, b)] += p.weight_m2 * phi[a].dot(&phi[b]);
                }
            }
        }
        // Fewer than three points off one line leave G singular (a moment about the line they
        // lie on cannot be carried).
        let scale = gram.diagonal().max().max(1e-300);
        let inverse = gram
            .cholesky()
            .filter(|ch| ch.l().diagonal().iter().all(|d| d * d > 1e-12 * scale))
            .ok_or_else(|| not_on_mesh(points.len()))?
            .inverse();
        Ok(std::array::from_fn(|j| {
            // t(r) = Σ_a λ_a φ_a(r) with G λ = e_j.
            let lambda = inverse.column(j);
            let mut nodal: std::collections::BTreeMap<usize, Vector3<f64>> = Default::default();
            for p in &points {
                let phi = kernels(&p.at);
                let t: Vector3<f64> = (0..6).map(|a| phi[a] * lambda[a]).sum();
                for k in 0..p.count {
                    *nodal.entry(p.nodes[k]).or_insert_with(Vector3::zeros) +=
                        t * (p.weight_m2 * p.shape[k]);
                }
            }
            nodal
                .into_iter()
                .map(|(i, f)| (i, [f[0], f[1], f[2], 0.0, 0.0, 0.0]))
                .collect()
        }))
    }

    /// The shell elements' integration points that lie on the panel `triangles`.
    fn panel_points(&self, triangles: &[[[f64; 3]; 3]], max_distance_m: f64) -> Vec<PanelPoint> {
        let mut lo = Vector3::repeat(f64::INFINITY);
        let mut hi = Vector3::repeat(f64::NEG_INFINITY);
        let mut normal = Vector3::zeros();
        let faces: Vec<Face> = triangles
            .iter()
            .map(|t| {
                let [a, b, c] = t.map(Vector3::from);
                for v in [a, b, c] {
                    lo = lo.inf(&v);
                    hi = hi.sup(&v);
                }
                let n = (b - a).cross(&(c - a));
                normal += n;
                (a, b, c, n.normalize())
            })
            .collect();
        let normal = normal.normalize();
        lo -= Vector3::repeat(max_distance_m);
        hi += Vector3::repeat(max_distance_m);
        let on_panel = |x: &Vector3<f64>| {
            faces.iter().any(|(a, b, c, n)| {
                let off = (x - a).dot(n);
                if off.abs() > max_distance_m {
                    return false;
                }
                let p = x - n * off;
                // Barycentric coordinates of the projection, edges included.
                let (v0, v1, v2) = (b - a, c - a, p - a);
                let (d00, d01, d11) = (v0.dot(&v0), v0.dot(&v1), v1.dot(&v1));
                let (d20, d21) = (v2.dot(&v0), v2.dot(&v1));
                let det = d00 * d11 - d01 * d01;
                let s = (d11 * d20 - d01 * d21) / det;
                let t = (d00 * d21 - d01 * d20) / det;
                let tol = 1e-9;
                s >= -tol && t >= -tol && s + t <= 1.0 + tol
            })
        };
        let mut points = Vec::new();
        for element in &self.elements {
            let (nodes, count): ([usize; 4], usize) = match element {
                Element::Quad(_, n) => (*n, 4),
                Element::Tri(_, n) => ([n[0], n[1], n[2], n[2]], 3),
                Element::Beam(..) => continue,
            };
            let x: Vec<Vector3<f64>> = nodes[..count]
                .iter()
                .map(|&i| Vector3::from(self.structure.nodes[i]))
                .collect();
            if !boxes_overlap(&x, &lo, &hi) {
                continue;
            }
            for &(gx, wx) in &GAUSS3 {
                for &(gy, wy) in &GAUSS3 {
                    // Shape functions and their derivatives at the point.
                    let (shape, dxi, deta, w) = if count == 4 {
                        let (n, dxi, deta) = Mitc4::shape_and_derivatives(gx, gy);
                        (n, dxi, deta, wx * wy)
                    } else {
                        // Collapsed square: r = u (1 − v), s = v with u, v ∈ [0, 1].
                        let (u, v) = (0.5 * (1.0 + gx), 0.5 * (1.0 + gy));
                        let (r, s) = (u * (1.0 - v), v);
                        (
                            [1.0 - r - s, r, s, 0.0],
                            [-1.0, 1.0, 0.0, 0.0],
                            [-1.0, 0.0, 1.0, 0.0],
                            0.25 * wx * wy * (1.0 - v),
                        )
                    };
                    let at: Vector3<f64> = (0..count).map(|k| x[k] * shape[k]).sum();
                    let ax: Vector3<f64> = (0..count).map(|k| x[k] * dxi[k]).sum();
                    let ay: Vector3<f64> = (0..count).map(|k| x[k] * deta[k]).sum();
                    let n = ax.cross(&ay);
                    let area = n.norm();
                    if area <= 0.0 || (n.dot(&normal) / area).abs() < 0.5 || !on_panel(&at) {
                        continue;
                    }
                    points.push(PanelPoint {
                        at,
                        weight_m2: w * area,
                        shape,
                        nodes,
                        count,
                    });
                }
            }
        }
        points
    }
}

/// Whether the box around `points` overlaps [lo, hi].
fn boxes_overlap(points: &[Vector3<f64>], lo: &Vector3<f64>, hi: &Vector3<f64>) -> bool {
    (0..3).all(|k| {
        let pmin = points.iter().map(|p| p[k]).fold(f64::INFINITY, f64::min);
        let pmax = points
            .iter()
            .map(|p| p[k])
            .fold(f64::NEG_INFINITY, f64::max);
        pmax >= lo[k] && pmin <= hi[k]
    })
}
