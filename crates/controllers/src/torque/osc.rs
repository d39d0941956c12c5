//! Operational-space control (Khatib 1987), theory §5.
//!
//! `(J, L = chol(M), b, g, J̇q̇, F*) => τ = Jᵀ Λ (F* − J̇q̇) + b + g + Nᵀ τ_0`, with
//! `Λ⁻¹ = J M⁻¹ Jᵀ`, `J̄ = M⁻¹ Jᵀ Λ`, `Nᵀ = I − Jᵀ J̄ᵀ`. This equals the textbook
//! `τ = Jᵀ(Λ F* + μ + p) + Nᵀ τ_0` (`μ = J̄ᵀ b − Λ J̇q̇`, `p = J̄ᵀ g`) with b and g additionally
//! compensated in joint space inside the null space (`τ_0 ← τ_0 + b + g`), which is what keeps a
//! collapsed task from sagging (theory §5 pitfall); the two are identical when J is square
//! and invertible (Nᵀ = 0).
//!
//! **Λ is never formed by inverting Λ⁻¹ near a singularity**: M⁻¹Jᵀ is solved with the
//! Cholesky factor of M, Λ⁻¹ is decomposed `Q diag(e) Qᵀ` (Jacobi, m ≤ 6), and Λ is built as
//! `Q diag(f(e)) Qᵀ` with `f = 1/e` above a relative floor (pseudo-inverse), `e/(e² + λ²)`
//! (DLS, [`crate::torque::osc_dls::OscDls`]), or by Cholesky only where Λ⁻¹ is known to be well conditioned
//! (filtered or collapsed tasks).
//!
//! Everything works in the scaled task metric of the analysis (`J̃ = W J`, `F̃* = W F*`); Λ̃ is
//! metric-dependent, τ is not.

use nalgebra::{DMatrix, DVector, Matrix6, Vector6};
use serde::{Deserialize, Serialize};
use singular_analysis::TaskSpace;
use singular_model::RobotModel;

use singular_kinematics::DynamicsData;

use crate::controller::{Controller, StepContext};
use crate::error::ControllerError;
use crate::error::{non_negative, positive};
use crate::goal::trajectory::Reference;
use crate::limits::{all_finite, clip_to_limits, JointLimitSet};
use crate::linalg::{cholesky, cholesky_solve, minv_jt, mul_j_x, sym_eigen, MAX_TASK};
use crate::solution::{CommandKind, Solution, Status};
use crate::task::{tip_state, TaskMap, TaskSelection, TrackingError};
use crate::torque::gains::{HasGains, OscGains};
use crate::velocity::resolved_rate::analysis_matches;

mod solve6;
mod torque_common;

use solve6::solve6;
pub use torque_common::VELOCITY_GUARD_GAIN;
pub(crate) use torque_common::{Prepared, TorqueCommon};

/// How Λ is obtained from Λ⁻¹ = Q diag(e) Qᵀ.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum LambdaInverse {
    /// Cholesky of Λ⁻¹ (only for well-conditioned Λ⁻¹: filtered or collapsed tasks); falls back
    /// to `Pseudo { 1e-12 }` if the factorisation fails.
    Cholesky,
    /// `f(e) = 1/e` for `e > rel_tol · e_max`, else 0.
    Pseudo {
        /// Relative eigenvalue floor.
        rel_tol: f64,
    },
    /// `f(e) = e/(e² + λ²)` (DLS on Λ⁻¹, λ in Λ⁻¹ units).
    Damped {
        /// λ².
        lambda_sq: f64,
    },
}

/// What [`solve`] reports.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct OscInfo {
    /// Smallest eigenvalue of Λ⁻¹ (task rows used).
    pub e_min: f64,
    /// Rank of Λ actually used.
    pub rank: usize,
    /// ‖Nᵀ τ_0‖ (N·m).
    pub null_torque_norm: f64,
    /// The Cholesky path failed and the pseudo-inverse was used.
    pub fell_back: bool,
}

