//! Direct Newmark integration on the sparse system (average acceleration by default).
//!
//! With β = ¼, γ = ½ the scheme is unconditionally stable and its period error is
//! (ωΔt/2)/atan(ωΔt/2) − 1 ≈ (ωΔt)²/12. The effective stiffness K + γ/(βΔt) C + 1/(βΔt²) M is
//! factored once; a step is two sparse products and one solve, in buffers kept here.

use super::stream::Method;
use super::{LinearSystem, LoadBasis, LoadHistory, OutputMap};
use crate::sparse::{Cholesky, NotPositiveDefinite};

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

/// A system being integrated: state and buffers.
#[derive(Debug)]
pub struct Newmark<'a> {
    system: &'a LinearSystem,
    dt: f64,
    p: NewmarkParams,
    factor: Cholesky,
    /// Displacements (free degrees of freedom).
    pub u: Vec<f64>,
    /// Velocities.
    pub v: Vec<f64>,
    /// Accelerations.
    pub a: Vec<f64>,
    mterm: Vec<f64>,
    kterm: Vec<f64>,
    rhs: Vec<f64>,
}

impl<'a> Newmark<'a> {
    /// Prepares the integration from rest under the initial load `f0` (a₀ = M⁻¹ f₀).
    pub fn new(
        system: &'a LinearSystem,
        dt: f64,
        p: NewmarkParams,
        f0: &[f64],
    ) -> Result<Newmark<'a>, NotPositiveDefinite> {
        Self::from_state(system, dt, p, vec![0.0; f0.len()], vec![0.0; f0.len()], f0)
    }

    /// Prepares the integration from displacements `u0` and velocities `v0` under the load `f0`.
    pub fn from_state(
        system: &'a LinearSystem,
        dt: f64,
        p: NewmarkParams,
        u0: Vec<f64>,
        v0: Vec<f64>,
        f0: &[f64],
    ) -> Result<Newmark<'a>, NotPositiveDefinite> {
        let pat = &system.pattern;
        let n = pat.dim();
        let (ca, cb) = (system.damping.mass_per_s, system.damping.stiffness_s);
        let (b, g) = (p.beta, p.gamma);
        let cm = 1.0 / (b * dt * dt) + ca * g / (b * dt);
        let ck = 1.0 + cb * g / (b * dt);
        let eff: Vec<f64> = system
            .stiffness
            .iter()
            .zip(&system.mass)
            .map(|(k, m)| ck * k + cm * m)
            .collect();
        let factor = Cholesky::new(pat, &eff)?;
        // a₀ = M⁻¹ (f₀ − C v₀ − K u₀).
        let mut rhs = f0.to_vec();
        let mut tmp = vec![0.0; n];
        pat.mul_vec(&system.stiffness, &u0, &mut tmp);
        for (r, t) in rhs.iter_mut().zip(&tmp) {
            *r -= t;
        }
        if ca != 0.0 || cb != 0.0 {
            pat.mul_vec(&system.mass, &v0, &mut tmp);
            rhs.iter_mut().zip(&tmp).for_each(|(r, t)| *r -= ca * t);
            pat.mul_vec(&system.stiffness, &v0, &mut tmp);
            rhs.iter_mut().zip(&tmp).for_each(|(r, t)| *r -= cb * t);
        }
        let mut mass_factor = Cholesky::new(pat, &system.mass)?;
        mass_factor.solve_in_place(&mut rhs);
        Ok(Newmark {
            system,
            dt,
            p,
            factor,
            u: u0,
            v: v0,
            a: rhs,
            mterm: vec![0.0; n],
            kterm: vec![0.0; n],
            rhs: vec![0.0; n],
        })
    }

    /// Advances one step to the load `f` at the end of the step.
    pub fn step(&mut self, f: &[f64]) {
        let (b, g, dt) = (self.p.beta, self.p.gamma, self.dt);
        let (ca, cb) = (
            self.system.damping.mass_per_s,
            self.system.damping.stiffness_s,
        );
        let n = self.u.len();
        // f + M(u/(βΔt²) + v/(βΔt) + (1/(2β) − 1) a) + C(γ u/(βΔt) + (γ/β − 1) v + Δt(γ/(2β) − 1) a),
        // with C = ca M + cb K.
        for i in 0..n {
            let (u, v, a) = (self.u[i], self.v[i], self.a[i]);
            let c = g / (b * dt) * u + (g / b - 1.0) * v + dt * (0.5 * g / b - 1.0) * a;
            self.mterm[i] = u / (b * dt * dt) + v / (b * dt) + (0.5 / b - 1.0) * a + ca * c;
            self.kterm[i] = cb * c;
        }
        self.rhs.copy_from_slice(f);
        let pat = &self.system.pattern;
        pat.mul_vec_add(&self.system.mass, &self.mterm, &mut self.rhs);
        if cb != 0.0 {
            pat.mul_vec_add(&self.system.stiffness, &self.kterm, &mut self.rhs);
        }
        self.factor.solve_in_place(&mut self.rhs);
        for i in 0..n {
            let u_new = self.rhs[i];
            let a_new = (u_new - self.u[i]) / (b * dt * dt)
                - self.v[i] / (b * dt)
                - (0.5 / b - 1.0) * self.a[i];
            self.v[i] += dt * ((1.0 - g) * self.a[i] + g * a_new);
            self.u[i] = u_new;
            self.a[i] = a_new;
        }
    }
}

