//! Mamunuzzaman and Mareczek's (2023) virtual control (Mamunuzzaman–Mareczek 2023), theory §11:
//! `q̇ = Ṽ S*⁻¹ ζ`, `S* = diag(σ̃_1 … σ̃_{n−r}, 1 … 1)`.
//!
//! `(σ̃, ũ, ṽ, ẋ̃_r) => q̇`: the modes with σ̃_i ≥ ε are decoupled single integrators
//! `ż_i = ζ_i = ũ_iᵀ ẋ̃_r` (eq. 13); the r modes with σ̃_i < ε (and the n − m null directions of
//! a redundant task) get σ replaced by 1, and their components of ζ are free inputs that drive
//! internal (null) motion (eq. 14). With `null_input = "align"` they descend the alignment
//! potential of theory §6.3 (`ζ_null = −k_null Ṽ_nullᵀ ∇V`), which turns the singular
//! direction away from the commanded motion at a Type-1 singularity; with `"none"` they are 0
//! (the degenerate components are simply removed).
//!
//! Self-motion exists only at a Type-1 singularity (Mamunuzzaman and Mareczek (2023), Lemma 4.2). Each tick the smallest
//! mode is tested online: `c = ∂σ̃_s/∂s` along `q + s ṽ_s`, `c = ũ_sᵀ W dJ[ṽ_s] ṽ_s` (one
//! directional Jacobian derivative). `|c| > type2_rate` means the null motion leaves the singular
//! set (Type-2): no self-motion is reported, and the free component is driven only when the
//! demand along ũ_s lies on the side the null motion can reach (`ũ_sᵀ ẋ̃_r · c > 0`; the tip
//! moves by `σ̃_s s + ½ c s²` along ũ_s). Otherwise it is held at 0, which stops the
//! enter/leave cycle at a Type-2 border with an unreachable goal.
//!
//! The Type-2 pass: an arm that arrives at a Type-2 point moving along ṽ_s, with its goal
//! lying through the singularity, keeps that joint velocity across the singular band and so
//! passes the singular set onto the other branch, as the paper's local accessibility allows
//! (the tip moves only to second order there; the alternative, turning back on the same
//! branch, needs the null-direction speed reversed in one tick). It is reported as
//! `escape_through`.

use nalgebra::{DVector, Vector6};
use serde::{Deserialize, Serialize};
use singular_model::RobotModel;

use crate::error::ControllerError;
use crate::error::{non_negative, positive};
use crate::potential::{alignment_potential, symmetry_breaking, PotentialWorkspace};
use crate::solution::{Solution, Status};
use crate::task::TaskSelection;
use crate::velocity::resolved_rate::{VelocityInput, VelocityMethod};

/// What drives the null components of ζ.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum NullInput {
    /// ζ_null = 0.
    None,
    /// ζ_null = −k_null Ṽ_nullᵀ ∇V (alignment potential).
    #[default]
    Align,
}

/// Parameters of `kind = "virtual_control"`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct VirtualControlParams {
    /// ε: modes with scaled σ̃_i < ε count as singular (rank n − r). Default 0.01 [STAND-IN:
    /// with the type-II threshold 0.035 the band where a mode is given to the null motion
    /// instead of the task is wide enough that the planar 3R tracked worse than DLS next to
    /// θ2 = π in 4 of 12 directions; with 0.01 it tracks better than DLS in all 12].
    pub epsilon: f64,
    /// A singular mode becomes regular again above `epsilon·hysteresis`. Default 1.2 [STAND-IN].
    pub hysteresis: f64,
    /// What drives the null components. Default `align`.
    pub null_input: NullInput,
    /// k_null (rad/s per unit of ∇V). Default 6 [STAND-IN: chosen on fans of line directions
    /// from next to the planar 3R's θ2 = π, where 2 left the self-motion slow enough that some
    /// directions tracked worse than DLS, and 10 and 20 were no better than 6; the held-out
    /// fans of `tests/tests/control_virtual_control_fan.rs` print their figures with
    /// `-- --nocapture`].
    pub null_gain: f64,
    /// κ of the symmetry-breaking term added along the smallest mode's null direction
    /// ([`crate::potential::symmetry_breaking`]); 0 = the pure gradient. Default 1 [STAND-IN].
    pub symmetry_breaking: f64,
    /// Closed-loop gain K (1/s). Default 20 [STAND-IN].
    pub gain: f64,
    /// |∂σ̃_s/∂s| above which the smallest mode counts as Type-2 (dimensionless, scaled σ per
    /// rad). Default 0.1 [STAND-IN: exact Type-1 points give 0, the planar 3R's θ2 = 0 gives
    /// about 1].
    pub type2_rate: f64,
    /// With the goal at rest, the pose error below which the null components are not driven
    /// (m; the test is `L |W e| < rest_tolerance`, orientation errors counted at the
    /// characteristic length L). Default 1e-3 m [STAND-IN].
    pub rest_tolerance: f64,
    /// Pass a Type-2 point the arm arrives at along its null direction
    /// ([`VirtualControl`]'s Type-2 pass); `false` holds the free component as at an unreachable
    /// goal and turns the arm back on its branch. Default `true`.
    pub type2_pass: bool,
    /// Task rows. Default `full`.
    pub task: TaskSelection,
}

