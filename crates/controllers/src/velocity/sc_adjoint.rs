//! Singularity-consistent (SC) adjoint-Jacobian method (Nenchev, Tsumaki, Uchiyama; Tsumaki et al. (1997)),
//! theory §10.
//!
//! `(J̃ = ŨΣ̃Ṽᵀ square, ẋ_r) => q̇ = a·b·adj(Ĵ)·û`, with the velocity metric `T_u`
//! (`Ĵ = T_u J`, `û = T_u ẋ_r/‖T_u ẋ_r‖`), so that `J q̇ = a·b·det(Ĵ)·(ẋ_r/‖·‖)`: the task
//! direction is kept exactly everywhere, singular points included; only the speed changes.
//!
//! * **b rule** \[REC\]: `b = min(v_r/|det Ĵ|, q̇_max/‖adj(Ĵ) û‖)`, so the speed is exact away
//!   from singularities and `‖q̇‖ ≤ q̇_max` near them.
//! * **sign a**: `sign(det Ĵ)` outside the vicinity (σ̃_min < `vicinity`, exit at
//!   `vicinity·hysteresis`), held constant inside it.
//! * **Motion patterns** inside the vicinity:
//!   - the command has a component along the singular directions (`> range_tolerance`): the
//!     law is used as is ("natural motion"): the end effector slows to zero at `det J = 0` while
//!     the joints keep moving — **self-motion** at the singular instant — and with `a` held it
//!     retraces after the crossing (the boundary fold-back of a 2R arm commanded outwards);
//!   - the command lies in range J (within `range_tolerance`) and `cancel` is on: the common
//!     zero φ of `det Ĵ = φ ψ` and `adj(Ĵ) û = φ ŵ` is cancelled, `q̇ = a_c b ŵ`,
//!     `ẋ̂ = a_c b ψ û`, with `a_c` held: the arm moves **through** (or escapes) the singular set
//!     with finite speed. φ and ψ come from the closed-form factors of the analysis
//!     (`Classification::det_factors`: s2, c5, f1, f2 for a 3-1-2 arm) where they exist, from
//!     the SVD (φ = sign(det)·Π σ̃_vanishing, ψ = Π σ̃_others) otherwise. ŵ is evaluated through
//!     the SVD as `ψ J̃⁻¹ ẋ̃` (the same vector, numerically robust); a mode with σ̃ below
//!     `singular_floor` is dropped (minimum-norm member of the 2-D solution set exactly at the
//!     singular point).
//!   - **boundary motion** when, moreover, the motion does not change the vanishing singular
//!     value: `|∇σ̃_min · ŵ|/‖ŵ‖ < boundary_tolerance` (evaluated with the closed-form
//!     Jacobian derivative).

use nalgebra::{DVector, Matrix6, Matrix6xX};
use serde::{Deserialize, Serialize};
use singular_analysis::Svd;
use singular_model::RobotModel;

use crate::error::ControllerError;
use crate::error::{at_least_one, non_negative, positive, positive_or_inf};
use crate::solution::{Solution, Status};
use crate::task::TaskSelection;
use crate::velocity::resolved_rate::{VelocityInput, VelocityMethod};
use singular_kinematics::jacobian_directional;

mod kernel;

pub use kernel::{solve, ScInput, ScOutput};

