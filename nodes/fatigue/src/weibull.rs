//! Closed-form damage for Weibull-distributed stress ranges, and fitting of Weibull and
//! log-normal distributions to load or stress amplitudes.
//!
//! With ranges S ~ Weibull(shape h, scale q), F(S) = 1 − exp(−(S/q)^h), and a curve of segments
//! N = a_i S^(−m_i) on [S_i, S_(i−1)) (S_0 = ∞, S_last = 0), the expected damage of n₀ cycles is
//!
//! D = n₀ Σ_i q^(m_i)/a_i · [γ(1 + m_i/h, (S_(i−1)/q)^h) − γ(1 + m_i/h, (S_i/q)^h)]
//!
//! with γ the lower incomplete gamma function: for two slopes, the familiar
//! n₀ [q^m₁/a₁ Γ(1 + m₁/h, (S₁/q)^h) + q^m₂/a₂ γ(1 + m₂/h, (S₁/q)^h)] (DNV-RP-C203 §5).

use serde::{Deserialize, Serialize};
use statrs::function::gamma::{gamma, gamma_lr, ln_gamma};

use crate::FatigueError;
use crate::error::FitError;
use crate::sn_curve::SnCurve;

/// A two-parameter Weibull distribution.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Weibull {
    /// Shape k (h).
    pub shape: f64,
    /// Scale λ (q), in the unit of the data.
    pub scale: f64,
}

/// A log-normal distribution: ln x ~ Normal(mu, sigma).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct LogNormal {
    /// Mean of ln x (the paper's λ_m).
    pub mu: f64,
    /// Standard deviation of ln x (the paper's σ_m).
    pub sigma: f64,
}

impl Weibull {
    /// Cumulative distribution function.
    pub fn cdf(&self, x: f64) -> f64 {
        if x <= 0.0 {
            0.0
        } else {
            1.0 - (-(x / self.scale).powf(self.shape)).exp()
        }
    }

    /// The value with exceedance probability `1 − u` (inverse CDF), for sampling.
    pub fn quantile(&self, u: f64) -> f64 {
        self.scale * (-(1.0 - u).ln()).powf(1.0 / self.shape)
    }

    /// Log-likelihood of `data`.
    pub fn log_likelihood(&self, data: &[f64]) -> f64 {
        let (k, l) = (self.shape, self.scale);
        data.iter()
            .map(|&x| (k / l).ln() + (k - 1.0) * (x / l).ln() - (x / l).powf(k))
            .sum()
    }
}

impl LogNormal {
    /// Cumulative distribution function.
    pub fn cdf(&self, x: f64) -> f64 {
        if x <= 0.0 {
            0.0
        } else {
            0.5 * statrs::function::erf::erfc(
                -(x.ln() - self.mu) / (self.sigma * std::f64::consts::SQRT_2),
            )
        }
    }

    /// Log-likelihood of `data`.
    pub fn log_likelihood(&self, data: &[f64]) -> f64 {
        let s = self.sigma;
        data.iter()
            .map(|&x| {
                let z = (x.ln() - self.mu) / s;
                -x.ln() - s.ln() - 0.5 * (2.0 * std::f64::consts::PI).ln() - 0.5 * z * z
            })
            .sum()
    }
}

/// Expected Miner damage of `cycles` stress ranges drawn from `ranges` (scale in MPa) on `curve`.
pub fn weibull_damage(ranges: Weibull, cycles: f64, curve: &SnCurve) -> f64 {
    let (h, q) = (ranges.shape, ranges.scale);
    let n = curve.segments.len();
    let mut d = 0.0;
    for (i, seg) in curve.segments.iter().enumerate() {
        let upper = if i == 0 {
            f64::INFINITY
        } else {
            curve.knee_stress_mpa(i - 1)
        };
        let lower = if i + 1 == n {
            0.0
        } else {
            curve.knee_stress_mpa(i)
        };
        let a = 1.0 + seg.m / h;
        let p = |s: f64| match s {
            s if s.is_infinite() => 1.0,
            s if s <= 0.0 => 0.0,
            s => gamma_lr(a, (s / q).powf(h)),
        };
        let incomplete = gamma(a) * (p(upper) - p(lower));
        d += q.powf(seg.m) / 10f64.powf(seg.log_a) * incomplete;
    }
    cycles * d
}

