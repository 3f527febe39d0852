//! Flat shell elements for the plating of the hull (paper §5.2): the 4-node [`quad`] and the
//! 3-node [`tri`] for transitions.
//!
//! Each element is a plate-bending part and a membrane part on the element's own plane, with six
//! degrees of freedom per node (u, v, w, θx, θy, θz in global axes, so that plates meeting at an
//! angle and stiffeners connect without special treatment):
//!
//! * bending: Reissner–Mindlin with the transverse shear of MITC (Bathe & Dvorkin 1985 for the
//!   quad, Lee & Bathe 2004 for the triangle), which removes shear locking;
//! * membrane: the bilinear quad with Taylor's incompatible modes (QM6, patch-test corrected),
//!   which removes the parasitic in-plane shear of bending; the constant-strain triangle;
//! * drilling rotation: a penalty tying θz to the in-plane rotation ½(∂v/∂x − ∂u/∂y) of the
//!   membrane (after Hughes & Brezzi), objective (a rigid rotation costs nothing). Its weight
//!   [`DRILLING_PENALTY`] = 0.1 G is a measured compromise: below about 0.01 G the nodal rotation
//!   about a normal is nearly free where neighbouring facets are almost coplanar, and the twisted
//!   beam comes out 30 % too flexible (1e-3 G) or a mechanism (1e-6 G); at G the coarse pinched
//!   hemisphere locks (4 × 4: 0.14 of the answer). See `examples/shell_convergence.rs`.
//!
//! A warped quad is put on its mean plane and joined to its nodes by rigid links (the warping
//! correction), see [`Facet`].
//!
//! Local axes: e₃ the element normal, e₁ in the plane along the first edge, e₂ = e₃ × e₁.
//! Rotations are rotation vectors (right-handed), so a point at height z above the mid-plane moves
//! by u = z θy, v = −z θx.

pub mod quad;
pub mod tri;

use nalgebra::{Matrix3, SMatrix, Vector3};

/// The drilling penalty γ / G: the drilling stiffness is γ t ∫ (θz − ω)² dA (see the module
/// documentation for why 0.1).
pub const DRILLING_PENALTY: f64 = 0.1;

/// The shear correction factor of a homogeneous plate.
pub const SHEAR_FACTOR: f64 = 5.0 / 6.0;

/// Material and thickness of a shell. SI units.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ShellSection {
    /// Thickness, m.
    pub thickness_m: f64,
    /// Young's modulus, Pa.
    pub young_pa: f64,
    /// Poisson's ratio.
    pub poisson: f64,
    /// Density, kg/m³.
    pub density_kg_m3: f64,
}

impl ShellSection {
    /// Hull steel of thickness `t` (m): E = 206 GPa, ν = 0.3, ρ = 7850 kg/m³.
    pub fn steel(thickness_m: f64) -> ShellSection {
        ShellSection {
            thickness_m,
            young_pa: 2.06e11,
            poisson: 0.3,
            density_kg_m3: 7850.0,
        }
    }

    /// Plane-stress elasticity matrix (σx, σy, τxy from εx, εy, γxy), Pa.
    pub fn plane_stress(&self) -> Matrix3<f64> {
        let (e, nu) = (self.young_pa, self.poisson);
        let c = e / (1.0 - nu * nu);
        Matrix3::new(
            c,
            c * nu,
            0.0,
            c * nu,
            c,
            0.0,
            0.0,
            0.0,
            c * (1.0 - nu) / 2.0,
        )
    }

    /// Shear modulus, Pa.
    pub fn shear_pa(&self) -> f64 {
        self.young_pa / (2.0 * (1.0 + self.poisson))
    }

    /// Why this section cannot be used, if it cannot.
    pub fn invalid(&self) -> Option<String> {
        let ok = |v: f64| v.is_finite() && v > 0.0;
        if !ok(self.thickness_m) {
            return Some(format!(
                "thickness {} m: it must be positive",
                self.thickness_m
            ));
        }
        if !ok(self.young_pa) {
            return Some(format!(
                "Young's modulus {} Pa: it must be positive",
                self.young_pa
            ));
        }
        if !(self.poisson > -1.0 && self.poisson < 0.5) {
            return Some(format!(
                "Poisson's ratio {}: it must lie in (−1, 0.5)",
                self.poisson
            ));
        }
        if !(self.density_kg_m3.is_finite() && self.density_kg_m3 >= 0.0) {
            return Some(format!(
                "density {} kg/m³: it must be zero or positive",
                self.density_kg_m3
            ));
        }
        None
    }
}

/// Why an element cannot be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ElementGeometryError {
    /// Nodes coincide or lie on a line.
    #[error("its nodes coincide or lie on one line (area {0:e} m²)")]
    Degenerate(f64),
    /// A quad that is not convex in its plane (or whose nodes are not in order around it).
    #[error("it is not convex, or its nodes are not in order around it (corner {0})")]
    NotConvex(usize),
    /// A quad too far from flat for a flat element.
    #[error(
        "it is warped by {0:.3} of its size (at most 0.1): split it into two triangles or refine"
    )]
    Warped(f64),
}

/// The plane of an element: local axes and the nodes' local coordinates.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Facet<const N: usize> {
    /// Rows e₁, e₂, e₃ (global → local).
    pub axes: Matrix3<f64>,
    /// Centre (mean of the nodes), m.
    pub centre: Vector3<f64>,
    /// Local x, y of each node projected on the plane, m.
    pub local_xy: [[f64; 2]; N],
    /// Distance of each node from the plane along e₃ (zero unless the quad is warped), m.
    pub warp_m: [f64; N],
}

