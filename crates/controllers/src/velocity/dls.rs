//! Damped least squares with constant damping (Wampler 1986), solved by Cholesky:
//! `q̇ = J̃ᵀ (J̃ J̃ᵀ + λ² I)⁻¹ ẋ̃_r`.
//!
//! `(J̃, ẋ̃_r, λ) => q̇`. Equivalent to `Σ σ̃_i/(σ̃_i² + λ²) ṽ_i ũ_iᵀ ẋ̃_r`: the gain peaks at
//! σ̃ = λ with 1/(2λ), so ‖q̇‖ ≤ ‖ẋ̃_r‖/(2λ) at every configuration.

use nalgebra::{DMatrix, DVector, Matrix6, Vector6};
use serde::{Deserialize, Serialize};

use crate::error::ControllerError;
use crate::error::{non_negative, positive};
use crate::linalg::{cholesky, cholesky_solve, jjt, jt_y, MAX_TASK};
use crate::solution::Solution;
use crate::task::TaskSelection;
use crate::velocity::resolved_rate::{region_status, VelocityInput, VelocityMethod};

/// Parameters of `kind = "dls"`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct DlsParams {
    /// Damping λ on the scaled Jacobian (dimensionless, the units of σ̃). Default 0.05
    /// [STAND-IN; the type-II paper's value is lost]. Must be > 0.
    pub damping: f64,
    /// Closed-loop gain K on the pose error (1/s). Default 20 [STAND-IN].
    pub gain: f64,
    /// Task rows. Default `full`.
    pub task: TaskSelection,
}

impl Default for DlsParams {
    fn default() -> Self {
        DlsParams {
            damping: 0.05,
            gain: 20.0,
            task: TaskSelection::Full,
        }
    }
}

impl DlsParams {
    /// Validated constructor: `self` when every field is in range, else the error naming the
    /// first offending field.
    pub fn validated(self) -> Result<Self, ControllerError> {
        self.validate()?;
        Ok(self)
    }

    /// Checks every field.
    pub fn validate(&self) -> Result<(), ControllerError> {
        positive("damping", self.damping)?;
        non_negative("gain", self.gain)?;
        Ok(())
    }

    /// Validated constructor (task `full`).
    pub fn new(damping: f64, gain: f64) -> Result<Self, ControllerError> {
        let p = DlsParams {
            damping,
            gain,
            ..Default::default()
        };
        p.validate()?;
        Ok(p)
    }
}

/// `(J m×n, ẋ m, λ²) => q̇ = Jᵀ (J Jᵀ + λ² I)⁻¹ ẋ` by Cholesky of the m×m matrix. Returns false
/// (q̇ = 0) when the system is not positive definite (λ² = 0 at a singularity).
pub fn damped_solve(
    j: &DMatrix<f64>,
    xdot: &DVector<f64>,
    lambda_sq: f64,
    qd: &mut DVector<f64>,
) -> bool {
    if let (Ok(j6), Ok(x6), Ok(out)) = (
        <&[f64; 36]>::try_from(j.as_slice()),
        <&[f64; 6]>::try_from(xdot.as_slice()),
        <&mut [f64; 6]>::try_from(qd.as_mut_slice()),
    ) {
        // fixed-size path (stack arrays), J 6×6
        if j.nrows() == 6 {
            if !crate::linalg::damped_solve6(j6, x6, lambda_sq, out) {
                out.fill(0.0);
                return false;
            }
            return true;
        }
    }
    let m = j.nrows();
    debug_assert!(m <= MAX_TASK, "at most 6 task rows");
    debug_assert_eq!(xdot.len(), m, "ẋ has one entry per task row");
    let mut a = Matrix6::zeros();
    jjt(j, &mut a);
    for i in 0..m {
        a[(i, i)] += lambda_sq;
    }
    if !cholesky(&mut a, m) {
        qd.fill(0.0);
        return false;
    }
    let mut y = Vector6::zeros();
    for i in 0..m {
        y[i] = xdot[i];
    }
    cholesky_solve(&a, m, &mut y);
    jt_y(j, m, &y, qd);
    true
}

/// `(J̃, ẋ̃, params) => q̇` (the `dls` core).
pub fn solve(
    j_scaled: &DMatrix<f64>,
    xdot_scaled: &DVector<f64>,
    params: &DlsParams,
    qd: &mut DVector<f64>,
) -> bool {
    damped_solve(j_scaled, xdot_scaled, params.damping * params.damping, qd)
}

/// The `dls` method.
#[derive(Debug, Clone)]
pub struct Dls {
    /// Parameters.
    pub params: DlsParams,
}

impl VelocityMethod for Dls {
    const KIND: &'static str = "dls";

    fn gain(&self) -> f64 {
        self.params.gain
    }

    fn solve(&mut self, input: &VelocityInput<'_>, sol: &mut Solution) {
        solve(
            input.j_scaled,
            input.xdot_scaled,
            &self.params,
            &mut sol.command,
        );
        sol.status = region_status(input.report);
        sol.diagnostics.damping = self.params.damping;
    }
}