/// Integrates from rest through a whole load history, returning the outputs at every sample
/// (`outputs[n][k]`, n = 0 at rest under the first sample).
pub fn respond(
    system: &LinearSystem,
    loads: &LoadBasis,
    history: &LoadHistory,
    outputs: &OutputMap,
) -> Result<Vec<Vec<f64>>, NotPositiveDefinite> {
    super::modal::run(system, loads, outputs, history, Method::Direct, None, false)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dynamics::Rayleigh;
    use crate::reference::{sdof_ramp, sdof_step};
    use crate::sparse::Pattern;

    /// One degree of freedom, m ü + c u̇ + k u = f, with c = a m (mass-proportional damping).
    fn sdof(m: f64, c: f64, k: f64) -> LinearSystem {
        LinearSystem {
            pattern: Pattern::from_columns(&[vec![0]]),
            stiffness: vec![k],
            mass: vec![m],
            damping: Rayleigh {
                mass_per_s: c / m,
                stiffness_s: 0.0,
            },
        }
    }

    #[test]
    fn sdof_step_load_follows_the_exact_response() {
        // ω = 2π rad/s, ζ = 0.05, a step of 1 kN: 20 periods at 200 steps per period.
        let (m, k) = (1.0, (2.0 * std::f64::consts::PI).powi(2));
        let c = 2.0 * 0.05 * (k * m).sqrt();
        let f = 1000.0;
        let dt = 1.0 / 200.0;
        let sys = sdof(m, c, k);
        let mut s = Newmark::new(&sys, dt, NewmarkParams::AVERAGE_ACCELERATION, &[f]).unwrap();
        let mut worst = 0.0f64;
        for n in 1..=4000 {
            s.step(&[f]);
            worst = worst.max((s.u[0] - sdof_step(m, c, k, f, n as f64 * dt)).abs());
        }
        // Static deflection f/k = 25.3 mm; the scheme's phase error (ωΔt)²/12 ≈ 8e-5 rad per rad.
        let scale = f / k;
        assert!(worst < 0.01 * scale, "worst {worst} of {scale}");
    }

    #[test]
    fn sdof_step_with_stiffness_damping_matches_too() {
        // The same ζ through the stiffness term: c = b k.
        let (m, k) = (1.0, (2.0 * std::f64::consts::PI).powi(2));
        let c = 2.0 * 0.05 * (k * m).sqrt();
        let sys = LinearSystem {
            damping: Rayleigh {
                mass_per_s: 0.0,
                stiffness_s: c / k,
            },
            ..sdof(m, c, k)
        };
        let dt = 1.0 / 400.0;
        let mut s = Newmark::new(&sys, dt, NewmarkParams::AVERAGE_ACCELERATION, &[1.0]).unwrap();
        let mut worst = 0.0f64;
        for n in 1..=4000 {
            s.step(&[1.0]);
            worst = worst.max((s.u[0] - sdof_step(m, c, k, 1.0, n as f64 * dt)).abs());
        }
        assert!(worst < 5e-3 / k, "worst {worst}");
    }

    #[test]
    fn sdof_ramp_load_follows_the_exact_response() {
        let (m, k, c) = (2.0, 800.0, 4.0);
        let rate = 50.0; // N/s
        let dt = 1e-3;
        let sys = sdof(m, c, k);
        let mut s = Newmark::new(&sys, dt, NewmarkParams::AVERAGE_ACCELERATION, &[0.0]).unwrap();
        let mut worst = 0.0f64;
        for n in 1..=5000 {
            let t = n as f64 * dt;
            s.step(&[rate * t]);
            worst = worst.max((s.u[0] - sdof_ramp(m, c, k, rate, t)).abs());
        }
        let scale = rate * 5.0 / k;
        assert!(worst < 1e-4 * scale, "worst {worst} of {scale}");
    }

    #[test]
    fn average_acceleration_is_stable_far_beyond_the_period_with_its_period_error() {
        // ωΔt = 1.0: explicit schemes would blow up at 2; this one keeps the amplitude and
        // lengthens the period by (ωΔt/2)/atan(ωΔt/2) − 1.
        let sys = sdof(1.0, 0.0, 1.0);
        let dt = 1.0;
        let mut s = Newmark::from_state(
            &sys,
            dt,
            NewmarkParams::AVERAGE_ACCELERATION,
            vec![1.0],
            vec![0.0],
            &[0.0],
        )
        .unwrap();
        let (mut peak, mut crossings, mut prev, mut t) = (0.0f64, Vec::new(), 1.0, 0.0);
        for _ in 0..10_000 {
            s.step(&[0.0]);
            t += dt;
            peak = peak.max(s.u[0].abs());
            if prev > 0.0 && s.u[0] <= 0.0 {
                crossings.push(t - dt * s.u[0] / (s.u[0] - prev));
            }
            prev = s.u[0];
        }
        assert!(peak <= 1.0 + 1e-12, "amplitude grew to {peak}");
        let period = (crossings[crossings.len() - 1] - crossings[0]) / (crossings.len() - 1) as f64;
        let error = period / (2.0 * std::f64::consts::PI) - 1.0;
        let expected = 0.5 / 0.5f64.atan() - 1.0;
        assert!(
            (error - expected).abs() < 1e-3,
            "period error {error} vs {expected}"
        );
    }
}
