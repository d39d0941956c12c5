//! Forward dynamics: `(M, b, g, τ) => q̈ = M⁻¹(τ − b − g)` by an in-place Cholesky factor.

use nalgebra::{DMatrix, DVector};
use robot_model::RobotModel;

use crate::{DynamicsData, KinematicsData};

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

/// `(mass_matrix) => chol`: lower-triangular L with M = L Lᵀ, written into `dyn_.chol`.
pub fn cholesky_factor(dyn_: &mut DynamicsData) -> Result<(), NotPositiveDefinite> {
    cholesky_in_place(&dyn_.mass_matrix, &mut dyn_.chol)
}

/// Factorises symmetric `a` into lower-triangular `l` (same size, preallocated) in place.
pub fn cholesky_in_place(
    a: &DMatrix<f64>,
    l: &mut DMatrix<f64>,
) -> Result<(), NotPositiveDefinite> {
    let n = a.nrows();
    debug_assert_eq!(l.shape(), a.shape(), "factor buffer has the wrong shape");
    for j in 0..n {
        let mut d = a[(j, j)];
        for k in 0..j {
            d -= l[(j, k)] * l[(j, k)];
        }
        if !(d > 0.0) || !d.is_finite() {
            return Err(NotPositiveDefinite { pivot: j });
        }
        let d = d.sqrt();
        l[(j, j)] = d;
        for i in (j + 1)..n {
            let mut s = a[(i, j)];
            for k in 0..j {
                s -= l[(i, k)] * l[(j, k)];
            }
            l[(i, j)] = s / d;
        }
        for i in 0..j {
            l[(i, j)] = 0.0;
        }
    }
    Ok(())
}

/// Solves `L Lᵀ x = x` in place with the factor from [`cholesky_in_place`].
pub fn cholesky_solve_in_place(l: &DMatrix<f64>, x: &mut DVector<f64>) {
    let n = l.nrows();
    debug_assert_eq!(x.len(), n, "right-hand side has the wrong length");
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

/// `(q, q̇, τ) => qdd`: forward dynamics q̈ = M⁻¹(τ − b − g). Runs CRBA, both RNEA passes and the
/// Cholesky solve. Prerequisite: [`crate::forward_kinematics`]. Stored in `dyn_.qdd`. Panics
/// if `tau` does not have `model.dof()` entries.
pub fn forward_dynamics(
    model: &RobotModel,
    kin: &KinematicsData,
    dyn_: &mut DynamicsData,
    qd: &DVector<f64>,
    tau: &DVector<f64>,
) -> Result<(), NotPositiveDefinite> {
    crate::dynamics_terms(model, kin, dyn_, qd);
    cholesky_factor(dyn_)?;
    let n = dyn_.qdd.len();
    assert_eq!(tau.len(), n, "tau: expected {n} entries (the model's dof)");
    for i in 0..n {
        dyn_.qdd[i] = tau[i] - dyn_.coriolis[i] - dyn_.gravity[i];
    }
    cholesky_solve_in_place(&dyn_.chol, &mut dyn_.qdd);
    Ok(())
}

impl std::error::Error for NotPositiveDefinite {}
