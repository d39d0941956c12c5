//! The type-II paper's type-II singularity handling for 3-1-2 arms (theory §6, Table-1
//! reconstruction §6.4 \[REC\]): boundary fold-back plus internal collapsed-Jacobian OSC with a
//! null-space potential.
//!
//! Every tick `(q, q̇, J, J̇q̇, M, b, g, SVD of J̃, x_d(t)) => τ`:
//!
//! ```text
//! mode NORMAL:    boundary_indicator < ε_b               -> BOUNDARY   (boundary first)
//!                 σ̃_min < ε_i, boundary excluded          -> INTERNAL
//! NORMAL:    τ = J̃ᵀ Λ̃ W(F* − J̇q̇) + b + g                               (13),(14)
//! BOUNDARY:  x_d(t) replaced by the geometric path to x_d(t2) (t2: first time the desired
//!            elbow triangle is back to indicator ≥ fold_back_target·ε_b), saturated goal law
//!            F*_lin = −K_v(ẋ − ν ẋ_des), orientation keeps tracking R_d(t);
//!            τ = J̃1ᵀ Λ̃1 W F* + b + g (J1, Λ1 of the last NORMAL tick)  or, with
//!            boundary_jacobian = radial_collapsed, OSC on J̃ with the radial row removed;
//!            exit when indicator > h·ε_b and t ≥ t2                     (28),(30)
//! RESUMING:  NORMAL torque with F* blended from the path law to the trajectory over
//!            resume_blend seconds (no time warping, no jump)
//! INTERNAL:  J_c = U_cᵀ J̃ (σ̃_i ≥ ε_i kept), F_c = Λ_c U_cᵀ W(F* − J̇q̇),
//!            τ_0 = −k_V ∇V − K_d q̇ with V = ½ Σ_s (ũ_sᵀ d̂)² (d̂ = desired motion direction),
//!            τ = J_cᵀ F_c + N_cᵀ τ_0 + b + g; exit when σ̃_min > h·ε_i      (31)-(36)
//! ```
//!
//! Gravity and Coriolis are compensated in joint space in every mode (a collapsed task would
//! otherwise sag along its null direction). With `blend = true` the INTERNAL torque is
//! `α τ_full + (1 − α) τ_collapsed`, `α = clamp((σ̃_min − blend_low·ε_i)/((1 − blend_low) ε_i))`.
//! U̇_c is neglected in the collapsed J̇q̇ (U_c frozen for the tick).

use nalgebra::{DMatrix, DVector, Matrix6, Vector3, Vector6};
use serde::{Deserialize, Serialize};
use singular_analysis::{ArmJoints, Factor, TaskSpace};
use singular_model::RobotModel;

use crate::controller::{Controller, StepContext};
use crate::error::ControllerError;
use crate::error::{at_least_one, non_negative, positive, unit_interval};
use crate::goal::path::{saturated_goal_law, LinePath};
use crate::potential::{alignment_potential, symmetry_breaking, PotentialWorkspace};
use crate::solution::{CommandKind, Solution, Status};
use crate::task::TaskSelection;
use crate::torque::gains::{HasGains, OscGains};
use crate::torque::osc::{solve, LambdaInverse, OscParams, Prepared, TorqueCommon};
use crate::torque::osc_type2_need::{need_step, NeedParams, NeedState};

mod fold_back;
mod internal;
mod params;

use fold_back::radial_complement;
pub use params::{BoundaryJacobian, OscType2Params, Type2Variant};

/// Mode of the type-II state machine.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Type2Mode {
    /// Regular OSC.
    #[default]
    Normal,
    /// Boundary fold-back.
    Boundary,
    /// Blending back to the trajectory after a fold-back.
    Resuming,
    /// Internal: collapsed Jacobian + null-space torque.
    Internal,
}

/// The `osc_type2` controller.
#[derive(Debug, Clone)]
pub struct OscType2 {
    /// Parameters.
    pub params: OscType2Params,
    common: TorqueCommon,
    /// Shoulder, elbow and wrist joints (the spec's, else read from the arm at construction).
    joints: ArmJoints,
    rotational: Vec<bool>,
    potential: PotentialWorkspace,
    /// Current mode.
    pub mode: Type2Mode,
    j_last: DMatrix<f64>,
    have_last: bool,
    j1: DMatrix<f64>,
    lambda1: Matrix6<f64>,
    j_c: DMatrix<f64>,
    tau0: DVector<f64>,
    tau_full: DVector<f64>,
    t2: f64,
    x_goal: Vector3<f64>,
    /// The fold-back path of the current/last boundary episode (entry point → x_d(t2)).
    pub fold_back_path: LinePath,
    resume_start: f64,
    d_hat: Vector6<f64>,
    last_indicator: Option<f64>,
    need: NeedState,
}

