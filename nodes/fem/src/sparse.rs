//! Sparse symmetric matrices on a fixed pattern, and their Cholesky factorization (faer's
//! supernodal LLᵀ, the symbolic analysis done once and reused for every numeric factorization on
//! the same pattern: the stiffness, K + c M of Newmark, K − σ M of a shifted eigen-solve).
//!
//! Both triangles are stored (compressed sparse columns, rows sorted), so the product with a
//! vector needs no special case; the factorization reads the lower triangle.

use dyn_stack::{MemBuffer, MemStack};
use faer::linalg::cholesky::llt::factor::{LltError, LltRegularization};
use faer::sparse::linalg::cholesky::{
    CholeskySymbolicParams, LltRef, SymbolicCholesky, SymmetricOrdering,
    factorize_symbolic_cholesky,
};
use faer::sparse::{SparseColMatRef, SymbolicSparseColMatRef};
use faer::{Conj, MatMut, Par, Side};

/// The pattern of a symmetric sparse matrix: compressed sparse columns, both triangles, rows in
/// increasing order within each column.
#[derive(Debug, Clone, PartialEq)]
pub struct Pattern {
    n: usize,
    col_ptr: Vec<usize>,
    row_idx: Vec<usize>,
}

impl Pattern {
    /// A pattern from the sorted, duplicate-free row lists of each column.
    pub fn from_columns(columns: &[Vec<usize>]) -> Pattern {
        let n = columns.len();
        let mut col_ptr = Vec::with_capacity(n + 1);
        let mut row_idx = Vec::with_capacity(columns.iter().map(Vec::len).sum());
        col_ptr.push(0);
        for c in columns {
            debug_assert!(c.windows(2).all(|w| w[0] < w[1]));
            row_idx.extend_from_slice(c);
            col_ptr.push(row_idx.len());
        }
        Pattern {
            n,
            col_ptr,
            row_idx,
        }
    }

    /// Order of the matrix.
    pub fn dim(&self) -> usize {
        self.n
    }

    /// The compressed columns: column pointers and row indices.
    pub fn raw(&self) -> (&[usize], &[usize]) {
        (&self.col_ptr, &self.row_idx)
    }

    /// Number of stored entries (both triangles).
    pub fn nnz(&self) -> usize {
        self.row_idx.len()
    }

    /// Index in the value array of entry (row, col); `None` if it is not in the pattern.
    pub fn position(&self, row: usize, col: usize) -> Option<usize> {
        let (a, b) = (self.col_ptr[col], self.col_ptr[col + 1]);
        self.row_idx[a..b].binary_search(&row).ok().map(|k| a + k)
    }

    /// y = A x for the values `a` on this pattern.
    pub fn mul_vec(&self, a: &[f64], x: &[f64], y: &mut [f64]) {
        y.fill(0.0);
        self.mul_vec_add(a, x, y);
    }

    /// y += A x.
    pub fn mul_vec_add(&self, a: &[f64], x: &[f64], y: &mut [f64]) {
        for (col, &xc) in x.iter().enumerate().take(self.n) {
            if xc == 0.0 {
                continue;
            }
            for k in self.col_ptr[col]..self.col_ptr[col + 1] {
                y[self.row_idx[k]] += a[k] * xc;
            }
        }
    }

    /// Y += A X for `columns` vectors at once (X and Y column by column, each of length n):
    /// one pass over the matrix for all of them.
    pub fn mul_columns_add(&self, a: &[f64], x: &[f64], y: &mut [f64], columns: usize) {
        let n = self.n;
        debug_assert!(x.len() == n * columns && y.len() == n * columns);
        for col in 0..n {
            let (from, to) = (self.col_ptr[col], self.col_ptr[col + 1]);
            for j in 0..columns {
                let xc = x[j * n + col];
                if xc == 0.0 {
                    continue;
                }
                let yj = &mut y[j * n..(j + 1) * n];
                for k in from..to {
                    yj[self.row_idx[k]] += a[k] * xc;
                }
            }
        }
    }

    /// The diagonal of A.
    pub fn diagonal(&self, a: &[f64]) -> Vec<f64> {
        (0..self.n)
            .map(|c| self.position(c, c).map_or(0.0, |k| a[k]))
            .collect()
    }

