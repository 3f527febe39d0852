//! The clumps stage: the rigid plate pieces' half kicks, drift and turn (a symplectic
//! splitting for the rotation, [`crate::clump::FreeRotor`]), and their members' loads gathered
//! onto them.

use super::Stepper;
use crate::clump::FreeRotor;
use crate::particles::Ice;
use crate::step_common::{SceneSettings, with_added_mass};
use crate::vec3::{add_to, cross, dot, scale, sub};
use nalgebra::Vector3;

impl Stepper {
    /// Half a kick of the clumps with their last loads: v += F/M Δt/2, L += τ Δt/2.
    pub(super) fn kick_clumps(&self, ice: &mut Ice, dt: f64) {
        for (k, c) in ice.clumps.iter_mut().enumerate() {
            add_to(
                &mut c.velocity_m_s,
                scale(self.clump_force[k], 0.5 * dt / c.mass_kg),
            );
            add_to(
                &mut c.angular_momentum,
                scale(self.clump_torque[k], 0.5 * dt),
            );
        }
    }

    /// Drift and turn of the clumps over `dt` (after their first half kick); their members are
    /// placed.
    pub(super) fn drift_and_turn_clumps(ice: &mut Ice, dt: f64) {
        for c in &mut ice.clumps {
            add_to(&mut c.position_m, scale(c.velocity_m_s, dt));
            let mut rotor = FreeRotor {
                orientation: c.orientation,
                body_momentum: c.orientation.inverse() * Vector3::from(c.angular_momentum),
                inertia: Vector3::from(c.inertia_kg_m2),
            };
            rotor.step(dt);
            c.orientation = rotor.orientation;
            c.angular_momentum = rotor.world_momentum().into();
        }
        ice.place_members(true);
    }

    /// Member forces onto their clumps: F = Σ F_i + M g (+ the external loads and the added
    /// mass), τ = Σ (x_i − x) × F_i + τ_i; the external loads' work added to `external_j`.
    pub(super) fn gather_clump_loads(
        &mut self,
        ice: &Ice,
        settings: &SceneSettings,
        external_j: &mut f64,
    ) {
        let dt = settings.dt_s;
        for (k, c) in ice.clumps.iter().enumerate() {
            let mut f = scale(settings.gravity_m_s2, c.mass_kg);
            let mut t = [0.0; 3];
            for i in c.first as usize..(c.first + c.count) as usize {
                add_to(&mut f, self.force[i]);
                add_to(
                    &mut t,
                    cross(sub(ice.spheres.position_m[i], c.position_m), self.force[i]),
                );
                add_to(&mut t, self.torque[i]);
            }
            if let Some(&e) = ice.external.clump_force_n.get(k) {
                add_to(&mut f, e);
                *external_j += dot(e, c.velocity_m_s) * dt;
            }
            if let Some(&e) = ice.external.clump_torque_nm.get(k) {
                add_to(&mut t, e);
                *external_j += dot(e, c.angular_velocity_rad_s()) * dt;
            }
            if let Some(&added) = ice.external.clump_added_mass_kg.get(k) {
                *external_j += with_added_mass(&mut f, c.mass_kg, added, c.velocity_m_s, dt);
            }
            self.clump_force[k] = f;
            self.clump_torque[k] = t;
        }
    }
}
