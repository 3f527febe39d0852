//! The jam check: when does a hull that keeps its speed whatever the resistance stop being a
//! model of a ship?
//!
//! The DEM sails the hull at a prescribed speed: however much ice piles up ahead, it pushes on.
//! A real ship has the thrust its engine gives and its momentum M U. Short impacts take a little
//! of that momentum and the thrust gives it back; a jam — ice compressed between the bow and the
//! channel's edges — takes it faster than any thrust returns it, and the ship slows or stops.
//! The check follows the momentum the ice takes beyond what the propulsion returns: with the
//! thrust balancing the mean resistance R̄ so far (the ship holds its speed on average), the
//! impulse J(t) = max(0, J(t − Δt) + (R(t) − R̄) Δt) (a one-sided cumulative sum: it forgets
//! whatever the thrust has already made good) is the momentum lost; when J exceeds
//! `speed_loss` × M U the ship would have lost that fraction of its speed, and the loads from
//! then on belong to a motion the model does not have. They are flagged ([`validity::JAM`]),
//! never shown as plain numbers.
//!
//! `R` is the ice resistance on the whole hull, −F_x (the force the propulsion must overcome).

use brash_schemas::validity;

/// The jam check's state.
#[derive(Debug, Clone)]
pub struct JamCheck {
    /// The ship's momentum M U, N·s.
    momentum_ns: f64,
    /// The fraction of it whose loss flags a jam.
    speed_loss: f64,
    resistance_sum_n: f64,
    samples: u64,
    lost_ns: f64,
    /// When the check first failed, s.
    pub jammed_at_s: Option<f64>,
    /// The largest lost momentum over M U seen.
    pub worst_speed_loss: f64,
}

impl JamCheck {
    /// A check for a ship of `mass_kg` at `speed_m_s`, flagging a loss of `speed_loss` of it.
    pub fn new(mass_kg: f64, speed_m_s: f64, speed_loss: f64) -> JamCheck {
        JamCheck {
            momentum_ns: mass_kg * speed_m_s,
            speed_loss,
            resistance_sum_n: 0.0,
            samples: 0,
            lost_ns: 0.0,
            jammed_at_s: None,
            worst_speed_loss: 0.0,
        }
    }

    /// Takes the resistance `resistance_n` (−F_x on the hull, N) over the interval `dt_s` ending
    /// at `time_s`; returns the flags of that sample ([`validity::JAM`] from the first failure on).
    pub fn push(&mut self, time_s: f64, resistance_n: f64, dt_s: f64) -> u32 {
        self.resistance_sum_n += resistance_n;
        self.samples += 1;
        let mean = self.resistance_sum_n / self.samples as f64;
        self.lost_ns = (self.lost_ns + (resistance_n - mean) * dt_s).max(0.0);
        if self.momentum_ns > 0.0 {
            let loss = self.lost_ns / self.momentum_ns;
            self.worst_speed_loss = self.worst_speed_loss.max(loss);
            if loss > self.speed_loss && self.jammed_at_s.is_none() {
                self.jammed_at_s = Some(time_s);
            }
        }
        if self.jammed_at_s.is_some() {
            validity::JAM
        } else {
            0
        }
    }
}

/// The hull's displacement below the design waterline, m³ (the half-breadths integrated by the
/// midpoint rule on a 400 × 100 grid: well within 0.1 % for these smooth hulls).
pub fn displacement_m3(hull: &brash_hull::HullParams) -> f64 {
    let (nx, nz) = (400, 100);
    let (dx, dz) = (hull.length_m / nx as f64, hull.draught_m / nz as f64);
    let mut v = 0.0;
    for i in 0..nx {
        for k in 0..nz {
            let x = (i as f64 + 0.5) * dx;
            let z = (k as f64 + 0.5) * dz;
            v += 2.0 * hull.half_breadth_m(x, z) * dx * dz;
        }
    }
    v
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn impacts_pass_and_a_growing_load_is_a_jam() {
        // A 22 t boat at 3 m/s (M U = 66 kN·s), samples every 5 ms over 2 s.
        let dt = 0.005;
        let mut impacts = JamCheck::new(22e3, 3.0, 0.1);
        let mut jam = JamCheck::new(22e3, 3.0, 0.1);
        let (mut first_jam, mut any_impact_flag) = (None, false);
        for n in 1..=400 {
            let t = n as f64 * dt;
            // 15 kN mean with a 150 kN, 20 ms impact every 0.25 s: 3 kN·s each.
            let impact = if (t % 0.25) < 0.02 { 150e3 } else { 15e3 };
            any_impact_flag |= impacts.push(t, impact, dt) != 0;
            // The same, then from 1 s on a load growing by 400 kN/s (the jam of a prescribed hull).
            let growing = impact + if t > 1.0 { 400e3 * (t - 1.0) } else { 0.0 };
            if jam.push(t, growing, dt) != 0 && first_jam.is_none() {
                first_jam = Some(t);
            }
        }
        assert!(
            !any_impact_flag,
            "impacts alone: lost {:.3} of the speed at worst",
            impacts.worst_speed_loss
        );
        // The excess over the mean grows as ~ ½ 400 kN/s (t − 1)² × (1 − mean's drift): 6.6 kN·s
        // is reached about 0.2 s after the jam begins.
        let t = first_jam.expect("the jam is flagged");
        assert!(t > 1.05 && t < 1.5, "flagged at {t} s");
        assert_eq!(jam.jammed_at_s, Some(t));
    }

    #[test]
    fn displacement_of_a_box_like_hull_is_close_to_its_block() {
        let hull = brash_hull::HullParams::ice_class_cargo_120m();
        let v = displacement_m3(&hull);
        let block = hull.length_m * hull.breadth_m * hull.draught_m;
        // A cargo ship's block coefficient lies between 0.5 and 0.9.
        assert!(v > 0.5 * block && v < 0.9 * block, "{v} of {block}");
    }
}