impl Default for VirtualControlParams {
    fn default() -> Self {
        VirtualControlParams {
            epsilon: 0.01,
            hysteresis: 1.2,
            null_input: NullInput::Align,
            null_gain: 6.0,
            symmetry_breaking: 1.0,
            gain: 20.0,
            type2_rate: 0.1,
            rest_tolerance: 1e-3,
            type2_pass: true,
            task: TaskSelection::Full,
        }
    }
}

impl VirtualControlParams {
    /// Validated constructor: `self` when every field is in range, else the error naming the
    /// first offending field.
    pub fn validated(self) -> Result<Self, ControllerError> {
        self.validate()?;
        Ok(self)
    }

    /// Checks every field.
    pub fn validate(&self) -> Result<(), ControllerError> {
        positive("epsilon", self.epsilon)?;
        crate::error::at_least_one("hysteresis", self.hysteresis)?;
        non_negative("null_gain", self.null_gain)?;
        non_negative("symmetry_breaking", self.symmetry_breaking)?;
        non_negative("gain", self.gain)?;
        non_negative("type2_rate", self.type2_rate)?;
        non_negative("rest_tolerance", self.rest_tolerance)?;
        Ok(())
    }
}

/// `(SVD of J̃, ẋ̃, ζ_null) => q̇ = Ṽ S*⁻¹ ζ`: modes with σ̃_i < ε are singular;
/// `zeta_null(i)` gives the free component of ζ for a singular/null mode i (column i of Ṽ).
/// `zeta` (n) receives ζ. Returns r, the number of singular task modes.
pub fn solve(
    svd: &singular_analysis::Svd,
    xdot_scaled: &DVector<f64>,
    epsilon: f64,
    zeta_null: impl Fn(usize) -> f64,
    zeta: &mut DVector<f64>,
    qd: &mut DVector<f64>,
) -> usize {
    let rank = svd.sigma.iter().take_while(|s| **s >= epsilon).count();
    solve_rank(svd, xdot_scaled, rank, zeta_null, zeta, qd)
}

/// `(SVD of J̃, ẋ̃, rank, ζ_null) => q̇ = Ṽ S*⁻¹ ζ` with the first `rank` modes regular
/// (`ζ_i = ũ_iᵀ ẋ̃`) and the rest free (`ζ_i = zeta_null(i)`), through
/// `singular_analysis::decoupled_velocity`. `zeta` (n) receives ζ. Returns the number of singular
/// task modes `min(m, n) − rank`.
pub fn solve_rank(
    svd: &singular_analysis::Svd,
    xdot_scaled: &DVector<f64>,
    rank: usize,
    zeta_null: impl Fn(usize) -> f64,
    zeta: &mut DVector<f64>,
    qd: &mut DVector<f64>,
) -> usize {
    let m = svd.u.nrows();
    debug_assert_eq!(xdot_scaled.len(), m, "ẋ̃ has one entry per task row");
    let k = svd.sigma.len();
    let rank = rank.min(k);
    for (i, z) in zeta.iter_mut().enumerate() {
        *z = if i < rank {
            let mut c = 0.0;
            for row in 0..m {
                c += svd.u[(row, i)] * xdot_scaled[row];
            }
            c
        } else {
            zeta_null(i)
        };
    }
    singular_analysis::decoupled_velocity(svd, rank, zeta, qd);
    k - rank
}

/// The `virtual_control` method.
#[derive(Debug, Clone)]
pub struct VirtualControl {
    /// Parameters.
    pub params: VirtualControlParams,
    rotational: Vec<bool>,
    ws: PotentialWorkspace,
    singular_prev: [bool; 6],
    zeta: DVector<f64>,
    fold: crate::fold_rate::FoldRateWorkspace,
    pass: Type2Pass,
}

