//! Variable damping (Chiaverini–Siciliano–Egeland 1994), theory §8:
//! `λ² = (1 − (σ̃_min/ε)²) λ_max²` for `σ̃_min < ε`, else 0.
//!
//! **Law used: the λ² form above, NOT the squared variant** `λ² = (1 − (σ̃/ε)²)² λ_max²` that
//! some public code computes by squaring `λ = (1 − (σ̃/ε)²) λ_max`.
//!
//! `(σ̃, ũ, ṽ, ẋ̃_r) => q̇ = Σ σ̃_i/(σ̃_i² + λ²) ṽ_i ũ_iᵀ ẋ̃_r` through the analysis' SVD.

use nalgebra::DVector;
use serde::{Deserialize, Serialize};
use singular_analysis::Svd;

use crate::error::ControllerError;
use crate::error::{non_negative, positive};
use crate::linalg::svd_apply;
use crate::solution::{Solution, Status};
use crate::task::TaskSelection;
use crate::velocity::resolved_rate::{VelocityInput, VelocityMethod};

/// Parameters of `kind = "dls_variable"`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct DlsVariableParams {
    /// λ_max (dimensionless, scaled σ units). Default 0.1 [STAND-IN, theory §6.5].
    pub lambda_max: f64,
    /// ε: damping starts when the scaled σ̃_min drops below it. Default 0.05 [STAND-IN, §6.5].
    pub epsilon: f64,
    /// Closed-loop gain K (1/s). Default 20 [STAND-IN].
    pub gain: f64,
    /// Task rows. Default `full`.
    pub task: TaskSelection,
}

impl Default for DlsVariableParams {
    fn default() -> Self {
        DlsVariableParams {
            lambda_max: 0.1,
            epsilon: 0.05,
            gain: 20.0,
            task: TaskSelection::Full,
        }
    }
}

impl DlsVariableParams {
    /// Validated constructor: `self` when every field is in range, else the error naming the
    /// first offending field.
    pub fn validated(self) -> Result<Self, ControllerError> {
        self.validate()?;
        Ok(self)
    }

    /// Checks every field.
    pub fn validate(&self) -> Result<(), ControllerError> {
        positive("lambda_max", self.lambda_max)?;
        positive("epsilon", self.epsilon)?;
        non_negative("gain", self.gain)?;
        Ok(())
    }

    /// Validated constructor (gain 20, task `full`).
    pub fn new(lambda_max: f64, epsilon: f64) -> Result<Self, ControllerError> {
        let p = DlsVariableParams {
            lambda_max,
            epsilon,
            ..Default::default()
        };
        p.validate()?;
        Ok(p)
    }
}

/// `σ̂_min => λ²` of theory §8 (the λ² form).
pub fn damping_squared(sigma_min: f64, lambda_max: f64, epsilon: f64) -> f64 {
    if sigma_min >= epsilon {
        0.0
    } else {
        let r = sigma_min / epsilon;
        (1.0 - r * r) * lambda_max * lambda_max
    }
}

/// `(SVD of J̃, ẋ̃, λ²) => q̇ = Σ σ̃_i/(σ̃_i² + λ²) ṽ_i ũ_iᵀ ẋ̃` (σ̃_i = 0 modes dropped when λ = 0).
pub fn solve(svd: &Svd, xdot_scaled: &DVector<f64>, lambda_sq: f64, qd: &mut DVector<f64>) {
    svd_apply(
        svd,
        |_, s| {
            let d = s * s + lambda_sq;
            if d > 0.0 {
                s / d
            } else {
                0.0
            }
        },
        xdot_scaled,
        qd,
    );
}

/// The `dls_variable` method.
#[derive(Debug, Clone)]
pub struct DlsVariable {
    /// Parameters.
    pub params: DlsVariableParams,
}

impl VelocityMethod for DlsVariable {
    const KIND: &'static str = "dls_variable";

    fn gain(&self) -> f64 {
        self.params.gain
    }

    fn solve(&mut self, input: &VelocityInput<'_>, sol: &mut Solution) {
        let smin = input.report.sigma_min_scaled;
        let l2 = damping_squared(smin, self.params.lambda_max, self.params.epsilon);
        solve(
            &input.report.scaled,
            input.xdot_scaled,
            l2,
            &mut sol.command,
        );
        sol.status = if l2 > 0.0 {
            Status::NearSingular
        } else {
            Status::Tracking
        };
        sol.diagnostics.damping = l2.sqrt();
        sol.diagnostics.sigma_used = smin;
    }
}
