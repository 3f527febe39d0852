//! Time-step bounds: the Rayleigh time and the Hertz contact time (Johnson 1985; the DEM
//! practice of Cundall & Strack 1979 and O'Sullivan & Bray 2004).

use crate::material::{Effective, Material};

/// Rayleigh time T_R = π R √(ρ/G) / (0.1631 ν + 0.8766), s.
pub fn rayleigh_time_s(m: &Material, radius_m: f64) -> f64 {
    std::f64::consts::PI * radius_m * (m.density_kg_m3 / m.shear_pa()).sqrt()
        / (0.1631 * m.poisson + 0.8766)
}

/// Hertz contact duration t_c ≈ 2.87 (m*² / (R* E*² v))^(1/5) at impact speed `v_m_s`, s.
pub fn hertz_contact_time_s(e: &Effective, v_m_s: f64) -> f64 {
    2.87 * (e.mass_kg.powi(2) / (e.radius_m * e.young_pa.powi(2) * v_m_s)).powf(0.2)
}

/// Peak overlap of an elastic impact δ_max = (15 m* v² / (16 E* √R*))^(2/5), m.
pub fn hertz_peak_overlap_m(e: &Effective, v_m_s: f64) -> f64 {
    (15.0 * e.mass_kg * v_m_s.powi(2) / (16.0 * e.young_pa * e.radius_m.sqrt())).powf(0.4)
}

/// A time step above the stable bound.
#[derive(Debug, Clone, thiserror::Error)]
#[error(
    "time step {dt_s:e} s is above the stable bound {bound_s:e} s ({reason}); use dt <= {bound_s:e} s"
)]
pub struct UnstableTimeStep {
    /// The step asked for, s.
    pub dt_s: f64,
    /// The bound, s.
    pub bound_s: f64,
    /// Which criterion sets the bound.
    pub reason: String,
}

/// The stable step: the smaller of `rayleigh_fraction` × T_R (common practice 0.1–0.2) and
/// t_c / `steps_per_contact` at the largest relative speed (common practice ≥ 10–20 steps).
pub fn stable_time_step_s(
    m: &Material,
    smallest_radius_m: f64,
    contact: &Effective,
    largest_speed_m_s: f64,
    rayleigh_fraction: f64,
    steps_per_contact: f64,
) -> (f64, String) {
    let tr = rayleigh_fraction * rayleigh_time_s(m, smallest_radius_m);
    let tc = hertz_contact_time_s(contact, largest_speed_m_s) / steps_per_contact;
    if tr <= tc {
        (
            tr,
            format!("{rayleigh_fraction} x the Rayleigh time of the smallest particle"),
        )
    } else {
        (
            tc,
            format!(
                "the Hertz contact time at {largest_speed_m_s} m/s over {steps_per_contact} steps"
            ),
        )
    }
}

/// Refuses `dt_s` above the bound, naming it.
pub fn check_time_step(dt_s: f64, bound: (f64, String)) -> Result<(), UnstableTimeStep> {
    if dt_s > bound.0 {
        Err(UnstableTimeStep {
            dt_s,
            bound_s: bound.0,
            reason: bound.1,
        })
    } else {
        Ok(())
    }
}
