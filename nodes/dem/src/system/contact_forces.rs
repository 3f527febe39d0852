//! The contact-forces stage: the force pass (`force_pass`) — sphere–sphere contacts
//! onto both spheres, then each free sphere's second half kick as soon as its loads are
//! complete (and, unless this is the call's last step, the next step's first half).

use super::integration::first_half_of;
use super::{PARALLEL_MIN, Stepper};
use crate::force_pass::{ForceInputs, ForceState, PassSums};
use crate::hertz_mindlin::ContactLaw;
use crate::material::Effective;
use crate::particles::Ice;
use crate::step_common::SceneSettings;
use crate::team::Team;

impl Stepper {
    /// Runs the force pass over the pair list; `energy_due`: the free spheres' energies are
    /// summed in it; `last`: the call's last step (no next first half).
    pub(super) fn contact_forces(
        &mut self,
        ice: &mut Ice,
        mass: &[f64],
        settings: &SceneSettings,
        team: &Team,
        energy_due: bool,
        last: bool,
    ) -> PassSums {
        let n = ice.spheres.len();
        let mat = &settings.material;
        let rebuilds = self.pair_list.rebuilds;
        let fresh = rebuilds != self.seen_rebuilds;
        self.seen_rebuilds = rebuilds;
        let stale_beyond_m2 = self.pair_list.stale_beyond_m2();
        let moved_bound_m = self.pair_list.moved_bound_m();
        let (pairs, history, reference) = self.pair_list.pairs_history_and_reference();
        self.pair_touching.resize(pairs.len(), false);
        let s = &mut ice.spheres;
        let next = (!last).then(|| {
            first_half_of(
                settings,
                self.beta,
                &ice.external,
                n,
                (reference, Some(moved_bound_m)),
                stale_beyond_m2,
                (&self.wall_near, &self.wall_near_for, rebuilds),
            )
        });
        let walls = &settings.walls;
        self.force_pass.run(
            &ForceInputs {
                radius_m: &s.radius_m,
                kinematic: &s.kinematic,
                clump_of: &s.clump_of,
                mass,
                external: &ice.external,
                law: {
                    let moduli = Effective::spheres(mat, 1.0, 1.0, mat, 1.0, 1.0);
                    ContactLaw::new(
                        moduli.young_pa,
                        moduli.shear_pa,
                        self.beta,
                        settings.friction,
                        settings.dt_s,
                    )
                },
                settings,
                energy_due,
                next,
            },
            ForceState {
                pairs,
                history,
                touching: &mut self.pair_touching,
                fresh,
                rebuilds,
                force: &mut self.force,
                torque: &mut self.torque,
                wall_history: &mut self.wall_history,
                wall_touching: &mut self.wall_touching,
                wall_stride: walls.len().max(1),
                position_m: &mut s.position_m,
                velocity_m_s: &mut s.velocity_m_s,
                angular_velocity_rad_s: &mut s.angular_velocity_rad_s,
            },
            team,
            PARALLEL_MIN,
        )
    }
}
