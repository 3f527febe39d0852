//! Watching a run for a blow-up: non-finite states, overlaps too deep for the contact model, and
//! energy appearing from nowhere. A blow-up is named (what, where, when) so the run can stop
//! with a message that says what to change.

use crate::particles::Ice;
use crate::system::Stepper;

/// What went wrong.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum Blowup {
    /// A position or velocity is not finite.
    #[error(
        "step {step}: sphere {sphere} has a non-finite position or velocity (the time step is too large, or a force is unbounded)"
    )]
    NonFinite {
        /// Step.
        step: u64,
        /// Sphere index.
        sphere: usize,
    },
    /// An overlap beyond the limit.
    #[error(
        "step {step}: an overlap reached {ratio:.3} of the radius (limit {limit}): the contacts are too soft or the time step too large for these impact speeds"
    )]
    Overlap {
        /// Step.
        step: u64,
        /// Overlap over radius.
        ratio: f64,
        /// The limit.
        limit: f64,
    },
    /// The energy balance gained.
    #[error(
        "step {step}: {gain_j:.4e} J of energy appeared without a source (allowed {allowed_j:.4e} J): the integration is unstable; lower dt_s"
    )]
    EnergyGain {
        /// Step.
        step: u64,
        /// Gain, J.
        gain_j: f64,
        /// Allowed, J.
        allowed_j: f64,
    },
}

/// The blow-up monitor of one run.
#[derive(Debug, Clone)]
pub struct Monitor {
    /// Largest overlap over radius allowed.
    pub max_overlap_ratio: f64,
    /// Energy gain allowed, as a fraction of the largest of the initial energy, the energy
    /// supplied and the energy dissipated (the ledger's own discretisation error lives there).
    pub gain_fraction: f64,
    start: Option<f64>,
}

impl Default for Monitor {
    fn default() -> Self {
        Monitor {
            max_overlap_ratio: 0.5,
            gain_fraction: 0.1,
            start: None,
        }
    }
}

impl Monitor {
    /// The energy balance E_mech + dissipated − supplied + removed, J (constant in an exact
    /// integration).
    pub fn balance_j(stepper: &Stepper) -> f64 {
        let l = &stepper.ledger;
        stepper.energy.total() + l.dissipated_j() - l.supplied_j() + l.removed_j
    }

    /// Checks the state after a step.
    pub fn check(&mut self, stepper: &Stepper, ice: &Ice) -> Result<(), Blowup> {
        let step = stepper.steps;
        let s = &ice.spheres;
        for i in 0..s.len() {
            let ok = s.position_m[i].iter().all(|v| v.is_finite())
                && s.velocity_m_s[i].iter().all(|v| v.is_finite());
            if !ok {
                return Err(Blowup::NonFinite { step, sphere: i });
            }
        }
        let ratio = stepper.energy.max_overlap_ratio;
        if ratio > self.max_overlap_ratio {
            return Err(Blowup::Overlap {
                step,
                ratio,
                limit: self.max_overlap_ratio,
            });
        }
        let balance = Self::balance_j(stepper);
        let start = *self.start.get_or_insert(balance);
        let l = &stepper.ledger;
        let scale = start
            .abs()
            .max(l.supplied_j().abs())
            .max(l.dissipated_j().abs())
            .max(1e-6);
        let gain = balance - start;
        let allowed = self.gain_fraction * scale;
        if gain > allowed {
            return Err(Blowup::EnergyGain {
                step,
                gain_j: gain,
                allowed_j: allowed,
            });
        }
        Ok(())
    }
}