/// Parameters of `kind = "sc_adjoint"`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ScAdjointParams {
    /// v_max of the metric T_u (m/s). Default 0.5 [STAND-IN].
    pub v_max: f64,
    /// ω_max of the metric T_u (rad/s). Default 2.0 [STAND-IN].
    pub omega_max: f64,
    /// η of T_u; `None` (default) = automatic: √2 for mixed translation+rotation commands, 1
    /// for pure ones (Tsumaki et al. (1997)).
    pub eta: Option<f64>,
    /// Joint-velocity norm bound q̇_max of the b rule (rad/s); `None` (default) = the smallest
    /// joint velocity limit of the model.
    pub qd_max: Option<f64>,
    /// Vicinity: scaled σ̃_min below this. Default 0.035 [STAND-IN, = ε_i of theory §6.1].
    pub vicinity: f64,
    /// Exit the vicinity at `vicinity·hysteresis`. Default 1.2 [STAND-IN].
    pub hysteresis: f64,
    /// Cancel the common zero of det J and adj(J)u (escape/through motion). Default true.
    pub cancel: bool,
    /// Largest fraction of the (scaled) command along the vanishing singular directions for
    /// which it counts as "in range J". Default 0.1 [STAND-IN].
    pub range_tolerance: f64,
    /// `|∇σ̃_min·ŵ|/‖ŵ‖` below this (1/rad) names the cancelled motion boundary motion.
    /// Default 0.05 [STAND-IN].
    pub boundary_tolerance: f64,
    /// Natural motion whose end-effector speed ratio `b|det Ĵ|/v_r` is below this is reported
    /// as self-motion. Default 0.1 [STAND-IN].
    pub self_motion_ratio: f64,
    /// σ̃ below which a mode counts as exactly zero. Default 1e-10.
    pub singular_floor: f64,
    /// Closed-loop gain K on the pose error (1/s). Default 20 [STAND-IN].
    pub gain: f64,
    /// In the cancelled (through) form, fade the command's part along the vanishing singular
    /// directions by `(σ̃/σ̃_v)²`, `σ̃_v = vicinity·hysteresis`. In closed loop that part is the
    /// error feedback's residue, which the exact inverse amplifies by 1/σ̃ until the tip stalls
    /// short of the singular set; faded, the arm passes through. Off: the exact law (the tip
    /// direction equals the command's to round-off, also near the singular set). Default true.
    pub fade_residue: bool,
    /// Self-motion at the velocity bound: when the natural law stalls the end effector (EE
    /// speed ratio below `self_motion_ratio`) with σ̃_min below `vicinity/10`, the joints move
    /// along the null vector ṽ_n alone, `q̇ = sign(a·c_n)·q̇_max·ṽ_n` (the sign of the natural
    /// law's own ṽ_n component), so the self-motion keeps its full speed until it has turned
    /// the blocked direction into a feasible one (the command then lies in range J and the
    /// cancelled form passes). Off: the natural law as published (its self-motion slows as the
    /// blocked component shrinks). Default false (measured on random lines through the PUMA
    /// and NTU singular poses it did not complete more of them).
    pub null_self_motion: bool,
    /// Self-motion ends: once a vicinity episode's self-motion has moved the joints this far
    /// (rad, joint-space path length), the motion resumes along the path in the cancelled form
    /// (the feasible part of the command followed, the blocked part faded) until the vicinity
    /// is left. A wrist flip needs at most π. `inf` = never. Default 3.6 [STAND-IN].
    pub self_motion_budget: f64,
    /// Commands whose size in the metric T_u, `‖T_u ẋ_r‖`, is below this are no command: the
    /// joints stay still. At a singular pose the b rule drives any nonzero command at the
    /// joint-speed bound, so without a floor the round-off of the error feedback on a goal at
    /// rest would self-move the arm. Default 1e-9 (0.5 nm/s at `v_max` 0.5 m/s) [STAND-IN].
    pub command_floor: f64,
    /// Task rows (the task Jacobian must be square). Default `full`.
    pub task: TaskSelection,
}

impl Default for ScAdjointParams {
    fn default() -> Self {
        ScAdjointParams {
            v_max: 0.5,
            omega_max: 2.0,
            eta: None,
            qd_max: None,
            vicinity: 0.035,
            hysteresis: 1.2,
            cancel: true,
            range_tolerance: 0.1,
            boundary_tolerance: 0.05,
            self_motion_ratio: 0.1,
            singular_floor: 1e-10,
            gain: 20.0,
            fade_residue: true,
            null_self_motion: false,
            self_motion_budget: 3.6,
            command_floor: 1e-9,
            task: TaskSelection::Full,
        }
    }
}

impl ScAdjointParams {
    /// Validated constructor: `self` when every field is in range, else the error naming the
    /// first offending field.
    pub fn validated(self) -> Result<Self, ControllerError> {
        self.validate()?;
        Ok(self)
    }

