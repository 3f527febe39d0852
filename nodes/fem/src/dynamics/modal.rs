//! Modal superposition with static correction, and quasi-static influence coefficients.

use super::lanczos::Modes;
use super::{LinearSystem, LoadBasis, LoadHistory, OutputMap};
use crate::sparse::{Cholesky, NotPositiveDefinite};

/// Static influence coefficients G = H K⁻¹ B (outputs × loads): one solve per load component.
pub fn static_influence(
    system: &LinearSystem,
    loads: &LoadBasis,
    outputs: &OutputMap,
) -> Result<Vec<Vec<f64>>, NotPositiveDefinite> {
    let n = system.pattern.dim();
    let mut factor = Cholesky::new(&system.pattern, &system.stiffness)?;
    let mut g = vec![vec![0.0; loads.len()]; outputs.len()];
    let mut x = vec![0.0; n];
    let mut y = vec![0.0; outputs.len()];
    for (j, col) in loads.columns.iter().enumerate() {
        x.fill(0.0);
        for &(i, v) in col {
            x[i] += v;
        }
        factor.solve_in_place(&mut x);
        outputs.apply(&x, &mut y);
        for (k, &yk) in y.iter().enumerate() {
            g[k][j] = yk;
        }
    }
    Ok(g)
}

/// The quasi-static response y = G F at every sample of the history.
#[derive(Debug, Clone)]
pub struct QuasiStatic {
    /// G = H K⁻¹ B.
    pub influence: Vec<Vec<f64>>,
}

impl QuasiStatic {
    /// Precomputes the influence coefficients.
    pub fn new(
        system: &LinearSystem,
        loads: &LoadBasis,
        outputs: &OutputMap,
    ) -> Result<Self, NotPositiveDefinite> {
        Ok(QuasiStatic {
            influence: static_influence(system, loads, outputs)?,
        })
    }

    /// Outputs at every sample.
    pub fn respond(&self, history: &LoadHistory) -> Vec<Vec<f64>> {
        history
            .values
            .iter()
            .map(|f| self.influence.iter().map(|row| dot(row, f)).collect())
            .collect()
    }
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// Modal superposition on a set of modes, each modal equation q̈ + 2ζω q̇ + ω² q = Γ F by the
/// average-acceleration Newmark rule (the same as the direct integration, so the two differ only
/// by the modes left out), plus optionally the static correction of those modes.
///
/// The correction keeps the stiffness-proportional damping of the modes left out: far above
/// the load's frequencies their inertia is negligible and K(u + b u̇) = f, so their share of each
/// output follows r + b ṙ = R F(t) (a first-order lag of time constant b, by the trapezoidal
/// rule like the rest), not R F(t) itself. Measured on the ship model (tests/ship.rs), the
/// plain correction stalls at about 1 % at a locally loaded hot spot with b = 0.5 ms.
#[derive(Debug, Clone)]
pub struct ModalResponse {
    omega: Vec<f64>,
    zeta: Vec<f64>,
    /// Γ = Φᵀ B (modes × loads).
    participation: Vec<Vec<f64>>,
    /// ψ = H Φ (outputs × modes).
    output_shapes: Vec<Vec<f64>>,
    /// H K⁻¹ B − Σ ψᵢ Γᵢ / ωᵢ² (outputs × loads), when corrected.
    residual: Option<Vec<Vec<f64>>>,
    /// The stiffness-proportional damping coefficient b, s.
    lag_s: f64,
}

impl ModalResponse {
    /// Precomputes the reduced quantities from the modes (Rayleigh damping gives each mode
    /// ζᵢ = a/(2ωᵢ) + b ωᵢ/2).
    pub fn new(
        system: &LinearSystem,
        modes: &Modes,
        loads: &LoadBasis,
        outputs: &OutputMap,
        static_correction: bool,
    ) -> Result<Self, NotPositiveDefinite> {
        let omega = modes.omega_rad_s.clone();
        let zeta = omega.iter().map(|&w| system.damping.ratio_at(w)).collect();
        let participation: Vec<Vec<f64>> = modes
            .shapes
            .iter()
            .map(|phi| {
                loads
                    .columns
                    .iter()
                    .map(|col| col.iter().map(|&(i, v)| v * phi[i]).sum())
                    .collect()
            })
            .collect();
        let mut y = vec![0.0; outputs.len()];
        let mut output_shapes = vec![vec![0.0; modes.shapes.len()]; outputs.len()];
        for (i, phi) in modes.shapes.iter().enumerate() {
            outputs.apply(phi, &mut y);
            for (k, &v) in y.iter().enumerate() {
                output_shapes[k][i] = v;
            }
        }
        let residual = if static_correction {
            let mut g = static_influence(system, loads, outputs)?;
            for (k, row) in g.iter_mut().enumerate() {
                for (j, gkj) in row.iter_mut().enumerate() {
                    for (i, w) in omega.iter().enumerate() {
                        *gkj -= output_shapes[k][i] * participation[i][j] / (w * w);
                    }
                }
            }
            Some(g)
        } else {
            None
        };
        Ok(ModalResponse {
            omega,
            zeta,
            participation,
            output_shapes,
            residual,
            lag_s: system.damping.stiffness_s,
        })
    }

