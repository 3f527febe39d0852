//! Newmark integration of M ü + C u̇ + K u = f(t).
//!
//! With β = ¼, γ = ½ (average acceleration) the scheme is unconditionally stable and its period
//! error is about (ωΔt)²/12. The effective stiffness K + γ/(βΔt) C + 1/(βΔt²) M is factored once
//! (Cholesky) and reused every step. (The step still builds small temporaries; the sparse,
//! allocation-free version is part of the FEM node's work.)

use nalgebra::{Cholesky, DMatrix, DVector, Dyn};

/// Newmark parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NewmarkParams {
    /// β.
    pub beta: f64,
    /// γ.
    pub gamma: f64,
}

impl NewmarkParams {
    /// Average acceleration (trapezoidal rule): β = ¼, γ = ½.
    pub const AVERAGE_ACCELERATION: NewmarkParams = NewmarkParams {
        beta: 0.25,
        gamma: 0.5,
    };
}

/// A linear system being integrated.
pub struct Newmark {
    m: DMatrix<f64>,
    c: DMatrix<f64>,
    k: DMatrix<f64>,
    dt: f64,
    p: NewmarkParams,
    factor: Cholesky<f64, Dyn>,
    /// Displacements.
    pub u: DVector<f64>,
    /// Velocities.
    pub v: DVector<f64>,
    /// Accelerations.
    pub a: DVector<f64>,
    rhs: DVector<f64>,
}

/// The system cannot be integrated.
#[derive(Debug, Clone, PartialEq)]
pub struct NotPositiveDefinite;