    /// Checks every field.
    pub fn validate(&self) -> Result<(), ControllerError> {
        positive("v_max", self.v_max)?;
        positive("omega_max", self.omega_max)?;
        if let Some(e) = self.eta {
            positive("eta", e)?;
        }
        if let Some(q) = self.qd_max {
            positive_or_inf("qd_max", q)?;
        }
        positive("vicinity", self.vicinity)?;
        at_least_one("hysteresis", self.hysteresis)?;
        non_negative("range_tolerance", self.range_tolerance)?;
        non_negative("boundary_tolerance", self.boundary_tolerance)?;
        non_negative("self_motion_ratio", self.self_motion_ratio)?;
        non_negative("singular_floor", self.singular_floor)?;
        non_negative("gain", self.gain)?;
        non_negative("self_motion_budget", self.self_motion_budget)?;
        non_negative("command_floor", self.command_floor)?;
        Ok(())
    }
}

/// Which form of the law a step used.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ScBranch {
    /// Outside the vicinity: `a = sign(det Ĵ)`.
    #[default]
    Regular,
    /// Inside, uncancelled ("natural motion", a held).
    Natural,
    /// Inside, common zero cancelled (a_c held).
    Cancelled,
}

/// Held signs and the vicinity flag.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ScState {
    /// Inside the vicinity.
    pub in_vicinity: bool,
    /// Held sign of the adjugate form.
    pub a: f64,
    /// Held sign of the cancelled form, taken relative to the exact inverse: q̇ = a_c b ŵ with
    /// ŵ = adj(Ĵ)û/φ has the direction `a_cancel · J̃⁻¹ẋ̃` (a_cancel = a_c·sign ψ), which does
    /// not depend on how det J̃ is split into φψ (closed form or SVD).
    pub a_cancel: f64,
    /// Branch of the last step.
    pub branch: ScBranch,
    /// Joint-space path length (rad) of the self-motion in the current vicinity episode.
    pub self_motion_path: f64,
    /// The self-motion used up its budget: the cancelled form is used until the vicinity is
    /// left.
    pub resumed: bool,
}

/// The `sc_adjoint` method (square task Jacobians only).
#[derive(Debug, Clone)]
pub struct ScAdjoint {
    /// Parameters.
    pub params: ScAdjointParams,
    /// Held signs.
    pub state: ScState,
    qd_max: f64,
    rotational: Vec<bool>,
    hat: [f64; 6],
    dj: Matrix6xX<f64>,
    dir: DVector<f64>,
}

impl ScAdjoint {
    /// Builds for `model`; fails unless the task Jacobian is square.
    pub fn new(model: &RobotModel, params: ScAdjointParams) -> Result<Self, ControllerError> {
        params.validate()?;
        let m = params.task.task_space().dim();
        let n = model.dof();
        if m != n {
            return Err(ControllerError::NotSquare {
                method: "sc_adjoint",
                rows: m,
                dof: n,
            });
        }
        let vmin = model
            .joints()
            .iter()
            .map(|j| j.limits.velocity)
            .fold(f64::INFINITY, f64::min);
        let qd_max = params.qd_max.unwrap_or(vmin);
        let qd_max = if qd_max.is_finite() { qd_max } else { 1e6 };
        Ok(ScAdjoint {
            params,
            state: ScState::default(),
            qd_max,
            rotational: model
                .joints()
                .iter()
                .map(|j| j.kind.is_rotational())
                .collect(),
            hat: [1.0; 6],
            dj: Matrix6xX::zeros(n),
            dir: DVector::zeros(n),
        })
    }
}

impl VelocityMethod for ScAdjoint {
    const KIND: &'static str = "sc_adjoint";

    fn gain(&self) -> f64 {
        self.params.gain
    }

    fn reset(&mut self) {
        self.state = ScState::default();
    }

