//! Forward dynamics: `(M, b, g, τ) => q̈ = M⁻¹(τ − b − g)` by the Cholesky factor of M.

use nalgebra::DVector;
use singular_model::RobotModel;

use crate::cholesky::{cholesky_factor, cholesky_solve_in_place, NotPositiveDefinite};
use crate::{DynamicsData, KinematicsData};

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
    let n = model.dof();
    assert_eq!(tau.len(), n, "tau: expected {n} entries (the model's dof)");
    crate::dynamics_terms(model, kin, dyn_, qd);
    cholesky_factor(dyn_)?;
    for i in 0..n {
        dyn_.qdd[i] = tau[i] - dyn_.coriolis[i] - dyn_.gravity[i];
    }
    cholesky_solve_in_place(&dyn_.chol, &mut dyn_.qdd);
    Ok(())
}