/// State of the Type-2 pass ([`Type2Pass::step`]).
#[derive(Debug, Clone)]
struct Type2Pass {
    /// The last tick's command q̇ (what the arm moved with).
    command_prev: DVector<f64>,
    /// The joint velocity along ṽ_s held while passing.
    velocity: DVector<f64>,
    /// Time left of the current pass (s); 0 when not passing.
    left: f64,
    /// The joints' velocity limits (rad/s or m/s; `inf` where none).
    velocity_limit: Vec<f64>,
}

impl VirtualControl {
    /// Builds for `model`.
    pub fn new(model: &RobotModel, params: VirtualControlParams) -> Result<Self, ControllerError> {
        params.validate()?;
        Ok(VirtualControl {
            params,
            rotational: model
                .joints()
                .iter()
                .map(|j| j.kind.is_rotational())
                .collect(),
            ws: PotentialWorkspace::new(model.dof()),
            singular_prev: [false; 6],
            zeta: DVector::zeros(model.dof()),
            fold: crate::fold_rate::FoldRateWorkspace::new(
                model
                    .joints()
                    .iter()
                    .map(|j| j.kind.is_rotational())
                    .collect(),
            ),
            pass: Type2Pass {
                command_prev: DVector::zeros(model.dof()),
                velocity: DVector::zeros(model.dof()),
                left: 0.0,
                velocity_limit: model.joints().iter().map(|j| j.limits.velocity).collect(),
            },
        })
    }
}

impl VelocityMethod for VirtualControl {
    const KIND: &'static str = "virtual_control";

    fn gain(&self) -> f64 {
        self.params.gain
    }

    fn reset(&mut self) {
        self.singular_prev = [false; 6];
        self.pass.command_prev.fill(0.0);
        self.pass.velocity.fill(0.0);
        self.pass.left = 0.0;
    }

    fn solve(&mut self, input: &VelocityInput<'_>, sol: &mut Solution) {
        let svd = &input.report.scaled;
        let eps = self.params.epsilon;
        let m = input.map.dim();
        let mut singular = [false; 6];
        let mut any = false;
        for i in 0..m.min(svd.sigma.len()) {
            // hysteresis: a singular mode stays singular up to ε·h
            let level = if self.singular_prev[i] {
                eps * self.params.hysteresis
            } else {
                eps
            };
            singular[i] = svd.sigma[i] < level;
            any |= singular[i];
        }
        let singular_prev = self.singular_prev;
        self.singular_prev = singular;
        let mut potential = 0.0;
        // the direction the null motion aligns to: the closed-loop demand ẋ̃_r. With the goal at
        // rest and the error below `rest_tolerance` there is none: aligning to the direction of
        // a small residual error moved the tip along ũ_s (a band mode's σ̃_s is not 0), which
        // grew that error and the drive with it.
        let mut d = Vector6::zeros();
        if self.params.null_input == NullInput::Align && any && self.params.null_gain > 0.0 {
            let x = input.xdot_scaled;
            let nx = x.norm();
            let at_rest = input.reference.twist() == Vector6::zeros();
            let settled =
                at_rest && nx < self.params.gain * self.params.rest_tolerance / input.length;
            if nx > 0.0 && !settled {
                for i in 0..m {
                    d[i] = x[i] / nx;
                }
            }
        }
        let align = d.iter().any(|x| *x != 0.0);
        if align {
            let kin = input.ctx.kin;
            potential = alignment_potential(
                &kin.jacobian,
                &kin.axis_world,
                &self.rotational,
                input.map,
                input.length,
                svd,
                &singular,
                &d,
                &mut self.ws,
            );
        } else {
            self.ws.gradient.fill(0.0);
        }
        let grad = &self.ws.gradient;
        let k_null = self.params.null_gain;
        // symmetry breaking along the smallest task mode's null direction
        let last = m.min(svd.sigma.len()).saturating_sub(1);
        let kick = if align
            && singular[last]
            && self.params.symmetry_breaking > 0.0
            && last < svd.v.ncols()
        {
            symmetry_breaking(
                grad,
                svd.v.column(last),
                potential,
                self.params.symmetry_breaking,
            )
        } else {
            0.0
        };
        // Type-1 or Type-2: c = ũ_sᵀ W dJ[ṽ_s] ṽ_s of the smallest mode
        let mut type2 = false;
        let mut reachable = true;
        let mut passing = false;
        if singular[last] && last < svd.v.ncols() {
            let kin = input.ctx.kin;
            let c = crate::fold_rate::fold_rate(
                &kin.jacobian,
                &kin.axis_world,
                svd,
                last,
                input.map.rows(),
                |i| input.map.weight(i, input.length),
                &mut self.fold,
            );
            let mut demand = 0.0;
            for i in 0..input.map.dim() {
                demand += svd.u[(i, last)] * input.xdot_scaled[i];
            }
            type2 = c.abs() > self.params.type2_rate;
            reachable = !type2 || demand * c > 0.0;
            let band = 2.0 * eps * self.params.hysteresis;
            passing = type2
                && self.params.type2_pass
                && self.pass.step(
                    svd,
                    last,
                    c,
                    demand,
                    singular_prev[last],
                    band,
                    input.ctx.dt,
                );
        }
        if !passing {
            self.pass.left = 0.0;
        }
        // the singular modes are a suffix of the sorted spectrum: rank = leading regular modes
        let rank = singular
            .iter()
            .take(m.min(svd.sigma.len()))
            .take_while(|s| !**s)
            .count();
        let r = solve_rank(
            svd,
            input.xdot_scaled,
            rank,
            |i| {
                if passing && i == last {
                    let mut z = 0.0;
                    for row in 0..svd.v.nrows() {
                        z += svd.v[(row, i)] * self.pass.velocity[row];
                    }
                    return z;
                }
                if !align || !reachable {
                    return 0.0;
                }
                let mut c = 0.0;
                for row in 0..grad.len().min(svd.v.nrows()) {
                    c += svd.v[(row, i)] * grad[row];
                }
                if i == last {
                    c += kick;
                }
                -k_null * c
            },
            &mut self.zeta,
            &mut sol.command,
        );
        sol.status = if r == 0 {
            Status::Tracking
        } else if passing {
            Status::EscapeThrough
        } else if align && potential > 1e-9 && !type2 {
            Status::SelfMotion
        } else {
            Status::NearSingular
        };
        sol.diagnostics.task_rank = m.saturating_sub(r);
        sol.diagnostics.potential = potential;
        sol.diagnostics.filter = eps;
        self.pass.command_prev.copy_from(&sol.command);
    }
}

