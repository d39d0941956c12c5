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
use robot_model::RobotModel;
use serde::{Deserialize, Serialize};
use singularity::{Factor, TaskSpace};

use crate::controller::{Controller, StepContext};
use crate::error::{at_least_one, non_negative, positive, unit_interval};
use crate::gains::{HasGains, OscGains};
use crate::osc::{solve, LambdaInverse, OscParams, TorqueCommon};
use crate::osc_type2_need::{need_step, NeedParams, NeedState};
use crate::path::{saturated_goal_law, LinePath};
use crate::potential::{alignment_potential, symmetry_breaking, PotentialWorkspace};
use crate::solution::{CommandKind, Solution, Status};
use crate::task::TaskSelection;
use crate::trajectory::Trajectory;
use crate::ControllerError;

/// Which Jacobian generates the fold-back force.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum BoundaryJacobian {
    /// J1 and Λ1 of the last configuration before the region (the type-II paper (IJARS 2019)).
    #[default]
    LastFullRank,
    /// The current J̃ with the radial singular direction removed (theory §6.2 alternative).
    RadialCollapsed,
}

/// Which type-II law `kind = "osc_type2"` runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Type2Variant {
    /// Handling on need (default): the reference is bent inside the reachable shell, and each
    /// singular direction is collapsed only as far as the joint velocity and torque limits
    /// require (`osc_type2_need.rs`).
    #[default]
    Need,
    /// The literal reconstruction of the type-II paper (IJARS 2019): σ-band state machine with fold-back and
    /// collapsed-Jacobian modes (this module).
    Paper,
}

/// Parameters of `kind = "osc_type2"`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct OscType2Params {
    /// Which law. Default `need`; `paper` is the type-II paper's state machine. Fields marked
    /// *(paper)* are read only by `paper`, fields marked *(need)* only by `need`.
    pub variant: Type2Variant,
    /// *(need)* Width w of the soft knee of the reach projection (m). Default 0.001 [tuned on
    /// our own random paths].
    pub reach_knee: f64,
    /// *(need)* Elbow indicator ι (|sin| of the elbow angle) the reach projection keeps the
    /// desired wrist at. Default 0.02 (tuned).
    pub reach_indicator: f64,
    /// *(need)* Absolute floor of the filtered singular values h_i (scaled σ units).
    /// Default 0.005 [tuned; the SVF baseline's σ0].
    pub sigma_floor: f64,
    /// *(need)* Share s of each joint's velocity and torque limit one singular direction may
    /// demand before it is collapsed. Default 1.2 [tuned: the velocity barrier and the effort
    /// clip are soft, a little overdrive pays].
    pub limit_share: f64,
    /// *(need)* Leave a collapsed Type-2 direction along ±ṽ_s when the demand lies on the side
    /// the fold opens to, and damp the motion along it. Default true.
    pub escape: bool,
    /// *(need)* |∂σ̃_s/∂s| above which the smallest direction counts as Type-2 (scaled σ per
    /// rad). Default 0.1 [STAND-IN].
    pub escape_rate: f64,
    /// *(need)* Largest joint step of the escape target (rad). Default 0.3 [STAND-IN].
    pub escape_step: f64,
    /// Task-space PD gains (`[gains]`).
    pub gains: OscGains,
    /// *(paper)* ε_b: boundary region when the analysis' boundary indicator drops below it.
    /// Default sin 5° = 0.0872 [STAND-IN, theory §6.1].
    pub epsilon_boundary: f64,
    /// ε_i: internal region when the scaled σ̃_min drops below it. Default 0.035
    /// [STAND-IN, §6.1].
    pub epsilon_internal: f64,
    /// Exit hysteresis factor on both borders. Default 1.2 [STAND-IN, §6.1].
    pub hysteresis: f64,
    /// "Boundary excluded" for the internal test: σ̃_min < ε_i only counts as internal when the
    /// boundary indicator is ≥ this multiple of ε_b, or an internal determinant factor is
    /// flagged by the analysis. Default 2 [STAND-IN].
    pub boundary_exclusion: f64,
    /// Time-to-boundary look-ahead (s): the boundary test also fires when the indicator,
    /// extrapolated with its current rate of decrease, would drop below ε_b within this time
    /// (the arm may reach the boundary faster than it can brake; 0 = the seed's pure
    /// threshold). Default 0.05 [STAND-IN, our addition].
    pub boundary_lookahead: f64,
    /// Fold-back force Jacobian. Default `last_full_rank`.
    pub boundary_jacobian: BoundaryJacobian,
    /// V_max of the saturated fold-back law (m/s). Default 0.2 [STAND-IN].
    pub fold_back_speed: f64,
    /// Target of the fold-back: the first desired point whose elbow indicator is ≥ this
    /// multiple of ε_b. Default 2 [STAND-IN].
    pub fold_back_target: f64,
    /// How far ahead the t2 search looks (s). Default 5.
    pub fold_back_horizon: f64,
    /// Blend time from the path law back to the trajectory (s). Default 0.05 [theory §6.2].
    pub resume_blend: f64,
    /// Joint whose origin is the shoulder centre S. Default 0.
    pub shoulder_joint: usize,
    /// Joint whose origin is the elbow. Default 3.
    pub elbow_joint: usize,
    /// Joint whose origin is the wrist centre W. Default 5.
    pub wrist_joint: usize,
    /// Null-space potential torque on (switch off to see the difference). Default true.
    pub null_space_motion: bool,
    /// k_V of τ_0 = −k_V ∇V (N·m per unit gradient). Default 2 [STAND-IN].
    pub k_potential: f64,
    /// κ of the symmetry-breaking term `−k_V κ V sign(∇V·ṽ_s) ṽ_s` added to τ_0 (see
    /// [`crate::symmetry_breaking`]); 0 = the pure gradient. Default 1 [STAND-IN].
    pub symmetry_breaking: f64,
    /// K_d of τ_0 = −K_d q̇ in the internal mode (N·m·s/rad). Default 0.15 [STAND-IN: about
    /// critical for the stand-in arm's light q1/q3 null motion].
    pub null_damping: f64,
    /// Blend the full-rank and collapsed torques in the internal mode. Default false.
    pub blend: bool,
    /// Lower end of the blend band as a fraction of ε_i. Default 0.6 [STAND-IN].
    pub blend_low: f64,
    /// Relative eigenvalue floor of the pseudo-inverses. Default 1e-10.
    pub eigen_tolerance: f64,
    /// Task rows. Default `full`.
    pub task: TaskSelection,
}

