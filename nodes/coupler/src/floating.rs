//! Hydrodynamic force on one sphere in still water (§2.3): buoyancy of the submerged cap at its
//! centroid, Morison drag on the submerged projected area (Eq. 14), and added mass (Eq. 16).
//!
//! Added mass is integrated implicitly: m_a = C_vm ρ V_sub moves to the left-hand side, which stays
//! stable however light the ice is compared with the water it displaces (an explicit added-mass
//! force is unstable when m_a > m). Because m_a changes as the sphere rises and sinks
//! (ṁ_a = (dm_a/dz) ż, dm_a/dz = −C_vm ρ A_wp), sinking deeper it must set the extra water
//! moving: (m + m_a) z̈ = F − ṁ_a ż while ṁ_a > 0 (momentum balance, an inelastic entry);
//! rising, the entrained water is left behind and nothing is added. The mechanical energy can
//! then only fall (the same rule as the coupler's, [`crate::piece_forces`]); without the entry
//! term the model would gain energy.

use std::f64::consts::PI;

use crate::drag::drag_force_n;
use crate::hydrostatics::{cap_volume_m3, waterplane_area_m2};

/// Still water and the coefficients of the hydrodynamic model.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StillWater {
    /// Water density, kg/m³.
    pub density_kg_m3: f64,
    /// Gravity, m/s².
    pub gravity_m_s2: f64,
    /// Drag coefficient C_d.
    pub drag_coefficient: f64,
    /// Added-mass coefficient C_vm (½ for a sphere in unbounded fluid).
    pub added_mass_coefficient: f64,
}

/// A sphere heaving at the free surface z = 0 (centre height z, up positive).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HeavingSphere {
    /// Radius, m.
    pub radius_m: f64,
    /// Mass, kg.
    pub mass_kg: f64,
    /// Centre height above the still water surface, m.
    pub z_m: f64,
    /// Vertical velocity, m/s.
    pub w_m_s: f64,
}

impl HeavingSphere {
    /// Depth of the submerged cap, m.
    pub fn cap_depth_m(&self) -> f64 {
        (self.radius_m - self.z_m).clamp(0.0, 2.0 * self.radius_m)
    }

    /// Hydrodynamic force (buoyancy + drag + the added-mass rate term) and the added mass.
    pub fn hydro(&self, water: &StillWater) -> (f64, f64) {
        let h = self.cap_depth_m();
        let v_sub = cap_volume_m3(self.radius_m, h);
        let buoyancy = water.density_kg_m3 * water.gravity_m_s2 * v_sub;
        // Projected area of the submerged part seen along the heave direction.
        let area = if h >= self.radius_m {
            PI * self.radius_m.powi(2)
        } else {
            waterplane_area_m2(self.radius_m, h)
        };
        let drag = drag_force_n(
            water.drag_coefficient,
            water.density_kg_m3,
            area,
            self.w_m_s,
        );
        let dma_dz = if h > 0.0 && h < 2.0 * self.radius_m {
            -water.added_mass_coefficient
                * water.density_kg_m3
                * waterplane_area_m2(self.radius_m, h)
        } else {
            0.0
        };
        let dma_dt = dma_dz * self.w_m_s;
        let rate_term = if dma_dt > 0.0 {
            -dma_dt * self.w_m_s
        } else {
            0.0
        };
        (
            buoyancy + drag + rate_term,
            water.added_mass_coefficient * water.density_kg_m3 * v_sub,
        )
    }

    /// One step of `dt_s` (velocity Verlet with the added mass on the left-hand side).
    pub fn step(&mut self, water: &StillWater, dt_s: f64) {
        let accel = |s: &HeavingSphere| {
            let (f, ma) = s.hydro(water);
            (f - s.mass_kg * water.gravity_m_s2) / (s.mass_kg + ma)
        };
        let a0 = accel(self);
        let w_half = self.w_m_s + 0.5 * a0 * dt_s;
        self.z_m += w_half * dt_s;
        let probe = HeavingSphere {
            w_m_s: w_half,
            ..*self
        };
        let a1 = accel(&probe);
        self.w_m_s = w_half + 0.5 * a1 * dt_s;
    }

