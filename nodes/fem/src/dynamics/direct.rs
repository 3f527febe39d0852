//! Direct time integration on the sparse system: Newmark's average acceleration (the default) or
//! the generalized-α method of Chung & Hulbert (1993).
//!
//! With β = ¼, γ = ½ (and α_m = α_f = 0) the scheme is unconditionally stable, second order and
//! free of numerical damping: its period error is (ωΔt/2)/atan(ωΔt/2) − 1 ≈ (ωΔt)²/12, and a
//! mode it cannot resolve (ωΔt ≫ 1) keeps ringing at the step's Nyquist rate. Generalized-α
//! balances the equation of motion at intermediate points,
//! M a_{n+1−α_m} + C v_{n+1−α_f} + K u_{n+1−α_f} = f_{n+1−α_f} (x_{n+1−α} = (1−α) x_{n+1} + α x_n),
//! with α_m = (2ρ∞ − 1)/(ρ∞ + 1), α_f = ρ∞/(ρ∞ + 1), γ = ½ − α_m + α_f, β = ¼ (1 − α_m + α_f)²:
//! still unconditionally stable and second order, with the least damping at low frequencies for
//! a chosen spectral radius ρ∞ ∈ [0, 1] in the limit ωΔt → ∞ — unresolved modes decay by ρ∞ per
//! step instead of ringing (ρ∞ = 1 is average acceleration).
//!
//! The effective matrix (1−α_f) K + (1−α_f)γ/(βΔt) C + (1−α_m)/(βΔt²) M is factored once; a step
//! is one or two sparse products and one solve, in buffers kept here.

use std::borrow::Cow;

use super::LinearSystem;
use crate::sparse::{Cholesky, NotPositiveDefinite};

/// Parameters of the Newmark family, generalized-α included.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NewmarkParams {
    /// β.
    pub beta: f64,
    /// γ.
    pub gamma: f64,
    /// α_m: the inertia term's lag (0 for Newmark).
    pub alpha_m: f64,
    /// α_f: the stiffness, damping and load terms' lag (0 for Newmark).
    pub alpha_f: f64,
}

impl NewmarkParams {
    /// Average acceleration (trapezoidal rule): β = ¼, γ = ½, no numerical damping.
    pub const AVERAGE_ACCELERATION: NewmarkParams = NewmarkParams {
        beta: 0.25,
        gamma: 0.5,
        alpha_m: 0.0,
        alpha_f: 0.0,
    };

    /// Generalized-α (Chung & Hulbert 1993) with spectral radius `rho_inf` ∈ [0, 1] at ωΔt → ∞
    /// (1 gives average acceleration).
    pub fn generalized_alpha(rho_inf: f64) -> NewmarkParams {
        let alpha_m = (2.0 * rho_inf - 1.0) / (rho_inf + 1.0);
        let alpha_f = rho_inf / (rho_inf + 1.0);
        let gamma = 0.5 - alpha_m + alpha_f;
        NewmarkParams {
            beta: 0.25 * (1.0 + alpha_f - alpha_m).powi(2),
            gamma,
            alpha_m,
            alpha_f,
        }
    }
}

/// The factored effective matrix of the scheme `p` at step `dt`:
/// (1−α_f)(1 + b γ/(βΔt)) K + ((1−α_m)/(βΔt²) + (1−α_f) a γ/(βΔt)) M with C = a M + b K.
fn effective_factor(
    system: &LinearSystem,
    dt: f64,
    p: NewmarkParams,
) -> Result<Cholesky, NotPositiveDefinite> {
    let (ca, cb) = (system.damping.mass_per_s, system.damping.stiffness_s);
    let (b, g, am, af) = (p.beta, p.gamma, p.alpha_m, p.alpha_f);
    let cm = (1.0 - am) / (b * dt * dt) + (1.0 - af) * ca * g / (b * dt);
    let ck = (1.0 - af) * (1.0 + cb * g / (b * dt));
    let eff: Vec<f64> = system
        .stiffness
        .iter()
        .zip(&system.mass)
        .map(|(k, m)| ck * k + cm * m)
        .collect();
    Cholesky::new(&system.pattern, &eff)
}

