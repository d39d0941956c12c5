//! Singular value filtering (Colomé–Torras 2015), theory §9:
//! `h(σ) = σ + 2σ0/(σ² + νσ + 2)`, `J̃_f⁺ = Σ ṽ_i ũ_iᵀ / h(σ̃_i)`.
//!
//! `(σ̃, ũ, ṽ, ẋ̃_r) => q̇ = J̃_f⁺ ẋ̃_r`. h(0) = σ0 and h ≥ σ0 when σ0ν < 2, so the gain is
//! bounded by 1/σ0 and the filtered condition number by h(σ̃_1)/σ0; h is smooth, so the output
//! is continuous everywhere (there is no switching threshold).

use nalgebra::DVector;
use serde::{Deserialize, Serialize};
use singular_analysis::Svd;

use crate::error::ControllerError;
use crate::error::{non_negative, positive};
use crate::linalg::svd_apply;
use crate::solution::Solution;
use crate::task::TaskSelection;
use crate::velocity::resolved_rate::{region_status, VelocityInput, VelocityMethod};

/// Parameters of `kind = "svf"`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SvfParams {
    /// Shape factor ν (dimensionless, larger = h hugs σ more closely). Default 10 [SRC-ish:
    /// public Colomé–Torras implementation, theory §9].
    pub nu: f64,
    /// Minimum singular value σ0 (scaled σ units). Default 0.005 [same provenance].
    pub sigma0: f64,
    /// Closed-loop gain K (1/s). Default 20 [STAND-IN].
    pub gain: f64,
    /// Task rows. Default `full`.
    pub task: TaskSelection,
}

impl Default for SvfParams {
    fn default() -> Self {
        SvfParams {
            nu: 10.0,
            sigma0: 0.005,
            gain: 20.0,
            task: TaskSelection::Full,
        }
    }
}

impl SvfParams {
    /// Validated constructor: `self` when every field is in range, else the error naming the
    /// first offending field.
    pub fn validated(self) -> Result<Self, ControllerError> {
        self.validate()?;
        Ok(self)
    }

    /// Checks every field (σ0ν < 2 is required for a monotone filter).
    pub fn validate(&self) -> Result<(), ControllerError> {
        positive("nu", self.nu)?;
        positive("sigma0", self.sigma0)?;
        if self.sigma0 * self.nu >= 2.0 {
            return Err(ControllerError::InvalidParameter {
                field: "sigma0",
                value: self.sigma0,
                reason: "sigma0 * nu must be < 2 (monotone filter, h >= sigma0)",
            });
        }
        non_negative("gain", self.gain)?;
        Ok(())
    }

    /// Validated constructor (gain 20, task `full`).
    pub fn new(nu: f64, sigma0: f64) -> Result<Self, ControllerError> {
        let p = SvfParams {
            nu,
            sigma0,
            ..Default::default()
        };
        p.validate()?;
        Ok(p)
    }
}

/// The filter `h_{ν,σ0}(σ) = σ + 2σ0/(σ² + νσ + 2)`.
#[inline]
pub fn filter(sigma: f64, nu: f64, sigma0: f64) -> f64 {
    sigma + 2.0 * sigma0 / (sigma * sigma + nu * sigma + 2.0)
}

/// `(SVD of J̃, ẋ̃) => q̇ = Σ ṽ_i ũ_iᵀ ẋ̃ / h(σ̃_i)`. Returns h(σ̃_min).
pub fn solve(
    svd: &Svd,
    xdot_scaled: &DVector<f64>,
    nu: f64,
    sigma0: f64,
    qd: &mut DVector<f64>,
) -> f64 {
    svd_apply(svd, |_, s| 1.0 / filter(s, nu, sigma0), xdot_scaled, qd);
    let smin = svd.sigma.iter().copied().fold(f64::INFINITY, f64::min);
    filter(if smin.is_finite() { smin } else { 0.0 }, nu, sigma0)
}

/// The `svf` method.
#[derive(Debug, Clone)]
pub struct Svf {
    /// Parameters.
    pub params: SvfParams,
}

impl VelocityMethod for Svf {
    const KIND: &'static str = "svf";

    fn gain(&self) -> f64 {
        self.params.gain
    }

    fn solve(&mut self, input: &VelocityInput<'_>, sol: &mut Solution) {
        let h = solve(
            &input.report.scaled,
            input.xdot_scaled,
            self.params.nu,
            self.params.sigma0,
            &mut sol.command,
        );
        sol.status = region_status(input.report);
        sol.diagnostics.filter = h;
    }
}