/// Buffers of the OSC core, sized for n joints and m ≤ 6 task rows.
#[derive(Debug, Clone)]
pub struct OscWorkspace {
    /// M⁻¹ Jᵀ (n×m), valid after [`solve`] (leading `rows` columns).
    pub minv_jt: DMatrix<f64>,
    /// Λ⁻¹ = J M⁻¹ Jᵀ (leading rows×rows block).
    pub lambda_inv: Matrix6<f64>,
    /// Λ actually used (leading rows×rows block).
    pub lambda: Matrix6<f64>,
    /// Eigenvalues of Λ⁻¹ (descending; valid on the eigen paths).
    pub eigenvalues: Vector6<f64>,
    /// Eigenvectors of Λ⁻¹ (columns).
    pub eigenvectors: Matrix6<f64>,
    scratch: DVector<f64>,
    /// Rows used by the last [`solve`].
    pub rows: usize,
    /// Fill `minv_jt` and `lambda` on every solve (default true). The controllers switch it
    /// off on their hot path: the 6×6 path then only forms them when a null-space torque needs
    /// them, and solves `Λ a` directly.
    pub full_outputs: bool,
}

impl OscWorkspace {
    /// For n joints.
    pub fn new(n: usize) -> Self {
        OscWorkspace {
            minv_jt: DMatrix::zeros(n, MAX_TASK),
            lambda_inv: Matrix6::zeros(),
            lambda: Matrix6::zeros(),
            eigenvalues: Vector6::zeros(),
            eigenvectors: Matrix6::identity(),
            scratch: DVector::zeros(n),
            rows: 0,
            full_outputs: true,
        }
    }
}

/// Gain of one eigenvalue `e` of Λ⁻¹ in Λ = V diag(gain) Vᵀ, by `law` (`e_max` the largest
/// eigenvalue): `e / (e² + λ²)` damped, else `1/e` above the relative tolerance (`rel_tol` for
/// the pseudo-inverse, 1e-12 for the Cholesky law's eigen fallback) and 0 below it.
pub(crate) fn eigen_gain(law: LambdaInverse, e: f64, e_max: f64) -> f64 {
    let tol = match law {
        LambdaInverse::Damped { lambda_sq } => {
            let d = e * e + lambda_sq;
            return if e > 0.0 && d > 0.0 { e / d } else { 0.0 };
        }
        LambdaInverse::Pseudo { rel_tol } => rel_tol,
        LambdaInverse::Cholesky => 1e-12,
    };
    if e > tol * e_max && e > 0.0 {
        1.0 / e
    } else {
        0.0
    }
}

/// Builds Λ (leading k×k of `ws.lambda`) from `ws.lambda_inv` by `law`.
fn build_lambda(ws: &mut OscWorkspace, k: usize, law: LambdaInverse, info: &mut OscInfo) {
    let k = k.min(MAX_TASK);
    if let LambdaInverse::Cholesky = law {
        let mut l = ws.lambda_inv;
        if cholesky(&mut l, k) {
            for c in 0..k {
                let mut e = Vector6::zeros();
                e[c] = 1.0;
                cholesky_solve(&l, k, &mut e);
                for r in 0..k {
                    ws.lambda[(r, c)] = e[r];
                }
            }
            // e_min from the factor diagonal is not an eigenvalue; report the smallest pivot²
            info.e_min = (0..k)
                .map(|i| l[(i, i)] * l[(i, i)])
                .fold(f64::INFINITY, f64::min);
            info.rank = k;
            return;
        }
        info.fell_back = true;
    }
    sym_eigen(&ws.lambda_inv, k, &mut ws.eigenvalues, &mut ws.eigenvectors);
    let e_max = if k > 0 {
        ws.eigenvalues[0].max(0.0)
    } else {
        0.0
    };
    info.e_min = if k > 0 { ws.eigenvalues[k - 1] } else { 0.0 };
    let mut rank = 0;
    let mut f = [0.0f64; 6];
    for i in 0..k {
        f[i] = eigen_gain(law, ws.eigenvalues[i], e_max);
        if f[i] > 0.0 {
            rank += 1;
        }
    }
    for r in 0..k {
        for c in 0..k {
            let mut s = 0.0;
            for i in 0..k {
                s += ws.eigenvectors[(r, i)] * f[i] * ws.eigenvectors[(c, i)];
            }
            ws.lambda[(r, c)] = s;
        }
    }
    info.rank = rank;
}