    fn symbolic(&self) -> SymbolicSparseColMatRef<'_, usize> {
        SymbolicSparseColMatRef::new_checked(self.n, self.n, &self.col_ptr, None, &self.row_idx)
    }

    /// A faer view of the values `a` on this pattern.
    pub fn view<'a>(&'a self, a: &'a [f64]) -> SparseColMatRef<'a, usize, f64> {
        SparseColMatRef::new(self.symbolic(), a)
    }
}

/// The matrix is not positive definite: the factorization met a pivot ≤ 0 at this row (in the
/// matrix's own numbering).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct NotPositiveDefinite {
    /// The row (degree of freedom) where elimination failed.
    pub row: usize,
}

/// A Cholesky factorization L Lᵀ = A of a symmetric positive definite matrix on a [`Pattern`].
/// The symbolic analysis (fill-reducing ordering, supernodes) is done once in [`Cholesky::new`];
/// [`Cholesky::refactor`] reuses it for new values; solving uses the buffers kept here.
pub struct Cholesky {
    symbolic: SymbolicCholesky<usize>,
    factor: Vec<f64>,
    scratch: MemBuffer,
    /// Right-hand sides the scratch holds room for.
    scratch_columns: usize,
    rhs: Vec<f64>,
}

impl std::fmt::Debug for Cholesky {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Cholesky")
            .field("dim", &self.rhs.len())
            .field("factor_len", &self.factor.len())
            .finish()
    }
}

impl Cholesky {
    /// Analyses the pattern and factors the values `a`.
    pub fn new(pattern: &Pattern, a: &[f64]) -> Result<Cholesky, NotPositiveDefinite> {
        let symbolic = factorize_symbolic_cholesky(
            pattern.symbolic(),
            Side::Lower,
            SymmetricOrdering::Amd,
            CholeskySymbolicParams::default(),
        )
        .expect("symbolic Cholesky analysis (out of memory?)");
        let factor_req =
            symbolic.factorize_numeric_llt_scratch::<f64>(Par::Seq, Default::default());
        let solve_req = symbolic.solve_in_place_scratch::<f64>(1, Par::Seq);
        let scratch = MemBuffer::new(factor_req.or(solve_req));
        let mut this = Cholesky {
            factor: vec![0.0; symbolic.len_val()],
            symbolic,
            scratch,
            scratch_columns: 1,
            rhs: vec![0.0; pattern.dim()],
        };
        this.refactor(pattern, a)?;
        Ok(this)
    }

    /// Factors new values on the same pattern, reusing the symbolic analysis.
    pub fn refactor(&mut self, pattern: &Pattern, a: &[f64]) -> Result<(), NotPositiveDefinite> {
        let result = self.symbolic.factorize_numeric_llt::<f64>(
            &mut self.factor,
            pattern.view(a),
            Side::Lower,
            LltRegularization::default(),
            Par::Seq,
            MemStack::new(&mut self.scratch),
            Default::default(),
        );
        match result {
            Ok(_) => Ok(()),
            Err(LltError::NonPositivePivot { index }) => {
                let row = match self.symbolic.perm() {
                    Some(perm) => perm.arrays().0[index],
                    None => index,
                };
                Err(NotPositiveDefinite { row })
            }
        }
    }

    /// Solves A x = b in place (`x` holds b on entry).
    pub fn solve_in_place(&mut self, x: &mut [f64]) {
        let n = x.len();
        self.rhs.copy_from_slice(x);
        let llt = LltRef::<'_, usize, f64>::new(&self.symbolic, &self.factor);
        let rhs = MatMut::from_column_major_slice_mut(&mut self.rhs, n, 1);
        llt.solve_in_place_with_conj(Conj::No, rhs, Par::Seq, MemStack::new(&mut self.scratch));
        x.copy_from_slice(&self.rhs);
    }

