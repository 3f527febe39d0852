//! Reference formulas for the ice resistance of a ship in a brash ice channel, for comparing the
//! DEM ice load with (issue 6): the Finnish-Swedish Ice Class Rules and the paper's Dubrovin load.

/// Ship and channel data of the Finnish-Swedish brash-channel formula (classes IA–IC).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FsicrShip {
    /// Length between perpendiculars L, m.
    pub length_m: f64,
    /// Breadth B, m.
    pub breadth_m: f64,
    /// Draught T, m.
    pub draught_m: f64,
    /// Length of the parallel mid-body L_PAR, m.
    pub parallel_length_m: f64,
    /// Waterline area of the foreship A_wf, m².
    pub foreship_waterplane_m2: f64,
    /// Waterline angle at B/4, α, degrees.
    pub waterline_angle_deg: f64,
    /// Bow angle at B/4, φ₂, degrees.
    pub bow_angle_deg: f64,
    /// Brash ice thickness in mid channel H_M, m (1.0 IA, 0.8 IB, 0.6 IC).
    pub channel_thickness_m: f64,
}

/// R_CH of the Finnish-Swedish Ice Class Rules, N:
/// C₃ C_μ (H_F + H_M)² (B + C_ψ H_F) + C₄ L_PAR H_F² + C₅ (L T/B²)³ A_wf / L.
pub fn fsicr_channel_resistance_n(s: &FsicrShip) -> f64 {
    let (c3, c4, c5) = (845.0, 42.0, 825.0);
    let alpha = s.waterline_angle_deg.to_radians();
    let phi2 = s.bow_angle_deg.to_radians();
    let psi = (phi2.tan() / alpha.sin()).atan();
    let c_mu = (0.15 * phi2.cos() + psi.sin() * alpha.sin()).max(0.45);
    let psi_deg = psi.to_degrees();
    let c_psi = if psi_deg <= 45.0 {
        0.0
    } else {
        0.047 * psi_deg - 2.115
    };
    let hm = s.channel_thickness_m;
    let hf = 0.26 + (hm * s.breadth_m).sqrt();
    let slenderness = (s.length_m * s.draught_m / s.breadth_m.powi(2))
        .powi(3)
        .clamp(5.0, 20.0);
    c3 * c_mu * (hf + hm).powi(2) * (s.breadth_m + c_psi * hf)
        + c4 * s.parallel_length_m * hf * hf
        + c5 * slenderness * s.foreship_waterplane_m2 / s.length_m
}

/// The paper's Dubrovin ice load (Eq. 17–19), in the paper's units.
///
/// L_ice = p₁ C_A + p₂ φ Frⁿ with C_A = ¼ B² √(r h ρ_i) (1 + 2 (L/B) μ α_H) and
/// φ = r h ρ_i B [μ + tan α₀ (α_H + (L/B) tan α₀)], p₁ = 0.12 and p₂ = 3 (channel-width
/// coefficients). The paper leaves r and n undefined beyond "coefficients"; they are inputs here.
#[allow(clippy::too_many_arguments)]
pub fn dubrovin_load(
    breadth: f64,
    length: f64,
    r: f64,
    ice_thickness: f64,
    ice_density: f64,
    friction: f64,
    wedge_coefficient: f64,
    half_entrance_angle_rad: f64,
    froude: f64,
    n: f64,
) -> f64 {
    let (p1, p2) = (0.12, 3.0);
    let c_a = 0.25
        * breadth.powi(2)
        * (r * ice_thickness * ice_density).sqrt()
        * (1.0 + 2.0 * length / breadth * friction * wedge_coefficient);
    let t = half_entrance_angle_rad.tan();
    let phi = r
        * ice_thickness
        * ice_density
        * breadth
        * (friction + t * (wedge_coefficient + length / breadth * t));
    p1 * c_a + p2 * phi * froude.powf(n)
}

