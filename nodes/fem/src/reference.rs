//! Closed-form solutions for verification.

/// Displacement of a damped single-degree-of-freedom system (m, c, k; underdamped) starting at
/// rest under a step load `f` applied at t = 0.
pub fn sdof_step(m: f64, c: f64, k: f64, f: f64, t: f64) -> f64 {
    let wn = (k / m).sqrt();
    let zeta = c / (2.0 * (k * m).sqrt());
    let wd = wn * (1.0 - zeta * zeta).sqrt();
    f / k * (1.0 - (-zeta * wn * t).exp() * ((wd * t).cos() + zeta * wn / wd * (wd * t).sin()))
}

/// Displacement of the same system under a ramp load f = `rate`·t from rest.
pub fn sdof_ramp(m: f64, c: f64, k: f64, rate: f64, t: f64) -> f64 {
    let wn = (k / m).sqrt();
    let zeta = c / (2.0 * (k * m).sqrt());
    let wd = wn * (1.0 - zeta * zeta).sqrt();
    // u = (r/k)[t − 2ζ/ωn + e^(−ζωn t)((2ζ/ωn) cos ωd t + ((2ζ² − 1)/ωd) sin ωd t)]
    let e = (-zeta * wn * t).exp();
    rate / k
        * (t - 2.0 * zeta / wn
            + e * (2.0 * zeta / wn * (wd * t).cos()
                + (2.0 * zeta * zeta - 1.0) / wd * (wd * t).sin()))
}

/// Centre deflection of a simply supported square plate (side a, rigidity D) under a uniform
/// load q, by the Navier series w = (16 q / (π⁶ D)) Σ_{m,n odd} sin(mπ/2) sin(nπ/2) / (mn (m²/a² + n²/a²)²).
pub fn navier_square_plate_center(q: f64, a: f64, d: f64, terms: usize) -> f64 {
    let pi = std::f64::consts::PI;
    let mut sum = 0.0;
    for mi in (1..=terms).step_by(2) {
        for ni in (1..=terms).step_by(2) {
            let (m, n) = (mi as f64, ni as f64);
            let sign = (m * pi / 2.0).sin() * (n * pi / 2.0).sin();
            sum += sign / (m * n * (m * m / (a * a) + n * n / (a * a)).powi(2));
        }
    }
    16.0 * q / (pi.powi(6) * d) * sum
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_navier_series_gives_the_tabulated_coefficient() {
        // Timoshenko & Woinowsky-Krieger (1959), Table 8: centre w = 0.0040624 q a⁴ / D (ν = 0.3 enters only through D).
        let w = navier_square_plate_center(1.0, 1.0, 1.0, 401);
        assert!((w - 0.0040624).abs() < 5e-7, "{w}");
    }

    #[test]
    fn sdof_references_satisfy_their_equations() {
        // m u'' + c u' + k u = f(t) checked by finite differences.
        let (m, c, k) = (2.0, 3.0, 500.0);
        let h = 1e-5;
        for t in [0.1, 0.37, 1.2] {
            for (u, f) in [
                (
                    Box::new(|t| sdof_step(m, c, k, 10.0, t)) as Box<dyn Fn(f64) -> f64>,
                    10.0,
                ),
                (Box::new(|t| sdof_ramp(m, c, k, 7.0, t)), 7.0 * t),
            ] {
                let (a, b, cc) = (u(t - h), u(t), u(t + h));
                let residual =
                    m * (a - 2.0 * b + cc) / (h * h) + c * (cc - a) / (2.0 * h) + k * b - f;
                assert!(
                    residual.abs() < 1e-3 * f.abs().max(1.0),
                    "t = {t}: residual {residual}"
                );
            }
        }
        assert_eq!(sdof_step(m, c, k, 10.0, 0.0), 0.0);
        assert!(sdof_ramp(m, c, k, 7.0, 0.0).abs() < 1e-15);
    }
}