/// `(J, chol M, b + g, F* − J̇q̇, τ_0) => τ = Jᵀ Λ (F* − J̇q̇) + b + g + Nᵀ τ_0`: the OSC core
/// over plain matrices.
///
/// * `j`: task Jacobian, leading `rows` rows used (m×n; scaled or raw, consistent with
///   `task_accel`);
/// * `chol_m`: lower Cholesky factor of M (n×n, `DynamicsData::chol`);
/// * `joint_bias`: `b + g` (n), compensated in joint space;
/// * `task_accel`: `F* − J̇q̇` in the same task metric (leading `rows` entries);
/// * `tau0`: optional null-space torque τ_0 (projected by `Nᵀ = I − Jᵀ J̄ᵀ`);
/// * writes `tau` (n). Never allocates.
#[allow(clippy::too_many_arguments)]
pub fn solve(
    j: &DMatrix<f64>,
    rows: usize,
    chol_m: &DMatrix<f64>,
    joint_bias: &DVector<f64>,
    task_accel: &Vector6<f64>,
    law: LambdaInverse,
    tau0: Option<&DVector<f64>>,
    ws: &mut OscWorkspace,
    tau: &mut DVector<f64>,
) -> OscInfo {
    let (k, n) = (rows, j.ncols());
    debug_assert!(k <= j.nrows() && k <= MAX_TASK, "rows");
    debug_assert_eq!(tau.len(), n, "τ buffer");
    debug_assert_eq!(joint_bias.len(), n, "b + g");
    let exact6 = k == 6
        && j.nrows() == 6
        && j.ncols() == 6
        && tau.len() == 6
        && joint_bias.len() == 6
        && chol_m.nrows() == 6
        && chol_m.ncols() == 6
        && ws.minv_jt.nrows() == 6
        && tau0.is_none_or(|t| t.len() == 6);
    if exact6 {
        return solve6(j, chol_m, joint_bias, task_accel, law, tau0, ws, tau);
    }
    let mut info = OscInfo::default();
    ws.rows = k;
    // M⁻¹ Jᵀ and Λ⁻¹ = J M⁻¹ Jᵀ
    minv_jt(chol_m, j, k, &mut ws.minv_jt, &mut ws.scratch);
    mul_j_x(j, &ws.minv_jt, k, &mut ws.lambda_inv);
    build_lambda(ws, k, law, &mut info);
    // τ = Jᵀ Λ a + b + g
    let mut y = Vector6::zeros();
    for r in 0..k {
        let mut s = 0.0;
        for c in 0..k {
            s += ws.lambda[(r, c)] * task_accel[c];
        }
        y[r] = s;
    }
    for c in 0..n {
        let mut s = joint_bias[c];
        for r in 0..k {
            s += j[(r, c)] * y[r];
        }
        tau[c] = s;
    }
    // + Nᵀ τ_0 = τ_0 − Jᵀ Λ J M⁻¹ τ_0
    if let Some(t0) = tau0 {
        debug_assert_eq!(t0.len(), n, "τ_0");
        debug_assert_eq!(ws.scratch.len(), n, "scratch");
        for c in 0..n {
            ws.scratch[c] = t0[c];
        }
        singular_kinematics::cholesky_solve_in_place(chol_m, &mut ws.scratch);
        let mut w = Vector6::zeros();
        for r in 0..k {
            let mut s = 0.0;
            for c in 0..n {
                s += j[(r, c)] * ws.scratch[c];
            }
            w[r] = s;
        }
        let mut v = Vector6::zeros();
        for r in 0..k {
            let mut s = 0.0;
            for c in 0..k {
                s += ws.lambda[(r, c)] * w[c];
            }
            v[r] = s;
        }
        let mut norm2 = 0.0;
        for c in 0..n {
            let mut s = t0[c];
            for r in 0..k {
                s -= j[(r, c)] * v[r];
            }
            tau[c] += s;
            norm2 += s * s;
        }
        info.null_torque_norm = norm2.sqrt();
    }
    info
}

