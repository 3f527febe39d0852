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

use faer::linalg::matmul::matmul;
use faer::{Accum, Mat, Par};
use nalgebra::{DMatrix, SymmetricEigen};

use super::{LinearSystem, SparseVector};
use crate::sparse::{Cholesky, Pattern};

/// A direction whose squared M-norm after orthogonalization is below this fraction of the
/// largest squared M-norm of its block before adds nothing the basis does not hold: it is
/// dropped. (The block's Gram matrix holds its eigenvalues only to about 1e-16 of the largest,
/// so a direction must stand well above that: 1e-10, a norm ratio of 1e-5.)
const DEPENDENT_SQUARED: f64 = 1e-10;

/// The growing basis and the reduced matrices on it.
#[derive(Debug, Clone)]
pub struct RitzBasis {
    /// The vectors x_i as columns (free degrees of freedom), M-orthonormal.
    vectors: Mat<f64>,
    /// M x_i, for the orthogonalization.
    mass_vectors: Mat<f64>,
    /// K_r = Xᵀ K X.
    stiffness: Mat<f64>,
    /// M_r = Xᵀ M X (the identity up to rounding).
    mass: Mat<f64>,
    /// Directions dropped as dependent on the rest.
    pub dropped: usize,
}

impl Default for RitzBasis {
    fn default() -> Self {
        RitzBasis {
            vectors: Mat::zeros(0, 0),
            mass_vectors: Mat::zeros(0, 0),
            stiffness: Mat::zeros(0, 0),
            mass: Mat::zeros(0, 0),
            dropped: 0,
        }
    }
}

/// `sys`'s sparse matrix `values` times each column of `x`.
fn times(pat: &Pattern, values: &[f64], x: &Mat<f64>) -> Mat<f64> {
    let mut y = Mat::zeros(x.nrows(), x.ncols());
    for j in 0..x.ncols() {
        pat.mul_vec(values, x.col_as_slice(j), y.col_as_slice_mut(j));
    }
    y
}

impl RitzBasis {
    /// Vectors in the basis.
    pub fn len(&self) -> usize {
        self.vectors.ncols()
    }

    /// Whether the basis is empty.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Vector `i`.
    pub fn vector(&self, i: usize) -> &[f64] {
        self.vectors.col_as_slice(i)
    }

    /// Adds the blocks of the load patterns `loads`: their static responses K⁻¹ b and
    /// `blocks − 1` more Krylov blocks (K⁻¹ M)ᵏ K⁻¹ b, each block M-orthogonalized against the
    /// basis (twice, block classical Gram–Schmidt, as matrix products) and M-orthonormalized
    /// within itself (from the eigen-decomposition of its Gram matrix, dropping dependent
    /// directions); `factor` is K's. Returns how many vectors were added.
    pub fn add_loads(
        &mut self,
        system: &LinearSystem,
        factor: &mut Cholesky,
        loads: &[SparseVector],
        blocks: usize,
    ) -> usize {
        let pat = &system.pattern;
        let n = pat.dim();
        self.size_for(n);
        let mut block = Mat::<f64>::zeros(n, loads.len());
        for (j, load) in loads.iter().enumerate() {
            let col = block.col_as_slice_mut(j);
            for &(i, v) in load {
                col[i] += v;
            }
            factor.solve_in_place(col);
        }
        let before = self.len();
        for level in 0..blocks.max(1) {
            if level > 0 {
                // The next Krylov block from the last one added: K⁻¹ M B.
                let (first, q) = (self.len() - block.ncols(), block.ncols());
                let mut next = Mat::<f64>::zeros(n, q);
                for j in 0..q {
                    let col = next.col_as_slice_mut(j);
                    pat.mul_vec(&system.mass, self.vectors.col_as_slice(first + j), col);
                    factor.solve_in_place(col);
                }
                block = next;
            }
            match self.orthonormal(system, block) {
                Some(b) => {
                    block = b;
                    self.push(system, &block);
                }
                None => break,
            }
        }
        self.len() - before
    }

    /// Adds `vectors` (of the free degrees of freedom: e.g. the structure's lowest eigenmodes)
    /// as one block, M-orthogonalized against the basis and M-orthonormalized in itself as a
    /// load's block is. Returns how many were added (dependent ones dropped).
    ///
    /// Eigenmodes put first hold the global vibration at its own frequencies, which the Krylov
    /// blocks of local loads reach only slowly: on the paper's ship the hot-spot stresses away
    /// from the bow ring at 2–50 Hz in the hull's global modes.
    pub fn add_vectors(&mut self, system: &LinearSystem, vectors: &[Vec<f64>]) -> usize {
        let n = system.pattern.dim();
        self.size_for(n);
        if vectors.is_empty() {
            return 0;
        }
        let block = Mat::<f64>::from_fn(n, vectors.len(), |i, j| vectors[j][i]);
        let before = self.len();
        if let Some(b) = self.orthonormal(system, block) {
            self.push(system, &b);
        }
        self.len() - before
    }

