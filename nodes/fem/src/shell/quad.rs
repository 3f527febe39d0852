//! The 4-node flat shell: MITC4 bending (Bathe & Dvorkin 1985), the QM6 membrane with
//! incompatible modes (Taylor, Beresford & Wilson 1976), a drilling penalty.
//!
//! Natural coordinates ξ, η ∈ [−1, 1]; nodes at (−1, −1), (1, −1), (1, 1), (−1, 1), counter-
//! clockwise about the normal. Local degrees of freedom per node: u, v, w, θx, θy, θz.

use nalgebra::{Matrix2, Matrix3, SMatrix, Vector3};

use super::{
    DRILLING_PENALTY, ElementGeometryError, Facet, Matrix6, ShellSection, rigidities, to_global,
};

/// A 24 × 24 element matrix.
pub type Matrix24 = SMatrix<f64, 24, 24>;
type Row24 = SMatrix<f64, 1, 24>;

const CORNERS: [[f64; 2]; 4] = [[-1.0, -1.0], [1.0, -1.0], [1.0, 1.0], [-1.0, 1.0]];
const GAUSS: f64 = 0.577_350_269_189_625_8;

/// Shape functions and their natural derivatives at (ξ, η).
fn shape(xi: f64, eta: f64) -> ([f64; 4], [f64; 4], [f64; 4]) {
    let mut n = [0.0; 4];
    let mut dxi = [0.0; 4];
    let mut deta = [0.0; 4];
    for (i, [a, b]) in CORNERS.iter().enumerate() {
        n[i] = 0.25 * (1.0 + a * xi) * (1.0 + b * eta);
        dxi[i] = 0.25 * a * (1.0 + b * eta);
        deta[i] = 0.25 * b * (1.0 + a * xi);
    }
    (n, dxi, deta)
}

/// A 4-node shell element.
#[derive(Debug, Clone, PartialEq)]
pub struct Mitc4 {
    /// Its plane.
    pub facet: Facet<4>,
    /// Material and thickness.
    pub section: ShellSection,
    transforms: [Matrix6; 4],
}

/// Geometry at one point: Jacobian J = [[x_ξ, y_ξ], [x_η, y_η]], its determinant, and the
/// Cartesian derivatives of the shape functions.
struct Point {
    n: [f64; 4],
    jac: Matrix2<f64>,
    det: f64,
    dx: [f64; 4],
    dy: [f64; 4],
}

impl Mitc4 {
    /// The element on four nodes (global coordinates, m).
    pub fn new(nodes: &[[f64; 3]; 4], section: ShellSection) -> Result<Self, ElementGeometryError> {
        let facet = Facet::new(nodes)?;
        Ok(Mitc4 {
            transforms: facet.node_transforms(),
            facet,
            section,
        })
    }

    fn point(&self, xi: f64, eta: f64) -> Point {
        let (n, dxi, deta) = shape(xi, eta);
        let xy = &self.facet.local_xy;
        let mut jac = Matrix2::zeros();
        for i in 0..4 {
            jac[(0, 0)] += dxi[i] * xy[i][0];
            jac[(0, 1)] += dxi[i] * xy[i][1];
            jac[(1, 0)] += deta[i] * xy[i][0];
            jac[(1, 1)] += deta[i] * xy[i][1];
        }
        let det = jac.determinant();
        let inv = jac
            .try_inverse()
            .expect("a convex quad has an invertible Jacobian");
        let mut dx = [0.0; 4];
        let mut dy = [0.0; 4];
        for i in 0..4 {
            dx[i] = inv[(0, 0)] * dxi[i] + inv[(0, 1)] * deta[i];
            dy[i] = inv[(1, 0)] * dxi[i] + inv[(1, 1)] * deta[i];
        }
        Point {
            n,
            jac,
            det,
            dx,
            dy,
        }
    }

    /// Membrane strain rows (εx, εy, γxy) of the compatible field.
    fn membrane_rows(p: &Point) -> SMatrix<f64, 3, 24> {
        let mut b = SMatrix::<f64, 3, 24>::zeros();
        for i in 0..4 {
            b[(0, 6 * i)] = p.dx[i];
            b[(1, 6 * i + 1)] = p.dy[i];
            b[(2, 6 * i)] = p.dy[i];
            b[(2, 6 * i + 1)] = p.dx[i];
        }
        b
    }