impl OscType2 {
    /// Builds for `model`.
    pub fn new(model: &RobotModel, params: OscType2Params) -> Result<Self, ControllerError> {
        params.validate()?;
        let n = model.dof();
        let mut params = params;
        let joints = params.arm_joints(ArmJoints::for_model(model));
        (
            params.shoulder_joint,
            params.elbow_joint,
            params.wrist_joint,
        ) = (
            Some(joints.shoulder),
            Some(joints.elbow),
            Some(joints.wrist),
        );
        for (field, j) in [
            ("shoulder_joint", joints.shoulder),
            ("elbow_joint", joints.elbow),
            ("wrist_joint", joints.wrist),
        ] {
            if j >= n {
                return Err(ControllerError::InvalidParameter {
                    field,
                    value: j as f64,
                    reason: "joint index must be < dof",
                });
            }
        }
        let common = TorqueCommon::new(model, params.task.task_space())?;
        let m = common.map.dim();
        Ok(OscType2 {
            params,
            common,
            joints,
            rotational: model
                .joints()
                .iter()
                .map(|j| j.kind.is_rotational())
                .collect(),
            potential: PotentialWorkspace::new(n),
            mode: Type2Mode::Normal,
            j_last: DMatrix::zeros(m, n),
            have_last: false,
            j1: DMatrix::zeros(m, n),
            lambda1: Matrix6::zeros(),
            j_c: DMatrix::zeros(m, n),
            tau0: DVector::zeros(n),
            tau_full: DVector::zeros(n),
            t2: 0.0,
            x_goal: Vector3::zeros(),
            fold_back_path: LinePath {
                from: Vector3::zeros(),
                to: Vector3::zeros(),
            },
            resume_start: 0.0,
            d_hat: Vector6::zeros(),
            last_indicator: None,
            need: NeedState::new(
                m,
                n,
                model
                    .joints()
                    .iter()
                    .map(|j| j.kind.is_rotational())
                    .collect(),
            ),
        })
    }
}

impl Controller for OscType2 {
    fn kind(&self) -> &'static str {
        "osc_type2"
    }
    fn command_kind(&self) -> CommandKind {
        CommandKind::JointTorque
    }
    fn task(&self) -> TaskSpace {
        self.common.map.space()
    }
    fn reset(&mut self) {
        self.mode = Type2Mode::Normal;
        self.have_last = false;
        self.d_hat = Vector6::zeros();
        self.last_indicator = None;
        self.need.reset();
        self.common.sol.command.fill(0.0);
        self.common.sol.begin();
    }

    /// The tick as named stages: `prepare` (task state, F*, J̇q̇) → the need law, or →
    /// `next_mode` → the mode's torque (`normal_torque`, `boundary_torque`,
    /// `internal_mode_torque`) → `finish` (limits, stops, diagnostics).
    fn step(&mut self, ctx: &StepContext<'_>) -> &Solution {
        let (kp, kv) = self.params.gains.per_row();
        let Some(prep) = self.common.prepare(ctx, &kp, &kv) else {
            return &self.common.sol;
        };
        if self.params.variant == Type2Variant::Need {
            self.need_tick(ctx, &prep, kp, kv);
        } else {
            let next = self.next_mode(ctx);
            if next == Type2Mode::Boundary && self.mode != Type2Mode::Boundary {
                self.enter_boundary(ctx);
            }
            self.mode = next;
            match self.mode {
                Type2Mode::Normal | Type2Mode::Resuming => self.normal_torque(ctx, &prep),
                Type2Mode::Boundary => self.boundary_torque(ctx, &prep),
                Type2Mode::Internal => self.internal_mode_torque(ctx, &prep),
            }
        }
        self.common.finish(&ctx.kin.qd);
        &self.common.sol
    }

    fn solution(&self) -> &Solution {
        &self.common.sol
    }
}

