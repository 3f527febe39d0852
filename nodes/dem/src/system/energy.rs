//! The energy stage: the energies of the ice after a step, the ledger of what left or entered
//! it, and the sums a step gathers on its way through the other stages.

use super::Stepper;
use crate::force_pass::ForceSums;
use crate::particles::Ice;
use crate::particles::Vec3;
use crate::step_common::SceneSettings;
use crate::vec3::dot;

/// Energies of the system now, J.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Energy {
    /// Translational kinetic energy.
    pub kinetic: f64,
    /// Rotational kinetic energy.
    pub rotational: f64,
    /// Gravitational potential energy (relative to the plane through the origin normal to g).
    pub potential: f64,
    /// Elastic energy stored in the normal contacts, Σ (8/15) E* √R* δ^(5/2). (What the
    /// tangential springs hold is booked with their work in [`EnergyLedger`].)
    pub elastic: f64,
    /// Elastic energy stored in the bonds, Σ F²/2k over their four springs.
    pub bond: f64,
    /// Largest overlap over radius seen this step.
    pub max_overlap_ratio: f64,
    /// Largest load component on a kinematic sphere this step (its contacts and bonds), per
    /// axis, N: what a rigid level-ice edge is checked by.
    pub max_kinematic_load_n: Vec3,
}

impl Energy {
    /// Mechanical total.
    pub fn total(&self) -> f64 {
        self.kinetic + self.rotational + self.potential + self.elastic + self.bond
    }
}

/// Energy that has left or entered the ice since the stepper was made, J (running sums).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct EnergyLedger {
    /// Dissipated by the normal dashpots (and the no-tension clamp), plus the work of the
    /// tangential forces on the slip while contacts stick (dashpot and spring content).
    pub damping_j: f64,
    /// Dissipated by sliding friction.
    pub friction_j: f64,
    /// Released by broken bonds.
    pub fracture_j: f64,
    /// Work done on the ice by the moving hull (a source).
    pub hull_work_j: f64,
    /// Work done on the ice by the external loads (hydrodynamics; a source or a sink).
    pub external_work_j: f64,
    /// Work done on the ice by kinematic spheres (prescribed motion; a source or a sink).
    pub kinematic_work_j: f64,
    /// Mechanical energy of particles removed by the moving window.
    pub removed_j: f64,
}

impl EnergyLedger {
    /// Total dissipated.
    pub fn dissipated_j(&self) -> f64 {
        self.damping_j + self.friction_j + self.fracture_j
    }

    /// Total supplied from outside.
    pub fn supplied_j(&self) -> f64 {
        self.hull_work_j + self.external_work_j + self.kinematic_work_j
    }
}

/// What a step gathers on its way through the stages before it is booked: the energies now and
/// the dissipation and work of this step, J.
#[derive(Debug, Clone, Copy, Default)]
pub(super) struct StepSums {
    /// The energies (kinetic and potential filled in at the end when due).
    pub energy: Energy,
    /// Dissipated by the dashpots this step.
    pub damping_j: f64,
    /// Dissipated by friction this step.
    pub friction_j: f64,
    /// Work of the external loads this step.
    pub external_j: f64,
    /// Work of the kinematic spheres this step.
    pub kinematic_j: f64,
}

impl StepSums {
    /// The sums of the own loads' pass (stage 2) to start from.
    pub(super) fn from_own_loads(own: &ForceSums) -> StepSums {
        let mut sums = StepSums {
            damping_j: own.damping_j,
            friction_j: own.friction_j,
            external_j: own.external_j,
            ..StepSums::default()
        };
        sums.energy.elastic += own.elastic_j;
        sums.energy.max_overlap_ratio = own.max_overlap;
        sums
    }

    /// Adds the force pass's sums of this step (stage 7).
    pub(super) fn add_pass(&mut self, step: &ForceSums) {
        self.damping_j += step.damping_j;
        self.friction_j += step.friction_j;
        self.external_j += step.external_j;
        self.kinematic_j = step.kinematic_j;
        self.energy.elastic += step.elastic_j;
        self.energy.max_overlap_ratio = self.energy.max_overlap_ratio.max(step.max_overlap);
        self.energy.max_kinematic_load_n = step.max_kinematic_load_n;
    }
}

impl Stepper {
    /// Books the step (stage 9): the kinetic and potential energies when `due` (the free
    /// spheres' from the force pass's sums, the clumps' here), else the last ones kept; the
    /// step's dissipation and work added to the ledger.
    pub(super) fn book_energy(
        &mut self,
        ice: &Ice,
        settings: &SceneSettings,
        sums: StepSums,
        due: Option<&ForceSums>,
    ) {
        let mut energy = sums.energy;
        if let Some(step) = due {
            energy.kinetic = step.kinetic_j;
            energy.rotational = step.rotational_j;
            energy.potential = step.potential_j;
            for c in &ice.clumps {
                energy.kinetic += 0.5 * c.mass_kg * dot(c.velocity_m_s, c.velocity_m_s);
                energy.rotational += c.rotational_energy_j();
                energy.potential -= c.mass_kg * dot(settings.gravity_m_s2, c.position_m);
            }
        } else {
            energy.kinetic = self.energy.kinetic;
            energy.rotational = self.energy.rotational;
            energy.potential = self.energy.potential;
        }
        self.ledger.damping_j += sums.damping_j;
        self.ledger.friction_j += sums.friction_j;
        self.ledger.external_work_j += sums.external_j;
        self.ledger.kinematic_work_j += sums.kinematic_j;
        self.energy = energy;
    }
}
