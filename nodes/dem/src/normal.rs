//! Hertz normal contact with viscous damping from the coefficient of restitution (Eq. 9–11).
//!
//! Elastic force F_e = 4/3 E* √R* δ^(3/2), normal stiffness S_n = 2 E* √(R* δ). Damping force
//! F_d = −γ_n v_n with γ_n = −2 √(5/6) β √(S_n m*), β = ln e / √(ln² e + π²) (the convention of
//! LIGGGHTS, Lethe and DEM-Engine; v_n is the rate of change of the overlap).
//!
//! With attraction allowed, the rebound velocity ratio equals e for any impact speed (the damping
//! scales with δ^(1/4), which makes the law self-similar). A real contact cannot pull, so the
//! total force is clamped at ≥ 0; clamped, the same damping lets the spheres part early with too
//! much velocity (e = 0.1 gives about 0.25, Thornton, Cummins & Cleary 2013). [`NormalLaw`]
//! therefore recalibrates β for the clamp: it solves the dimensionless contact once by bisection
//! so that the clamped rebound equals the target e.

use crate::material::Effective;

/// How the normal force is bounded.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Tension {
    /// The damped force may pull near separation (the textbook law).
    Allowed,
    /// The force is clamped at ≥ 0, with β recalibrated so the rebound still equals e.
    Clamped,
}

/// The normal contact law of one pair of materials.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NormalLaw {
    /// Effective values of the contact.
    pub effective: Effective,
    /// Target coefficient of restitution e.
    pub restitution: f64,
    /// The damping parameter β used (negative; recalibrated when clamped, when it can go below −1).
    pub beta: f64,
    /// Tension rule.
    pub tension: Tension,
}

/// β of the textbook law for restitution `e` (Eq. 11 with the sign of the references).
pub fn beta_of(e: f64) -> f64 {
    let l = e.ln();
    l / (l * l + std::f64::consts::PI.powi(2)).sqrt()
}

impl NormalLaw {
    /// The law for `effective` and restitution `e` in (0, 1].
    pub fn new(effective: Effective, e: f64, tension: Tension) -> NormalLaw {
        let beta = match tension {
            Tension::Allowed => beta_of(e),
            Tension::Clamped => clamped_beta(e),
        };
        NormalLaw {
            effective,
            restitution: e,
            beta,
            tension,
        }
    }

    /// The elastic part of the normal force, 4/3 E* √R* δ^(3/2), N.
    pub fn elastic_force(&self, delta_m: f64) -> f64 {
        let e = &self.effective;
        4.0 / 3.0 * e.young_pa * (e.radius_m * delta_m.max(0.0)).sqrt() * delta_m.max(0.0)
    }

    /// Normal force (N, positive = repulsive) at overlap `delta_m` > 0 and overlap rate
    /// `delta_rate_m_s` (positive while approaching).
    pub fn force(&self, delta_m: f64, delta_rate_m_s: f64) -> f64 {
        if delta_m <= 0.0 {
            return 0.0;
        }
        let e = &self.effective;
        let root = (e.radius_m * delta_m).sqrt();
        let elastic = 4.0 / 3.0 * e.young_pa * root * delta_m;
        let stiffness = 2.0 * e.young_pa * root;
        let gamma = -2.0 * (5.0f64 / 6.0).sqrt() * self.beta * (stiffness * e.mass_kg).sqrt();
        let f = elastic + gamma * delta_rate_m_s;
        match self.tension {
            Tension::Allowed => f,
            Tension::Clamped => f.max(0.0),
        }
    }
}

/// Elastic energy stored in a Hertz contact at overlap `delta_m`: ∫ F_e dδ = (8/15) E* √R* δ^(5/2), J.
pub fn elastic_energy_j(effective: &Effective, delta_m: f64) -> f64 {
    let d = delta_m.max(0.0);
    8.0 / 15.0 * effective.young_pa * effective.radius_m.sqrt() * d * d * d.sqrt()
}