    fn solve(&mut self, input: &VelocityInput<'_>, sol: &mut Solution) {
        let map = input.map;
        let m = map.dim();
        let x = input.xdot_scaled;
        debug_assert_eq!(x.len(), m, "ẋ̃ has one entry per task row");
        // η: √2 for mixed commands, 1 for pure ones
        let (mut lin, mut ang) = (0.0, 0.0);
        for (i, &r) in map.rows().iter().enumerate() {
            let v = x[i];
            if r < 3 {
                lin += v * v;
            } else {
                ang += v * v;
            }
        }
        let tot = lin + ang;
        let mixed = tot > 0.0 && lin > 1e-12 * tot && ang > 1e-12 * tot;
        let eta = self
            .params
            .eta
            .unwrap_or(if mixed { std::f64::consts::SQRT_2 } else { 1.0 });
        for (i, &r) in map.rows().iter().enumerate() {
            let t_u = if r < 3 {
                1.0 / (eta * self.params.v_max)
            } else {
                1.0 / (eta * self.params.omega_max)
            };
            let w = map.weight(i, input.length);
            if let Some(h) = self.hat.get_mut(i) {
                *h = t_u / w;
            }
        }
        // closed-form factors of det J (raw) → det J̃ = det(W) det J
        let cls = &input.report.classification;
        let mut det_w = 1.0;
        for i in 0..m {
            det_w *= map.weight(i, input.length);
        }
        let factors = closed_form_split(cls).map(|(phi, psi)| (phi, psi * det_w));
        let sc_in = ScInput {
            svd: &input.report.scaled,
            xdot_scaled: x,
            hat_from_scaled: self.hat.get(..m).unwrap_or(&[]),
            factors,
            qd_max: self.qd_max,
            det_scaled: input.report.det.map(|d| d * det_w),
        };
        let out = solve(&sc_in, &self.params, &mut self.state, &mut sol.command);
        let d = &mut sol.diagnostics;
        d.phi = out.phi;
        d.speed_scale = out.speed_scale;
        d.filter = out.singular_fraction;
        sol.status = match out.branch {
            ScBranch::Regular => {
                if out.capped {
                    Status::Saturated
                } else {
                    Status::Tracking
                }
            }
            ScBranch::Natural => {
                if out.speed_ratio < self.params.self_motion_ratio {
                    Status::SelfMotion
                } else if out.reflecting {
                    Status::Reflect
                } else {
                    Status::NearSingular
                }
            }
            ScBranch::Cancelled => {
                // rate of the smallest σ̃ along the motion direction
                let qn = sol.command.norm();
                let rate = if qn > 0.0 {
                    for (o, v) in self.dir.iter_mut().zip(sol.command.iter()) {
                        *o = v / qn;
                    }
                    jacobian_directional(
                        &input.ctx.kin.jacobian,
                        &input.ctx.kin.axis_world,
                        &self.rotational,
                        &self.dir,
                        &mut self.dj,
                    );
                    smallest_sigma_rate(&input.report.scaled, &self.dj, map, input.length)
                } else {
                    0.0
                };
                if rate.abs() < self.params.boundary_tolerance {
                    Status::BoundaryMotion
                } else {
                    Status::EscapeThrough
                }
            }
        };
        if sol.status == Status::SelfMotion {
            self.state.self_motion_path += sol.command.norm() * input.ctx.dt.abs();
            if self.params.cancel && self.state.self_motion_path > self.params.self_motion_budget {
                self.state.resumed = true;
            }
        }
        if out.capped && out.branch == ScBranch::Regular {
            d.saturated = true;
        }
    }
}

/// `dσ̃_min = ũ_nᵀ (W dJ) ṽ_n` for a world-Jacobian derivative `dj` (6×n).
pub(crate) fn smallest_sigma_rate(
    svd: &Svd,
    dj: &Matrix6xX<f64>,
    map: &crate::task::TaskMap,
    length: f64,
) -> f64 {
    let k = svd.sigma.len();
    if k == 0 {
        return 0.0;
    }
    let s = k - 1;
    let n = dj.ncols().min(svd.v.nrows());
    let mut acc = 0.0;
    for (i, &r) in map.rows().iter().enumerate() {
        if i >= svd.u.nrows() {
            break;
        }
        let w = map.weight(i, length);
        let mut row = 0.0;
        for c in 0..n {
            row += dj[(r, c)] * svd.v[(c, s)];
        }
        acc += svd.u[(i, s)] * w * row;
    }
    acc
}

/// `(classification) => (φ, ψ)` with `det J = φ ψ` from the closed-form factors: φ = product of
/// the factors flagged near zero, ψ = product of the others. `None` without closed form or
/// without a flagged factor.
pub(crate) fn closed_form_split(cls: &singular_analysis::Classification) -> Option<(f64, f64)> {
    if cls.det_factors.iter().any(|f| f.is_none()) {
        return None;
    }
    let mut phi = 1.0;
    let mut psi = 1.0;
    let mut any = false;
    for (f, v) in cls.det_factors.iter().flatten() {
        if cls.factors.iter().flatten().any(|g| g == f) {
            phi *= v;
            any = true;
        } else {
            psi *= v;
        }
    }
    if any {
        Some((phi, psi))
    } else {
        None
    }
}