/// The stages of [`OscType2`]'s tick (`Controller::step` calls them in order).
impl OscType2 {
    /// `(q, q̇, analysis, F*, J̇q̇) => τ, status` by the need law (`variant = "need"`).
    fn need_tick(
        &mut self,
        ctx: &StepContext<'_>,
        prep: &Prepared,
        kp: Vector6<f64>,
        kv: Vector6<f64>,
    ) {
        let p = &self.params;
        let np = NeedParams {
            k_p: kp,
            k_v: kv,
            indicator: p.reach_indicator,
            knee: p.reach_knee,
            sigma_floor: p.sigma_floor,
            limit_share: p.limit_share,
            torque_share: p.torque_share,
            escape: p.escape,
            escape_rate: p.escape_rate,
            escape_step: p.escape_step,
            joints: self.joints.as_array(),
        };
        need_step(&mut self.common, &mut self.need, &np, ctx, prep);
        self.mode = match self.common.sol.status {
            Status::BoundaryFoldBack => Type2Mode::Boundary,
            Status::InternalCollapsed => Type2Mode::Internal,
            _ => Type2Mode::Normal,
        };
    }

    /// `(mode, boundary indicator and its rate, σ̃_min, t) => next mode` of the paper's state
    /// machine, boundary first, with the time-to-boundary look-ahead and the hysteresis `h`.
    fn next_mode(&mut self, ctx: &StepContext<'_>) -> Type2Mode {
        let p = self.params;
        let rep = &ctx.analysis.report;
        let ind = rep.classification.boundary_indicator;
        let smin = rep.sigma_min_scaled;
        let (eb, ei, h) = (p.epsilon_boundary, p.epsilon_internal, p.hysteresis);
        let rate = match self.last_indicator {
            Some(prev) if ctx.dt > 0.0 => ((ind - prev) / ctx.dt).min(0.0),
            _ => 0.0,
        };
        self.last_indicator = Some(ind);
        let ind_test = ind + rate * p.boundary_lookahead;
        match self.mode {
            Type2Mode::Normal => {
                if ind_test < eb {
                    Type2Mode::Boundary
                } else if self.internal_triggered(ctx, ei) {
                    Type2Mode::Internal
                } else {
                    Type2Mode::Normal
                }
            }
            Type2Mode::Boundary => {
                if ind > eb * h && ctx.t >= self.t2 {
                    self.resume_start = ctx.t;
                    Type2Mode::Resuming
                } else {
                    Type2Mode::Boundary
                }
            }
            Type2Mode::Resuming => {
                if ind_test < eb {
                    Type2Mode::Boundary
                } else if self.internal_triggered(ctx, ei) {
                    Type2Mode::Internal
                } else if ctx.t - self.resume_start >= p.resume_blend {
                    Type2Mode::Normal
                } else {
                    Type2Mode::Resuming
                }
            }
            Type2Mode::Internal => {
                if ind_test < eb {
                    Type2Mode::Boundary
                } else if smin > ei * h {
                    Type2Mode::Normal
                } else {
                    Type2Mode::Internal
                }
            }
        }
    }

    /// NORMAL and RESUMING: `(J̃, chol M, b + g, F*, J̇q̇) => τ = J̃ᵀ Λ̃ W(F* − J̇q̇) + b + g`, with F*
    /// blended from the fold-back path law to the trajectory while resuming.
    fn normal_torque(&mut self, ctx: &StepContext<'_>, prep: &Prepared) {
        let p = self.params;
        let m = self.common.map.dim();
        let tracking = prep.fstar;
        let fstar = if self.mode == Type2Mode::Resuming {
            let beta = if p.resume_blend > 0.0 {
                ((ctx.t - self.resume_start) / p.resume_blend).clamp(0.0, 1.0)
            } else {
                1.0
            };
            let path = self.fold_back_fstar(ctx, &tracking);
            tracking * beta + path * (1.0 - beta)
        } else {
            tracking
        };
        let a = self.common.scaled_task(&(fstar - prep.jdqd), prep.length);
        let c = &mut self.common;
        let info = solve(
            &c.j_scaled,
            m,
            &c.dynamics.chol,
            &c.bias,
            &a,
            LambdaInverse::Cholesky,
            None,
            &mut c.ws,
            &mut c.sol.command,
        );
        if self.mode == Type2Mode::Normal {
            self.j_last.copy_from(&c.j_scaled);
            self.have_last = true;
        }
        c.sol.status = if self.mode == Type2Mode::Normal {
            Status::Tracking
        } else {
            Status::Resuming
        };
        c.sol.diagnostics.task_rank = info.rank;
    }

