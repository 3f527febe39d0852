//! The 2-node Timoshenko beam (12 degrees of freedom: u, v, w, θx, θy, θz at each end), for the
//! stiffeners and frames of the hull (paper §5.2).
//!
//! Stiffness (Przemieniecki, *Theory of Matrix Structural Analysis*, §5.6): axial EA/L, torsion
//! GJ/L, and bending in each plane with the shear-deformation parameter Φ = 12 EI / (κ G A L²),
//! which makes one element exact for end loads (bending + shear). Mass: consistent
//! (translational cubic shape functions of the Euler–Bernoulli beam, linear for axial and
//! torsion — rotary inertia and shear left out of the mass), or lumped (half the mass on each
//! end's translations, a twelfth of the axial rotary inertia on the rotations).
//!
//! Local axes: x from node 1 to node 2, y and z the section's principal axes (the `up` vector
//! fixes y: z = x × up normalised, y = z × x). Offsets of the beam axis from the nodes (a
//! stiffener's eccentricity from the plate mid-plane) are not in this element yet.

use nalgebra::{Matrix3, SMatrix, Vector3};

/// A 12 × 12 element matrix.
pub type Matrix12 = SMatrix<f64, 12, 12>;

/// Material and section of a beam. SI units.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BeamSection {
    /// Young's modulus, Pa.
    pub young_pa: f64,
    /// Shear modulus, Pa.
    pub shear_pa: f64,
    /// Density, kg/m³.
    pub density_kg_m3: f64,
    /// Area, m².
    pub area_m2: f64,
    /// Second moment about local y (bending in the x–z plane), m⁴.
    pub iy_m4: f64,
    /// Second moment about local z (bending in the x–y plane), m⁴.
    pub iz_m4: f64,
    /// Torsion constant, m⁴.
    pub j_m4: f64,
    /// Shear area factor κ for shear along y (5/6 for a rectangle; infinite: Euler–Bernoulli).
    pub shear_factor_y: f64,
    /// Shear area factor κ for shear along z.
    pub shear_factor_z: f64,
}

impl BeamSection {
    /// A solid rectangle b (along local y) × h (along local z) of an isotropic material.
    pub fn rectangle(b_m: f64, h_m: f64, young_pa: f64, poisson: f64, density_kg_m3: f64) -> Self {
        let (a, bb) = (b_m.max(h_m), b_m.min(h_m));
        // Torsion constant of a rectangle (Roark): a b³ (1/3 − 0.21 (b/a)(1 − b⁴/(12 a⁴))).
        let j =
            a * bb.powi(3) * (1.0 / 3.0 - 0.21 * bb / a * (1.0 - bb.powi(4) / (12.0 * a.powi(4))));
        BeamSection {
            young_pa,
            shear_pa: young_pa / (2.0 * (1.0 + poisson)),
            density_kg_m3,
            area_m2: b_m * h_m,
            iy_m4: b_m * h_m.powi(3) / 12.0,
            iz_m4: h_m * b_m.powi(3) / 12.0,
            j_m4: j,
            shear_factor_y: 5.0 / 6.0,
            shear_factor_z: 5.0 / 6.0,
        }
    }
}

/// Stiffness of a beam of length `l_m` in its local axes.
pub fn local_stiffness(s: &BeamSection, l_m: f64) -> Matrix12 {
    let l = l_m;
    let (e, g) = (s.young_pa, s.shear_pa);
    let mut k = Matrix12::zeros();
    let axial = e * s.area_m2 / l;
    let torsion = g * s.j_m4 / l;
    for (a, c) in [(0usize, axial), (3, torsion)] {
        k[(a, a)] += c;
        k[(a + 6, a + 6)] += c;
        k[(a, a + 6)] -= c;
        k[(a + 6, a)] -= c;
    }
    // Bending in x–y: (v, θz) at dofs 1, 5, 7, 11; in x–z: (w, θy) at 2, 4, 8, 10 with the signs
    // of θy = −dw/dx.
    let phi = |i: f64, kappa: f64| 12.0 * e * i / (kappa * g * s.area_m2 * l * l);
    for (dofs, i, kappa, sign) in [
        ([1usize, 5, 7, 11], s.iz_m4, s.shear_factor_y, 1.0),
        ([2usize, 4, 8, 10], s.iy_m4, s.shear_factor_z, -1.0),
    ] {
        let p = if kappa.is_finite() {
            phi(i, kappa)
        } else {
            0.0
        };
        let c = e * i / ((1.0 + p) * l.powi(3));
        let m = [
            [12.0, sign * 6.0 * l, -12.0, sign * 6.0 * l],
            [
                sign * 6.0 * l,
                (4.0 + p) * l * l,
                -sign * 6.0 * l,
                (2.0 - p) * l * l,
            ],
            [-12.0, -sign * 6.0 * l, 12.0, -sign * 6.0 * l],
            [
                sign * 6.0 * l,
                (2.0 - p) * l * l,
                -sign * 6.0 * l,
                (4.0 + p) * l * l,
            ],
        ];
        for a in 0..4 {
            for b in 0..4 {
                k[(dofs[a], dofs[b])] += c * m[a][b];
            }
        }
    }
    k
}

