//! The 3-node flat shell for mesh transitions: MITC3 bending (Lee & Bathe 2004), the
//! constant-strain membrane, the same drilling penalty as the quad.
//!
//! Area coordinates r, s (N₁ = 1 − r − s, N₂ = r, N₃ = s); nodes counter-clockwise about the
//! normal. Local degrees of freedom per node: u, v, w, θx, θy, θz.

use nalgebra::{Matrix2, SMatrix, Vector3};

use super::{
    DRILLING_PENALTY, ElementGeometryError, Facet, Matrix6, ShellSection, rigidities, to_global,
};

/// An 18 × 18 element matrix.
pub type Matrix18 = SMatrix<f64, 18, 18>;
type Row18 = SMatrix<f64, 1, 18>;

/// The three-point interior rule, exact for quadratics: (r, s), weight 1/6 each.
const POINTS: [(f64, f64); 3] = [
    (1.0 / 6.0, 1.0 / 6.0),
    (2.0 / 3.0, 1.0 / 6.0),
    (1.0 / 6.0, 2.0 / 3.0),
];

fn shape(r: f64, s: f64) -> [f64; 3] {
    [1.0 - r - s, r, s]
}

/// A 3-node shell element.
#[derive(Debug, Clone, PartialEq)]
pub struct Mitc3 {
    /// Its plane.
    pub facet: Facet<3>,
    /// Material and thickness.
    pub section: ShellSection,
    transforms: [Matrix6; 3],
    /// J = [[x_r, y_r], [x_s, y_s]] (constant).
    jac: Matrix2<f64>,
    /// ∂Nᵢ/∂x, ∂Nᵢ/∂y (constant).
    dx: [f64; 3],
    dy: [f64; 3],
}

impl Mitc3 {
    /// The element on three nodes (global coordinates, m).
    pub fn new(nodes: &[[f64; 3]; 3], section: ShellSection) -> Result<Self, ElementGeometryError> {
        let facet = Facet::new(nodes)?;
        let p = &facet.local_xy;
        let jac = Matrix2::new(
            p[1][0] - p[0][0],
            p[1][1] - p[0][1],
            p[2][0] - p[0][0],
            p[2][1] - p[0][1],
        );
        let inv = jac
            .try_inverse()
            .ok_or(ElementGeometryError::Degenerate(0.0))?;
        let (dr, ds) = ([-1.0, 1.0, 0.0], [-1.0, 0.0, 1.0]);
        let dx = std::array::from_fn(|i| inv[(0, 0)] * dr[i] + inv[(0, 1)] * ds[i]);
        let dy = std::array::from_fn(|i| inv[(1, 0)] * dr[i] + inv[(1, 1)] * ds[i]);
        Ok(Mitc3 {
            transforms: facet.node_transforms(),
            facet,
            section,
            jac,
            dx,
            dy,
        })
    }

    /// Area, m².
    pub fn area_m2(&self) -> f64 {
        0.5 * self.jac.determinant()
    }

    fn membrane_rows(&self) -> SMatrix<f64, 3, 18> {
        let mut b = SMatrix::<f64, 3, 18>::zeros();
        for i in 0..3 {
            b[(0, 6 * i)] = self.dx[i];
            b[(1, 6 * i + 1)] = self.dy[i];
            b[(2, 6 * i)] = self.dy[i];
            b[(2, 6 * i + 1)] = self.dx[i];
        }
        b
    }

    fn bending_rows(&self) -> SMatrix<f64, 3, 18> {
        let mut b = SMatrix::<f64, 3, 18>::zeros();
        for i in 0..3 {
            b[(0, 6 * i + 4)] = self.dx[i];
            b[(1, 6 * i + 3)] = -self.dy[i];
            b[(2, 6 * i + 4)] = self.dy[i];
            b[(2, 6 * i + 3)] = -self.dx[i];
        }
        b
    }

    fn drilling_row(&self, r: f64, s: f64) -> Row18 {
        let n = shape(r, s);
        let mut b = Row18::zeros();
        for i in 0..3 {
            b[6 * i] = 0.5 * self.dy[i];
            b[6 * i + 1] = -0.5 * self.dx[i];
            b[6 * i + 5] = n[i];
        }
        b
    }

    /// Covariant shear along r (`along_r`) or s at a point: ∂w/∂r + x_r θy − y_r θx.
    fn covariant_shear_row(&self, r: f64, s: f64, along_r: bool) -> Row18 {
        let n = shape(r, s);
        let (dn, row) = if along_r {
            ([-1.0, 1.0, 0.0], 0)
        } else {
            ([-1.0, 0.0, 1.0], 1)
        };
        let (x_d, y_d) = (self.jac[(row, 0)], self.jac[(row, 1)]);
        let mut b = Row18::zeros();
        for i in 0..3 {
            b[6 * i + 2] = dn[i];
            b[6 * i + 4] = x_d * n[i];
            b[6 * i + 3] = -y_d * n[i];
        }
        b
    }