/// A fit with its goodness of fit.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Fit<D> {
    /// The fitted distribution.
    pub distribution: D,
    /// Log-likelihood at the fit.
    pub log_likelihood: f64,
    /// Kolmogorov–Smirnov statistic sup |F_n − F|.
    pub ks_statistic: f64,
    /// Asymptotic KS p-value (parameters estimated from the same data, so optimistic).
    pub ks_p_value: f64,
}

fn check_sample(data: &[f64]) -> Result<(), FatigueError> {
    if data.len() < 3 {
        return Err(FitError::TooFew { got: data.len() }.into());
    }
    if let Some((i, x)) = data
        .iter()
        .enumerate()
        .find(|(_, x)| !(x.is_finite() && **x > 0.0))
    {
        return Err(FitError::NotPositive {
            index: i,
            value: *x,
        }
        .into());
    }
    Ok(())
}

fn ks(data: &[f64], cdf: impl Fn(f64) -> f64) -> (f64, f64) {
    let mut v = data.to_vec();
    v.sort_by(f64::total_cmp);
    let n = v.len() as f64;
    let d = v
        .iter()
        .enumerate()
        .map(|(i, &x)| {
            let f = cdf(x);
            (f - i as f64 / n).abs().max(((i + 1) as f64 / n - f).abs())
        })
        .fold(0.0, f64::max);
    // Kolmogorov distribution: P(K > t) = 2 Σ (−1)^(j−1) exp(−2 j² t²).
    let t = (n.sqrt() + 0.12 + 0.11 / n.sqrt()) * d;
    let p = (1..=100)
        .map(|j| 2.0 * (-1f64).powi(j - 1) * (-2.0 * (j * j) as f64 * t * t).exp())
        .sum::<f64>();
    (d, p.clamp(0.0, 1.0))
}

/// Maximum-likelihood Weibull fit.
pub fn fit_weibull(data: &[f64]) -> Result<Fit<Weibull>, FatigueError> {
    check_sample(data)?;
    let n = data.len() as f64;
    let mean_ln = data.iter().map(|x| x.ln()).sum::<f64>() / n;
    // Profile equation in k: 1/k + mean(ln x) − Σ x^k ln x / Σ x^k = 0, decreasing in k.
    let g = |k: f64| {
        let (mut s, mut sl) = (0.0, 0.0);
        for &x in data {
            let xk = x.powf(k);
            s += xk;
            sl += xk * x.ln();
        }
        1.0 / k + mean_ln - sl / s
    };
    let (mut lo, mut hi) = (1e-3, 1.0);
    while g(hi) > 0.0 {
        hi *= 2.0;
        if hi > 1e4 {
            return Err(FitError::NoFiniteShape.into());
        }
    }
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if g(mid) > 0.0 { lo = mid } else { hi = mid }
    }
    let k = 0.5 * (lo + hi);
    let scale = (data.iter().map(|x| x.powf(k)).sum::<f64>() / n).powf(1.0 / k);
    let w = Weibull { shape: k, scale };
    let (ks_statistic, ks_p_value) = ks(data, |x| w.cdf(x));
    Ok(Fit {
        distribution: w,
        log_likelihood: w.log_likelihood(data),
        ks_statistic,
        ks_p_value,
    })
}

/// Maximum-likelihood log-normal fit.
pub fn fit_lognormal(data: &[f64]) -> Result<Fit<LogNormal>, FatigueError> {
    check_sample(data)?;
    let n = data.len() as f64;
    let mu = data.iter().map(|x| x.ln()).sum::<f64>() / n;
    let sigma = (data.iter().map(|x| (x.ln() - mu).powi(2)).sum::<f64>() / n).sqrt();
    let l = LogNormal { mu, sigma };
    let (ks_statistic, ks_p_value) = ks(data, |x| l.cdf(x));
    Ok(Fit {
        distribution: l,
        log_likelihood: l.log_likelihood(data),
        ks_statistic,
        ks_p_value,
    })
}

