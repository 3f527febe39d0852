//! Parallel bonds between particles (paper §2.2, Eq. 3–8; Potyondy & Cundall 2004).
//!
//! A bond is a disc of radius R̄ between two particles, carrying force and moment. With area
//! A = πR̄², moment of inertia I = πR̄⁴/4 and polar moment J = πR̄⁴/2 (the paper prints R_c² in I
//! and J, a typo: the units need R̄⁴), normal and shear stiffness per area k̄_n, k̄_s (Pa/m), the
//! bond's loads grow with the relative motion of the particles:
//! ΔF_n = k̄_n A Δu_n, ΔF_s = −k̄_s A Δu_s, ΔM_n = −k̄_s J Δθ_n (twist), ΔM_s = −k̄_n I Δθ_s
//! (bending). Largest stresses on the disc (Eq. 3–4): σ = −F_n/A + |M_s| R̄/I (tension positive,
//! F_n positive in compression), τ = |F_s|/A + |M_n| R̄/J.
//!
//! Failure (Eq. 5–6): in tension when σ > σ_b^n; in shear when τ > σ_b^s + μ_b σ_c, where this
//! code reads the paper's σ_max in Eq. 6 as the compressive normal stress of the disc F_n/A
//! (Mohr–Coulomb: compression strengthens a bond in shear). Taken literally, Eq. 6 would make a
//! bond stronger in shear the more it is pulled.

/// A 3-vector.
pub type Vec3 = [f64; 3];

/// Geometry and stiffness of a bond.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BondProperties {
    /// Disc radius R̄, m.
    pub radius_m: f64,
    /// Normal stiffness per area k̄_n, Pa/m.
    pub normal_stiffness_pa_m: f64,
    /// Shear stiffness per area k̄_s, Pa/m.
    pub shear_stiffness_pa_m: f64,
    /// Tensile strength σ_b^n, Pa.
    pub tensile_strength_pa: f64,
    /// Shear strength (cohesion) σ_b^s, Pa.
    pub shear_strength_pa: f64,
    /// Internal friction coefficient μ_b.
    pub friction: f64,
}

impl BondProperties {
    /// A = πR̄².
    pub fn area_m2(&self) -> f64 {
        std::f64::consts::PI * self.radius_m.powi(2)
    }
    /// I = πR̄⁴/4.
    pub fn inertia_m4(&self) -> f64 {
        std::f64::consts::PI * self.radius_m.powi(4) / 4.0
    }
    /// J = πR̄⁴/2.
    pub fn polar_m4(&self) -> f64 {
        std::f64::consts::PI * self.radius_m.powi(4) / 2.0
    }
}

/// How a bond failed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum BondFailure {
    /// σ > σ_b^n.
    Tension {
        /// The stress, Pa.
        stress_pa: f64,
    },
    /// τ > σ_b^s + μ_b σ_c.
    Shear {
        /// The stress, Pa.
        stress_pa: f64,
        /// The strength it exceeded, Pa.
        strength_pa: f64,
    },
}

/// The loads a bond carries (in the current contact frame: n is the bond axis).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct BondState {
    /// Normal force, N (positive in compression).
    pub normal_force_n: f64,
    /// Shear force (⊥ n), N.
    pub shear_force_n: Vec3,
    /// Twisting moment about n, N·m.
    pub twist_nm: f64,
    /// Bending moment (⊥ n), N·m.
    pub bending_nm: Vec3,
}

