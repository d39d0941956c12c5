//! Cholesky factorisation `A = L Lᵀ` and its solve: one hand-written kernel for any square
//! storage (`IndexMut<(usize, usize)>`), used for the joint-space M here and for the reduced
//! task-space blocks of the controllers (leading k×k blocks of 6×6 buffers; their 6×6 OSC path
//! uses nalgebra's fixed-size `Cholesky`).
//!
//! Written out rather than taken from nalgebra: `Cholesky::new_unchecked` on M's reused buffer
//! measured 100 ns slower (`bench/RESULTS.md`, "The dynamics terms of a torque tick"). Neither
//! allocates.

use std::ops::{Index, IndexMut};

use nalgebra::{DMatrix, DVector};

use crate::DynamicsData;

/// Why a Cholesky factorisation failed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NotPositiveDefinite {
    /// The pivot index where the factorisation broke down.
    pub pivot: usize,
}

impl std::fmt::Display for NotPositiveDefinite {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "matrix is not positive definite (pivot {})", self.pivot)
    }
}

impl std::error::Error for NotPositiveDefinite {}

/// `(mass_matrix) => chol`: lower-triangular L with M = L Lᵀ, written into `dyn_.chol`.
pub fn cholesky_factor(dyn_: &mut DynamicsData) -> Result<(), NotPositiveDefinite> {
    cholesky_in_place(&dyn_.mass_matrix, &mut dyn_.chol)
}

/// Factorises symmetric `a` into lower-triangular `l` (same size, preallocated): `a` is
/// copied into `l`, then [`cholesky_lower`] runs on it.
pub fn cholesky_in_place(
    a: &DMatrix<f64>,
    l: &mut DMatrix<f64>,
) -> Result<(), NotPositiveDefinite> {
    debug_assert_eq!(l.shape(), a.shape(), "factor buffer has the wrong shape");
    if a.shape() == (6, 6) && l.shape() == (6, 6) {
        // six joints: the same kernel on a stack copy, where the indexing is fixed-size (the
        // same operations in the same order, so the same bits)
        let mut m6 = nalgebra::Matrix6::<f64>::from_column_slice(a.as_slice());
        let res = cholesky_lower(&mut m6, 6);
        l.copy_from_slice(m6.as_slice());
        return res;
    }
    l.copy_from(a);
    cholesky_lower(l, a.nrows())
}

/// `A => L` in place on the leading n×n block of `a`: `A = L Lᵀ`, the lower triangle (diagonal
/// included) overwritten by L and the strict upper triangle zeroed. Reads only the lower
/// triangle of A. The error names the first pivot that is not positive and finite (the block
/// is then partly overwritten).
#[inline]
pub fn cholesky_lower<M>(a: &mut M, n: usize) -> Result<(), NotPositiveDefinite>
where
    M: IndexMut<(usize, usize), Output = f64> + ?Sized,
{
    for j in 0..n {
        let mut d = a[(j, j)];
        for k in 0..j {
            d -= a[(j, k)] * a[(j, k)];
        }
        if !(d > 0.0) || !d.is_finite() {
            return Err(NotPositiveDefinite { pivot: j });
        }
        let d = d.sqrt();
        a[(j, j)] = d;
        for i in (j + 1)..n {
            let mut s = a[(i, j)];
            for k in 0..j {
                s -= a[(i, k)] * a[(j, k)];
            }
            a[(i, j)] = s / d;
        }
        for i in 0..j {
            a[(i, j)] = 0.0;
        }
    }
    Ok(())
}

/// Solves `L Lᵀ x = b` in place (`x` holds b on entry) on the leading n entries, with the
/// factor of [`cholesky_lower`] in the leading n×n block of `l`.
pub fn cholesky_solve_lower<M, V>(l: &M, n: usize, x: &mut V)
where
    M: Index<(usize, usize), Output = f64> + ?Sized,
    V: IndexMut<usize, Output = f64> + ?Sized,
{
    for i in 0..n {
        let mut s = x[i];
        for k in 0..i {
            s -= l[(i, k)] * x[k];
        }
        x[i] = s / l[(i, i)];
    }
    for i in (0..n).rev() {
        let mut s = x[i];
        for k in (i + 1)..n {
            s -= l[(k, i)] * x[k];
        }
        x[i] = s / l[(i, i)];
    }
}

/// Solves `L Lᵀ x = x` in place with the factor from [`cholesky_in_place`].
pub fn cholesky_solve_in_place(l: &DMatrix<f64>, x: &mut DVector<f64>) {
    debug_assert_eq!(x.len(), l.nrows(), "right-hand side has the wrong length");
    cholesky_solve_lower(l, l.nrows(), x);
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Matrix6, Vector6};

    #[test]
    fn one_kernel_for_leading_blocks_and_dynamic_matrices() {
        let b = Matrix6::from_fn(|i, j| {
            ((i * 5 + j * 2) % 7) as f64 * 0.3 + if i == j { 2.0 } else { 0.0 }
        });
        let a = b * b.transpose();
        for k in 1..=6 {
            // the leading k×k block of a 6×6 buffer, and the same block as its own matrix
            let mut blk = a;
            cholesky_lower(&mut blk, k).unwrap();
            let dyn_a = DMatrix::from_fn(k, k, |i, j| a[(i, j)]);
            let mut l = DMatrix::zeros(k, k);
            cholesky_in_place(&dyn_a, &mut l).unwrap();
            // and the kernel run on the dynamic matrix itself (`cholesky_in_place` takes a
            // stack copy for 6×6)
            let mut l_dyn = dyn_a.clone();
            cholesky_lower(&mut l_dyn, k).unwrap();
            for i in 0..k {
                for j in 0..k {
                    assert_eq!(
                        blk[(i, j)].to_bits(),
                        l[(i, j)].to_bits(),
                        "k {k} ({i}, {j})"
                    );
                    assert_eq!(
                        l_dyn[(i, j)].to_bits(),
                        l[(i, j)].to_bits(),
                        "k {k} ({i}, {j})"
                    );
                }
            }
            // the entries outside the block are untouched; the solve inverts the block
            if k < 6 {
                assert_eq!((blk[(5, 5)], blk[(5, 0)]), (a[(5, 5)], a[(5, 0)]), "k {k}");
            }
            let x = Vector6::new(1.0, -2.0, 0.5, 3.0, 0.1, -0.7);
            let mut y = Vector6::zeros();
            for i in 0..k {
                y[i] = (0..k).map(|j| a[(i, j)] * x[j]).sum();
            }
            cholesky_solve_lower(&blk, k, &mut y);
            assert!((0..k).all(|i| (y[i] - x[i]).abs() < 1e-12), "k {k}");
        }
        // not positive definite: the pivot is named
        let mut bad = Matrix6::<f64>::identity();
        bad[(3, 3)] = -1.0;
        assert_eq!(
            cholesky_lower(&mut bad, 6),
            Err(NotPositiveDefinite { pivot: 3 })
        );
    }
}