/// Restitution of the clamped contact for damping parameter `beta`.
///
/// The law is self-similar: scaling the overlap by δ_max and time by δ_max/v removes E*, R*, m*
/// and v, so the restitution depends on β alone. It is computed on the unit problem
/// (E*√R* = 1, m* = 1, v = 1) with velocity Verlet at δ_max/20 000 per step.
fn clamped_restitution(beta: f64) -> f64 {
    // Unit problem: E* √R* = 1, m* = 1, v = 1.
    let k = 4.0 / 3.0; // F_e = k δ^(3/2)
    let damping = |x: f64| -2.0 * (5.0f64 / 6.0).sqrt() * beta * (2.0 * x.sqrt()).sqrt();
    let delta_max = (15.0 / 16.0f64).powf(0.4);
    // (Under Miri a hundred times coarser: the interpreter is there to check the memory safety
    // of the stepping that follows, not this number, which it would take hours to refine.)
    let dt = delta_max / if cfg!(miri) { 200.0 } else { 20_000.0 };
    let (mut x, mut v) = (0.0f64, 1.0f64);
    let accel = |x: f64, v: f64| {
        if x <= 0.0 {
            0.0
        } else {
            -(k * x.powf(1.5) + damping(x) * v).max(0.0)
        }
    };
    // Velocity Verlet with a half-step velocity for the damping term.
    let mut a = accel(x, v);
    for _ in 0..10_000_000 {
        x += v * dt + 0.5 * a * dt * dt;
        let v_half = v + 0.5 * a * dt;
        let a_new = accel(x, v_half);
        v += 0.5 * (a + a_new) * dt;
        a = a_new;
        if x <= 0.0 && v < 0.0 {
            break;
        }
        if a == 0.0 && v < 0.0 {
            // Clamped to zero force while still overlapping: it leaves at this speed.
            break;
        }
    }
    -v
}

/// β that makes the clamped contact rebound with `e`, by bisection (about 0.1 s: 60 unit
/// impacts), remembered per `e` for the process (every stepper and node start needs it).
fn clamped_beta(e: f64) -> f64 {
    static FOUND: std::sync::Mutex<Vec<(u64, f64)>> = std::sync::Mutex::new(Vec::new());
    let known = |found: &[(u64, f64)]| found.iter().find(|(k, _)| *k == e.to_bits()).map(|f| f.1);
    if let Some(beta) = known(&FOUND.lock().expect("calibrated betas")) {
        return beta;
    }
    let beta = bisect_clamped_beta(e);
    FOUND
        .lock()
        .expect("calibrated betas")
        .push((e.to_bits(), beta));
    beta
}

/// [`clamped_beta`] computed.
fn bisect_clamped_beta(e: f64) -> f64 {
    if e >= 1.0 {
        return 0.0;
    }
    // Restitution decreases as |β| grows. The damping parameter is not bounded by the textbook
    // map e → β (which stays in (−1, 0]); the clamped law needs |β| > 1 for small e.
    let (mut lo, mut hi) = (-20.0, 0.0);
    for _ in 0..if cfg!(miri) { 20 } else { 60 } {
        let mid = 0.5 * (lo + hi);
        if clamped_restitution(mid) > e {
            hi = mid
        } else {
            lo = mid
        }
    }
    0.5 * (lo + hi)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn beta_matches_its_formula() {
        let e: f64 = 0.5;
        assert!(
            (beta_of(e) - e.ln() / (e.ln().powi(2) + std::f64::consts::PI.powi(2)).sqrt()).abs()
                < 1e-15
        );
        assert_eq!(beta_of(1.0), 0.0);
    }

    #[test]
    fn the_clamp_needs_more_damping_than_the_textbook_law() {
        // Thornton et al.: with the textbook β, e = 0.1 rebounds at about 0.25 when clamped.
        let r = clamped_restitution(beta_of(0.1));
        assert!(r > 0.2 && r < 0.3, "{r}");
        let b = clamped_beta(0.1);
        assert!(b < beta_of(0.1));
        assert!((clamped_restitution(b) - 0.1).abs() < 1e-6);
    }
}
