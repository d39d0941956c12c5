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
//! (DLS, [`crate::OscDls`]), or by Cholesky only where Λ⁻¹ is known to be well conditioned
//! (filtered or collapsed tasks).
//!
//! Everything works in the scaled task metric of the analysis (`J̃ = W J`, `F̃* = W F*`); Λ̃ is
//! metric-dependent, τ is not.

use nalgebra::{DMatrix, DVector, Matrix6, Vector6};
use robot_model::RobotModel;
use serde::{Deserialize, Serialize};
use singularity::TaskSpace;

use kinematics::DynamicsData;

use crate::controller::{Controller, StepContext};
use crate::error::{non_negative, positive};
use crate::gains::{HasGains, OscGains};
use crate::limits::{all_finite, clip_to_limits, JointLimitSet};
use crate::linalg::{cholesky, cholesky_solve, minv_jt, mul_j_x, sym_eigen, MAX_TASK};
use crate::resolved_rate::analysis_matches;
use crate::solution::{CommandKind, Solution, Status};
use crate::task::{tip_state, TaskMap, TaskSelection, TrackingError};
use crate::trajectory::Reference;
use crate::ControllerError;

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

    /// The textbook operational terms of the last [`solve`] (same task metric):
    /// `μ = J̄ᵀ b − Λ J̇q̇` and `p = J̄ᵀ g` (leading `rows` entries), for diagnostics and
    /// identity checks (`τ = Jᵀ(Λ F* + μ + p)` when J is square and invertible).
    pub fn operational_terms(
        &self,
        b: &DVector<f64>,
        g: &DVector<f64>,
        jdqd: &Vector6<f64>,
    ) -> (Vector6<f64>, Vector6<f64>) {
        let k = self.rows;
        let n = self.minv_jt.nrows();
        debug_assert!(
            b.len() == n && g.len() == n,
            "b and g have one entry per joint"
        );
        // J̄ᵀ x = Λ (M⁻¹Jᵀ)ᵀ x
        let (mut jb, mut jg) = (Vector6::<f64>::zeros(), Vector6::<f64>::zeros());
        for r in 0..k {
            for c in 0..n {
                jb[r] += self.minv_jt[(c, r)] * b[c];
                jg[r] += self.minv_jt[(c, r)] * g[c];
            }
            jb[r] -= jdqd[r];
        }
        let (mut mu, mut p) = (Vector6::<f64>::zeros(), Vector6::<f64>::zeros());
        for r in 0..k {
            for c in 0..k {
                mu[r] += self.lambda[(r, c)] * jb[c];
                p[r] += self.lambda[(r, c)] * jg[c];
            }
        }
        (mu, p)
    }

    /// `J̄ = M⁻¹ Jᵀ Λ` (n×rows) of the last [`solve`] into `out` (n×m, leading columns).
    pub fn dynamically_consistent_inverse(&self, out: &mut DMatrix<f64>) {
        let k = self.rows;
        let n = self.minv_jt.nrows().min(out.nrows());
        for r in 0..n {
            for c in 0..k.min(out.ncols()) {
                let mut s = 0.0;
                for p in 0..k {
                    s += self.minv_jt[(r, p)] * self.lambda[(p, c)];
                }
                out[(r, c)] = s;
            }
        }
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
    let gain = |e: f64| -> f64 {
        match law {
            LambdaInverse::Damped { lambda_sq } => {
                let d = e * e + lambda_sq;
                if e > 0.0 && d > 0.0 {
                    e / d
                } else {
                    0.0
                }
            }
            LambdaInverse::Pseudo { rel_tol } => {
                if e > rel_tol * e_max && e > 0.0 {
                    1.0 / e
                } else {
                    0.0
                }
            }
            LambdaInverse::Cholesky => {
                if e > 1e-12 * e_max && e > 0.0 {
                    1.0 / e
                } else {
                    0.0
                }
            }
        }
    };
    let mut f = [0.0f64; 6];
    for i in 0..k {
        f[i] = gain(ws.eigenvalues[i]);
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
        kinematics::cholesky_solve_in_place(chol_m, &mut ws.scratch);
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

/// Fixed-size 6×6 path of [`solve`] (nalgebra stack matrices): `A = L⁻¹ Jᵀ`, `Λ⁻¹ = Aᵀ A`,
/// `M⁻¹ Jᵀ = L⁻ᵀ A`; Λ by Cholesky where Λ⁻¹ is well conditioned, the damped law by the
/// Cholesky of `Λ⁻² + λ² I` (`Λ_λ = (Λ⁻² + λ²I)⁻¹ Λ⁻¹ = Q diag(e/(e² + λ²)) Qᵀ`), and the
/// eigen-decomposition only for the pseudo-inverse of an ill-conditioned Λ⁻¹.
#[allow(clippy::too_many_arguments)]
fn solve6(
    j: &DMatrix<f64>,
    chol_m: &DMatrix<f64>,
    joint_bias: &DVector<f64>,
    task_accel: &Vector6<f64>,
    law: LambdaInverse,
    tau0: Option<&DVector<f64>>,
    ws: &mut OscWorkspace,
    tau: &mut DVector<f64>,
) -> OscInfo {
    let mut info = OscInfo::default();
    ws.rows = 6;
    let jm = Matrix6::from_column_slice(j.as_slice());
    let l = Matrix6::from_column_slice(chol_m.as_slice()).lower_triangle();
    let jt = jm.transpose();
    let Some(a) = l.solve_lower_triangular(&jt) else {
        tau.fill(0.0);
        return info;
    };
    let lam_inv = a.transpose() * a;
    ws.lambda_inv = lam_inv;
    let full = ws.full_outputs || tau0.is_some();
    if full {
        if let Some(minv_jt) = l.transpose().solve_upper_triangular(&a) {
            for c in 0..6 {
                for r in 0..6 {
                    ws.minv_jt[(r, c)] = minv_jt[(r, c)];
                }
            }
        }
    }
    // fast path: Λ a by one Cholesky solve, Λ itself not formed
    if !full {
        let direct = match law {
            LambdaInverse::Cholesky => {
                nalgebra::Cholesky::new(lam_inv).map(|ch| ch.solve(task_accel))
            }
            LambdaInverse::Damped { lambda_sq } => {
                nalgebra::Cholesky::new(lam_inv * lam_inv + Matrix6::identity() * lambda_sq)
                    .map(|ch| ch.solve(&(lam_inv * task_accel)))
            }
            // well-conditioned Λ⁻¹ (smallest pivot² far above the floor): the pseudo-inverse is
            // the inverse
            LambdaInverse::Pseudo { rel_tol } => nalgebra::Cholesky::new(lam_inv).and_then(|ch| {
                let lf = ch.l_dirty();
                let max_diag = (0..6).map(|i| lam_inv[(i, i)]).fold(0.0, f64::max);
                let pmin = (0..6)
                    .map(|i| lf[(i, i)] * lf[(i, i)])
                    .fold(f64::INFINITY, f64::min);
                (pmin > 1e4 * rel_tol.max(1e-16) * max_diag).then(|| ch.solve(task_accel))
            }),
        };
        if let Some(y) = direct {
            info.rank = 6;
            let t = jt * y + Vector6::from_column_slice(joint_bias.as_slice());
            tau.copy_from_slice(t.as_slice());
            return info;
        }
    }
    let max_diag = (0..6).map(|i| lam_inv[(i, i)]).fold(0.0, f64::max);
    let chol_lambda = |m: &Matrix6<f64>, info: &mut OscInfo| -> Option<Matrix6<f64>> {
        let ch = nalgebra::Cholesky::new(*m)?;
        let lf = ch.l_dirty();
        info.e_min = (0..6)
            .map(|i| lf[(i, i)] * lf[(i, i)])
            .fold(f64::INFINITY, f64::min);
        Some(ch.inverse())
    };
    let lambda = match law {
        LambdaInverse::Cholesky => chol_lambda(&lam_inv, &mut info).inspect(|_x| {
            info.rank = 6;
        }),
        LambdaInverse::Pseudo { rel_tol } => match chol_lambda(&lam_inv, &mut info) {
            // well conditioned: plain inverse (pivots ≥ a safe multiple of the floor)
            Some(x) if info.e_min > 1e4 * rel_tol.max(1e-16) * max_diag => {
                info.rank = 6;
                Some(x)
            }
            _ => None,
        },
        LambdaInverse::Damped { lambda_sq } => {
            let s = lam_inv * lam_inv + Matrix6::identity() * lambda_sq;
            nalgebra::Cholesky::new(s).map(|ch| {
                info.rank = 6;
                ch.solve(&lam_inv)
            })
        }
    };
    let lambda = match lambda {
        Some(x) => x,
        None => {
            info.fell_back = true;
            let eig = nalgebra::SymmetricEigen::new(lam_inv);
            let e_max = eig.eigenvalues.iter().copied().fold(0.0, f64::max);
            let tol = match law {
                LambdaInverse::Pseudo { rel_tol } => rel_tol,
                _ => 1e-12,
            };
            let mut f = Vector6::zeros();
            let mut rank = 0;
            let mut e_min = f64::INFINITY;
            for i in 0..6 {
                let e = eig.eigenvalues[i];
                e_min = e_min.min(e);
                f[i] = match law {
                    LambdaInverse::Damped { lambda_sq } => {
                        let d = e * e + lambda_sq;
                        if e > 0.0 && d > 0.0 {
                            e / d
                        } else {
                            0.0
                        }
                    }
                    _ => {
                        if e > tol * e_max && e > 0.0 {
                            1.0 / e
                        } else {
                            0.0
                        }
                    }
                };
                if f[i] > 0.0 {
                    rank += 1;
                }
            }
            info.rank = rank;
            info.e_min = e_min;
            eig.eigenvectors * Matrix6::from_diagonal(&f) * eig.eigenvectors.transpose()
        }
    };
    ws.lambda = lambda;
    let y = lambda * task_accel;
    let bias = Vector6::from_column_slice(joint_bias.as_slice());
    let mut t = jt * y + bias;
    if let Some(t0) = tau0 {
        let t0v = Vector6::from_column_slice(t0.as_slice());
        // Nᵀ τ_0 = τ_0 − Jᵀ Λ J M⁻¹ τ_0, with M⁻¹ τ_0 = L⁻ᵀ L⁻¹ τ_0
        if let Some(z) = l
            .solve_lower_triangular(&t0v)
            .and_then(|z| l.transpose().solve_upper_triangular(&z))
        {
            let proj = t0v - jt * (lambda * (jm * z));
            info.null_torque_norm = proj.norm();
            t += proj;
        }
    }
    tau.copy_from_slice(t.as_slice());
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

/// Gain of the joint-velocity barrier of the torque controllers (N·m·s/rad). [STAND-IN]
pub const VELOCITY_GUARD_GAIN: f64 = 2.0;

/// Joint-space plumbing shared by the torque controllers: dynamics of the state, task
/// Jacobians, the OSC workspace, limits and the solution.
#[derive(Debug, Clone)]
pub(crate) struct TorqueCommon {
    pub map: TaskMap,
    pub limits: JointLimitSet,
    pub dynamics: DynamicsData,
    pub j_raw: DMatrix<f64>,
    pub j_scaled: DMatrix<f64>,
    pub bias: DVector<f64>,
    pub ws: OscWorkspace,
    pub sol: Solution,
}

/// One prepared step: `F*`, `J̇q̇` and the length used.
pub(crate) struct Prepared {
    /// `F*` (6, world).
    pub fstar: Vector6<f64>,
    /// `J̇q̇` (6, world).
    pub jdqd: Vector6<f64>,
    pub length: f64,
    /// The reference sampled at t.
    pub reference: Reference,
    /// The tracking error against it.
    pub error: TrackingError,
}

impl TorqueCommon {
    pub fn new(model: &RobotModel, task: TaskSpace) -> Result<Self, ControllerError> {
        let map = TaskMap::new(task);
        let (m, n) = (map.dim(), model.dof());
        if m == 0 || n == 0 {
            return Err(ControllerError::Unsupported {
                reason: format!("task dimension {m}, dof {n}"),
            });
        }
        Ok(TorqueCommon {
            map,
            limits: JointLimitSet::from_model(model),
            dynamics: DynamicsData::new(model),
            j_raw: DMatrix::zeros(m, n),
            j_scaled: DMatrix::zeros(m, n),
            bias: DVector::zeros(n),
            ws: OscWorkspace {
                full_outputs: false,
                ..OscWorkspace::new(n)
            },
            sol: Solution::new(n, CommandKind::JointTorque),
        })
    }

    /// `(q, q̇) => (M, chol M, b, g, J, J̃, e, F*)`. Returns `None` (and marks the solution
    /// invalid) when the inputs are unusable.
    pub fn prepare(
        &mut self,
        ctx: &StepContext<'_>,
        k_p: &Vector6<f64>,
        k_v: &Vector6<f64>,
    ) -> Option<Prepared> {
        self.sol.begin();
        let length = ctx.analysis_params.length();
        self.map.jacobian(&ctx.kin.jacobian, None, &mut self.j_raw);
        self.map
            .jacobian(&ctx.kin.jacobian, Some(length), &mut self.j_scaled);
        if !(length > 0.0)
            || !analysis_matches(ctx, &self.map, &self.j_raw)
            || !all_finite(&ctx.kin.qd)
            || !all_finite(&ctx.kin.q)
        {
            self.sol.set_invalid();
            return None;
        }
        kinematics::mass_matrix(ctx.model, ctx.kin, &mut self.dynamics);
        kinematics::coriolis_and_gravity(ctx.model, ctx.kin, &mut self.dynamics, &ctx.kin.qd);
        if kinematics::cholesky_factor(&mut self.dynamics).is_err() {
            self.sol.set_invalid();
            return None;
        }
        for i in 0..self.bias.len() {
            self.bias[i] = self.dynamics.coriolis[i] + self.dynamics.gravity[i];
        }
        let reference = ctx.goal.sample(ctx.t);
        let (p, rot, twist) = tip_state(ctx.kin);
        let error = TrackingError::new(&p, &rot, &twist, &reference);
        let fstar = task_acceleration(&reference, &error, k_p, k_v);
        let rep = &ctx.analysis.report;
        let d = &mut self.sol.diagnostics;
        d.region = rep.classification.region;
        d.boundary_indicator = rep.classification.boundary_indicator;
        d.sigma_used = rep.sigma_min_scaled;
        let (ep, eo) = error.task_norms(&self.map);
        d.position_error = ep;
        d.orientation_error = eo;
        Some(Prepared {
            fstar,
            jdqd: ctx.kin.bias_acceleration,
            length,
            reference,
            error,
        })
    }

    /// `W (v6)` restricted to the task rows, as a 6-vector with the leading m entries used.
    pub fn scaled_task(&self, v: &Vector6<f64>, length: f64) -> Vector6<f64> {
        let mut out = Vector6::zeros();
        for (i, &r) in self.map.rows().iter().enumerate() {
            out[i] = v[r] * self.map.weight(i, length);
        }
        out
    }

    /// Velocity guard, torque limits and health; sets `Saturated` on a `Tracking` status.
    ///
    /// A torque controller cannot command a velocity, so the joint velocity limits are enforced
    /// by a viscous barrier: beyond `|q̇_i| > v_i` the torque `−k_g (|q̇_i| − v_i) sign q̇_i` is
    /// added (k_g = [`VELOCITY_GUARD_GAIN`]), then torques are clipped to the effort limits.
    pub fn finish(&mut self, qd: &DVector<f64>) {
        if !all_finite(&self.sol.command) {
            self.sol.set_invalid();
            return;
        }
        let mut guarded = false;
        for ((t, v), lim) in self
            .sol
            .command
            .iter_mut()
            .zip(qd.iter())
            .zip(&self.limits.velocity)
        {
            let excess = v.abs() - lim;
            if excess > 0.0 {
                *t -= VELOCITY_GUARD_GAIN * excess * v.signum();
                guarded = true;
            }
        }
        if guarded {
            self.sol.diagnostics.saturated = true;
            if self.sol.status == Status::Tracking {
                self.sol.status = Status::Saturated;
            }
        }
        let s = clip_to_limits(&mut self.sol.command, &self.limits.effort);
        self.sol.diagnostics.saturation_scale = s;
        if s < 1.0 {
            self.sol.diagnostics.saturated = true;
            if self.sol.status == Status::Tracking {
                self.sol.status = Status::Saturated;
            }
        }
    }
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
        c.sol.status = crate::resolved_rate::region_status(&ctx.analysis.report);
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