impl Default for OscType2Params {
    fn default() -> Self {
        OscType2Params {
            variant: Type2Variant::Need,
            reach_knee: 0.001,
            reach_indicator: 0.02,
            sigma_floor: 0.005,
            limit_share: 1.2,
            escape: true,
            escape_rate: 0.1,
            escape_step: 0.3,
            gains: OscGains::default(),
            epsilon_boundary: 5f64.to_radians().sin(),
            epsilon_internal: 0.035,
            hysteresis: 1.2,
            boundary_exclusion: 2.0,
            boundary_lookahead: 0.05,
            boundary_jacobian: BoundaryJacobian::LastFullRank,
            fold_back_speed: 0.2,
            fold_back_target: 2.0,
            fold_back_horizon: 5.0,
            resume_blend: 0.05,
            shoulder_joint: 0,
            elbow_joint: 3,
            wrist_joint: 5,
            null_space_motion: true,
            k_potential: 2.0,
            symmetry_breaking: 1.0,
            null_damping: 0.15,
            blend: false,
            blend_low: 0.6,
            eigen_tolerance: 1e-10,
            task: TaskSelection::Full,
        }
    }
}

impl HasGains for OscType2Params {
    fn gains_mut(&mut self) -> &mut OscGains {
        &mut self.gains
    }
}

impl OscType2Params {
    /// Validated constructor: `self` when every field is in range, else the error naming the
    /// first offending field.
    pub fn validated(self) -> Result<Self, ControllerError> {
        self.validate()?;
        Ok(self)
    }