    /// Membrane strain rows of the four incompatible modes (1 − ξ², 1 − η² in u and in v),
    /// with the Jacobian of the centre and the factor det J₀ / det J so that the element passes
    /// the patch test.
    fn incompatible_rows(xi: f64, eta: f64, p: &Point, centre: &Point) -> SMatrix<f64, 3, 4> {
        let inv0 = centre.jac.try_inverse().expect("invertible at the centre");
        let scale = centre.det / p.det;
        // Natural derivatives of the two modes.
        let modes = [[-2.0 * xi, 0.0], [0.0, -2.0 * eta]];
        let mut b = SMatrix::<f64, 3, 4>::zeros();
        for (k, [d_xi, d_eta]) in modes.iter().enumerate() {
            let px = scale * (inv0[(0, 0)] * d_xi + inv0[(0, 1)] * d_eta);
            let py = scale * (inv0[(1, 0)] * d_xi + inv0[(1, 1)] * d_eta);
            b[(0, k)] = px; // u modes
            b[(2, k)] = py;
            b[(1, 2 + k)] = py; // v modes
            b[(2, 2 + k)] = px;
        }
        b
    }

    /// Drilling row θz − ½(∂v/∂x − ∂u/∂y).
    fn drilling_row(p: &Point) -> Row24 {
        let mut b = Row24::zeros();
        for i in 0..4 {
            b[6 * i] = 0.5 * p.dy[i];
            b[6 * i + 1] = -0.5 * p.dx[i];
            b[6 * i + 5] = p.n[i];
        }
        b
    }

    /// Curvature rows (κx = ∂θy/∂x, κy = −∂θx/∂y, κxy = ∂θy/∂y − ∂θx/∂x).
    fn bending_rows(p: &Point) -> SMatrix<f64, 3, 24> {
        let mut b = SMatrix::<f64, 3, 24>::zeros();
        for i in 0..4 {
            b[(0, 6 * i + 4)] = p.dx[i];
            b[(1, 6 * i + 3)] = -p.dy[i];
            b[(2, 6 * i + 4)] = p.dy[i];
            b[(2, 6 * i + 3)] = -p.dx[i];
        }
        b
    }

    /// The covariant transverse shear strain along ξ (`along_xi`) or η at a point:
    /// γ_ξ = ∂w/∂ξ + x_ξ θy − y_ξ θx.
    fn covariant_shear_row(&self, xi: f64, eta: f64, along_xi: bool) -> Row24 {
        let (n, dxi, deta) = shape(xi, eta);
        let p = self.point(xi, eta);
        let (dn, row) = if along_xi { (dxi, 0) } else { (deta, 1) };
        let (x_d, y_d) = (p.jac[(row, 0)], p.jac[(row, 1)]);
        let mut b = Row24::zeros();
        for i in 0..4 {
            b[6 * i + 2] = dn[i];
            b[6 * i + 4] = x_d * n[i];
            b[6 * i + 3] = -y_d * n[i];
        }
        b
    }

    /// The covariant shear rows at the four tying points (edge midpoints): γ_ξ at (0, −1) and
    /// (0, 1), γ_η at (−1, 0) and (1, 0). They do not depend on the integration point.
    fn tying_rows(&self) -> [Row24; 4] {
        [
            self.covariant_shear_row(0.0, -1.0, true),
            self.covariant_shear_row(0.0, 1.0, true),
            self.covariant_shear_row(-1.0, 0.0, false),
            self.covariant_shear_row(1.0, 0.0, false),
        ]
    }