    /// The MITC3 shear rows (γxz, γyz) at (r, s): ẽ_rt = e_rt⁽¹⁾ + c s, ẽ_st = e_st⁽²⁾ − c r,
    /// c = e_st⁽²⁾ − e_rt⁽¹⁾ − e_st⁽³⁾ + e_rt⁽³⁾, tying points (½, 0), (0, ½), (½, ½) — the
    /// tangential shear is constant along each edge.
    fn shear_rows(&self, r: f64, s: f64) -> SMatrix<f64, 2, 18> {
        let e_rt1 = self.covariant_shear_row(0.5, 0.0, true);
        let e_st2 = self.covariant_shear_row(0.0, 0.5, false);
        let e_rt3 = self.covariant_shear_row(0.5, 0.5, true);
        let e_st3 = self.covariant_shear_row(0.5, 0.5, false);
        let c = e_st2 - e_rt1 - e_st3 + e_rt3;
        let g_r = e_rt1 + c * s;
        let g_s = e_st2 - c * r;
        let inv = self.jac.try_inverse().expect("invertible");
        let mut b = SMatrix::<f64, 2, 18>::zeros();
        for k in 0..18 {
            b[(0, k)] = inv[(0, 0)] * g_r[k] + inv[(0, 1)] * g_s[k];
            b[(1, k)] = inv[(1, 0)] * g_r[k] + inv[(1, 1)] * g_s[k];
        }
        b
    }

    /// Stiffness in local degrees of freedom.
    pub fn local_stiffness(&self) -> Matrix18 {
        let (cm, cb, shear) = rigidities(&self.section);
        let area = self.area_m2();
        let bm = self.membrane_rows();
        let bb = self.bending_rows();
        let mut k = bm.transpose() * cm * bm * area + bb.transpose() * cb * bb * area;
        let drill = DRILLING_PENALTY * self.section.shear_pa() * self.section.thickness_m;
        let w = area / 3.0;
        for (r, s) in POINTS {
            let bs = self.shear_rows(r, s);
            let bd = self.drilling_row(r, s);
            k += bs.transpose() * bs * (shear * w);
            k += bd.transpose() * bd * (drill * w);
        }
        0.5 * (k + k.transpose())
    }

    /// Stiffness in global degrees of freedom.
    pub fn stiffness(&self) -> Matrix18 {
        to_global(&self.local_stiffness(), &self.transforms)
    }

    /// Mass in global degrees of freedom, consistent or lumped (row sums).
    pub fn mass(&self, lumped: bool) -> Matrix18 {
        let s = &self.section;
        let t = s.thickness_m;
        let (translational, rotary) = (s.density_kg_m3 * t, s.density_kg_m3 * t * t * t / 12.0);
        let area = self.area_m2();
        let mut m = Matrix18::zeros();
        for i in 0..3 {
            for j in 0..3 {
                let nn = area / 12.0 * if i == j { 2.0 } else { 1.0 };
                for d in 0..6 {
                    let c = if d < 3 { translational } else { rotary };
                    m[(6 * i + d, 6 * j + d)] = c * nn;
                }
            }
        }
        if lumped {
            let mut diag = Matrix18::zeros();
            for r in 0..18 {
                diag[(r, r)] = m.row(r).sum();
            }
            m = diag;
        }
        to_global(&m, &self.transforms)
    }

    /// The linear map from the 18 global nodal displacements to the surface stresses (constant
    /// over the element): σx, σy, τxy at the bottom, then the top (local axes, Pa).
    pub fn stress_operator(&self) -> SMatrix<f64, 6, 18> {
        let c = self.section.plane_stress();
        let half = self.section.thickness_m / 2.0;
        let bm = self.membrane_rows();
        let bb = self.bending_rows();
        let mut local = SMatrix::<f64, 6, 18>::zeros();
        local
            .fixed_view_mut::<3, 18>(0, 0)
            .copy_from(&(c * (bm - bb * half)));
        local
            .fixed_view_mut::<3, 18>(3, 0)
            .copy_from(&(c * (bm + bb * half)));
        let mut t = Matrix18::zeros();
        for i in 0..3 {
            t.fixed_view_mut::<6, 6>(6 * i, 6 * i)
                .copy_from(&self.transforms[i]);
        }
        local * t
    }

    /// Area coordinates (r, s) of a global point projected on the plane; `None` outside the
    /// element (beyond `tolerance`).
    pub fn natural_coordinates(&self, point: [f64; 3], tolerance: f64) -> Option<(f64, f64)> {
        let d = Vector3::from(point) - self.facet.centre;
        let p = &self.facet.local_xy;
        let x = self.facet.axes.row(0).transpose().dot(&d) - p[0][0];
        let y = self.facet.axes.row(1).transpose().dot(&d) - p[0][1];
        // [x, y] = Jᵀ [r, s].
        let rs = self.jac.transpose().try_inverse()? * nalgebra::Vector2::new(x, y);
        let (r, s) = (rs[0], rs[1]);
        (r >= -tolerance && s >= -tolerance && r + s <= 1.0 + tolerance).then_some((r, s))
    }
}
