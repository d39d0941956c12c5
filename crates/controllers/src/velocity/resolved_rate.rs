//! Shared closed loop of the velocity-level controllers: `q̇ = J̃# W (ẋ_d + K e)`.
//!
//! [`ResolvedRate`] is the thin [`Controller`] over a matrix-level [`VelocityMethod`]: it builds
//! the scaled task Jacobian `J̃ = W J` and the scaled reference `ẋ̃_r = W (ẋ_d + K e)`, calls the
//! method, enforces the joint velocity limits (whole-vector scaling, direction kept) and the
//! joint position limits (`joint_stops.rs`), and fills the tracking diagnostics.

use nalgebra::{DMatrix, DVector, Vector6};
use singular_analysis::{SingularityReport, TaskSpace};
use singular_model::RobotModel;

use crate::controller::{Controller, StepContext};
use crate::error::ControllerError;
use crate::goal::Reference;
use crate::limits::joint_stops::JointStops;
use crate::limits::{all_finite, scale_to_limits, JointLimitSet};
use crate::solution::{CommandKind, Solution, Status};
use crate::task::{tip_state, TaskMap, TrackingError};

/// What a velocity method reads in one step.
pub struct VelocityInput<'a> {
    /// Scaled task Jacobian `J̃ = W J` (m×n).
    pub j_scaled: &'a DMatrix<f64>,
    /// Raw task Jacobian `J` (m×n, SI).
    pub j_raw: &'a DMatrix<f64>,
    /// Scaled task reference velocity `ẋ̃_r = W (ẋ_d + K e)` (m).
    pub xdot_scaled: &'a DVector<f64>,
    /// Raw task reference velocity `ẋ_r = ẋ_d + K e` (m, SI).
    pub xdot_raw: &'a DVector<f64>,
    /// The goal's reference at this tick (pose, ẋ_d, ẍ_d; world frame).
    pub reference: &'a Reference,
    /// The analysis of this state (`report.scaled` is the SVD of `J̃`).
    pub report: &'a SingularityReport,
    /// The task rows.
    pub map: &'a TaskMap,
    /// Characteristic length L (m) of W.
    pub length: f64,
    /// The whole step context (model, kinematics, goal, t, dt).
    pub ctx: &'a StepContext<'a>,
}

/// A velocity-level method: `(J̃, ẋ̃_r, analysis) => q̇` written into `sol.command`, with status
/// and the damping/filter it applied in `sol.diagnostics`. Must not allocate or panic.
pub trait VelocityMethod {
    /// Kind name as in the scenario TOML.
    const KIND: &'static str;
    /// The closed-loop gain K (1/s) on the pose error.
    fn gain(&self) -> f64;
    /// One step.
    fn solve(&mut self, input: &VelocityInput<'_>, sol: &mut Solution);
    /// Forget internal state.
    fn reset(&mut self) {}
}

/// Resolved-rate controller with closed-loop error feedback around a [`VelocityMethod`].
#[derive(Debug, Clone)]
pub struct ResolvedRate<M> {
    /// The method (its params and workspace).
    pub method: M,
    map: TaskMap,
    limits: JointLimitSet,
    stops: JointStops,
    j_raw: DMatrix<f64>,
    j_scaled: DMatrix<f64>,
    xd_raw: DVector<f64>,
    xd_scaled: DVector<f64>,
    sol: Solution,
}

impl<M: VelocityMethod> ResolvedRate<M> {
    /// Sizes every buffer for `model` and the task `task`.
    pub fn new(model: &RobotModel, task: TaskSpace, method: M) -> Result<Self, ControllerError> {
        let map = TaskMap::new(task);
        let (m, n) = (map.dim(), model.dof());
        if m == 0 || n == 0 {
            return Err(ControllerError::Unsupported {
                reason: format!("task dimension {m}, dof {n}"),
            });
        }
        Ok(ResolvedRate {
            method,
            map,
            limits: JointLimitSet::from_model(model),
            stops: JointStops::from_model(model),
            j_raw: DMatrix::zeros(m, n),
            j_scaled: DMatrix::zeros(m, n),
            xd_raw: DVector::zeros(m),
            xd_scaled: DVector::zeros(m),
            sol: Solution::new(n, CommandKind::JointVelocity),
        })
    }
}

/// Checks the analysis belongs to this task and state: same shape and the same raw task
/// Jacobian (a stale or mismatched analysis would silently use wrong singular vectors).
pub(crate) fn analysis_matches(ctx: &StepContext<'_>, map: &TaskMap, j_raw: &DMatrix<f64>) -> bool {
    let a = &ctx.analysis.task_jacobian;
    let rep = &ctx.analysis.report;
    let (m, n) = (map.dim(), j_raw.ncols());
    if ctx.analysis.task != map.space() || a.nrows() != m || a.ncols() != n || ctx.kin.dof() != n {
        return false;
    }
    if rep.scaled.u.nrows() != m || rep.scaled.v.nrows() != n || rep.raw.u.nrows() != m {
        return false;
    }
    a.as_slice()
        .iter()
        .zip(j_raw.as_slice())
        .all(|(x, y)| (x - y).abs() <= 1e-9 * (1.0 + y.abs()))
}

impl<M: VelocityMethod> Controller for ResolvedRate<M> {
    fn kind(&self) -> &'static str {
        M::KIND
    }