    /// The MITC4 shear rows (γxz, γyz) at a point: the covariant strains interpolated from the
    /// tying points ([`Mitc4::tying_rows`]), then turned Cartesian with J⁻¹.
    fn shear_rows(xi: f64, eta: f64, p: &Point, tying: &[Row24; 4]) -> SMatrix<f64, 2, 24> {
        let g_xi = tying[0] * (0.5 * (1.0 - eta)) + tying[1] * (0.5 * (1.0 + eta));
        let g_eta = tying[2] * (0.5 * (1.0 - xi)) + tying[3] * (0.5 * (1.0 + xi));
        let inv = p.jac.try_inverse().expect("invertible");
        let mut b = SMatrix::<f64, 2, 24>::zeros();
        for c in 0..24 {
            b[(0, c)] = inv[(0, 0)] * g_xi[c] + inv[(0, 1)] * g_eta[c];
            b[(1, c)] = inv[(1, 0)] * g_xi[c] + inv[(1, 1)] * g_eta[c];
        }
        b
    }

    fn gauss_points() -> [(f64, f64); 4] {
        [
            (-GAUSS, -GAUSS),
            (GAUSS, -GAUSS),
            (GAUSS, GAUSS),
            (-GAUSS, GAUSS),
        ]
    }

    /// The membrane blocks: compatible–compatible, compatible–incompatible, incompatible–
    /// incompatible (local degrees of freedom).
    fn membrane_blocks(&self) -> (Matrix24, SMatrix<f64, 24, 4>, SMatrix<f64, 4, 4>) {
        let (cm, _, _) = rigidities(&self.section);
        let mut kcc = Matrix24::zeros();
        let mut kci = SMatrix::<f64, 24, 4>::zeros();
        let mut kii = SMatrix::<f64, 4, 4>::zeros();
        let centre = self.point(0.0, 0.0);
        for (xi, eta) in Self::gauss_points() {
            let p = self.point(xi, eta);
            let bc = Self::membrane_rows(&p);
            let bi = Self::incompatible_rows(xi, eta, &p, &centre);
            kcc += bc.transpose() * cm * bc * p.det;
            kci += bc.transpose() * cm * bi * p.det;
            kii += bi.transpose() * cm * bi * p.det;
        }
        (kcc, kci, kii)
    }

    /// Stiffness in local degrees of freedom at the projected nodes.
    pub fn local_stiffness(&self) -> Matrix24 {
        let (_, cb, shear) = rigidities(&self.section);
        let (kcc, kci, kii) = self.membrane_blocks();
        let kii_inv = kii
            .try_inverse()
            .expect("the incompatible modes are independent");
        let mut k = kcc - kci * kii_inv * kci.transpose();
        let drill = DRILLING_PENALTY * self.section.shear_pa() * self.section.thickness_m;
        let tying = self.tying_rows();
        for (xi, eta) in Self::gauss_points() {
            let p = self.point(xi, eta);
            let bb = Self::bending_rows(&p);
            let bs = Self::shear_rows(xi, eta, &p, &tying);
            let bd = Self::drilling_row(&p);
            k += bb.transpose() * cb * bb * p.det;
            k += bs.transpose() * bs * (shear * p.det);
            k += bd.transpose() * bd * (drill * p.det);
        }
        0.5 * (k + k.transpose())
    }

    /// Stiffness in global degrees of freedom (u, v, w, θx, θy, θz of each node).
    pub fn stiffness(&self) -> Matrix24 {
        to_global(&self.local_stiffness(), &self.transforms)
    }

    /// Mass in global degrees of freedom: consistent (∫ Nᵢ Nⱼ ρt for translations, ρt³/12 for
    /// rotations) or lumped (the row sums on the diagonal).
    pub fn mass(&self, lumped: bool) -> Matrix24 {
        let s = &self.section;
        let t = s.thickness_m;
        let (translational, rotary) = (s.density_kg_m3 * t, s.density_kg_m3 * t * t * t / 12.0);
        let mut m = Matrix24::zeros();
        for (xi, eta) in Self::gauss_points() {
            let p = self.point(xi, eta);
            for i in 0..4 {
                for j in 0..4 {
                    let nn = p.n[i] * p.n[j] * p.det;
                    for d in 0..6 {
                        let c = if d < 3 { translational } else { rotary };
                        m[(6 * i + d, 6 * j + d)] += c * nn;
                    }
                }
            }
        }
        if lumped {
            let mut diag = Matrix24::zeros();
            for r in 0..24 {
                diag[(r, r)] = m.row(r).sum();
            }
            m = diag;
        }
        to_global(&m, &self.transforms)
    }

