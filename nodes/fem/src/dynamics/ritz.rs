//! Load-dependent Ritz vectors (Wilson, Yuan & Dickens 1982): a basis that holds each load
//! pattern's static response exactly, K⁻¹ b, and the first Krylov blocks of the dynamic
//! operator on it, (K⁻¹ M)ᵏ K⁻¹ b, M-orthonormal. The structure projected onto it (Galerkin:
//! K_r = Xᵀ K X, M_r = Xᵀ M X = I, the same Rayleigh damping) is a small dense system that the
//! direct method's own Newmark / generalized-α scheme integrates: in the limit of a full basis it
//! is the direct method, and the only error is what the subspace leaves out — measured against
//! direct Newmark over the validation window like any reduced method.
//!
//! Where eigenmodes describe the structure whatever loads it, these vectors describe what *these*
//! loads do: a bow panel's local plate bending, which needs hundreds of eigenmodes of the whole
//! ship, is the first vector of that panel's block.
//!
//! The basis grows as load patterns appear (a bow panel's six traction patterns the first time
//! it carries load): the old vectors stay, so the reduced state carries over unchanged.

use rayon::prelude::*;

use super::{LinearSystem, SparseVector};
use crate::sparse::{Cholesky, Pattern};

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// A vector whose M-norm after orthogonalization is below this fraction of its norm before
/// adds nothing the basis does not hold: it is dropped.
const DEPENDENT: f64 = 1e-8;

/// The growing basis and the reduced matrices on it.
#[derive(Debug, Clone, Default)]
pub struct RitzBasis {
    /// The vectors x_i (free degrees of freedom), M-orthonormal.
    vectors: Vec<Vec<f64>>,
    /// M x_i, for the orthogonalization.
    mass_vectors: Vec<Vec<f64>>,
    /// K_r = Xᵀ K X, row by row (symmetric; row i has i + 1 entries: j ≤ i).
    stiffness_rows: Vec<Vec<f64>>,
    /// M_r = Xᵀ M X (the identity up to rounding), as `stiffness_rows`.
    mass_rows: Vec<Vec<f64>>,
    /// Vectors dropped as dependent on the rest.
    pub dropped: usize,
}

impl RitzBasis {
    /// Vectors in the basis.
    pub fn len(&self) -> usize {
        self.vectors.len()
    }

    /// Whether the basis is empty.
    pub fn is_empty(&self) -> bool {
        self.vectors.is_empty()
    }

    /// The vectors.
    pub fn vectors(&self) -> &[Vec<f64>] {
        &self.vectors
    }

    /// Adds the block of load pattern `load`: its static response K⁻¹ b and `blocks − 1` more
    /// Krylov vectors (K⁻¹ M)ᵏ K⁻¹ b, each M-orthogonalized against the basis (twice, classical
    /// Gram–Schmidt) and normalised; `factor` is K's. Returns how many vectors were added.
    pub fn add_load(
        &mut self,
        system: &LinearSystem,
        factor: &mut Cholesky,
        load: &SparseVector,
        blocks: usize,
    ) -> usize {
        let pat = &system.pattern;
        let n = pat.dim();
        let mut x = vec![0.0; n];
        for &(i, v) in load {
            x[i] += v;
        }
        factor.solve_in_place(&mut x);
        let mut added = 0;
        let mut mx = vec![0.0; n];
        for block in 0..blocks.max(1) {
            if block > 0 {
                // The next Krylov vector from the last one added: K⁻¹ M x.
                let last = self.vectors.last().expect("a vector was added");
                pat.mul_vec(&system.mass, last, &mut x);
                factor.solve_in_place(&mut x);
            }
            pat.mul_vec(&system.mass, &x, &mut mx);
            let before = dot(&x, &mx).sqrt();
            if !(before.is_finite() && before > 0.0) {
                self.dropped += 1;
                break;
            }
            for _pass in 0..2 {
                let coefficients: Vec<f64> =
                    self.mass_vectors.par_iter().map(|m| dot(m, &x)).collect();
                for (c, v) in coefficients.iter().zip(&self.vectors) {
                    x.iter_mut().zip(v).for_each(|(xi, vi)| *xi -= c * vi);
                }
            }
            pat.mul_vec(&system.mass, &x, &mut mx);
            let after = dot(&x, &mx).sqrt();
            if after.is_nan() || after <= DEPENDENT * before {
                self.dropped += 1;
                break;
            }
            x.iter_mut().for_each(|v| *v /= after);
            mx.iter_mut().for_each(|v| *v /= after);
            self.push(system, x.clone(), mx.clone());
            added += 1;
        }
        added
    }

