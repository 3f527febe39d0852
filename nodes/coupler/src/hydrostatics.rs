//! Hydrostatics of a sphere cut by the free surface (Archimedes: the spherical cap's volume and
//! centroid).
//!
//! For a sphere of radius R whose lowest point is a depth h below the surface (0 ≤ h ≤ 2R), the
//! submerged cap has volume V = π h² (3R − h)/3; its centroid lies 3(2R − h)²/(4(3R − h)) from
//! the sphere centre, on the side of the cap; the waterplane is a disc of area π(2Rh − h²).
//! Buoyancy ρ g V acts at that centroid, so a clump of spheres gets righting moments.

use std::f64::consts::PI;

/// Submerged volume of the cap of depth `h_m` of a sphere of radius `r_m`, m³.
pub fn cap_volume_m3(r_m: f64, h_m: f64) -> f64 {
    let h = h_m.clamp(0.0, 2.0 * r_m);
    PI * h * h * (3.0 * r_m - h) / 3.0
}

/// Distance from the sphere centre to the centroid of the submerged cap, m (towards the cap).
pub fn cap_centroid_from_center_m(r_m: f64, h_m: f64) -> f64 {
    let h = h_m.clamp(0.0, 2.0 * r_m);
    if h == 0.0 {
        return r_m;
    }
    3.0 * (2.0 * r_m - h).powi(2) / (4.0 * (3.0 * r_m - h))
}

/// Waterplane area at cap depth `h_m`, m².
pub fn waterplane_area_m2(r_m: f64, h_m: f64) -> f64 {
    let h = h_m.clamp(0.0, 2.0 * r_m);
    PI * (2.0 * r_m * h - h * h)
}

/// Equilibrium draft h of a floating sphere: h²(3R − h)/(4R³) = ρ_body/ρ_water, by bisection
/// (the left side increases monotonically on [0, 2R]). Returns `None` if the body sinks.
pub fn floating_draft_m(r_m: f64, body_density: f64, water_density: f64) -> Option<f64> {
    let ratio = body_density / water_density;
    if !(0.0..1.0).contains(&ratio) {
        return None;
    }
    let f = |h: f64| h * h * (3.0 * r_m - h) / (4.0 * r_m.powi(3)) - ratio;
    let (mut lo, mut hi) = (0.0, 2.0 * r_m);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if f(mid) < 0.0 { lo = mid } else { hi = mid }
    }
    Some(0.5 * (lo + hi))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cap_limits_are_nothing_half_and_whole_sphere() {
        let r = 0.7;
        assert_eq!(cap_volume_m3(r, 0.0), 0.0);
        assert!((cap_volume_m3(r, r) - 2.0 / 3.0 * PI * r.powi(3)).abs() < 1e-12);
        assert!((cap_volume_m3(r, 2.0 * r) - 4.0 / 3.0 * PI * r.powi(3)).abs() < 1e-12);
        // Half sphere: centroid 3R/8 from the centre; whole sphere: at the centre.
        assert!((cap_centroid_from_center_m(r, r) - 3.0 * r / 8.0).abs() < 1e-12);
        assert!(cap_centroid_from_center_m(r, 2.0 * r).abs() < 1e-12);
        assert!((waterplane_area_m2(r, r) - PI * r * r).abs() < 1e-12);
    }

    #[test]
    fn cap_volume_is_the_integral_of_the_waterplane_area() {
        // dV/dh = waterplane area: check by a fine midpoint sum.
        let (r, h) = (1.3, 1.9);
        let n = 20_000;
        let sum: f64 = (0..n)
            .map(|i| waterplane_area_m2(r, (i as f64 + 0.5) * h / n as f64) * h / n as f64)
            .sum();
        assert!((sum / cap_volume_m3(r, h) - 1.0).abs() < 1e-8);
    }

    #[test]
    fn ice_floats_at_the_draft_of_the_cap_balance() {
        // Archimedes for ρ_ice/ρ_w = 900/1025: h/R ≈ 1.564; the balance itself to 1e-12.
        let r = 0.5;
        let h = floating_draft_m(r, 900.0, 1025.0).unwrap();
        assert!((h * h * (3.0 * r - h) / (4.0 * r.powi(3)) - 900.0 / 1025.0).abs() < 1e-12);
        assert!((h / r - 1.564).abs() < 0.001, "{}", h / r);
        assert!(floating_draft_m(r, 1100.0, 1025.0).is_none());
    }
}
