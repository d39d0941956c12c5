//! Singularity-robust inverse (Nakamura–Hanafusa 1986), theory §8:
//! `J* = J̃ᵀ (J̃ J̃ᵀ + k I)⁻¹`, `k = k0 (1 − w/w0)²` for `w < w0`, else 0, with the scaled
//! manipulability `w = √det(J̃ J̃ᵀ) = Π σ̃_i`.
//!
//! `(J̃, w, ẋ̃_r) => q̇ = J* ẋ̃_r`, solved by Cholesky.

use nalgebra::{DMatrix, DVector};
use serde::{Deserialize, Serialize};

use crate::error::ControllerError;
use crate::error::{non_negative, positive};
use crate::solution::{Solution, Status};
use crate::task::TaskSelection;
use crate::velocity::dls::damped_solve;
use crate::velocity::resolved_rate::{VelocityInput, VelocityMethod};

/// Parameters of `kind = "sr_inverse"`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SrInverseParams {
    /// k0 (dimensionless, σ̃² units). Default 0.01 [STAND-IN, theory §12 case 10].
    pub k0: f64,
    /// w0: damping starts when the scaled manipulability drops below it. Default 0.01
    /// [STAND-IN, §12 case 10].
    pub w0: f64,
    /// Closed-loop gain K (1/s). Default 20 [STAND-IN].
    pub gain: f64,
    /// Task rows. Default `full`.
    pub task: TaskSelection,
}

impl Default for SrInverseParams {
    fn default() -> Self {
        SrInverseParams {
            k0: 0.01,
            w0: 0.01,
            gain: 20.0,
            task: TaskSelection::Full,
        }
    }
}

impl SrInverseParams {
    /// Validated constructor: `self` when every field is in range, else the error naming the
    /// first offending field.
    pub fn validated(self) -> Result<Self, ControllerError> {
        self.validate()?;
        Ok(self)
    }

    /// Checks every field.
    pub fn validate(&self) -> Result<(), ControllerError> {
        positive("k0", self.k0)?;
        positive("w0", self.w0)?;
        non_negative("gain", self.gain)?;
        Ok(())
    }

    /// Validated constructor (gain 20, task `full`).
    pub fn new(k0: f64, w0: f64) -> Result<Self, ControllerError> {
        let p = SrInverseParams {
            k0,
            w0,
            ..Default::default()
        };
        p.validate()?;
        Ok(p)
    }
}

/// `w => k` of Nakamura–Hanafusa.
pub fn damping(w: f64, k0: f64, w0: f64) -> f64 {
    if w >= w0 {
        0.0
    } else {
        let r = 1.0 - w / w0;
        k0 * r * r
    }
}

/// `(J̃, ẋ̃, w, params) => q̇ = J̃ᵀ (J̃J̃ᵀ + kI)⁻¹ ẋ̃`. Returns k.
pub fn solve(
    j_scaled: &DMatrix<f64>,
    xdot_scaled: &DVector<f64>,
    w: f64,
    params: &SrInverseParams,
    qd: &mut DVector<f64>,
) -> f64 {
    let k = damping(w, params.k0, params.w0);
    if !damped_solve(j_scaled, xdot_scaled, k, qd) {
        // k = 0 and exactly singular: fall back on the k0 damping
        damped_solve(j_scaled, xdot_scaled, params.k0, qd);
        return params.k0;
    }
    k
}

/// The `sr_inverse` method.
#[derive(Debug, Clone)]
pub struct SrInverse {
    /// Parameters.
    pub params: SrInverseParams,
}

impl VelocityMethod for SrInverse {
    const KIND: &'static str = "sr_inverse";

    fn gain(&self) -> f64 {
        self.params.gain
    }

    fn solve(&mut self, input: &VelocityInput<'_>, sol: &mut Solution) {
        let w = input.report.manipulability_scaled;
        let k = solve(
            input.j_scaled,
            input.xdot_scaled,
            w,
            &self.params,
            &mut sol.command,
        );
        sol.status = if k > 0.0 {
            Status::NearSingular
        } else {
            Status::Tracking
        };
        sol.diagnostics.damping = k;
        sol.diagnostics.sigma_used = input.report.sigma_min_scaled;
    }
}