/// The Finnish-Swedish data of a parametric hull, measured on its surface: L_PAR from the runs;
/// the foreship waterplane area A_wf = 2 ∫ y(x, T) dx over the bow run; at the quarter breadth
/// (y = B/4) the waterline angle α (slope of the waterline) and the bow angle φ₂ (slope of the
/// buttock y = B/4 to the horizontal, from the waterline and 0.5 m below). `channel_thickness_m`
/// is H_M.
pub fn fsicr_ship_from_hull(hull: &brash_hull::HullParams, channel_thickness_m: f64) -> FsicrShip {
    let t = hull.draught_m;
    let x0 = hull.bow_start_m();
    let x1 = hull.stem_x_m(t);
    let n = 2000;
    let dx = (x1 - x0) / n as f64;
    let a_wf = 2.0
        * (0..n)
            .map(|k| hull.half_breadth_m(x0 + (k as f64 + 0.5) * dx, t) * dx)
            .sum::<f64>();
    // x where the half-breadth at height z falls to B/4 (bisection over the bow run).
    let quarter = |z: f64| {
        let (mut lo, mut hi) = (x0, hull.stem_x_m(z));
        for _ in 0..80 {
            let mid = 0.5 * (lo + hi);
            if hull.half_breadth_m(mid, z) > 0.25 * hull.breadth_m {
                lo = mid
            } else {
                hi = mid
            }
        }
        0.5 * (lo + hi)
    };
    let xq = quarter(t);
    let h = 1e-3 * hull.length_m;
    let slope = (hull.half_breadth_m(xq - h, t) - hull.half_breadth_m(xq + h, t)) / (2.0 * h);
    let dz = 0.5f64.min(0.5 * t);
    let buttock = (quarter(t) - quarter(t - dz)).abs();
    FsicrShip {
        length_m: hull.length_m,
        breadth_m: hull.breadth_m,
        draught_m: t,
        parallel_length_m: hull.length_m - hull.bow_length_m - hull.stern_length_m,
        foreship_waterplane_m2: a_wf,
        waterline_angle_deg: slope.atan().to_degrees(),
        bow_angle_deg: (dz / buttock.max(1e-9)).atan().to_degrees(),
        channel_thickness_m,
    }
}