    fn command_kind(&self) -> CommandKind {
        CommandKind::JointVelocity
    }

    fn task(&self) -> TaskSpace {
        self.map.space()
    }

    fn reset(&mut self) {
        self.method.reset();
        self.sol.command.fill(0.0);
        self.sol.begin();
    }

    fn step(&mut self, ctx: &StepContext<'_>) -> &Solution {
        self.sol.begin();
        let length = ctx.analysis_params.length();
        self.map.jacobian(&ctx.kin.jacobian, None, &mut self.j_raw);
        self.map
            .jacobian(&ctx.kin.jacobian, Some(length), &mut self.j_scaled);
        if !(length > 0.0) || !analysis_matches(ctx, &self.map, &self.j_raw) {
            self.sol.set_invalid();
            return &self.sol;
        }
        // reference and closed-loop task velocity
        let r = ctx.goal.sample(ctx.t);
        let (p, rot, twist) = tip_state(ctx.kin);
        let err = TrackingError::new(&p, &rot, &twist, &r);
        let xr: Vector6<f64> = r.twist() + err.pose * self.method.gain();
        self.map.select(&xr, None, &mut self.xd_raw);
        self.map.select(&xr, Some(length), &mut self.xd_scaled);
        let rep = &ctx.analysis.report;
        {
            let input = VelocityInput {
                j_scaled: &self.j_scaled,
                j_raw: &self.j_raw,
                xdot_scaled: &self.xd_scaled,
                xdot_raw: &self.xd_raw,
                reference: &r,
                report: rep,
                map: &self.map,
                length,
                ctx,
            };
            self.method.solve(&input, &mut self.sol);
        }
        // limits, health
        let d = &mut self.sol.diagnostics;
        if d.task_rank == 0 {
            d.task_rank = self.map.dim();
        }
        d.region = rep.classification.region;
        d.boundary_indicator = rep.classification.boundary_indicator;
        if d.sigma_used == 0.0 {
            d.sigma_used = rep.sigma_min_scaled;
        }
        let (ep, eo) = err.task_norms(&self.map);
        d.position_error = ep;
        d.orientation_error = eo;
        if !all_finite(&self.sol.command) {
            self.sol.set_invalid();
            return &self.sol;
        }
        // tight joints saturated on their own first, the task re-solved in the others
        let held_tight = if self.limits.any_tight() {
            self.stops.hold_velocity(
                &ctx.kin.q,
                &mut self.sol.command,
                &self.j_scaled,
                &self.limits.tight_velocity,
            )
        } else {
            0
        };
        let s = scale_to_limits(&mut self.sol.command, &self.limits.velocity);
        self.sol.diagnostics.saturation_scale = s;
        let held = held_tight
            + self.stops.hold_velocity(
                &ctx.kin.q,
                &mut self.sol.command,
                &self.j_scaled,
                &self.limits.velocity,
            );
        if s < 1.0 || held > 0 {
            self.sol.diagnostics.saturated = true;
            if self.sol.status == Status::Tracking {
                self.sol.status = Status::Saturated;
            }
        }
        &self.sol
    }

    fn solution(&self) -> &Solution {
        &self.sol
    }
}

/// Status from the analysis region: `Tracking` when regular, `NearSingular` otherwise.
pub(crate) fn region_status(report: &SingularityReport) -> Status {
    match report.classification.region {
        singular_analysis::Region::Regular => Status::Tracking,
        _ => Status::NearSingular,
    }
}