    /// An empty basis for `n` degrees of freedom unless it already is for them.
    fn size_for(&mut self, n: usize) {
        if self.vectors.nrows() != n {
            *self = RitzBasis {
                vectors: Mat::zeros(n, 0),
                mass_vectors: Mat::zeros(n, 0),
                ..RitzBasis::default()
            };
        }
    }

    /// Adds the block of one load pattern ([`RitzBasis::add_loads`]).
    pub fn add_load(
        &mut self,
        system: &LinearSystem,
        factor: &mut Cholesky,
        load: &SparseVector,
        blocks: usize,
    ) -> usize {
        self.add_loads(system, factor, std::slice::from_ref(load), blocks)
    }

    /// `b` made M-orthogonal to the basis and M-orthonormal in itself (dependent directions
    /// dropped; `None` if none is left).
    fn orthonormal(&mut self, system: &LinearSystem, mut b: Mat<f64>) -> Option<Mat<f64>> {
        let pat = &system.pattern;
        let mb = times(pat, &system.mass, &b);
        let scale = (0..b.ncols())
            .map(|j| dot(b.col_as_slice(j), mb.col_as_slice(j)))
            .fold(0.0f64, f64::max);
        if !(scale.is_finite() && scale > 0.0) {
            self.dropped += b.ncols();
            return None;
        }
        for _pass in 0..2 {
            // Against the basis: B −= X (MX)ᵀ B.
            if !self.is_empty() {
                let mut c = Mat::<f64>::zeros(self.len(), b.ncols());
                matmul(
                    &mut c,
                    Accum::Replace,
                    self.mass_vectors.transpose(),
                    &b,
                    1.0,
                    Par::Seq,
                );
                matmul(&mut b, Accum::Add, &self.vectors, &c, -1.0, Par::Seq);
            }
            // In itself: from G = Bᵀ M B = V Λ Vᵀ, B ← B V Λ^(-1/2) on the kept directions.
            let mb = times(pat, &system.mass, &b);
            let mut g = Mat::<f64>::zeros(b.ncols(), b.ncols());
            matmul(&mut g, Accum::Replace, b.transpose(), &mb, 1.0, Par::Seq);
            let p = b.ncols();
            let gram = DMatrix::from_fn(p, p, |i, j| 0.5 * (g[(i, j)] + g[(j, i)]));
            let eig = SymmetricEigen::new(gram);
            let mut kept: Vec<usize> = (0..p)
                .filter(|&k| eig.eigenvalues[k] > DEPENDENT_SQUARED * scale)
                .collect();
            // Largest first: a fixed order for a given block.
            kept.sort_by(|&a, &c| eig.eigenvalues[c].total_cmp(&eig.eigenvalues[a]));
            self.dropped += p - kept.len();
            if kept.is_empty() {
                return None;
            }
            let w = Mat::<f64>::from_fn(p, kept.len(), |i, k| {
                eig.eigenvectors[(i, kept[k])] / eig.eigenvalues[kept[k]].sqrt()
            });
            let mut out = Mat::<f64>::zeros(b.nrows(), kept.len());
            matmul(&mut out, Accum::Replace, &b, &w, 1.0, Par::Seq);
            b = out;
        }
        Some(b)
    }

    /// Appends the M-orthonormal columns of `b` and their rows and columns of K_r and M_r.
    fn push(&mut self, system: &LinearSystem, b: &Mat<f64>) {
        let pat = &system.pattern;
        let (m, q) = (self.len(), b.ncols());
        let kb = times(pat, &system.stiffness, b);
        let mb = times(pat, &system.mass, b);
        let mut stiffness = Mat::<f64>::zeros(m + q, m + q);
        let mut mass = Mat::<f64>::zeros(m + q, m + q);
        for i in 0..m {
            for j in 0..m {
                stiffness[(i, j)] = self.stiffness[(i, j)];
                mass[(i, j)] = self.mass[(i, j)];
            }
        }
        let all = {
            let mut x = Mat::<f64>::zeros(b.nrows(), m + q);
            for j in 0..m {
                x.col_as_slice_mut(j)
                    .copy_from_slice(self.vectors.col_as_slice(j));
            }
            for j in 0..q {
                x.col_as_slice_mut(m + j).copy_from_slice(b.col_as_slice(j));
            }
            x
        };
        let mut xk = Mat::<f64>::zeros(m + q, q);
        matmul(&mut xk, Accum::Replace, all.transpose(), &kb, 1.0, Par::Seq);
        let mut xm = Mat::<f64>::zeros(m + q, q);
        matmul(&mut xm, Accum::Replace, all.transpose(), &mb, 1.0, Par::Seq);
        for i in 0..m + q {
            for j in 0..q {
                stiffness[(i, m + j)] = xk[(i, j)];
                stiffness[(m + j, i)] = xk[(i, j)];
                mass[(i, m + j)] = xm[(i, j)];
                mass[(m + j, i)] = xm[(i, j)];
            }
        }
        let mut mass_vectors = Mat::<f64>::zeros(b.nrows(), m + q);
        for j in 0..m {
            mass_vectors
                .col_as_slice_mut(j)
                .copy_from_slice(self.mass_vectors.col_as_slice(j));
        }
        for j in 0..q {
            mass_vectors
                .col_as_slice_mut(m + j)
                .copy_from_slice(mb.col_as_slice(j));
        }
        self.vectors = all;
        self.mass_vectors = mass_vectors;
        self.stiffness = stiffness;
        self.mass = mass;
    }

