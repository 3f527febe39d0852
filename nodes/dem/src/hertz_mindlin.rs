//! The Hertz–Mindlin contact of two bodies in one evaluation (Eq. 9–13): the laws of
//! [`crate::normal`] (clamped, β recalibrated) and [`crate::tangential`] with their common
//! factors taken once — √(R* δ) serves the elastic force and both stiffnesses, and the tangential
//! damping is the normal one times √(S_t/S_n) = √(4G*/E*), a constant. The elastic energy is
//! 2/5 F_e δ. The hot loop of the force pass calls this; the tests check it against the two laws.

use crate::tangential::{TangentialHistory, Vec3, spring_step};
use crate::vec3::{dot, scale, sub};

/// The constants of one pair of materials (E*, G*, restitution's β, friction, time step).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactLaw {
    /// E*, Pa.
    pub young_pa: f64,
    /// G*, Pa.
    pub shear_pa: f64,
    /// −2 √(5/6) β (β of the clamped law, negative): γ = this × √(S m*).
    pub damping_factor: f64,
    /// √(4 G*/E*) = γ_t/γ_n.
    pub tangential_damping_ratio: f64,
    /// Coulomb friction coefficient μ.
    pub friction: f64,
    /// Time step, s.
    pub dt_s: f64,
}

impl ContactLaw {
    /// The law for E* `young_pa`, G* `shear_pa`, damping parameter `beta`, friction μ and
    /// time step `dt_s`.
    pub fn new(young_pa: f64, shear_pa: f64, beta: f64, friction: f64, dt_s: f64) -> ContactLaw {
        ContactLaw {
            young_pa,
            shear_pa,
            damping_factor: -2.0 * (5.0f64 / 6.0).sqrt() * beta,
            tangential_damping_ratio: (4.0 * shear_pa / young_pa).sqrt(),
            friction,
            dt_s,
        }
    }
}

/// One step of a contact.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactStep {
    /// Normal force, N (≥ 0, repulsive).
    pub normal_force_n: f64,
    /// Tangential force on body i, N.
    pub tangential_force_n: Vec3,
    /// Elastic energy of the normal contact, J.
    pub elastic_j: f64,
    /// Taken out of the motion by the normal dashpot (and the clamp) and, while sticking, by
    /// the tangential spring and dashpot, J.
    pub damping_j: f64,
    /// Taken out by sliding friction, J.
    pub friction_j: f64,
}

/// The contact at overlap `delta_m` > 0 with unit normal `normal` (from i to the other body),
/// effective radius `radius_m` and mass `mass_kg`, and `relative_velocity_m_s` the velocity of
/// i's contact point relative to the other's; `history` is updated.
#[inline(always)]
pub fn contact(
    law: &ContactLaw,
    radius_m: f64,
    mass_kg: f64,
    delta_m: f64,
    normal: Vec3,
    relative_velocity_m_s: Vec3,
    history: &mut TangentialHistory,
) -> ContactStep {
    let dt = law.dt_s;
    let root = (radius_m * delta_m).sqrt();
    // Normal (Eq. 9–11), clamped at no tension.
    let elastic = 4.0 / 3.0 * law.young_pa * root * delta_m;
    let normal_stiffness = 2.0 * law.young_pa * root;
    let gamma_n = law.damping_factor * (normal_stiffness * mass_kg).sqrt();
    // The overlap's rate of change: i's contact point moving towards the other body along n.
    let vn = dot(relative_velocity_m_s, normal);
    let rate = vn;
    let fn_ = (elastic + gamma_n * rate).max(0.0);
    // Tangential (Eq. 12): spring, dashpot, Coulomb limit; history turned into the plane.
    let st = 8.0 * law.shear_pa * root;
    let gamma_t = gamma_n * law.tangential_damping_ratio;
    let vt = sub(relative_velocity_m_s, scale(normal, vn));
    let limit = law.friction * fn_;
    let (f, sliding) = spring_step(history, normal, vt, st, gamma_t, limit, dt);
    let removed = -dot(f, vt) * dt;
    let normal_damping = (fn_ - elastic) * rate * dt;
    ContactStep {
        normal_force_n: fn_,
        tangential_force_n: f,
        elastic_j: 0.4 * elastic * delta_m,
        damping_j: normal_damping + if sliding { 0.0 } else { removed },
        friction_j: if sliding { removed } else { 0.0 },
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::material::{Effective, Material};
    use crate::normal::{NormalLaw, Tension, elastic_energy_j};
    use crate::tangential::TangentialLaw;

    /// The fused law against the normal and tangential laws: relative 1e-12 on forces, energies
    /// and the history, over loading, unloading, sticking, sliding and a turned history.
    #[test]
    fn equals_the_normal_and_tangential_laws() {
        let ice = Material {
            young_pa: 5e7,
            poisson: 0.3,
            density_kg_m3: 910.0,
        };
        let eff = Effective::spheres(&ice, 0.25, 59.6, &ice, 0.2, 30.5);
        let dt = 2e-4;
        let law_n = NormalLaw::new(eff, 0.3, Tension::Clamped);
        let law_t = TangentialLaw {
            effective: eff,
            friction: 0.2,
            beta: law_n.beta,
        };
        let fused = ContactLaw::new(eff.young_pa, eff.shear_pa, law_n.beta, 0.2, dt);
        let n = {
            let v = [0.3, -0.5, 0.81];
            let l = dot(v, v).sqrt();
            scale(v, 1.0 / l)
        };
        let close = |a: f64, b: f64, what: &str| {
            assert!(
                (a - b).abs() <= 1e-12 * a.abs().max(b.abs()).max(1e-300),
                "{what}: {a} against {b}"
            );
        };
        let mut cases = 0;
        for &delta in &[1e-6, 3e-4, 2e-3] {
            for &vn in &[-2.0, -0.1, 0.05, 1.5] {
                for &slip in &[0.0, 0.01, 0.3, 4.0] {
                    for &old in &[[0.0; 3], [1e-4, 2e-5, -3e-5], [-3e-3, 1e-3, 2e-3]] {
                        let rel = [
                            vn * n[0] + slip,
                            vn * n[1] - 0.5 * slip,
                            vn * n[2] + 0.2 * slip,
                        ];
                        let mut h1 = TangentialHistory {
                            displacement_m: old,
                        };
                        let mut h2 = h1;
                        let rate = dot(rel, n);
                        let fn_ = law_n.force(delta, rate);
                        let t = law_t.force_with_energy(&mut h1, n, delta, fn_, rel, dt);
                        let damping = (fn_ - law_n.elastic_force(delta)) * rate * dt + t.damping_j;
                        let c = contact(&fused, eff.radius_m, eff.mass_kg, delta, n, rel, &mut h2);
                        close(c.normal_force_n, fn_, "normal force");
                        for k in 0..3 {
                            close(c.tangential_force_n[k], t.force_n[k], "tangential force");
                            close(h2.displacement_m[k], h1.displacement_m[k], "history");
                        }
                        close(c.elastic_j, elastic_energy_j(&eff, delta), "elastic energy");
                        close(c.damping_j, damping, "damping");
                        close(c.friction_j, t.friction_j, "friction");
                        cases += 1;
                    }
                }
            }
        }
        assert_eq!(cases, 144);
    }
}
