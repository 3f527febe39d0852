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