    /// Outputs at every sample of the history, from rest.
    pub fn respond(&self, history: &LoadHistory) -> Vec<Vec<f64>> {
        let dt = history.dt_s;
        let (b, g) = (0.25, 0.5);
        let modes = self.omega.len();
        let (mut q, mut v, mut a) = (vec![0.0; modes], vec![0.0; modes], vec![0.0; modes]);
        let force = |f: &[f64], i: usize| dot(&self.participation[i], f);
        // Effective stiffness of each mode.
        let eff: Vec<f64> = (0..modes)
            .map(|i| {
                let (w, z) = (self.omega[i], self.zeta[i]);
                w * w + 2.0 * z * w * g / (b * dt) + 1.0 / (b * dt * dt)
            })
            .collect();
        let outputs = self.output_shapes.len();
        // The residual share r of each output: r + b ṙ = R F.
        let static_residual = |f: &[f64]| -> Vec<f64> {
            match &self.residual {
                Some(r) => r.iter().map(|row| dot(row, f)).collect(),
                None => vec![0.0; outputs],
            }
        };
        let output = |q: &[f64], r: &[f64]| -> Vec<f64> {
            (0..outputs)
                .map(|k| dot(&self.output_shapes[k], q) + r[k])
                .collect()
        };
        let mut out = Vec::with_capacity(history.values.len());
        let Some(first) = history.values.first() else {
            return out;
        };
        for (i, ai) in a.iter_mut().enumerate() {
            *ai = force(first, i);
        }
        let mut g_old = static_residual(first);
        let mut r = g_old.clone();
        out.push(output(&q, &r));
        let lag = self.lag_s / dt;
        for f in history.values.iter().skip(1) {
            let g_new = static_residual(f);
            for k in 0..outputs {
                r[k] = (0.5 * (g_new[k] + g_old[k]) + (lag - 0.5) * r[k]) / (lag + 0.5);
            }
            g_old = g_new;
            for i in 0..modes {
                let (w, z) = (self.omega[i], self.zeta[i]);
                let c = 2.0 * z * w;
                let rhs = force(f, i)
                    + (q[i] / (b * dt * dt) + v[i] / (b * dt) + (0.5 / b - 1.0) * a[i])
                    + c * (g / (b * dt) * q[i]
                        + (g / b - 1.0) * v[i]
                        + dt * (0.5 * g / b - 1.0) * a[i]);
                let q_new = rhs / eff[i];
                let a_new =
                    (q_new - q[i]) / (b * dt * dt) - v[i] / (b * dt) - (0.5 / b - 1.0) * a[i];
                v[i] += dt * ((1.0 - g) * a[i] + g * a_new);
                q[i] = q_new;
                a[i] = a_new;
            }
            out.push(output(&q, &r));
        }
        out
    }
}