impl<const N: usize> Facet<N> {
    /// The plane through `nodes` (3: the triangle's plane; 4: the mean plane, normal along the
    /// cross product of the diagonals).
    pub fn new(nodes: &[[f64; 3]; N]) -> Result<Self, ElementGeometryError> {
        let p: Vec<Vector3<f64>> = nodes.iter().map(|&x| Vector3::from(x)).collect();
        let centre = p.iter().sum::<Vector3<f64>>() / N as f64;
        let normal = if N == 3 {
            (p[1] - p[0]).cross(&(p[2] - p[0]))
        } else {
            (p[2] - p[0]).cross(&(p[3] - p[1]))
        };
        let size = (0..N)
            .map(|i| (p[(i + 1) % N] - p[i]).norm())
            .fold(0.0, f64::max);
        let area_scale = normal.norm() / 2.0;
        if area_scale.is_nan() || area_scale <= 1e-10 * size * size {
            return Err(ElementGeometryError::Degenerate(area_scale));
        }
        let e3 = normal.normalize();
        let d01 = p[1] - p[0];
        let e1 = (d01 - e3 * d01.dot(&e3)).normalize();
        let e2 = e3.cross(&e1);
        let axes = Matrix3::from_rows(&[e1.transpose(), e2.transpose(), e3.transpose()]);
        let mut local_xy = [[0.0; 2]; N];
        let mut warp_m = [0.0; N];
        for i in 0..N {
            let d = p[i] - centre;
            local_xy[i] = [d.dot(&e1), d.dot(&e2)];
            warp_m[i] = d.dot(&e3);
        }
        if N == 4 {
            let warp = warp_m.iter().fold(0.0f64, |a, &h| a.max(h.abs())) / size;
            if warp > 0.1 {
                return Err(ElementGeometryError::Warped(warp));
            }
            for i in 0..4 {
                let [a, b, c] = [i, (i + 1) % 4, (i + 2) % 4].map(|k| local_xy[k]);
                let cross = (b[0] - a[0]) * (c[1] - b[1]) - (b[1] - a[1]) * (c[0] - b[0]);
                if cross <= 1e-12 * size * size {
                    return Err(ElementGeometryError::NotConvex((i + 1) % 4));
                }
            }
        }
        Ok(Facet {
            axes,
            centre,
            local_xy,
            warp_m,
        })
    }

    /// The normal stress along a global direction `dir` (projected on the plane, normalised) from
    /// local plane stresses σx, σy, τxy: σ = σx c² + σy s² + 2 τxy c s.
    pub fn normal_stress_along(&self, local: [f64; 3], dir: [f64; 3]) -> f64 {
        let d = Vector3::from(dir);
        let (c, s) = (
            self.axes.row(0).transpose().dot(&d),
            self.axes.row(1).transpose().dot(&d),
        );
        let norm = (c * c + s * s).sqrt();
        let (c, s) = (c / norm, s / norm);
        local[0] * c * c + local[1] * s * s + 2.0 * local[2] * c * s
    }

    /// The transformation from global nodal degrees of freedom to local ones at the projected
    /// nodes, one 6 × 6 block Tᵢ per node: u_local = R (u + θ × r), θ_local = R θ, with r = −h e₃
    /// the rigid link from the node to its projection. See [`to_global`].
    pub fn node_transforms(&self) -> [Matrix6; N] {
        let r = self.axes;
        let e3 = Vector3::new(r[(2, 0)], r[(2, 1)], r[(2, 2)]);
        std::array::from_fn(|i| {
            let link = -e3 * self.warp_m[i];
            let mut t = Matrix6::zeros();
            t.fixed_view_mut::<3, 3>(0, 0).copy_from(&r);
            t.fixed_view_mut::<3, 3>(0, 3)
                .copy_from(&(-r * link.cross_matrix()));
            t.fixed_view_mut::<3, 3>(3, 3).copy_from(&r);
            t
        })
    }
}

/// A 6 × 6 block.
pub type Matrix6 = SMatrix<f64, 6, 6>;

/// An element matrix in local degrees of freedom turned global: blocks Tᵢᵀ K_ij T_j.
pub fn to_global<const D: usize>(local: &SMatrix<f64, D, D>, t: &[Matrix6]) -> SMatrix<f64, D, D> {
    let n = D / 6;
    assert_eq!(t.len(), n);
    let mut out = SMatrix::<f64, D, D>::zeros();
    for i in 0..n {
        for j in 0..n {
            let block = t[i].transpose() * local.fixed_view::<6, 6>(6 * i, 6 * j) * t[j];
            out.fixed_view_mut::<6, 6>(6 * i, 6 * j).copy_from(&block);
        }
    }
    out
}

/// The in-plane elasticity, bending rigidity and shear rigidity of a section, per unit width:
/// (t·C, t³/12·C, κ G t).
pub(crate) fn rigidities(s: &ShellSection) -> (Matrix3<f64>, Matrix3<f64>, f64) {
    let c = s.plane_stress();
    let t = s.thickness_m;
    (
        c * t,
        c * (t * t * t / 12.0),
        SHEAR_FACTOR * s.shear_pa() * t,
    )
}
