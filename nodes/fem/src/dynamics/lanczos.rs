//! The lowest natural modes K φ = ω² M φ by shift-invert Lanczos (Ericsson & Ruhe 1980): the
//! Lanczos process on the operator (K − σM)⁻¹ M in the M inner product, with full
//! reorthogonalization, so that the largest Ritz values θ = 1/(ω² − σ) — the modes nearest the
//! shift — converge first. K − σM is factored once (sparse Cholesky; σ < ω₁² keeps it positive
//! definite).

use nalgebra::{DMatrix, SymmetricEigen};

use super::LinearSystem;
use crate::sparse::{Cholesky, NotPositiveDefinite};

/// Natural modes, lowest first.
#[derive(Debug, Clone, PartialEq)]
pub struct Modes {
    /// Angular frequencies, rad/s.
    pub omega_rad_s: Vec<f64>,
    /// Mode shapes on the free degrees of freedom, M-normalised (φᵀ M φ = 1).
    pub shapes: Vec<Vec<f64>>,
    /// Lanczos steps taken.
    pub steps: usize,
}

impl Modes {
    /// ψ = H Φ: each output's value in each mode (`[output][mode]`).
    pub fn at_outputs(&self, outputs: &super::OutputMap) -> Vec<Vec<f64>> {
        let mut psi = vec![vec![0.0; self.shapes.len()]; outputs.len()];
        let mut y = vec![0.0; outputs.len()];
        for (j, phi) in self.shapes.iter().enumerate() {
            outputs.apply(phi, &mut y);
            for (row, v) in psi.iter_mut().zip(&y) {
                row[j] = *v;
            }
        }
        psi
    }

    /// Γ = Φᵀ b: a load vector's participation in each mode.
    pub fn participation(&self, nodal: &super::SparseVector) -> Vec<f64> {
        self.shapes
            .iter()
            .map(|phi| nodal.iter().map(|&(i, v)| v * phi[i]).sum())
            .collect()
    }
}

/// The modes could not be found.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ModesError {
    /// K − σM is not positive definite (the structure is not held, or σ is above ω₁²).
    #[error(
        "K − σM is not positive definite at equation {}: the structure is not held, or the shift is above the first eigenvalue",
        .0.row
    )]
    NotPositiveDefinite(NotPositiveDefinite),
    /// More modes asked for than degrees of freedom.
    #[error("{asked} modes asked for, but the structure has {dofs} free degrees of freedom")]
    TooMany {
        /// Modes asked for.
        asked: usize,
        /// Degrees of freedom.
        dofs: usize,
    },
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// The `count` lowest modes, each converged to a relative eigenvalue residual `tolerance`
/// (e.g. 1e-10), with shift `shift` (rad²/s²; 0 for a held structure).
pub fn lowest_modes(
    system: &LinearSystem,
    count: usize,
    shift: f64,
    tolerance: f64,
) -> Result<Modes, ModesError> {
    let pat = &system.pattern;
    let n = pat.dim();
    if count > n || count == 0 {
        return Err(ModesError::TooMany {
            asked: count,
            dofs: n,
        });
    }
    let shifted: Vec<f64> = system
        .stiffness
        .iter()
        .zip(&system.mass)
        .map(|(k, m)| k - shift * m)
        .collect();
    let mut factor = Cholesky::new(pat, &shifted).map_err(ModesError::NotPositiveDefinite)?;
    // Deterministic start vector with every component present.
    let mut q: Vec<f64> = (0..n)
        .map(|i| 1.0 + 0.5 * ((i as f64 * 0.618_033_988_749_895).fract() - 0.5))
        .collect();
    let mut mq = vec![0.0; n];
    pat.mul_vec(&system.mass, &q, &mut mq);
    let norm = dot(&q, &mq).sqrt();
    q.iter_mut().for_each(|v| *v /= norm);
    mq.iter_mut().for_each(|v| *v /= norm);
    let mut basis: Vec<Vec<f64>> = Vec::new();
    let mut m_basis: Vec<Vec<f64>> = Vec::new();
    let (mut alpha, mut beta) = (Vec::<f64>::new(), Vec::<f64>::new());
    let mut w = vec![0.0; n];
    let mut mw = vec![0.0; n];
    let max_steps = n;
    loop {
        basis.push(q.clone());
        m_basis.push(mq.clone());
        let j = basis.len() - 1;
        // w = (K − σM)⁻¹ M q_j.
        w.copy_from_slice(&mq);
        factor.solve_in_place(&mut w);
        let a = dot(&w, &m_basis[j]);
        alpha.push(a);
        // Full reorthogonalization, twice (Kahan: twice is enough).
        for _ in 0..2 {
            for (qi, mqi) in basis.iter().zip(&m_basis) {
                let c = dot(&w, mqi);
                w.iter_mut().zip(qi).for_each(|(x, y)| *x -= c * y);
            }
        }
        pat.mul_vec(&system.mass, &w, &mut mw);
        let b = dot(&w, &mw).max(0.0).sqrt();
        let steps = basis.len();
        let check =
            steps >= count && (steps - count).is_multiple_of(5) || steps == max_steps || b == 0.0;
        if check {
            let t = DMatrix::from_fn(steps, steps, |r, c| {
                if r == c {
                    alpha[r]
                } else if r == c + 1 {
                    beta[c]
                } else if c == r + 1 {
                    beta[r]
                } else {
                    0.0
                }
            });
            let eig = SymmetricEigen::new(t);
            let mut order: Vec<usize> = (0..steps).collect();
            order.sort_by(|&x, &y| eig.eigenvalues[y].total_cmp(&eig.eigenvalues[x]));
            let wanted = &order[..count.min(steps)];
            let converged = wanted.iter().all(|&i| {
                let theta = eig.eigenvalues[i];
                let residual = (b * eig.eigenvectors[(steps - 1, i)]).abs();
                theta > 0.0 && residual <= tolerance * theta
            });
            if (converged && wanted.len() == count) || steps == max_steps || b == 0.0 {
                let mut omega = Vec::with_capacity(count);
                let mut shapes = Vec::with_capacity(count);
                for &i in wanted {
                    let theta = eig.eigenvalues[i];
                    omega.push((shift + 1.0 / theta).max(0.0).sqrt());
                    let mut phi = vec![0.0; n];
                    for (k, qk) in basis.iter().enumerate() {
                        let s = eig.eigenvectors[(k, i)];
                        phi.iter_mut().zip(qk).for_each(|(p, v)| *p += s * v);
                    }
                    pat.mul_vec(&system.mass, &phi, &mut mw);
                    let norm = dot(&phi, &mw).sqrt();
                    phi.iter_mut().for_each(|p| *p /= norm);
                    shapes.push(phi);
                }
                return Ok(Modes {
                    omega_rad_s: omega,
                    shapes,
                    steps,
                });
            }
        }
        beta.push(b);
        q.iter_mut().zip(&w).for_each(|(x, y)| *x = y / b);
        mq.iter_mut().zip(&mw).for_each(|(x, y)| *x = y / b);
    }
}
