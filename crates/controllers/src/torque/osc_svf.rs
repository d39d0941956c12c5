//! Type-I baseline of the type-II paper (IJARS 2019): OSC on the singular-value-filtered Jacobian (theory §9).
//!
//! `J̃_f = Ũ h(Σ̃) Ṽᵀ` (h of [`crate::velocity::svf::filter`], so every singular value is ≥ σ0) replaces
//! J̃ in the OSC law, i.e. OSC of the "filtered arm": `Λ̃_f = (J̃_f M⁻¹ J̃_fᵀ)⁻¹` (Cholesky;
//! well conditioned by construction) and `τ = J̃_fᵀ Λ̃_f W(F* − J̇q̇) + b + g`. The resulting task
//! acceleration of the real arm is exactly `J̃ M⁻¹ J̃_fᵀ Λ̃_f F̃* = Ũ diag(σ̃_i/h(σ̃_i)) Ũᵀ F̃*`,
//! the torque-level analogue of the velocity filter `ẋ = J̃ J̃_f⁺ ẋ̃_d`: identical to OSC for
//! σ̃ ≫ σ0, smoothly vanishing gain along a vanishing direction.
//!
//! Alternative tried (mapping the force by the true J̃, `τ = J̃ᵀ Λ̃_f F̃`, the literal "J_f
//! wherever inverted"): its task acceleration is only approximately filtered (coupled through
//! ṼᵀM⁻¹Ṽ) and on scenario B with the 5 cm overshoot it lost the arm (RMS 0.13 m vs 0.05 m).

use nalgebra::{DMatrix, DVector};
use serde::{Deserialize, Serialize};
use singular_analysis::{Svd, TaskSpace};
use singular_model::RobotModel;

use crate::controller::{Controller, StepContext};
use crate::error::positive;
use crate::error::ControllerError;
use crate::solution::{CommandKind, Solution};
use crate::torque::gains::{HasGains, OscGains};
use crate::torque::osc::{solve, LambdaInverse, OscParams, TorqueCommon};
use crate::velocity::resolved_rate::region_status;
use crate::velocity::svf::filter;

/// Parameters of `kind = "osc_svf"`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct OscSvfParams {
    /// Shape factor ν. Default 10 [theory §9 / §6.5].
    pub nu: f64,
    /// Minimum singular value σ0 (scaled σ units). Default 0.005 [§9 / §6.5].
    pub sigma0: f64,
    /// Task-space PD gains (`[gains]`).
    pub gains: OscGains,
    /// Joint damping of the null-space torque (N·m·s/rad). Default 0.
    pub null_damping: f64,
    /// Relative eigenvalue floor of the pseudo-inverse of Λ⁻¹. Default 1e-10.
    pub eigen_tolerance: f64,
    /// Task rows. Default `full`.
    pub task: crate::task::TaskSelection,
}

impl Default for OscSvfParams {
    fn default() -> Self {
        OscSvfParams {
            nu: 10.0,
            sigma0: 0.005,
            gains: OscGains::default(),
            null_damping: 0.0,
            eigen_tolerance: 1e-10,
            task: crate::task::TaskSelection::Full,
        }
    }
}

impl HasGains for OscSvfParams {
    fn gains_mut(&mut self) -> &mut OscGains {
        &mut self.gains
    }
}

impl OscSvfParams {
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
        crate::velocity::svf::SvfParams {
            nu: self.nu,
            sigma0: self.sigma0,
            ..Default::default()
        }
        .validate()?;
        positive("nu", self.nu)?;
        self.osc().validate()
    }
}

/// `(SVD of J̃) => J̃_f = Ũ h(Σ̃) Ṽᵀ` (m×n).
pub fn filtered_jacobian(svd: &Svd, nu: f64, sigma0: f64, out: &mut DMatrix<f64>) {
    let m = svd.u.nrows().min(out.nrows());
    let n = svd.v.nrows().min(out.ncols());
    let k = svd.sigma.len().min(svd.u.ncols()).min(svd.v.ncols());
    out.fill(0.0);
    for i in 0..k {
        let h = filter(svd.sigma[i], nu, sigma0);
        for r in 0..m {
            let ur = svd.u[(r, i)] * h;
            for c in 0..n {
                out[(r, c)] += ur * svd.v[(c, i)];
            }
        }
    }
}

/// The `osc_svf` controller.
#[derive(Debug, Clone)]
pub struct OscSvf {
    /// Parameters.
    pub params: OscSvfParams,
    common: TorqueCommon,
    j_filtered: DMatrix<f64>,
    tau0: DVector<f64>,
}

impl OscSvf {
    /// Builds for `model`.
    pub fn new(model: &RobotModel, params: OscSvfParams) -> Result<Self, ControllerError> {
        params.validate()?;
        let common = TorqueCommon::new(model, params.task.task_space())?;
        let j_filtered = DMatrix::zeros(common.map.dim(), model.dof());
        Ok(OscSvf {
            params,
            common,
            j_filtered,
            tau0: DVector::zeros(model.dof()),
        })
    }
}

impl Controller for OscSvf {
    fn kind(&self) -> &'static str {
        "osc_svf"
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
        let svd = &ctx.analysis.report.scaled;
        filtered_jacobian(
            svd,
            self.params.nu,
            self.params.sigma0,
            &mut self.j_filtered,
        );
        for (t, v) in self.tau0.iter_mut().zip(ctx.kin.qd.iter()) {
            *t = -self.params.null_damping * v;
        }
        let c = &mut self.common;
        let m = c.map.dim();
        // OSC of the filtered Jacobian: Λ̃_f = (J̃_f M⁻¹ J̃_fᵀ)⁻¹, τ = J̃_fᵀ Λ̃_f a + b + g
        let info = solve(
            &self.j_filtered,
            m,
            &c.dynamics.chol,
            &c.bias,
            &a,
            LambdaInverse::Cholesky,
            (self.params.null_damping > 0.0).then_some(&self.tau0),
            &mut c.ws,
            &mut c.sol.command,
        );
        c.sol.status = region_status(&ctx.analysis.report);
        let smin = ctx.analysis.report.sigma_min_scaled;
        c.sol.diagnostics.filter = filter(smin, self.params.nu, self.params.sigma0);
        c.sol.diagnostics.task_rank = info.rank;
        c.sol.diagnostics.null_torque_norm = info.null_torque_norm;
        c.finish(&ctx.kin.qd);
        &c.sol
    }
    fn solution(&self) -> &Solution {
        &self.common.sol
    }
}