    /// BOUNDARY: `(fold-back path, J̃1 and Λ̃1 of the last NORMAL tick, or J̃ without its radial
    /// row) => τ` by the saturated goal law along the path.
    fn boundary_torque(&mut self, ctx: &StepContext<'_>, prep: &Prepared) {
        let p = self.params;
        let m = self.common.map.dim();
        let fstar = self.fold_back_fstar(ctx, &prep.fstar);
        match p.boundary_jacobian {
            BoundaryJacobian::LastFullRank => {
                let f = self.common.scaled_task(&fstar, prep.length);
                let c = &mut self.common;
                let mut y = Vector6::zeros();
                for r in 0..m {
                    let mut s = 0.0;
                    for q in 0..m {
                        s += self.lambda1[(r, q)] * f[q];
                    }
                    y[r] = s;
                }
                let n = c.sol.command.len();
                for j in 0..n {
                    let mut s = c.bias[j];
                    for r in 0..m {
                        s += self.j1[(r, j)] * y[r];
                    }
                    c.sol.command[j] = s;
                }
                c.sol.diagnostics.task_rank = m;
            }
            BoundaryJacobian::RadialCollapsed => {
                let a = self.common.scaled_task(&(fstar - prep.jdqd), prep.length);
                let k = radial_complement(
                    ctx,
                    self.joints,
                    &self.common,
                    &mut self.j_c,
                    &a,
                    &mut self.tau_full,
                );
                let mut a_c = Vector6::zeros();
                for i in 0..k {
                    a_c[i] = self.tau_full[i];
                }
                for (t, v) in self.tau0.iter_mut().zip(ctx.kin.qd.iter()) {
                    *t = -p.null_damping * v;
                }
                let c = &mut self.common;
                let info = solve(
                    &self.j_c,
                    k,
                    &c.dynamics.chol,
                    &c.bias,
                    &a_c,
                    LambdaInverse::Pseudo { rel_tol: 1e-8 },
                    Some(&self.tau0),
                    &mut c.ws,
                    &mut c.sol.command,
                );
                c.sol.diagnostics.task_rank = info.rank;
                c.sol.diagnostics.null_torque_norm = info.null_torque_norm;
            }
        }
        self.common.sol.status = Status::BoundaryFoldBack;
    }

    /// INTERNAL: `(J̃, its SVD, F*, J̇q̇) => τ = J_cᵀ F_c + N_cᵀ τ_0 + b + g` on the collapsed
    /// Jacobian, blended with the full OSC torque by σ̃_min when `blend = true`.
    fn internal_mode_torque(&mut self, ctx: &StepContext<'_>, prep: &Prepared) {
        let p = self.params;
        let m = self.common.map.dim();
        let smin = ctx.analysis.report.sigma_min_scaled;
        let ei = p.epsilon_internal;
        let a = self
            .common
            .scaled_task(&(prep.fstar - prep.jdqd), prep.length);
        let (k, null_norm, v) = self.internal_torque(ctx, &a);
        let mut alpha = 0.0;
        if p.blend {
            let lo = p.blend_low * ei;
            let hi = ei;
            alpha = if hi > lo {
                ((smin - lo) / (hi - lo)).clamp(0.0, 1.0)
            } else {
                0.0
            };
            if alpha > 0.0 {
                self.tau_full.copy_from(&self.common.sol.command);
                let c = &mut self.common;
                solve(
                    &c.j_scaled,
                    m,
                    &c.dynamics.chol,
                    &c.bias,
                    &a,
                    LambdaInverse::Pseudo {
                        rel_tol: p.eigen_tolerance,
                    },
                    None,
                    &mut c.ws,
                    &mut c.sol.command,
                );
                for (full, coll) in c.sol.command.iter_mut().zip(self.tau_full.iter()) {
                    *full = alpha * *full + (1.0 - alpha) * coll;
                }
            }
        }
        let d = &mut self.common.sol.diagnostics;
        d.task_rank = k;
        d.null_torque_norm = null_norm;
        d.potential = v;
        d.phi = alpha;
        self.common.sol.status = Status::InternalCollapsed;
    }
}