impl Newmark {
    /// Prepares the integration from the initial state `u0`, `v0` under the initial load `f0`.
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        m: DMatrix<f64>,
        c: DMatrix<f64>,
        k: DMatrix<f64>,
        dt: f64,
        p: NewmarkParams,
        u0: DVector<f64>,
        v0: DVector<f64>,
        f0: &DVector<f64>,
    ) -> Result<Newmark, NotPositiveDefinite> {
        let eff = &k + &c * (p.gamma / (p.beta * dt)) + &m * (1.0 / (p.beta * dt * dt));
        let factor = Cholesky::new(eff).ok_or(NotPositiveDefinite)?;
        let m_factor = Cholesky::new(m.clone()).ok_or(NotPositiveDefinite)?;
        let a0 = m_factor.solve(&(f0 - &c * &v0 - &k * &u0));
        let n = u0.len();
        Ok(Newmark {
            m,
            c,
            k,
            dt,
            p,
            factor,
            u: u0,
            v: v0,
            a: a0,
            rhs: DVector::zeros(n),
        })
    }

    /// Advances one step to the load `f` at the end of the step.
    pub fn step(&mut self, f: &DVector<f64>) {
        let (b, g, dt) = (self.p.beta, self.p.gamma, self.dt);
        // Effective load: f + M(u/(βΔt²) + v/(βΔt) + (1/(2β) − 1) a) + C(γ u/(βΔt) + (γ/β − 1) v + Δt(γ/(2β) − 1) a).
        let mterm = &self.u * (1.0 / (b * dt * dt))
            + &self.v * (1.0 / (b * dt))
            + &self.a * (0.5 / b - 1.0);
        let cterm = &self.u * (g / (b * dt))
            + &self.v * (g / b - 1.0)
            + &self.a * (dt * (0.5 * g / b - 1.0));
        self.rhs.copy_from(f);
        self.rhs += &self.m * mterm + &self.c * cterm;
        let u_new = self.factor.solve(&self.rhs);
        let a_new = (&u_new - &self.u) * (1.0 / (b * dt * dt))
            - &self.v * (1.0 / (b * dt))
            - &self.a * (0.5 / b - 1.0);
        let v_new = &self.v + (&self.a * (1.0 - g) + &a_new * g) * dt;
        self.u = u_new;
        self.v = v_new;
        self.a = a_new;
    }

    /// The stiffness matrix (for energy checks).
    pub fn stiffness(&self) -> &DMatrix<f64> {
        &self.k
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::reference::{sdof_ramp, sdof_step};

    fn sdof(m: f64, c: f64, k: f64, dt: f64, f0: f64) -> Newmark {
        Newmark::new(
            DMatrix::from_element(1, 1, m),
            DMatrix::from_element(1, 1, c),
            DMatrix::from_element(1, 1, k),
            dt,
            NewmarkParams::AVERAGE_ACCELERATION,
            DVector::zeros(1),
            DVector::zeros(1),
            &DVector::from_element(1, f0),
        )
        .unwrap()
    }

    #[test]
    fn sdof_step_load_follows_the_exact_response() {
        // ω = 2π rad/s, ζ = 0.05, step of 1 kN: 20 periods at 200 steps per period.
        let (m, k) = (1.0, (2.0 * std::f64::consts::PI).powi(2));
        let zeta = 0.05;
        let c = 2.0 * zeta * (k * m).sqrt();
        let f = 1000.0;
        let dt = 1.0 / 200.0;
        let mut s = sdof(m, c, k, dt, f);
        let load = DVector::from_element(1, f);
        let mut worst = 0.0f64;
        for n in 1..=4000 {
            s.step(&load);
            let exact = sdof_step(m, c, k, f, n as f64 * dt);
            worst = worst.max((s.u[0] - exact).abs());
        }
        // Static deflection f/k = 25.3 mm; the scheme's phase error (ωΔt)²/12 ≈ 8e-5 rad per rad.
        assert!(
            worst < 0.01 * f / k,
            "worst error {worst} of static {}",
            f / k
        );
    }

    #[test]
    fn sdof_ramp_load_follows_the_exact_response() {
        let (m, k, c) = (2.0, 800.0, 4.0);
        let rate = 50.0; // N/s
        let dt = 1e-3;
        let mut s = sdof(m, c, k, dt, 0.0);
        let mut worst = 0.0f64;
        for n in 1..=5000 {
            let t = n as f64 * dt;
            s.step(&DVector::from_element(1, rate * t));
            worst = worst.max((s.u[0] - sdof_ramp(m, c, k, rate, t)).abs());
        }
        let scale = rate * 5.0 / k;
        assert!(worst < 1e-4 * scale, "worst {worst} of {scale}");
    }

    #[test]
    fn average_acceleration_is_stable_far_beyond_the_period_with_its_period_error() {
        // ωΔt = 1.0: explicit schemes would blow up at 2; this one keeps the amplitude and
        // lengthens the period by about (ωΔt)²/12.
        let (m, k) = (1.0, 1.0);
        let dt = 1.0;
        let mut s = Newmark::new(
            DMatrix::from_element(1, 1, m),
            DMatrix::zeros(1, 1),
            DMatrix::from_element(1, 1, k),
            dt,
            NewmarkParams::AVERAGE_ACCELERATION,
            DVector::from_element(1, 1.0),
            DVector::zeros(1),
            &DVector::zeros(1),
        )
        .unwrap();
        let zero = DVector::zeros(1);
        let (mut peak, mut crossings, mut prev, mut t) = (0.0f64, Vec::new(), 1.0, 0.0);
        for _ in 0..10_000 {
            s.step(&zero);
            t += dt;
            peak = peak.max(s.u[0].abs());
            if prev > 0.0 && s.u[0] <= 0.0 {
                crossings.push(t - dt * s.u[0] / (s.u[0] - prev));
            }
            prev = s.u[0];
        }
        assert!(peak <= 1.0 + 1e-12, "amplitude grew to {peak}");
        let period = (crossings[crossings.len() - 1] - crossings[0]) / (crossings.len() - 1) as f64;
        let exact = 2.0 * std::f64::consts::PI;
        let error = period / exact - 1.0;
        // The exact period error of the trapezoidal rule: ω̄Δt = 2 atan(ωΔt/2) → T̄/T = (ωΔt/2)/atan(ωΔt/2).
        let expected = 0.5 / 0.5f64.atan() - 1.0;
        assert!(
            (error - expected).abs() < 1e-3,
            "period error {error} vs {expected} (≈ (ωΔt)²/12 = {})",
            1.0 / 12.0
        );
    }
}