    /// Checks every field (joint indices against the model in [`OscType2::new`]).
    pub fn validate(&self) -> Result<(), ControllerError> {
        self.osc().validate()?;
        positive("reach_knee", self.reach_knee)?;
        unit_interval("reach_indicator", self.reach_indicator)?;
        positive("sigma_floor", self.sigma_floor)?;
        positive("limit_share", self.limit_share)?;
        non_negative("escape_rate", self.escape_rate)?;
        positive("escape_step", self.escape_step)?;
        positive("epsilon_boundary", self.epsilon_boundary)?;
        positive("epsilon_internal", self.epsilon_internal)?;
        at_least_one("hysteresis", self.hysteresis)?;
        at_least_one("boundary_exclusion", self.boundary_exclusion)?;
        non_negative("boundary_lookahead", self.boundary_lookahead)?;
        positive("fold_back_speed", self.fold_back_speed)?;
        at_least_one("fold_back_target", self.fold_back_target)?;
        positive("fold_back_horizon", self.fold_back_horizon)?;
        non_negative("resume_blend", self.resume_blend)?;
        non_negative("k_potential", self.k_potential)?;
        non_negative("null_damping", self.null_damping)?;
        non_negative("symmetry_breaking", self.symmetry_breaking)?;
        unit_interval("blend_low", self.blend_low)?;
        Ok(())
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
}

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

/// The elbow-triangle boundary indicator `|sin θ|` of a wrist point W at distance d from S
/// (`d² = l_u² + l_f² + 2 l_u l_f cos θ`, θ = 0 straight). 0 when unreachable.
pub fn triangle_indicator(d: f64, l_u: f64, l_f: f64) -> f64 {
    let c = (d * d - l_u * l_u - l_f * l_f) / (2.0 * l_u * l_f);
    if !(-1.0..=1.0).contains(&c) {
        0.0
    } else {
        (1.0 - c * c).max(0.0).sqrt()
    }
}

/// The `osc_type2` controller.
#[derive(Debug, Clone)]
pub struct OscType2 {
    /// Parameters.
    pub params: OscType2Params,
    common: TorqueCommon,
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
        for (field, j) in [
            ("shoulder_joint", params.shoulder_joint),
            ("elbow_joint", params.elbow_joint),
            ("wrist_joint", params.wrist_joint),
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

    /// Start of the fold-back (t1 = `t`): store J1/Λ1, find t2 and the goal point x_d(t2).
    fn enter_boundary(&mut self, ctx: &StepContext<'_>) {
        let p = &self.params;
        let m = self.common.map.dim();
        // J1: the last full-rank configuration (or the current one if none)
        if self.have_last {
            self.j1.copy_from(&self.j_last);
        } else {
            self.j1.copy_from(&self.common.j_scaled);
        }
        let c = &mut self.common;
        let zero = Vector6::zeros();
        // Λ1 itself is needed: ask the core for its full outputs
        c.ws.full_outputs = true;
        solve(
            &self.j1,
            m,
            &c.dynamics.chol,
            &c.bias,
            &zero,
            LambdaInverse::Pseudo {
                rel_tol: p.eigen_tolerance,
            },
            None,
            &mut c.ws,
            &mut c.sol.command,
        );
        c.ws.full_outputs = false;
        self.lambda1 = c.ws.lambda;
        // elbow triangle from the current FK
        let kin = ctx.kin;
        let s = kin
            .body_pos
            .get(p.shoulder_joint)
            .copied()
            .unwrap_or_else(Vector3::zeros);
        let e = kin
            .body_pos
            .get(p.elbow_joint)
            .copied()
            .unwrap_or_else(Vector3::zeros);
        let w = kin
            .body_pos
            .get(p.wrist_joint)
            .copied()
            .unwrap_or_else(Vector3::zeros);
        let (l_u, l_f) = ((e - s).norm(), (w - e).norm());
        let tip = kin.world_from_tip;
        let r_tip = tip.rotation.to_rotation_matrix();
        let c_w = r_tip.transpose() * (w - tip.translation.vector);
        let target = (p.fold_back_target * p.epsilon_boundary).min(1.0);
        let dt = ctx.dt.max(1e-4);
        let steps = (p.fold_back_horizon / dt).ceil().min(1e6) as usize;
        self.t2 = f64::INFINITY;
        for i in 1..=steps {
            let t = ctx.t + i as f64 * dt;
            let r = ctx.goal.sample(t);
            let wd = r.position + r.rotation * c_w;
            if l_u > 0.0 && l_f > 0.0 && triangle_indicator((wd - s).norm(), l_u, l_f) >= target {
                self.t2 = t;
                self.x_goal = r.position;
                break;
            }
            if t > ctx.goal.end_time() + dt {
                break;
            }
        }
        if !self.t2.is_finite() {
            // nothing ahead comes back: fold back radially to the target indicator and hold
            let cos_t = (1.0 - target * target).max(0.0).sqrt();
            let d_t = (l_u * l_u + l_f * l_f + 2.0 * l_u * l_f * cos_t).sqrt();
            let sw = w - s;
            let dist = sw.norm();
            let shift = if dist > 0.0 {
                sw * ((d_t - dist) / dist)
            } else {
                Vector3::zeros()
            };
            self.x_goal = tip.translation.vector + shift;
        }
        self.fold_back_path = LinePath {
            from: tip.translation.vector,
            to: self.x_goal,
        };
    }

    /// t2 of the current/last fold-back (s; `inf` when the desired trajectory never comes back).
    pub fn fold_back_resume_time(&self) -> f64 {
        self.t2
    }

    /// Saturated goal law toward `x_goal` for the linear rows, trajectory tracking for the
    /// angular rows (6, world).
    fn fold_back_fstar(&self, ctx: &StepContext<'_>, tracking: &Vector6<f64>) -> Vector6<f64> {
        let p = &self.params;
        let x = ctx.kin.world_from_tip.translation.vector;
        let v = ctx.kin.tip_twist.fixed_rows::<3>(0).into_owned();
        let f = saturated_goal_law(
            &x,
            &v,
            &self.x_goal,
            p.gains.k_p,
            p.gains.k_v,
            p.fold_back_speed,
        );
        Vector6::new(f.x, f.y, f.z, tracking[3], tracking[4], tracking[5])
    }

    /// Internal-mode test with the boundary excluded.
    fn internal_triggered(&self, ctx: &StepContext<'_>, level: f64) -> bool {
        let rep = &ctx.analysis.report;
        if rep.sigma_min_scaled >= level {
            return false;
        }
        let cls = &rep.classification;
        let internal_factor = cls
            .factors
            .iter()
            .flatten()
            .any(|f| matches!(f, Factor::Shoulder | Factor::Wrist | Factor::ElbowInternal));
        cls.boundary_indicator >= self.params.boundary_exclusion * self.params.epsilon_boundary
            || internal_factor
    }

    /// The collapsed OSC of the internal mode into `self.common.sol.command`.
    fn internal_torque(&mut self, ctx: &StepContext<'_>, a6: &Vector6<f64>) -> (usize, f64, f64) {
        let p = self.params;
        let length = ctx.analysis_params.length();
        let c = &mut self.common;
        let m = c.map.dim();
        let svd = &ctx.analysis.report.scaled;
        let level = p.epsilon_internal * p.hysteresis;
        let mut singular = [false; 6];
        let mut kept = [0usize; 6];
        let mut k = 0;
        let ks = svd.sigma.len().min(m);
        for i in 0..m {
            let s = if i < ks { svd.sigma[i] } else { 0.0 };
            singular[i] = s < level || i + 1 == m;
            if !singular[i] {
                kept[k] = i;
                k += 1;
            }
        }
        // J_c = U_cᵀ J̃ and a_c = U_cᵀ W(F* − J̇q̇)
        let n = c.j_scaled.ncols();
        let mut a_c = Vector6::zeros();
        for (row, &col) in kept.iter().take(k).enumerate() {
            for j in 0..n {
                let mut acc = 0.0;
                for r in 0..m {
                    acc += svd.u[(r, col)] * c.j_scaled[(r, j)];
                }
                self.j_c[(row, j)] = acc;
            }
            let mut acc = 0.0;
            for r in 0..m {
                acc += svd.u[(r, col)] * a6[r];
            }
            a_c[row] = acc;
        }
        // desired motion direction (scaled), kept when the reference is at rest
        let r = ctx.goal.sample(ctx.t);
        let xd = c.scaled_task(&r.twist(), length);
        let nx = xd.rows(0, m).norm();
        if nx > 1e-6 {
            self.d_hat = xd / nx;
        }
        let mut v = 0.0;
        if p.null_space_motion && p.k_potential > 0.0 && self.d_hat.norm() > 0.0 {
            let kin = ctx.kin;
            v = alignment_potential(
                &kin.jacobian,
                &kin.axis_world,
                &self.rotational,
                &c.map,
                length,
                svd,
                &singular,
                &self.d_hat,
                &mut self.potential,
            );
        } else {
            self.potential.gradient.fill(0.0);
        }
        // symmetry breaking along the null joint direction of the smallest mode
        let kick = if p.null_space_motion
            && v > 0.0
            && p.symmetry_breaking > 0.0
            && svd.v.ncols() >= m
            && m > 0
        {
            symmetry_breaking(
                &self.potential.gradient,
                svd.v.column(m - 1),
                v,
                p.symmetry_breaking,
            )
        } else {
            0.0
        };
        for i in 0..self.tau0.len() {
            let vn = if kick != 0.0 { svd.v[(i, m - 1)] } else { 0.0 };
            let g = self.potential.gradient[i] + kick * vn;
            let qd = ctx.kin.qd[i];
            self.tau0[i] = if p.null_space_motion {
                -p.k_potential * g
            } else {
                0.0
            } - p.null_damping * qd;
        }
        let info = solve(
            &self.j_c,
            k,
            &c.dynamics.chol,
            &c.bias,
            &a_c,
            LambdaInverse::Cholesky,
            Some(&self.tau0),
            &mut c.ws,
            &mut c.sol.command,
        );
        (k, info.null_torque_norm, v)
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

    fn step(&mut self, ctx: &StepContext<'_>) -> &Solution {
        let p = self.params;
        let (kp, kv) = p.gains.per_row();
        let Some(prep) = self.common.prepare(ctx, &kp, &kv) else {
            return &self.common.sol;
        };
        if p.variant == Type2Variant::Need {
            let np = NeedParams {
                k_p: kp,
                k_v: kv,
                indicator: p.reach_indicator,
                knee: p.reach_knee,
                sigma_floor: p.sigma_floor,
                limit_share: p.limit_share,
                escape: p.escape,
                escape_rate: p.escape_rate,
                escape_step: p.escape_step,
                joints: [p.shoulder_joint, p.elbow_joint, p.wrist_joint],
            };
            need_step(&mut self.common, &mut self.need, &np, ctx, &prep);
            self.mode = match self.common.sol.status {
                Status::BoundaryFoldBack => Type2Mode::Boundary,
                Status::InternalCollapsed => Type2Mode::Internal,
                _ => Type2Mode::Normal,
            };
            self.common.finish(&ctx.kin.qd);
            return &self.common.sol;
        }
        let m = self.common.map.dim();
        let rep = &ctx.analysis.report;
        let ind = rep.classification.boundary_indicator;
        let smin = rep.sigma_min_scaled;
        let (eb, ei, h) = (p.epsilon_boundary, p.epsilon_internal, p.hysteresis);
        // boundary test with time-to-boundary look-ahead
        let rate = match self.last_indicator {
            Some(prev) if ctx.dt > 0.0 => ((ind - prev) / ctx.dt).min(0.0),
            _ => 0.0,
        };
        self.last_indicator = Some(ind);
        let ind_test = ind + rate * p.boundary_lookahead;
        // transitions, boundary first
        let next = match self.mode {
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
        };
        if next == Type2Mode::Boundary && self.mode != Type2Mode::Boundary {
            self.enter_boundary(ctx);
        }
        self.mode = next;
        let length = prep.length;
        let tracking = prep.fstar;
        match self.mode {
            Type2Mode::Normal | Type2Mode::Resuming => {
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
                let a = self.common.scaled_task(&(fstar - prep.jdqd), length);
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
            Type2Mode::Boundary => {
                let fstar = self.fold_back_fstar(ctx, &tracking);
                match p.boundary_jacobian {
                    BoundaryJacobian::LastFullRank => {
                        let f = self.common.scaled_task(&fstar, length);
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
                        let a = self.common.scaled_task(&(fstar - prep.jdqd), length);
                        let k = radial_complement(
                            ctx,
                            &self.params,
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
            Type2Mode::Internal => {
                let a = self.common.scaled_task(&(tracking - prep.jdqd), length);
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
        self.common.finish(&ctx.kin.qd);
        &self.common.sol
    }

    fn solution(&self) -> &Solution {
        &self.common.sol
    }
}

/// Radially collapsed task for the fold-back: `J_c = U_rᵀ J̃` with U_r an orthonormal basis of
/// the complement of the scaled boundary direction `ũ_r ∝ W⁻¹ (r̂; r̂ × (p − W))`
/// (r̂ = (W − S)/‖W − S‖). Writes `j_c` (leading m−1 rows) and `U_rᵀ a` into `a_out[..m−1]`;
/// returns m − 1.
fn radial_complement(
    ctx: &StepContext<'_>,
    p: &OscType2Params,
    c: &TorqueCommon,
    j_c: &mut DMatrix<f64>,
    a: &Vector6<f64>,
    a_out: &mut DVector<f64>,
) -> usize {
    let kin = ctx.kin;
    let length = ctx.analysis_params.length();
    let s = kin
        .body_pos
        .get(p.shoulder_joint)
        .copied()
        .unwrap_or_else(Vector3::zeros);
    let w = kin
        .body_pos
        .get(p.wrist_joint)
        .copied()
        .unwrap_or_else(Vector3::zeros);
    let tip = kin.world_from_tip.translation.vector;
    let rhat = (w - s).try_normalize(1e-12).unwrap_or_else(Vector3::x);
    let u6 = Vector6::new(rhat.x, rhat.y, rhat.z, 0.0, 0.0, 0.0);
    let tw = rhat.cross(&(tip - w));
    let u6 = u6 + Vector6::new(0.0, 0.0, 0.0, tw.x, tw.y, tw.z);
    // scaled metric, task rows: ũ = W⁻¹ u
    let m = c.map.dim();
    let mut ut = Vector6::zeros();
    for (i, &r) in c.map.rows().iter().enumerate() {
        ut[i] = u6[r] / c.map.weight(i, length);
    }
    let nrm = ut.rows(0, m).norm();
    if nrm > 0.0 {
        ut /= nrm;
    } else {
        ut[m - 1] = 1.0;
    }
    // Householder H = I − 2 v vᵀ/(vᵀv) with v = ũ − e_m maps ũ to e_m; columns 0..m−1 of H
    // span the complement
    let mut v = ut;
    v[m - 1] -= 1.0;
    let vv = v.rows(0, m).norm_squared();
    let mut basis = Matrix6::zeros();
    for col in 0..m {
        for row in 0..m {
            let id = if row == col { 1.0 } else { 0.0 };
            basis[(row, col)] = if vv > 1e-24 {
                id - 2.0 * v[row] * v[col] / vv
            } else {
                id
            };
        }
    }
    let k = m - 1;
    let n = c.j_scaled.ncols();
    for col in 0..k {
        for j in 0..n {
            let mut acc = 0.0;
            for r in 0..m {
                acc += basis[(r, col)] * c.j_scaled[(r, j)];
            }
            j_c[(col, j)] = acc;
        }
        let mut acc = 0.0;
        for r in 0..m {
            acc += basis[(r, col)] * a[r];
        }
        if let Some(o) = a_out.get_mut(col) {
            *o = acc;
        }
    }
    k
}

/// Helper for tests and the runner: the desired trajectory's elbow indicator at time t for the
/// arm in its current configuration (same model as the fold-back's t2 search).
pub fn desired_indicator(
    ctx: &StepContext<'_>,
    params: &OscType2Params,
    goal: &dyn Trajectory,
    t: f64,
) -> f64 {
    let kin = ctx.kin;
    let s = kin
        .body_pos
        .get(params.shoulder_joint)
        .copied()
        .unwrap_or_else(Vector3::zeros);
    let e = kin
        .body_pos
        .get(params.elbow_joint)
        .copied()
        .unwrap_or_else(Vector3::zeros);
    let w = kin
        .body_pos
        .get(params.wrist_joint)
        .copied()
        .unwrap_or_else(Vector3::zeros);
    let tip = kin.world_from_tip;
    let c_w = tip.rotation.to_rotation_matrix().transpose() * (w - tip.translation.vector);
    let r = goal.sample(t);
    let wd = r.position + r.rotation * c_w;
    triangle_indicator((wd - s).norm(), (e - s).norm(), (w - e).norm())
}
