//! Pseudo-inverse resolved rate (the undamped reference): `q̇ = J̃⁺ ẋ̃_r`.
//!
//! `(σ̃, ũ, ṽ, ẋ̃_r) => q̇ = Σ_{σ̃_i > tol} ṽ_i ũ_iᵀ ẋ̃_r / σ̃_i`. Near a singularity the gain
//! 1/σ̃ explodes; only the joint velocity limits (whole-vector scaling) keep the command finite.

use nalgebra::DVector;
use serde::{Deserialize, Serialize};
use singular_analysis::Svd;

use crate::error::non_negative;
use crate::error::ControllerError;
use crate::linalg::svd_apply;
use crate::solution::{Solution, Status};
use crate::task::TaskSelection;
use crate::velocity::resolved_rate::{region_status, VelocityInput, VelocityMethod};

/// Parameters of `kind = "pinv"`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PinvParams {
    /// Singular values σ̃ ≤ this (scaled, dimensionless) are treated as zero. Default 1e-6
    /// [STAND-IN: numerical floor, not a handling threshold].
    pub rank_tolerance: f64,
    /// Closed-loop gain K on the pose error (1/s). Default 20 [STAND-IN].
    pub gain: f64,
    /// Task rows. Default `full`.
    pub task: TaskSelection,
}

impl Default for PinvParams {
    fn default() -> Self {
        PinvParams {
            rank_tolerance: 1e-6,
            gain: 20.0,
            task: TaskSelection::Full,
        }
    }
}

impl PinvParams {
    /// Validated constructor: `self` when every field is in range, else the error naming the
    /// first offending field.
    pub fn validated(self) -> Result<Self, ControllerError> {
        self.validate()?;
        Ok(self)
    }

    /// Checks every field.
    pub fn validate(&self) -> Result<(), ControllerError> {
        non_negative("rank_tolerance", self.rank_tolerance)?;
        non_negative("gain", self.gain)?;
        Ok(())
    }

    /// Validated constructor.
    pub fn new(rank_tolerance: f64, gain: f64) -> Result<Self, ControllerError> {
        let p = PinvParams {
            rank_tolerance,
            gain,
            ..Default::default()
        };
        p.validate()?;
        Ok(p)
    }
}

/// `(SVD of J̃, ẋ̃) => q̇ = J̃⁺ ẋ̃` with modes σ̃ ≤ `tol` dropped. Returns the number of modes
/// kept.
pub fn solve(svd: &Svd, xdot_scaled: &DVector<f64>, tol: f64, qd: &mut DVector<f64>) -> usize {
    let mut kept = 0;
    for &s in svd.sigma.iter() {
        if s > tol {
            kept += 1;
        }
    }
    svd_apply(
        svd,
        |_, s| if s > tol { 1.0 / s } else { 0.0 },
        xdot_scaled,
        qd,
    );
    kept
}

/// The `pinv` method.
#[derive(Debug, Clone)]
pub struct Pinv {
    /// Parameters.
    pub params: PinvParams,
}

impl VelocityMethod for Pinv {
    const KIND: &'static str = "pinv";

    fn gain(&self) -> f64 {
        self.params.gain
    }

    fn solve(&mut self, input: &VelocityInput<'_>, sol: &mut Solution) {
        let svd = &input.report.scaled;
        let kept = solve(
            svd,
            input.xdot_scaled,
            self.params.rank_tolerance,
            &mut sol.command,
        );
        sol.status = region_status(input.report);
        if kept < input.map.dim() {
            sol.status = Status::NearSingular;
        }
        sol.diagnostics.task_rank = kept;
        sol.diagnostics.filter = self.params.rank_tolerance;
    }
}