fn norm(a: Vec3) -> f64 {
    (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt()
}

impl BondState {
    /// Adds the loads of one step of relative motion: `du_n` closing displacement (m, positive
    /// when the particles approach), `du_s` shear displacement, `dtheta_n` twist and
    /// `dtheta_s` bending rotation (rad) of particle i relative to j.
    pub fn accumulate(
        &mut self,
        p: &BondProperties,
        du_n: f64,
        du_s: Vec3,
        dtheta_n: f64,
        dtheta_s: Vec3,
    ) {
        let (a, i, j) = (p.area_m2(), p.inertia_m4(), p.polar_m4());
        self.normal_force_n += p.normal_stiffness_pa_m * a * du_n;
        for k in 0..3 {
            self.shear_force_n[k] -= p.shear_stiffness_pa_m * a * du_s[k];
            self.bending_nm[k] -= p.normal_stiffness_pa_m * i * dtheta_s[k];
        }
        self.twist_nm -= p.shear_stiffness_pa_m * j * dtheta_n;
    }

    /// Largest tensile stress on the disc (Eq. 3), Pa.
    pub fn max_tensile_stress_pa(&self, p: &BondProperties) -> f64 {
        -self.normal_force_n / p.area_m2() + norm(self.bending_nm) * p.radius_m / p.inertia_m4()
    }

    /// Largest shear stress on the disc (Eq. 4), Pa.
    pub fn max_shear_stress_pa(&self, p: &BondProperties) -> f64 {
        norm(self.shear_force_n) / p.area_m2() + self.twist_nm.abs() * p.radius_m / p.polar_m4()
    }

    /// Whether the bond has failed (Eq. 5–6), tension checked first.
    pub fn failure(&self, p: &BondProperties) -> Option<BondFailure> {
        let sigma = self.max_tensile_stress_pa(p);
        if sigma > p.tensile_strength_pa {
            return Some(BondFailure::Tension { stress_pa: sigma });
        }
        let tau = self.max_shear_stress_pa(p);
        let compression = (self.normal_force_n / p.area_m2()).max(0.0);
        let strength = p.shear_strength_pa + p.friction * compression;
        (tau > strength).then_some(BondFailure::Shear {
            stress_pa: tau,
            strength_pa: strength,
        })
    }
}

/// Compressive strength of the bonded ice (Eq. 7) from the bond strength σ_b and the ratio L/D of
/// the constructed ice's thickness to its number of layers, in the unit of σ_b.
pub fn ice_compressive_strength(sigma_b: f64, thickness_over_layers: f64) -> f64 {
    3.5 * ice_flexural_strength(sigma_b, thickness_over_layers)
}

/// Flexural strength of the bonded ice (Eq. 8), in the unit of σ_b.
pub fn ice_flexural_strength(sigma_b: f64, thickness_over_layers: f64) -> f64 {
    (1.77 - 1.81 * (-thickness_over_layers / 4.78).exp()) * sigma_b
}

/// Internal friction coefficient μ_b = 0.23 (σ_c − σ_f) − 0.5 (paper §2.2), with the strengths in
/// MPa as the empirical fit takes them.
pub fn internal_friction(sigma_c_mpa: f64, sigma_f_mpa: f64) -> f64 {
    0.23 * (sigma_c_mpa - sigma_f_mpa) - 0.5
}

#[cfg(test)]
mod tests {
    use super::*;

    fn props() -> BondProperties {
        BondProperties {
            radius_m: 0.05,
            normal_stiffness_pa_m: 2e10,
            shear_stiffness_pa_m: 8e9,
            tensile_strength_pa: 0.6e6,
            shear_strength_pa: 1.0e6,
            friction: 0.5,
        }
    }

    #[test]
    fn two_particle_axial_bending_and_twist_stiffness_are_analytic() {
        let p = props();
        // The disc's section values from its radius (R̄⁴, not the paper's R_c²): 0.05 m.
        let r = 0.05f64;
        assert!((p.area_m2() - std::f64::consts::PI * r * r).abs() < 1e-15);
        assert!((p.inertia_m4() - std::f64::consts::PI * r.powi(4) / 4.0).abs() < 1e-18);
        assert!((p.polar_m4() - 2.0 * p.inertia_m4()).abs() < 1e-18);
        // Axial stretch under F: Δ = F/(k̄_n A).
        let mut s = BondState::default();
        let f = 1000.0;
        let stretch = f / (p.normal_stiffness_pa_m * p.area_m2());
        s.accumulate(&p, -stretch, [0.0; 3], 0.0, [0.0; 3]);
        assert!((s.normal_force_n + f).abs() < 1e-9 * f);
        // Bending rotation under M: θ = M/(k̄_n I).
        let m = 50.0;
        let mut s = BondState::default();
        s.accumulate(
            &p,
            0.0,
            [0.0; 3],
            0.0,
            [0.0, m / (p.normal_stiffness_pa_m * p.inertia_m4()), 0.0],
        );
        assert!((norm(s.bending_nm) - m).abs() < 1e-9 * m);
        // Twist under T: θ = T/(k̄_s J).
        let t = 20.0;
        let mut s = BondState::default();
        s.accumulate(
            &p,
            0.0,
            [0.0; 3],
            t / (p.shear_stiffness_pa_m * p.polar_m4()),
            [0.0; 3],
        );
        assert!((s.twist_nm.abs() - t).abs() < 1e-9 * t);
    }

    #[test]
    fn a_bond_breaks_in_tension_at_the_load_its_criterion_gives() {
        let p = props();
        let breaking = p.tensile_strength_pa * p.area_m2();
        for (factor, broken) in [(0.999, false), (1.001, true)] {
            let mut s = BondState::default();
            s.accumulate(
                &p,
                -factor * breaking / (p.normal_stiffness_pa_m * p.area_m2()),
                [0.0; 3],
                0.0,
                [0.0; 3],
            );
            assert_eq!(
                s.failure(&p).is_some(),
                broken,
                "at {factor} of the breaking load"
            );
        }
        // Bending: σ = M R̄ / I.
        let m_break = p.tensile_strength_pa * p.inertia_m4() / p.radius_m;
        let mut s = BondState::default();
        s.accumulate(
            &p,
            0.0,
            [0.0; 3],
            0.0,
            [
                1.001 * m_break / (p.normal_stiffness_pa_m * p.inertia_m4()),
                0.0,
                0.0,
            ],
        );
        assert!(matches!(s.failure(&p), Some(BondFailure::Tension { .. })));
    }

    #[test]
    fn compression_strengthens_a_bond_in_shear() {
        let p = props();
        let shear = 1.2 * p.shear_strength_pa * p.area_m2();
        let mut s = BondState::default();
        s.accumulate(
            &p,
            0.0,
            [shear / (p.shear_stiffness_pa_m * p.area_m2()), 0.0, 0.0],
            0.0,
            [0.0; 3],
        );
        assert!(matches!(s.failure(&p), Some(BondFailure::Shear { .. })));
        // Add compression σ_c with μ_b σ_c above the excess: it holds.
        let compression = 0.5 * p.shear_strength_pa * p.area_m2() / p.friction;
        s.accumulate(
            &p,
            compression / (p.normal_stiffness_pa_m * p.area_m2()),
            [0.0; 3],
            0.0,
            [0.0; 3],
        );
        assert_eq!(s.failure(&p), None);
    }

    #[test]
    fn eq_7_and_8_keep_their_ratio_of_3_5() {
        let (c, f) = (
            ice_compressive_strength(0.6, 2.0),
            ice_flexural_strength(0.6, 2.0),
        );
        assert!((c / f - 3.5).abs() < 1e-12);
        assert!((f - (1.77 - 1.81 * (-2.0f64 / 4.78).exp()) * 0.6).abs() < 1e-15);
    }
}