    /// The projected system on the basis (dense, on a full pattern), with `system`'s damping.
    pub fn reduced_system(&self, system: &LinearSystem) -> LinearSystem {
        let m = self.len();
        let pattern = Pattern::from_columns(&vec![(0..m).collect::<Vec<usize>>(); m]);
        let mut stiffness = vec![0.0; pattern.nnz()];
        let mut mass = vec![0.0; pattern.nnz()];
        for i in 0..m {
            for j in 0..m {
                let k = pattern.position(i, j).expect("full pattern");
                // Symmetrised against rounding.
                stiffness[k] = 0.5 * (self.stiffness[(i, j)] + self.stiffness[(j, i)]);
                mass[k] = 0.5 * (self.mass[(i, j)] + self.mass[(j, i)]);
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
        (from..self.len())
            .map(|k| {
                let x = self.vector(k);
                b.iter().map(|&(i, v)| v * x[i]).sum()
            })
            .collect()
    }
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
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

    /// Checks that the reduced system's static solution is the full one: K_r q = Xᵀ b gives
    /// X q = K⁻¹ b at every dof, within `tolerance` of the largest displacement (on the chain,
    /// the loaded dof's).
    fn assert_holds_static_response(
        basis: &RitzBasis,
        reduced: &LinearSystem,
        factor: &mut Cholesky,
        load: &SparseVector,
        tolerance: f64,
    ) {
        let mut rf = Cholesky::new(&reduced.pattern, &reduced.stiffness).unwrap();
        let mut q = basis.project(load, 0);
        rf.solve_in_place(&mut q);
        let mut exact = vec![0.0; basis.vector(0).len()];
        for &(i, v) in load {
            exact[i] += v;
        }
        factor.solve_in_place(&mut exact);
        let scale = exact.iter().fold(0.0f64, |m, e| m.max(e.abs()));
        for (d, e) in exact.iter().enumerate() {
            let u: f64 = (0..basis.len()).map(|k| basis.vector(k)[d] * q[k]).sum();
            assert!(
                (u - e).abs() < tolerance * scale,
                "dof {d}: {u} against {e}"
            );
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
        // The static solution of the reduced system is the full one.
        assert_holds_static_response(&basis, &reduced, &mut factor, &load, 1e-12);
        // The same pattern again adds nothing.
        assert_eq!(basis.add_load(&sys, &mut factor, &load, 2), 0);
        assert_eq!(basis.dropped, 1);
        // Two patterns at once, one of them a combination already held: one block of new
        // directions per level, the dependent one dropped.
        let mut both = RitzBasis::default();
        let other: SparseVector = vec![(10, 1.0)];
        let twice: SparseVector = vec![(25, 2.0)];
        assert_eq!(
            both.add_loads(&sys, &mut factor, &[load.clone(), other, twice], 3),
            6
        );
    }

    #[test]
    fn eigenmodes_put_first_keep_their_frequencies_and_the_static_response_is_still_held() {
        // The chain's 5 lowest modes, then one load's blocks: the reduced system's 5 lowest
        // eigenvalues are the modes' ω² (Rayleigh–Ritz on a space holding them: exact up to the
        // modes' own accuracy, 1e-9 relative here), the basis stays M-orthonormal, and the
        // static response K⁻¹ b is still held.
        let sys = chain(40, 1000.0);
        let modes = crate::dynamics::lanczos::lowest_modes(&sys, 5, 0.0, 1e-12).unwrap();
        let mut factor = Cholesky::new(&sys.pattern, &sys.stiffness).unwrap();
        let mut basis = RitzBasis::default();
        assert_eq!(basis.add_vectors(&sys, &modes.shapes), 5);
        let load: SparseVector = vec![(25, 1.0)];
        assert_eq!(basis.add_load(&sys, &mut factor, &load, 3), 3);
        let reduced = basis.reduced_system(&sys);
        let m = basis.len();
        let dense = |values: &[f64]| {
            DMatrix::from_fn(m, m, |i, j| values[reduced.pattern.position(i, j).unwrap()])
        };
        let (kr, mr) = (dense(&reduced.stiffness), dense(&reduced.mass));
        assert!(
            (&mr - DMatrix::identity(m, m)).amax() < 1e-12,
            "M_r is not I"
        );
        let mut ritz_values: Vec<f64> = SymmetricEigen::new(kr)
            .eigenvalues
            .iter()
            .copied()
            .collect();
        ritz_values.sort_by(f64::total_cmp);
        for (k, w) in modes.omega_rad_s.iter().enumerate() {
            let rel = (ritz_values[k] / (w * w) - 1.0).abs();
            assert!(
                rel < 1e-9,
                "mode {k}: Ritz value {} against ω² {}",
                ritz_values[k],
                w * w
            );
        }
        assert_holds_static_response(&basis, &reduced, &mut factor, &load, 1e-10);
    }
}