/// A system being integrated: state and buffers.
#[derive(Debug)]
pub struct Newmark<'a> {
    /// The system: borrowed (the full structure) or owned (a reduced one, [`super::ritz`]).
    system: Cow<'a, LinearSystem>,
    dt: f64,
    p: NewmarkParams,
    factor: Cholesky,
    /// Displacements (free degrees of freedom).
    pub u: Vec<f64>,
    /// Velocities.
    pub v: Vec<f64>,
    /// Accelerations.
    pub a: Vec<f64>,
    /// The load of the last step (generalized-α balances at f_{n+1−α_f}).
    f_prev: Vec<f64>,
    /// Independent load cases integrated together (each of u, v, a, f holds them column by
    /// column): one pass over the factor solves all of them.
    columns: usize,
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
        Self::on(Cow::Borrowed(system), dt, p, u0, v0, f0)
    }

    /// `columns` independent load cases of the same system at rest and unloaded (u = v = a = 0,
    /// no load before): each [`Newmark::step`] takes the next load of every case, column by
    /// column (n × `columns` values), and advances them all with one solve of `columns`
    /// right-hand sides. What a unit load at the first step does afterwards is the scheme's
    /// impulse response ([`super::impulse`]).
    pub fn at_rest_unloaded(
        system: &'a LinearSystem,
        dt: f64,
        p: NewmarkParams,
        columns: usize,
    ) -> Result<Newmark<'a>, NotPositiveDefinite> {
        let n = system.pattern.dim() * columns;
        Ok(Newmark {
            factor: effective_factor(system, dt, p)?,
            system: Cow::Borrowed(system),
            dt,
            p,
            u: vec![0.0; n],
            v: vec![0.0; n],
            a: vec![0.0; n],
            f_prev: vec![0.0; n],
            columns,
            mterm: vec![0.0; n],
            kterm: vec![0.0; n],
            rhs: vec![0.0; n],
        })
    }

    /// As [`Newmark::from_state`], owning its system.
    pub fn owning(
        system: LinearSystem,
        dt: f64,
        p: NewmarkParams,
        u0: Vec<f64>,
        v0: Vec<f64>,
        f0: &[f64],
    ) -> Result<Newmark<'static>, NotPositiveDefinite> {
        Newmark::on(Cow::Owned(system), dt, p, u0, v0, f0)
    }

    fn on(
        system: Cow<'a, LinearSystem>,
        dt: f64,
        p: NewmarkParams,
        u0: Vec<f64>,
        v0: Vec<f64>,
        f0: &[f64],
    ) -> Result<Newmark<'a>, NotPositiveDefinite> {
        let pat = &system.pattern;
        let n = pat.dim();
        let (ca, cb) = (system.damping.mass_per_s, system.damping.stiffness_s);
        let factor = effective_factor(&system, dt, p)?;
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
            f_prev: f0.to_vec(),
            columns: 1,
            mterm: vec![0.0; n],
            kterm: vec![0.0; n],
            rhs: vec![0.0; n],
        })
    }

    /// Advances one step to the load `f` at the end of the step (for several load cases, theirs
    /// column by column).
    pub fn step(&mut self, f: &[f64]) {
        let (b, g, dt) = (self.p.beta, self.p.gamma, self.dt);
        let (am, af) = (self.p.alpha_m, self.p.alpha_f);
        let (ca, cb) = (
            self.system.damping.mass_per_s,
            self.system.damping.stiffness_s,
        );
        let n = self.u.len();
        // rhs = f_{n+1−α_f} + M m + K k with C = ca M + cb K and, from the Newmark updates,
        //   m = (1−α_m)(u/(βΔt²) + v/(βΔt) + (1/(2β) − 1) a) − α_m a + ca c,
        //   c = (1−α_f)(γ u/(βΔt) + (γ/β − 1) v + Δt(γ/(2β) − 1) a) − α_f v,
        //   k = cb c − α_f u.
        let (m0, m1, m2) = (
            (1.0 - am) / (b * dt * dt),
            (1.0 - am) / (b * dt),
            (1.0 - am) * (0.5 / b - 1.0) - am,
        );
        let (c0, c1, c2) = (
            (1.0 - af) * g / (b * dt),
            (1.0 - af) * (g / b - 1.0) - af,
            (1.0 - af) * dt * (0.5 * g / b - 1.0),
        );
        for i in 0..n {
            let (u, v, a) = (self.u[i], self.v[i], self.a[i]);
            let c = c0 * u + c1 * v + c2 * a;
            self.mterm[i] = m0 * u + m1 * v + m2 * a + ca * c;
            self.kterm[i] = cb * c - af * u;
        }
        for ((r, f1), f0) in self.rhs.iter_mut().zip(f).zip(&self.f_prev) {
            *r = (1.0 - af) * f1 + af * f0;
        }
        self.f_prev.copy_from_slice(f);
        let pat = &self.system.pattern;
        let dim = pat.dim();
        debug_assert_eq!(self.rhs.len(), dim * self.columns);
        pat.mul_columns_add(&self.system.mass, &self.mterm, &mut self.rhs, self.columns);
        if cb != 0.0 || af != 0.0 {
            pat.mul_columns_add(
                &self.system.stiffness,
                &self.kterm,
                &mut self.rhs,
                self.columns,
            );
        }
        if self.columns == 1 {
            self.factor.solve_in_place(&mut self.rhs);
        } else {
            self.factor
                .solve_columns_in_place(&mut self.rhs, self.columns);
        }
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

    /// The largest error against the exact response of a damped SDOF under a step load over
    /// 0 < t ≤ 2 s, at step `dt`.
    fn sdof_step_error(p: NewmarkParams, dt: f64) -> f64 {
        let (m, k) = (1.0, (2.0 * std::f64::consts::PI * 2.0).powi(2));
        let c = 2.0 * 0.02 * (k * m).sqrt();
        let sys = sdof(m, c, k);
        let mut s = Newmark::new(&sys, dt, p, &[1.0]).unwrap();
        let steps = (2.0 / dt).round() as usize;
        let mut worst = 0.0f64;
        for n in 1..=steps {
            s.step(&[1.0]);
            worst = worst.max((s.u[0] - sdof_step(m, c, k, 1.0, n as f64 * dt)).abs());
        }
        worst * k
    }

    #[test]
    fn both_schemes_converge_at_second_order() {
        // A 2 Hz oscillator, ζ = 2 %, under a step load: the error against the exact response
        // falls by 4 when the step is halved (order 2), from 20 to 160 steps per period.
        for (name, p) in [
            ("average acceleration", NewmarkParams::AVERAGE_ACCELERATION),
            ("generalized-α 0.8", NewmarkParams::generalized_alpha(0.8)),
            ("generalized-α 0.5", NewmarkParams::generalized_alpha(0.5)),
        ] {
            let errors: Vec<f64> = [0.025, 0.0125, 0.00625, 0.003125]
                .iter()
                .map(|&dt| sdof_step_error(p, dt))
                .collect();
            for w in errors.windows(2) {
                let order = (w[0] / w[1]).log2();
                println!(
                    "{name}: error {:.3e} -> {:.3e}: order {order:.3}",
                    w[0], w[1]
                );
                assert!((1.85..2.15).contains(&order), "{name}: order {order}");
            }
        }
    }

    /// The spectral radius of one step's amplification matrix for a free undamped SDOF at
    /// ωΔt = `w_dt`: the matrix from one step of each unit state (u, Δt v, Δt² a), its radius
    /// as ‖A^65536‖^(1/65536) (by repeated squaring; a Jordan block's polynomial factor adds < 0.05 %).
    fn spectral_radius(p: NewmarkParams, w_dt: f64) -> f64 {
        let sys = sdof(1.0, 0.0, 1.0);
        let dt = w_dt;
        let mut a = nalgebra::Matrix3::<f64>::zeros();
        for j in 0..3 {
            let mut s = Newmark::from_state(&sys, dt, p, vec![0.0], vec![0.0], &[0.0]).unwrap();
            let x = [
                (j == 0) as u8 as f64,
                (j == 1) as u8 as f64 / dt,
                (j == 2) as u8 as f64 / (dt * dt),
            ];
            (s.u[0], s.v[0], s.a[0]) = (x[0], x[1], x[2]);
            s.step(&[0.0]);
            a[(0, j)] = s.u[0];
            a[(1, j)] = s.v[0] * dt;
            a[(2, j)] = s.a[0] * dt * dt;
        }
        let mut log_scale = 0.0;
        for _ in 0..16 {
            a = a * a;
            let norm = a.norm();
            log_scale = 2.0 * log_scale + norm.ln();
            a /= norm;
        }
        (log_scale / 65536.0).exp()
    }

    #[test]
    fn generalized_alpha_damps_unresolved_modes_by_its_spectral_radius() {
        // ωΔt = 10⁴: average acceleration keeps the amplitude (ρ = 1); generalized-α shrinks an
        // unresolved mode by ρ∞ per step (Chung & Hulbert 1993, their Fig. 1).
        for rho_inf in [1.0, 0.8, 0.6, 0.3] {
            let p = NewmarkParams::generalized_alpha(rho_inf);
            let rho = spectral_radius(p, 1e4);
            println!("ρ∞ = {rho_inf}: ρ(ωΔt = 1e4) = {rho:.4}");
            assert!((rho - rho_inf).abs() < 0.005, "ρ∞ {rho_inf}: {rho}");
        }
        assert!((spectral_radius(NewmarkParams::AVERAGE_ACCELERATION, 1e4) - 1.0).abs() < 0.005);
    }

    #[test]
    fn generalized_alpha_barely_damps_resolved_modes() {
        // 40 steps per period, ρ∞ = 0.8: the amplitude after 10 undamped periods stays within
        // 1 % (Chung & Hulbert: the algorithmic damping ratio grows as (ωΔt)³ at low ωΔt).
        let sys = sdof(1.0, 0.0, 1.0);
        let dt = 2.0 * std::f64::consts::PI / 40.0;
        let p = NewmarkParams::generalized_alpha(0.8);
        let mut s = Newmark::from_state(&sys, dt, p, vec![1.0], vec![0.0], &[0.0]).unwrap();
        let mut last_peak = 0.0f64;
        for n in 0..400 {
            s.step(&[0.0]);
            if n >= 360 {
                last_peak = last_peak.max(s.u[0].abs());
            }
        }
        assert!(last_peak > 0.99 && last_peak <= 1.0 + 1e-12, "{last_peak}");
    }
}