    /// Appends an M-normalised vector with its M product, and its row of K_r and M_r.
    fn push(&mut self, system: &LinearSystem, x: Vec<f64>, mx: Vec<f64>) {
        let mut kx = vec![0.0; x.len()];
        system.pattern.mul_vec(&system.stiffness, &x, &mut kx);
        let mut k_row: Vec<f64> = self.vectors.par_iter().map(|v| dot(v, &kx)).collect();
        k_row.push(dot(&x, &kx));
        let mut m_row: Vec<f64> = self.vectors.par_iter().map(|v| dot(v, &mx)).collect();
        m_row.push(dot(&x, &mx));
        self.stiffness_rows.push(k_row);
        self.mass_rows.push(m_row);
        self.vectors.push(x);
        self.mass_vectors.push(mx);
    }

    /// The projected system on the basis (dense, on a full pattern), with `system`'s damping.
    pub fn reduced_system(&self, system: &LinearSystem) -> LinearSystem {
        let m = self.len();
        let pattern = Pattern::from_columns(&vec![(0..m).collect::<Vec<usize>>(); m]);
        let mut stiffness = vec![0.0; pattern.nnz()];
        let mut mass = vec![0.0; pattern.nnz()];
        for i in 0..m {
            for j in 0..=i {
                for (r, c) in [(i, j), (j, i)] {
                    let k = pattern.position(r, c).expect("full pattern");
                    stiffness[k] = self.stiffness_rows[i][j];
                    mass[k] = self.mass_rows[i][j];
                }
            }
        }
        LinearSystem {
            pattern,
            stiffness,
            mass,
            damping: system.damping,
        }
    }

    /// The projection Xᵀ b of a sparse vector onto the vectors from `from` on.
    pub fn project(&self, b: &SparseVector, from: usize) -> Vec<f64> {
        self.vectors[from..]
            .iter()
            .map(|x| b.iter().map(|&(i, v)| v * x[i]).sum())
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dynamics::Rayleigh;

    /// A chain of `n` unit masses between springs of stiffness `k`, held at one end.
    fn chain(n: usize, k: f64) -> LinearSystem {
        let columns: Vec<Vec<usize>> = (0..n)
            .map(|c| (c.saturating_sub(1)..(c + 2).min(n)).collect())
            .collect();
        let pattern = Pattern::from_columns(&columns);
        let mut stiffness = vec![0.0; pattern.nnz()];
        let mut mass = vec![0.0; pattern.nnz()];
        for i in 0..n {
            let diag = if i + 1 == n { k } else { 2.0 * k };
            stiffness[pattern.position(i, i).unwrap()] = diag;
            mass[pattern.position(i, i).unwrap()] = 1.0;
            if i + 1 < n {
                stiffness[pattern.position(i, i + 1).unwrap()] = -k;
                stiffness[pattern.position(i + 1, i).unwrap()] = -k;
            }
        }
        LinearSystem {
            pattern,
            stiffness,
            mass,
            damping: Rayleigh::NONE,
        }
    }

    #[test]
    fn the_basis_is_m_orthonormal_and_holds_the_static_response() {
        let sys = chain(40, 1000.0);
        let mut factor = Cholesky::new(&sys.pattern, &sys.stiffness).unwrap();
        let mut basis = RitzBasis::default();
        let load: SparseVector = vec![(25, 1.0)];
        assert_eq!(basis.add_load(&sys, &mut factor, &load, 4), 4);
        let reduced = basis.reduced_system(&sys);
        for i in 0..4 {
            for j in 0..4 {
                let m = reduced.mass[reduced.pattern.position(i, j).unwrap()];
                let expected = if i == j { 1.0 } else { 0.0 };
                assert!((m - expected).abs() < 1e-12, "M_r[{i}][{j}] = {m}");
            }
        }
        // The static solution of the reduced system is the full one: K_r q = Xᵀ b, X q = K⁻¹ b.
        let mut rf = Cholesky::new(&reduced.pattern, &reduced.stiffness).unwrap();
        let mut q = basis.project(&load, 0);
        rf.solve_in_place(&mut q);
        let mut exact = vec![0.0; 40];
        exact[25] = 1.0;
        factor.solve_in_place(&mut exact);
        for (d, e) in exact.iter().enumerate() {
            let u: f64 = basis.vectors().iter().zip(&q).map(|(x, c)| x[d] * c).sum();
            assert!(
                (u - e).abs() < 1e-12 * exact[25].abs(),
                "dof {d}: {u} against {e}"
            );
        }
        // The same pattern again adds nothing.
        assert_eq!(basis.add_load(&sys, &mut factor, &load, 2), 0);
        assert_eq!(basis.dropped, 1);
    }
}