    /// Solves A X = B in place for `columns` right-hand sides at once (`x` holds B column by
    /// column on entry, each of length n): one pass over the factor for all of them, which
    /// costs little more than a single solve when the factor is large.
    pub fn solve_columns_in_place(&mut self, x: &mut [f64], columns: usize) {
        let n = self.rhs.len();
        assert_eq!(x.len(), n * columns, "{columns} columns of {n}");
        if columns > self.scratch_columns {
            let factor_req = self
                .symbolic
                .factorize_numeric_llt_scratch::<f64>(Par::Seq, Default::default());
            let solve_req = self
                .symbolic
                .solve_in_place_scratch::<f64>(columns, Par::Seq);
            self.scratch = MemBuffer::new(factor_req.or(solve_req));
            self.scratch_columns = columns;
        }
        let llt = LltRef::<'_, usize, f64>::new(&self.symbolic, &self.factor);
        let rhs = MatMut::from_column_major_slice_mut(x, n, columns);
        llt.solve_in_place_with_conj(Conj::No, rhs, Par::Seq, MemStack::new(&mut self.scratch));
    }

    /// Entries of the factor (a measure of fill-in).
    pub fn factor_len(&self) -> usize {
        self.factor.len()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The 1D Laplacian with a positive shift: tridiagonal, positive definite.
    fn laplacian(n: usize) -> (Pattern, Vec<f64>) {
        let columns: Vec<Vec<usize>> = (0..n)
            .map(|c| (c.saturating_sub(1)..(c + 2).min(n)).collect())
            .collect();
        let p = Pattern::from_columns(&columns);
        let mut a = vec![0.0; p.nnz()];
        for c in 0..n {
            for r in c.saturating_sub(1)..(c + 2).min(n) {
                a[p.position(r, c).unwrap()] = if r == c { 2.5 } else { -1.0 };
            }
        }
        (p, a)
    }

    #[test]
    fn solves_and_refactors_on_the_same_pattern() {
        let (p, a) = laplacian(200);
        let x_true: Vec<f64> = (0..200).map(|i| (i as f64 * 0.1).sin()).collect();
        let mut b = vec![0.0; 200];
        p.mul_vec(&a, &x_true, &mut b);
        let mut chol = Cholesky::new(&p, &a).unwrap();
        let mut x = b.clone();
        chol.solve_in_place(&mut x);
        let err = x
            .iter()
            .zip(&x_true)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        assert!(err < 1e-12, "{err}");
        // Doubling the matrix halves the solution.
        let a2: Vec<f64> = a.iter().map(|v| 2.0 * v).collect();
        chol.refactor(&p, &a2).unwrap();
        let mut x = b.clone();
        chol.solve_in_place(&mut x);
        let err = x
            .iter()
            .zip(&x_true)
            .map(|(a, b)| (2.0 * a - b).abs())
            .fold(0.0, f64::max);
        assert!(err < 1e-12, "{err}");
    }

    #[test]
    fn several_columns_solve_as_each_alone() {
        let (p, a) = laplacian(300);
        let mut chol = Cholesky::new(&p, &a).unwrap();
        let columns = 5;
        let b: Vec<f64> = (0..300 * columns)
            .map(|i| ((i * 7 % 13) as f64).cos())
            .collect();
        let mut together = b.clone();
        chol.solve_columns_in_place(&mut together, columns);
        for c in 0..columns {
            let mut alone = b[c * 300..(c + 1) * 300].to_vec();
            chol.solve_in_place(&mut alone);
            let err = alone
                .iter()
                .zip(&together[c * 300..(c + 1) * 300])
                .map(|(x, y)| (x - y).abs())
                .fold(0.0, f64::max);
            assert!(err < 1e-12, "column {c}: {err}");
        }
        // The factor still refactors and solves with the larger scratch.
        chol.refactor(&p, &a).unwrap();
        let mut x = b[..300].to_vec();
        chol.solve_in_place(&mut x);
        assert!((x[0] - together[0]).abs() < 1e-12);
    }

    #[test]
    fn an_indefinite_matrix_is_refused_at_its_row() {
        let (p, mut a) = laplacian(50);
        let k = p.position(17, 17).unwrap();
        a[k] = -5.0;
        let e = Cholesky::new(&p, &a).unwrap_err();
        assert!(e.row < 50);
    }
}