/// Mean of a Weibull distribution (for reports): λ Γ(1 + 1/k).
pub fn weibull_mean(w: Weibull) -> f64 {
    w.scale * ln_gamma(1.0 + 1.0 / w.shape).exp()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::damage::{DamageModel, MinerSum};
    use crate::rainflow::Cycle;
    use crate::sn_curve::KneeConvention;

    /// xorshift64*: a fixed generator, so these checks are the same on every run.
    struct Rng(u64);
    impl Rng {
        fn uniform(&mut self) -> f64 {
            self.0 ^= self.0 >> 12;
            self.0 ^= self.0 << 25;
            self.0 ^= self.0 >> 27;
            ((self.0.wrapping_mul(0x2545_f491_4f6c_dd1d) >> 11) as f64 + 0.5) / (1u64 << 53) as f64
        }
    }

    #[test]
    fn closed_form_agrees_with_monte_carlo_within_half_a_percent() {
        // Two-slope D curve, ranges straddling the knee (52.6 MPa).
        let curve = SnCurve::by_name("D-air", KneeConvention::Tabulated).unwrap();
        let model = DamageModel::uncorrected(curve.clone());
        for (shape, scale) in [(3.636, 40.0), (2.0, 30.0), (1.5, 60.0)] {
            let w = Weibull { shape, scale };
            let n = 2_000_000;
            let mut rng = Rng(0x5eed ^ (shape * 1000.0) as u64);
            let mut sum = MinerSum::default();
            for _ in 0..n {
                let s = w.quantile(rng.uniform()) * 1e6;
                model
                    .add(
                        &mut sum,
                        &Cycle {
                            range: s,
                            mean: 0.0,
                            count: 1.0,
                            start: 0,
                            end: 0,
                            from: 0.0,
                            to: s,
                        },
                    )
                    .unwrap();
            }
            let exact = weibull_damage(w, n as f64, &curve);
            let rel = sum.damage / exact - 1.0;
            assert!(
                rel.abs() < 0.005,
                "shape {shape}, scale {scale}: Monte Carlo {} vs closed form {exact} ({:.3} %)",
                sum.damage,
                rel * 100.0
            );
        }
    }

    #[test]
    fn one_slope_closed_form_is_the_gamma_moment() {
        // N = a S^-m on one slope: D = n q^m Γ(1 + m/h) / a.
        let curve = SnCurve::user("one", &[3.0], &[12.0], &[]).unwrap();
        let w = Weibull {
            shape: 1.2,
            scale: 20.0,
        };
        let expected = 1e6 * 20f64.powi(3) * gamma(1.0 + 3.0 / 1.2) / 1e12;
        assert!((weibull_damage(w, 1e6, &curve) / expected - 1.0).abs() < 1e-12);
    }

    #[test]
    fn fits_recover_the_papers_distributions() {
        // The paper's fits of ice-load amplitudes: Weibull k = 3.636, scale 98.296; log-normal
        // λ = 1.954, σ = 0.3. Sample each and fit it back.
        let w = Weibull {
            shape: 3.636,
            scale: 98.296,
        };
        let mut rng = Rng(42);
        let data: Vec<f64> = (0..20_000).map(|_| w.quantile(rng.uniform())).collect();
        let f = fit_weibull(&data).unwrap();
        assert!((f.distribution.shape / 3.636 - 1.0).abs() < 0.02, "{f:?}");
        assert!((f.distribution.scale / 98.296 - 1.0).abs() < 0.01, "{f:?}");
        assert!(f.ks_p_value > 0.01, "{f:?}");
        // The Weibull sample is fitted better by the Weibull than by the log-normal.
        assert!(f.log_likelihood > fit_lognormal(&data).unwrap().log_likelihood);

        let data: Vec<f64> = (0..20_000)
            .map(|_| {
                // Box–Muller.
                let (u, v) = (rng.uniform(), rng.uniform());
                (1.954 + 0.3 * (-2.0 * u.ln()).sqrt() * (2.0 * std::f64::consts::PI * v).cos())
                    .exp()
            })
            .collect();
        let l = fit_lognormal(&data).unwrap();
        assert!(
            (l.distribution.mu - 1.954).abs() < 0.01 && (l.distribution.sigma - 0.3).abs() < 0.01,
            "{l:?}"
        );
    }

    #[test]
    fn bad_samples_are_refused() {
        assert!(fit_weibull(&[1.0, 2.0]).is_err());
        assert!(
            fit_weibull(&[1.0, -2.0, 3.0])
                .unwrap_err()
                .to_string()
                .contains("value 1 = -2")
        );
    }
}