    /// Mechanical energy of the undamped system, J: kinetic energy of body and added mass,
    /// gravity, and the potential of buoyancy (∫ ρ g V_sub dz), relative to z = 0.
    pub fn energy_j(&self, water: &StillWater) -> f64 {
        let (_, added) = self.hydro(&StillWater {
            drag_coefficient: 0.0,
            ..*water
        });
        let r = self.radius_m;
        // ∫_{z}^{R} ρ g V(R − ζ) dζ = ρ g ∫_0^{R−z} V(h) dh, V(h) = π h²(3R − h)/3 up to
        // h = 2R, the whole volume 4πR³/3 deeper.
        let depth = (r - self.z_m).max(0.0);
        let h = depth.min(2.0 * r);
        let buoyancy_potential = water.density_kg_m3
            * water.gravity_m_s2
            * (PI * (r * h.powi(3) / 3.0 - h.powi(4) / 12.0)
                + 4.0 / 3.0 * PI * r.powi(3) * (depth - h));
        0.5 * (self.mass_kg + added) * self.w_m_s.powi(2)
            + self.mass_kg * water.gravity_m_s2 * self.z_m
            + buoyancy_potential
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::hydrostatics::floating_draft_m;

    fn water(cd: f64) -> StillWater {
        StillWater {
            density_kg_m3: 1025.0,
            gravity_m_s2: 9.81,
            drag_coefficient: cd,
            added_mass_coefficient: 0.5,
        }
    }

    fn ice(r: f64) -> f64 {
        900.0 * 4.0 / 3.0 * PI * r.powi(3)
    }

    #[test]
    fn a_released_sphere_settles_to_its_analytic_draft() {
        // Dropped touching the water, damped by quadratic drag alone (the amplitude falls like
        // 1/t): after 300 s the heave is small, and the depth it oscillates about — its mean over
        // the last 20 s, some 14 periods — is the analytic draft.
        let r = 0.5;
        let w = water(1.0);
        let mut s = HeavingSphere {
            radius_m: r,
            mass_kg: ice(r),
            z_m: r,
            w_m_s: 0.0,
        };
        let draft = floating_draft_m(r, 900.0, 1025.0).unwrap();
        let dt = 1e-3;
        let (mut sum, mut count, mut first_swing, mut last_swing) = (0.0, 0usize, 0.0f64, 0.0f64);
        for k in 0..300_000 {
            s.step(&w, dt);
            let dev = (s.cap_depth_m() - draft).abs();
            if k < 5_000 {
                first_swing = first_swing.max(dev);
            }
            if k >= 280_000 {
                sum += s.cap_depth_m();
                count += 1;
                last_swing = last_swing.max(dev);
            }
        }
        let mean = sum / count as f64;
        assert!((mean / draft - 1.0).abs() < 1e-3, "{mean} vs {draft}");
        assert!(
            last_swing < 0.05 * first_swing,
            "heave {last_swing} m after {first_swing} m"
        );
    }

    #[test]
    fn small_heave_oscillations_have_the_analytic_period_added_mass_included() {
        let r = 0.5;
        let w = water(0.0);
        let m = ice(r);
        let draft = floating_draft_m(r, 900.0, 1025.0).unwrap();
        let z_eq = r - draft;
        let a = 0.002 * r;
        let mut s = HeavingSphere {
            radius_m: r,
            mass_kg: m,
            z_m: z_eq + a,
            w_m_s: 0.0,
        };
        // Period from upward zero crossings of z − z_eq.
        let dt = 1e-4;
        let (mut crossings, mut prev, mut t) = (Vec::new(), a, 0.0);
        while crossings.len() < 6 {
            s.step(&w, dt);
            t += dt;
            let x = s.z_m - z_eq;
            if prev < 0.0 && x >= 0.0 {
                crossings.push(t - dt * x / (x - prev));
            }
            prev = x;
        }
        let period = (crossings[5] - crossings[0]) / 5.0;
        let m_added = 0.5 * 1025.0 * cap_volume_m3(r, draft);
        let expected =
            2.0 * PI * ((m + m_added) / (1025.0 * 9.81 * waterplane_area_m2(r, draft))).sqrt();
        assert!(
            (period / expected - 1.0).abs() < 0.02,
            "{period} vs {expected}"
        );
    }

    #[test]
    fn no_energy_gain_in_still_water_over_100000_steps_even_for_light_ice() {
        // Very light "ice" (100 kg/m³): the added mass is several times the body's mass, which an
        // explicit added-mass force could not take.
        let r: f64 = 0.5;
        let w = water(0.0);
        let m = 100.0 * 4.0 / 3.0 * PI * r.powi(3);
        let draft = floating_draft_m(r, 100.0, 1025.0).unwrap();
        let mut s = HeavingSphere {
            radius_m: r,
            mass_kg: m,
            z_m: r - draft + 0.05,
            w_m_s: 0.0,
        };
        let e0 = s.energy_j(&w);
        let mut worst = 0.0f64;
        for _ in 0..100_000 {
            s.step(&w, 1e-3);
            worst = worst.max(s.energy_j(&w) - e0);
        }
        assert!(
            worst <= 1e-4 * e0.abs(),
            "energy grew by {worst} J (E0 = {e0} J)"
        );
    }
}