/// Parameters of `kind = "osc"`: the task-space gains and the null-space and Λ⁻¹ settings.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct OscParams {
    /// Task-space PD gains (`[gains]`).
    pub gains: OscGains,
    /// Joint damping K_d of the null-space torque τ_0 = −K_d q̇ (N·m·s/rad). Default 0 (a square
    /// non-redundant task has Nᵀ = 0 anyway).
    pub null_damping: f64,
    /// Relative eigenvalue floor of the pseudo-inverse of Λ⁻¹. Default 1e-10.
    pub eigen_tolerance: f64,
    /// Task rows. Default `full`.
    pub task: TaskSelection,
}

impl Default for OscParams {
    fn default() -> Self {
        OscParams {
            gains: OscGains::default(),
            null_damping: 0.0,
            eigen_tolerance: 1e-10,
            task: TaskSelection::Full,
        }
    }
}

impl HasGains for OscParams {
    fn gains_mut(&mut self) -> &mut OscGains {
        &mut self.gains
    }
}

impl OscParams {
    /// Validated constructor: `self` when every field is in range, else the error naming the
    /// first offending field.
    pub fn validated(self) -> Result<Self, ControllerError> {
        self.validate()?;
        Ok(self)
    }

    /// Checks every field.
    pub fn validate(&self) -> Result<(), ControllerError> {
        self.gains.validate()?;
        non_negative("null_damping", self.null_damping)?;
        positive("eigen_tolerance", self.eigen_tolerance)?;
        Ok(())
    }
}

/// `F* = ẍ_d + K_v (ẋ_d − ẋ) + K_p e` (6, world, linear first).
pub fn task_acceleration(
    reference: &Reference,
    err: &TrackingError,
    k_p: &Vector6<f64>,
    k_v: &Vector6<f64>,
) -> Vector6<f64> {
    reference.acceleration6() + k_v.component_mul(&err.twist) + k_p.component_mul(&err.pose)
}

/// The `osc` controller: full task, Λ by the pseudo-inverse of the eigen-decomposition of Λ⁻¹
/// (the undamped reference; near a singularity it demands very large torques, which the torque
/// limits clip).
#[derive(Debug, Clone)]
pub struct Osc {
    /// Parameters.
    pub params: OscParams,
    common: TorqueCommon,
    tau0: DVector<f64>,
}

impl Osc {
    /// Builds for `model`.
    pub fn new(model: &RobotModel, params: OscParams) -> Result<Self, ControllerError> {
        params.validate()?;
        Ok(Osc {
            params,
            common: TorqueCommon::new(model, params.task.task_space())?,
            tau0: DVector::zeros(model.dof()),
        })
    }

    /// The OSC workspace of the last step (Λ̃, M⁻¹J̃ᵀ, eigen-decomposition).
    pub fn workspace(&self) -> &OscWorkspace {
        &self.common.ws
    }
}

impl Controller for Osc {
    fn kind(&self) -> &'static str {
        "osc"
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
        for (t, v) in self.tau0.iter_mut().zip(ctx.kin.qd.iter()) {
            *t = -self.params.null_damping * v;
        }
        let c = &mut self.common;
        let m = c.map.dim();
        let info = solve(
            &c.j_scaled,
            m,
            &c.dynamics.chol,
            &c.bias,
            &a,
            LambdaInverse::Pseudo {
                rel_tol: self.params.eigen_tolerance,
            },
            (self.params.null_damping > 0.0).then_some(&self.tau0),
            &mut c.ws,
            &mut c.sol.command,
        );
        c.sol.status = crate::velocity::resolved_rate::region_status(&ctx.analysis.report);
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
