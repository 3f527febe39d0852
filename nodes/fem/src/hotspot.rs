//! Hot-spot stress by surface extrapolation (IIW; DNV-RP-C203 type "a"): with a t × t mesh at
//! the hot spot, σ_hs = 1.5 σ(0.5 t) − 0.5 σ(1.5 t), the surface stress normal to the weld toe
//! read at 0.5 t and 1.5 t from it (paper §5.2). The result is a fixed linear functional of the
//! displacements — one row over the free degrees of freedom — so a stress history costs one
//! dot product per sample (and fits the reduced modal and quasi-static methods).

use nalgebra::Vector3;

use crate::dynamics::SparseVector;
use crate::mapping::NotOnMesh;
use crate::structure::{Element, Model};

/// Which surface of the plate the weld toe is on, relative to the element normal e₃.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Surface {
    /// z = +t/2 (the side the normal points to).
    Top,
    /// z = −t/2.
    Bottom,
}

/// A hot spot: the weld toe, the direction across the weld into the plate (the stress read is
/// the normal stress along it), the surface.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct HotSpot {
    /// Name (e.g. "HS1").
    pub name: String,
    /// The weld toe, m.
    pub toe_m: [f64; 3],
    /// From the toe into the plate, along which the read-out points lie (need not be unit).
    pub direction: [f64; 3],
    /// The surface.
    pub surface: Surface,
}

/// The hot-spot row could not be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum HotSpotError {
    /// A read-out point is off the mesh.
    #[error("hot spot {name}: read-out point {which}: {source}")]
    NotOnMesh {
        /// Hot spot.
        name: String,
        /// "0.5t" or "1.5t".
        which: &'static str,
        /// Where.
        source: NotOnMesh,
    },
    /// The toe is not on a shell.
    #[error("hot spot {name}: the weld toe: {source}")]
    ToeNotOnMesh {
        /// Hot spot.
        name: String,
        /// Where.
        source: NotOnMesh,
    },
}

/// The normal stress along `direction` at a located point on `surface`, as a row.
fn stress_row(
    model: &Model,
    element: usize,
    natural: (f64, f64),
    direction: Vector3<f64>,
    surface: Surface,
) -> SparseVector {
    let axes = match &model.elements[element] {
        Element::Quad(q, _) => q.facet.axes,
        Element::Tri(t, _) => t.facet.axes,
        Element::Beam(..) => unreachable!("located points lie on shells"),
    };
    let (c, s) = (
        axes.row(0).transpose().dot(&direction),
        axes.row(1).transpose().dot(&direction),
    );
    let norm = (c * c + s * s).sqrt();
    let (c, s) = (c / norm, s / norm);
    let weights = [c * c, s * s, 2.0 * c * s];
    let rows = model
        .stress_rows(element, natural.0, natural.1)
        .expect("a shell element");
    let base = if surface == Surface::Top { 3 } else { 0 };
    let mut out: SparseVector = Vec::new();
    for (k, w) in weights.iter().enumerate() {
        for &(i, v) in &rows[base + k] {
            out.push((i, w * v));
        }
    }
    merge(out)
}

fn merge(mut row: SparseVector) -> SparseVector {
    row.sort_by_key(|e| e.0);
    let mut out: SparseVector = Vec::with_capacity(row.len());
    for (i, v) in row {
        match out.last_mut() {
            Some(last) if last.0 == i => last.1 += v,
            _ => out.push((i, v)),
        }
    }
    out
}

impl Model {
    /// The hot-spot stress of `hs` as a row over the free degrees of freedom (Pa per m or rad),
    /// and the plate thickness used for the read-out points (that of the element at the toe).
    pub fn hot_spot_row(&self, hs: &HotSpot) -> Result<(SparseVector, f64), HotSpotError> {
        let search = 1e-3 + self.max_thickness();
        let toe = self
            .locate(hs.toe_m, search)
            .map_err(|source| HotSpotError::ToeNotOnMesh {
                name: hs.name.clone(),
                source,
            })?;
        let (t, normal) = match &self.elements[toe.element] {
            Element::Quad(q, _) => (q.section.thickness_m, q.facet.axes.row(2).transpose()),
            Element::Tri(e, _) => (e.section.thickness_m, e.facet.axes.row(2).transpose()),
            Element::Beam(..) => unreachable!(),
        };
        let d = Vector3::from(hs.direction);
        let d = (d - normal * d.dot(&normal)).normalize();
        let mut row: SparseVector = Vec::new();
        for (factor, distance, which) in [(1.5, 0.5, "0.5t"), (-0.5, 1.5, "1.5t")] {
            let p: [f64; 3] = (Vector3::from(hs.toe_m) + d * (distance * t)).into();
            let at = self
                .locate(p, search)
                .map_err(|source| HotSpotError::NotOnMesh {
                    name: hs.name.clone(),
                    which,
                    source,
                })?;
            for (i, v) in stress_row(self, at.element, at.natural, d, hs.surface) {
                row.push((i, factor * v));
            }
        }
        Ok((merge(row), t))
    }

    /// The largest shell thickness, m.
    pub fn max_thickness(&self) -> f64 {
        self.structure
            .shell_sections
            .iter()
            .map(|s| s.thickness_m)
            .fold(0.0, f64::max)
    }
}