impl Type2Pass {
    /// `(ṽ_s, c, ũ_sᵀ ẋ̃_r, last tick's q̇) => passing?`: the Type-2 pass. On the tick the
    /// smallest mode enters the singular band while the arm moves along ṽ_s towards the singular
    /// set (`c · ṽ_sᵀ q̇ < 0`: the signed σ̃_s = σ̃_s + c s falls) and the demand still points
    /// beyond it (`c · ũ_sᵀ ẋ̃_r < 0`, the side the singular set bounds: the goal lies through
    /// the singularity, not back on the branch the arm came from), and that motion was within
    /// the joints' velocity limits (a faster one was scaled down and the arm lags), the joint
    /// velocity along ṽ_s is
    /// kept (`velocity`) until the mode is regular again on the other side, or for twice
    /// the time that speed needs to cross the band (`2 · band / |c ṽ_sᵀ q̇|`, band = 2εh). Mamunuzzaman and
    /// Mareczek (2023) §5: at a Type-2 point only the null direction moves, and moving along it
    /// passes the singularity; holding it at 0 (the behaviour without the pass) stops the arm on
    /// the border and turns it back on the branch it came from.
    fn step(
        &mut self,
        svd: &singular_analysis::Svd,
        last: usize,
        c: f64,
        demand: f64,
        was_singular: bool,
        band: f64,
        dt: f64,
    ) -> bool {
        if self.left > 0.0 {
            self.left -= dt;
            return true;
        }
        if was_singular {
            return false;
        }
        let v_s = svd.v.column(last);
        let speed = v_s.dot(&self.command_prev);
        if c * speed >= 0.0 || speed.abs() < 1e-9 || demand * c >= 0.0 {
            return false;
        }
        // an approach faster than the joints can go was scaled down: the arm lags its goal, which
        // may already have turned back, and a pass at the scaled speed would fall further behind
        let lagging = self
            .command_prev
            .iter()
            .zip(&self.velocity_limit)
            .any(|(v, l)| v.abs() > *l);
        if lagging {
            return false;
        }
        self.velocity.copy_from(&v_s);
        self.velocity *= speed;
        self.left = 2.0 * band / (c * speed).abs();
        true
    }
}