    /// Area of the projected element, m².
    pub fn area_m2(&self) -> f64 {
        Self::gauss_points()
            .iter()
            .map(|&(xi, eta)| self.point(xi, eta).det)
            .sum()
    }

    /// The linear map from the element's 24 global nodal displacements to the surface stresses
    /// at (ξ, η): rows σx, σy, τxy at the bottom, then at the top (local axes, Pa). The
    /// incompatible modes are recovered from the nodal displacements.
    pub fn stress_operator(&self, xi: f64, eta: f64) -> SMatrix<f64, 6, 24> {
        let (_, kci, kii) = self.membrane_blocks();
        let kii_inv = kii.try_inverse().expect("independent modes");
        // α = −K_ii⁻¹ K_ic u (local).
        let recover = -kii_inv * kci.transpose();
        let p = self.point(xi, eta);
        let centre = self.point(0.0, 0.0);
        let membrane =
            Self::membrane_rows(&p) + Self::incompatible_rows(xi, eta, &p, &centre) * recover;
        let curvature = Self::bending_rows(&p);
        let c: Matrix3<f64> = self.section.plane_stress();
        let half = self.section.thickness_m / 2.0;
        let bottom = c * (membrane - curvature * half);
        let top = c * (membrane + curvature * half);
        let mut local = SMatrix::<f64, 6, 24>::zeros();
        local.fixed_view_mut::<3, 24>(0, 0).copy_from(&bottom);
        local.fixed_view_mut::<3, 24>(3, 0).copy_from(&top);
        // Global → local nodal degrees of freedom.
        let mut t = Matrix24::zeros();
        for i in 0..4 {
            t.fixed_view_mut::<6, 6>(6 * i, 6 * i)
                .copy_from(&self.transforms[i]);
        }
        local * t
    }

    /// The bilinear shape functions N₁…N₄ at (ξ, η).
    pub fn shape_functions(xi: f64, eta: f64) -> [f64; 4] {
        shape(xi, eta).0
    }

    /// The shape functions and their derivatives ∂N/∂ξ, ∂N/∂η at (ξ, η).
    pub fn shape_and_derivatives(xi: f64, eta: f64) -> ([f64; 4], [f64; 4], [f64; 4]) {
        shape(xi, eta)
    }

    /// The local in-plane position (m) of natural coordinates (ξ, η).
    pub fn local_position(&self, xi: f64, eta: f64) -> [f64; 2] {
        let (n, _, _) = shape(xi, eta);
        let xy = &self.facet.local_xy;
        [
            (0..4).map(|i| n[i] * xy[i][0]).sum(),
            (0..4).map(|i| n[i] * xy[i][1]).sum(),
        ]
    }

    /// The natural coordinates of a global point projected on the element's plane (Newton on
    /// the bilinear map); `None` when it lies outside the element (beyond `tolerance` in ξ, η).
    pub fn natural_coordinates(&self, point: [f64; 3], tolerance: f64) -> Option<(f64, f64)> {
        let d = Vector3::from(point) - self.facet.centre;
        let target = [
            self.facet.axes.row(0).dot(&d.transpose()),
            self.facet.axes.row(1).dot(&d.transpose()),
        ];
        let (mut xi, mut eta) = (0.0, 0.0);
        for _ in 0..30 {
            let [x, y] = self.local_position(xi, eta);
            let r = nalgebra::Vector2::new(target[0] - x, target[1] - y);
            if r.norm() < 1e-12 * (1.0 + target[0].abs() + target[1].abs()) {
                break;
            }
            // d(x, y)/d(ξ, η) = Jᵀ.
            let jt = self.point(xi, eta).jac.transpose();
            let step = jt.try_inverse()? * r;
            xi += step[0];
            eta += step[1];
        }
        let limit = 1.0 + tolerance;
        (xi.abs() <= limit && eta.abs() <= limit).then_some((xi, eta))
    }
}
