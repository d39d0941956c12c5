//! Selective damping of the smallest mode (numerical filtering, theory §8):
//! `q̇ = Σ_{i<n} ṽ_i ũ_iᵀ ẋ̃/σ̃_i + ṽ_n σ̃_n/(σ̃_n² + λ²) ũ_nᵀ ẋ̃`, λ² from the variable law
//! (the λ² form of `dls_variable`).
//!
//! With `all_small_modes` every mode with σ̃_i < ε gets its own `λ_i² = (1 − (σ̃_i/ε)²) λ_max²`
//! (useful at multiply singular poses such as the NTU arm's q = 0, rank 3).

use nalgebra::DVector;
use serde::{Deserialize, Serialize};
use singular_analysis::Svd;

use crate::error::ControllerError;
use crate::error::{non_negative, positive};
use crate::linalg::svd_apply;
use crate::solution::{Solution, Status};
use crate::task::TaskSelection;
use crate::velocity::dls_variable::damping_squared;
use crate::velocity::resolved_rate::{VelocityInput, VelocityMethod};

/// Parameters of `kind = "dls_selective"`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct DlsSelectiveParams {
    /// λ_max (scaled σ units). Default 0.1 [STAND-IN, theory §6.5].
    pub lambda_max: f64,
    /// ε (scaled σ). Default 0.05 [STAND-IN, §6.5].
    pub epsilon: f64,
    /// Damp every mode below ε, not only the smallest. Default false (theory §8 form).
    pub all_small_modes: bool,
    /// Closed-loop gain K (1/s). Default 20 [STAND-IN].
    pub gain: f64,
    /// Task rows. Default `full`.
    pub task: TaskSelection,
}

impl Default for DlsSelectiveParams {
    fn default() -> Self {
        DlsSelectiveParams {
            lambda_max: 0.1,
            epsilon: 0.05,
            all_small_modes: false,
            gain: 20.0,
            task: TaskSelection::Full,
        }
    }
}

impl DlsSelectiveParams {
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
}

/// `(SVD of J̃, ẋ̃) => q̇` with only the smallest mode (or every mode below ε) damped.
/// Returns the largest λ applied. Undamped modes with σ̃ = 0 are dropped.
pub fn solve(
    svd: &Svd,
    xdot_scaled: &DVector<f64>,
    params: &DlsSelectiveParams,
    qd: &mut DVector<f64>,
) -> f64 {
    let k = svd.sigma.len();
    let last = k.saturating_sub(1);
    let mut lmax = 0.0f64;
    for (i, &s) in svd.sigma.iter().enumerate() {
        if i == last || params.all_small_modes {
            lmax = lmax.max(damping_squared(s, params.lambda_max, params.epsilon));
        }
    }
    svd_apply(
        svd,
        |i, s| {
            let l2 = if i == last || params.all_small_modes {
                damping_squared(s, params.lambda_max, params.epsilon)
            } else {
                0.0
            };
            let d = s * s + l2;
            if d > 0.0 {
                s / d
            } else {
                0.0
            }
        },
        xdot_scaled,
        qd,
    );
    lmax.sqrt()
}

/// The `dls_selective` method.
#[derive(Debug, Clone)]
pub struct DlsSelective {
    /// Parameters.
    pub params: DlsSelectiveParams,
}

impl VelocityMethod for DlsSelective {
    const KIND: &'static str = "dls_selective";

    fn gain(&self) -> f64 {
        self.params.gain
    }

    fn solve(&mut self, input: &VelocityInput<'_>, sol: &mut Solution) {
        let l = solve(
            &input.report.scaled,
            input.xdot_scaled,
            &self.params,
            &mut sol.command,
        );
        sol.status = if l > 0.0 {
            Status::NearSingular
        } else {
            Status::Tracking
        };
        sol.diagnostics.damping = l;
    }
}
