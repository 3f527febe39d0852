//! Removing particles from the ice (the moving window's far end) with the contact histories
//! of the rest kept.

use super::Stepper;
use crate::particles::{FREE, Ice, Vec3};
use crate::step_common::SceneSettings;
use crate::vec3::dot;

impl Stepper {
    /// Removes particles from the ice (the moving window's far end) for which `remove` is true
    /// given the particle's centre, keeping the contact histories of the rest; their mechanical
    /// energy is booked in [`super::EnergyLedger::removed_j`]. Returns how many spheres were removed.
    pub fn remove_particles(
        &mut self,
        ice: &mut Ice,
        settings: &SceneSettings,
        mut remove: impl FnMut(Vec3) -> bool,
    ) -> usize {
        let before = ice.spheres.len();
        // Book the energy of what leaves.
        let mat = &settings.material;
        for i in 0..before {
            let s = &ice.spheres;
            if s.clump_of[i] == FREE && !s.kinematic[i] && remove(s.position_m[i]) {
                let m = mat.sphere_mass_kg(s.radius_m[i]);
                let (v, w) = (s.velocity_m_s[i], s.angular_velocity_rad_s[i]);
                self.ledger.removed_j += 0.5 * m * dot(v, v)
                    + 0.2 * m * s.radius_m[i].powi(2) * dot(w, w)
                    - m * dot(settings.gravity_m_s2, s.position_m[i]);
            }
        }
        for c in &ice.clumps {
            if remove(c.position_m) {
                self.ledger.removed_j += 0.5 * c.mass_kg * dot(c.velocity_m_s, c.velocity_m_s)
                    + c.rotational_energy_j()
                    - c.mass_kg * dot(settings.gravity_m_s2, c.position_m);
            }
        }
        let kept_clumps: Vec<bool> = ice.clumps.iter().map(|c| !remove(c.position_m)).collect();
        let map = ice.remove_particles(&mut remove);
        // Pair histories by pair, re-indexed; the pair list is rebuilt at the next step.
        let mut carried = self.pair_list.touching();
        carried.retain_mut(|((a, b), _)| {
            let (na, nb) = (map[*a as usize], map[*b as usize]);
            *a = na;
            *b = nb;
            na != u32::MAX && nb != u32::MAX
        });
        carried.sort_by_key(|e| e.0);
        self.pair_list.invalidate(carried);
        let nw = settings.walls.len().max(1);
        if self.wall_history.len() == map.len() * nw {
            let mut k = 0;
            self.wall_history.retain(|_| {
                k += 1;
                map[(k - 1) / nw] != u32::MAX
            });
            let mut k = 0;
            self.wall_touching.retain(|_| {
                k += 1;
                map[k - 1] != u32::MAX
            });
        } else {
            self.wall_history.clear();
            self.wall_touching.clear();
        }
        self.mesh_history.retain_mut(|((a, _), _)| {
            *a = map[*a as usize];
            *a != u32::MAX
        });
        self.mesh_history.sort_by_key(|e| e.0);
        let mut keep_force = map.iter().map(|&m| m != u32::MAX);
        self.force
            .retain(|_| keep_force.next().expect("one per sphere"));
        let mut keep_torque = map.iter().map(|&m| m != u32::MAX);
        self.torque
            .retain(|_| keep_torque.next().expect("one per sphere"));
        let mut kc = kept_clumps.iter();
        self.clump_force
            .retain(|_| *kc.next().expect("one per clump"));
        let mut kc = kept_clumps.iter();
        self.clump_torque
            .retain(|_| *kc.next().expect("one per clump"));
        before - ice.spheres.len()
    }
}