/// The paper's Dubrovin load (Eq. 17–19) for a parametric hull, with what the paper leaves open
/// stated here: r = 1 (a fully covered channel), n = 1, the wedge coefficient α_H taken as the
/// fullness of the bow waterplane A_wf / (L_run B), α₀ the entrance half-angle, Fr = U/√(gL),
/// ice density in t/m³; the result in the paper's (unstated) unit.
pub fn dubrovin_for_hull(
    hull: &brash_hull::HullParams,
    ice_thickness_m: f64,
    ice_density_t_m3: f64,
    friction: f64,
    speed_m_s: f64,
) -> f64 {
    let s = fsicr_ship_from_hull(hull, ice_thickness_m);
    let run = hull.stem_x_m(hull.draught_m) - hull.bow_start_m();
    let wedge = s.foreship_waterplane_m2 / (run * hull.breadth_m);
    let froude = speed_m_s / (9.81 * hull.length_m).sqrt();
    dubrovin_load(
        hull.breadth_m,
        hull.length_m,
        1.0,
        ice_thickness_m,
        ice_density_t_m3,
        friction,
        wedge,
        hull.entrance_half_angle_deg.to_radians(),
        froude,
        1.0,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ship() -> FsicrShip {
        FsicrShip {
            length_m: 120.0,
            breadth_m: 20.0,
            draught_m: 7.0,
            parallel_length_m: 50.0,
            foreship_waterplane_m2: 700.0,
            waterline_angle_deg: 25.0,
            bow_angle_deg: 45.0,
            channel_thickness_m: 1.0,
        }
    }

    #[test]
    fn fsicr_terms_follow_the_rule_text() {
        // Worked by hand for this ship: ψ = atan(tan45°/sin25°) = 67.09°, C_μ = max(0.15 cos45° +
        // sin ψ sin25°, 0.45) = 0.4955, C_ψ = 0.047·67.09 − 2.115 = 1.0383, H_F = 0.26 + √20 = 4.7321,
        // (LT/B²)³ = 2.1³ = 9.261.
        let s = ship();
        let psi = (1.0f64 / 25f64.to_radians().sin()).atan();
        let c_mu = 0.15 * 45f64.to_radians().cos() + psi.sin() * 25f64.to_radians().sin();
        let c_psi = 0.047 * psi.to_degrees() - 2.115;
        let hf = 0.26 + 20f64.sqrt();
        let expected = 845.0 * c_mu * (hf + 1.0).powi(2) * (20.0 + c_psi * hf)
            + 42.0 * 50.0 * hf * hf
            + 825.0 * 2.1f64.powi(3) * 700.0 / 120.0;
        assert!((fsicr_channel_resistance_n(&s) / expected - 1.0).abs() < 1e-12);
        assert!((psi.to_degrees() - 67.09).abs() < 0.01 && (c_mu - 0.4955).abs() < 1e-3);
        // A thicker channel resists more; the slenderness term is clamped to [5, 20].
        assert!(
            fsicr_channel_resistance_n(&FsicrShip {
                channel_thickness_m: 0.6,
                ..s
            }) < fsicr_channel_resistance_n(&s)
        );
        // (LT/B²)³ = 1.05³ = 1.16 for a 60 m ship: clamped to 5 in the third term. The first two
        // terms do not depend on L, so only the third changes.
        let stubby = FsicrShip {
            length_m: 60.0,
            ..s
        };
        let first_two = fsicr_channel_resistance_n(&s) - 825.0 * 2.1f64.powi(3) * 700.0 / 120.0;
        let expected_stubby = first_two + 825.0 * 5.0 * 700.0 / 60.0;
        assert!((fsicr_channel_resistance_n(&stubby) / expected_stubby - 1.0).abs() < 1e-12);
    }

    #[test]
    fn dubrovin_load_grows_with_froude_number() {
        let f = |fr| dubrovin_load(20.0, 120.0, 1.0, 0.7, 900.0, 0.1, 0.6, 0.4, fr, 1.5);
        assert!(f(0.2) > f(0.1));
        let base = f(0.0);
        let c_a = 0.25 * 400.0 * (0.7f64 * 900.0).sqrt() * (1.0 + 2.0 * 6.0 * 0.1 * 0.6);
        assert!((base - 0.12 * c_a).abs() < 1e-9);
    }

    #[test]
    fn the_hull_data_follow_from_its_shape() {
        let hull = brash_hull::HullParams::ice_class_cargo_120m();
        let s = fsicr_ship_from_hull(&hull, 1.0);
        assert_eq!(s.parallel_length_m, 50.0);
        // The bow waterline y = (B/2)(1 − ξ^p): A_wf = 2 (B/2) L_run p / (p + 1).
        let p = hull.bow_exponent();
        let run = hull.stem_x_m(hull.draught_m) - hull.bow_start_m();
        let expected = hull.breadth_m * run * p / (p + 1.0);
        assert!(
            (s.foreship_waterplane_m2 / expected - 1.0).abs() < 1e-4,
            "{}",
            s.foreship_waterplane_m2
        );
        // At B/4 the waterline slope is (B/2) p ξ^(p−1) / L_run with ξ^p = ½.
        let xi = 0.5f64.powf(1.0 / p);
        let alpha = (0.5 * hull.breadth_m * p * xi.powf(p - 1.0) / run)
            .atan()
            .to_degrees();
        assert!(
            (s.waterline_angle_deg - alpha).abs() < 0.05,
            "{} vs {alpha}",
            s.waterline_angle_deg
        );
        assert!(s.bow_angle_deg > 0.0 && s.bow_angle_deg < 90.0);
    }
}