/// Mass of a beam of length `l_m` in its local axes: consistent or lumped.
pub fn local_mass(s: &BeamSection, l_m: f64, lumped: bool) -> Matrix12 {
    let l = l_m;
    let m = s.density_kg_m3 * s.area_m2 * l;
    let polar = s.density_kg_m3 * (s.iy_m4 + s.iz_m4) * l;
    let mut out = Matrix12::zeros();
    if lumped {
        for d in [0usize, 1, 2, 6, 7, 8] {
            out[(d, d)] = 0.5 * m;
        }
        for d in [3usize, 9] {
            out[(d, d)] = 0.5 * polar;
        }
        // A small rotary mass keeps the lumped matrix positive definite: m l² / 24 per end.
        for d in [4usize, 5, 10, 11] {
            out[(d, d)] = m * l * l / 24.0;
        }
        return out;
    }
    for (a, c) in [(0usize, m), (3, polar)] {
        out[(a, a)] += c / 3.0;
        out[(a + 6, a + 6)] += c / 3.0;
        out[(a, a + 6)] += c / 6.0;
        out[(a + 6, a)] += c / 6.0;
    }
    for (dofs, sign) in [([1usize, 5, 7, 11], 1.0), ([2usize, 4, 8, 10], -1.0)] {
        let q = [
            [156.0, sign * 22.0 * l, 54.0, -sign * 13.0 * l],
            [sign * 22.0 * l, 4.0 * l * l, sign * 13.0 * l, -3.0 * l * l],
            [54.0, sign * 13.0 * l, 156.0, -sign * 22.0 * l],
            [
                -sign * 13.0 * l,
                -3.0 * l * l,
                -sign * 22.0 * l,
                4.0 * l * l,
            ],
        ];
        for a in 0..4 {
            for b in 0..4 {
                out[(dofs[a], dofs[b])] += m / 420.0 * q[a][b];
            }
        }
    }
    out
}

/// The rotation from global to local axes of a beam from `a` to `b` with section axis hint `up`
/// (not parallel to the beam), and the length.
pub fn local_axes(a: [f64; 3], b: [f64; 3], up: [f64; 3]) -> Option<(Matrix3<f64>, f64)> {
    let d = Vector3::from(b) - Vector3::from(a);
    let l = d.norm();
    if l == 0.0 {
        return None;
    }
    let x = d / l;
    let z = x.cross(&Vector3::from(up));
    if z.norm() < 1e-9 {
        return None;
    }
    let z = z.normalize();
    let y = z.cross(&x);
    Some((
        Matrix3::from_rows(&[x.transpose(), y.transpose(), z.transpose()]),
        l,
    ))
}

/// A local element matrix turned into global axes: Tᵀ K T with T = diag(R, R, R, R).
pub fn to_global(local: &Matrix12, r: &Matrix3<f64>) -> Matrix12 {
    let mut t = Matrix12::zeros();
    for b in 0..4 {
        t.fixed_view_mut::<3, 3>(3 * b, 3 * b).copy_from(r);
    }
    t.transpose() * local * t
}

#[cfg(test)]
mod tests {
    use super::*;

    fn section() -> BeamSection {
        BeamSection::rectangle(0.02, 0.05, 2.06e11, 0.3, 7850.0)
    }

    #[test]
    fn the_stiffness_is_symmetric_with_six_rigid_body_modes() {
        let k = local_stiffness(&section(), 1.3);
        assert!((k - k.transpose()).norm() < 1e-6 * k.norm());
        let eig = nalgebra::SymmetricEigen::new(k);
        let zero = eig
            .eigenvalues
            .iter()
            .filter(|v| v.abs() < 1e-9 * k.norm())
            .count();
        assert_eq!(zero, 6, "{:?}", eig.eigenvalues);
        // A rigid rotation about z (θz = 1, v = x) produces no force.
        let mut u = SMatrix::<f64, 12, 1>::zeros();
        u[5] = 1.0;
        u[11] = 1.0;
        u[7] = 1.3;
        assert!((k * u).norm() < 1e-6 * k.norm());
    }

    #[test]
    fn the_consistent_mass_holds_the_beam_mass_in_every_direction() {
        let s = section();
        let m = local_mass(&s, 2.0, false);
        let total = s.density_kg_m3 * s.area_m2 * 2.0;
        for dir in 0..3 {
            let mut u = SMatrix::<f64, 12, 1>::zeros();
            u[dir] = 1.0;
            u[dir + 6] = 1.0;
            assert!(((u.transpose() * m * u)[0] / total - 1.0).abs() < 1e-12);
        }
        let lumped = local_mass(&s, 2.0, true);
        let translational: f64 = [0usize, 1, 2, 6, 7, 8]
            .iter()
            .map(|&d| lumped[(d, d)])
            .sum();
        assert!((translational / (3.0 * total) - 1.0).abs() < 1e-12);
    }
}
