//! Morison drag (Eq. 14): F = −½ C_d ρ_f A U_rel |U_rel|.

/// Drag force along the relative velocity `u_rel_m_s` (particle minus fluid), N (opposing it).
pub fn drag_force_n(cd: f64, fluid_density: f64, projected_area_m2: f64, u_rel_m_s: f64) -> f64 {
    -0.5 * cd * fluid_density * projected_area_m2 * u_rel_m_s * u_rel_m_s.abs()
}

/// Terminal sinking speed of a sphere of radius `r_m` and density `rho_p` in a fluid of density
/// `rho_f` with drag coefficient `cd` (buoyancy included): (8 r g (ρ_p − ρ_f) / (3 C_d ρ_f))^½.
pub fn terminal_speed_m_s(r_m: f64, rho_p: f64, rho_f: f64, cd: f64, g: f64) -> f64 {
    (8.0 * r_m * g * (rho_p - rho_f) / (3.0 * cd * rho_f)).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_sinking_sphere_reaches_its_terminal_speed() {
        // Integrate m dv/dt = (ρ_p − ρ_f) V g + drag, with added mass ½ρ_f V (Eq. 16, C_vm = ½).
        let (r, rho_p, rho_f, cd, g) = (0.05f64, 2500.0, 1025.0, 0.47, 9.81);
        let v = 4.0 / 3.0 * std::f64::consts::PI * r.powi(3);
        let area = std::f64::consts::PI * r * r;
        let m = rho_p * v + 0.5 * rho_f * v;
        let (mut u, dt) = (0.0f64, 1e-4);
        for _ in 0..200_000 {
            let f = (rho_p - rho_f) * v * g + drag_force_n(cd, rho_f, area, u);
            u += f / m * dt;
        }
        let ut = terminal_speed_m_s(r, rho_p, rho_f, cd, g);
        assert!((u / ut - 1.0).abs() < 0.005, "{u} vs {ut}");
    }
}
