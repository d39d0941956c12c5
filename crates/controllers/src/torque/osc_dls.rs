//! Type-I baseline of the type-II paper (IJARS 2019): OSC with DLS damping of Λ⁻¹ (theory §8, last item \[REC\]).
//!
//! `Λ̃⁻¹ = J̃ M⁻¹ J̃ᵀ = Q diag(e) Qᵀ  =>  Λ̃_λ = Q diag(e_i/(e_i² + λ²)) Qᵀ`,
//! `τ = J̃ᵀ Λ̃_λ W(F* − J̇q̇) + b + g`, so the task acceleration is `Q diag(e²/(e² + λ²)) Qᵀ F̃*`.
//! λ follows the variable law of theory §8 on the scaled σ̃_min (the λ² form):
//! `λ² = (1 − (σ̃_min/ε)²) λ_max²` below ε, 0 above. λ is in the units of the eigenvalues of
//! the scaled Λ̃⁻¹ (1/(kg·m²) for revolute joints).

use nalgebra::DVector;
use serde::{Deserialize, Serialize};
use singular_analysis::TaskSpace;
use singular_model::RobotModel;

use crate::controller::{Controller, StepContext};
use crate::error::positive;
use crate::error::ControllerError;
use crate::solution::{CommandKind, Solution, Status};
use crate::torque::gains::{HasGains, OscGains};
use crate::torque::osc::{solve, LambdaInverse, OscParams, TorqueCommon};
use crate::velocity::dls_variable::damping_squared;

/// Parameters of `kind = "osc_dls"`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct OscDlsParams {
    /// λ_max (units of the Λ̃⁻¹ eigenvalues). Default 0.1 [STAND-IN, theory §6.5].
    pub lambda_max: f64,
    /// ε on the scaled σ̃_min. Default 0.05 [STAND-IN, §6.5].
    pub epsilon: f64,
    /// Task-space PD gains (`[gains]`).
    pub gains: OscGains,
    /// Joint damping of the null-space torque (N·m·s/rad). Default 0.
    pub null_damping: f64,
    /// Relative eigenvalue floor of the pseudo-inverse of Λ⁻¹. Default 1e-10.
    pub eigen_tolerance: f64,
    /// Task rows. Default `full`.
    pub task: crate::task::TaskSelection,
}

impl Default for OscDlsParams {
    fn default() -> Self {
        OscDlsParams {
            lambda_max: 0.1,
            epsilon: 0.05,
            gains: OscGains::default(),
            null_damping: 0.0,
            eigen_tolerance: 1e-10,
            task: crate::task::TaskSelection::Full,
        }
    }
}

impl HasGains for OscDlsParams {
    fn gains_mut(&mut self) -> &mut OscGains {
        &mut self.gains
    }
}

impl OscDlsParams {
    /// Validated constructor: `self` when every field is in range, else the error naming the
    /// first offending field.
    pub fn validated(self) -> Result<Self, ControllerError> {
        self.validate()?;
        Ok(self)
    }

    /// The OSC gains part.
    pub fn osc(&self) -> OscParams {
        OscParams {
            gains: self.gains,
            null_damping: self.null_damping,
            eigen_tolerance: self.eigen_tolerance,
            task: self.task,
        }
    }

    /// Checks every field.
    pub fn validate(&self) -> Result<(), ControllerError> {
        positive("lambda_max", self.lambda_max)?;
        positive("epsilon", self.epsilon)?;
        self.osc().validate()
    }
}

/// The `osc_dls` controller.
#[derive(Debug, Clone)]
pub struct OscDls {
    /// Parameters.
    pub params: OscDlsParams,
    common: TorqueCommon,
    tau0: DVector<f64>,
}

impl OscDls {
    /// Builds for `model`.
    pub fn new(model: &RobotModel, params: OscDlsParams) -> Result<Self, ControllerError> {
        params.validate()?;
        Ok(OscDls {
            params,
            common: TorqueCommon::new(model, params.task.task_space())?,
            tau0: DVector::zeros(model.dof()),
        })
    }
}

impl Controller for OscDls {
    fn kind(&self) -> &'static str {
        "osc_dls"
    }
    fn command_kind(&self) -> CommandKind {
        CommandKind::JointTorque
    }
    fn task(&self) -> TaskSpace {
        self.common.map.space()
    }
    fn reset(&mut self) {
        self.common.sol.command.fill(0.0);
        self.common.sol.begin();
    }
    fn step(&mut self, ctx: &StepContext<'_>) -> &Solution {
        let (kp, kv) = self.params.gains.per_row();
        let Some(prep) = self.common.prepare(ctx, &kp, &kv) else {
            return &self.common.sol;
        };
        let a = self
            .common
            .scaled_task(&(prep.fstar - prep.jdqd), prep.length);
        let smin = ctx.analysis.report.sigma_min_scaled;
        let l2 = damping_squared(smin, self.params.lambda_max, self.params.epsilon);
        for (t, v) in self.tau0.iter_mut().zip(ctx.kin.qd.iter()) {
            *t = -self.params.null_damping * v;
        }
        let c = &mut self.common;
        let m = c.map.dim();
        let law = if l2 > 0.0 {
            LambdaInverse::Damped { lambda_sq: l2 }
        } else {
            LambdaInverse::Pseudo {
                rel_tol: self.params.eigen_tolerance,
            }
        };
        let info = solve(
            &c.j_scaled,
            m,
            &c.dynamics.chol,
            &c.bias,
            &a,
            law,
            (self.params.null_damping > 0.0).then_some(&self.tau0),
            &mut c.ws,
            &mut c.sol.command,
        );
        c.sol.status = if l2 > 0.0 {
            Status::NearSingular
        } else {
            Status::Tracking
        };
        c.sol.diagnostics.damping = l2.sqrt();
        c.sol.diagnostics.task_rank = info.rank;
        c.sol.diagnostics.null_torque_norm = info.null_torque_norm;
        c.sol.diagnostics.filter = info.e_min;
        c.finish(&ctx.kin.qd);
        &c.sol
    }
    fn solution(&self) -> &Solution {
        &self.common.sol
    }
}
