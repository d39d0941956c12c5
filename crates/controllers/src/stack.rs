//! The control stack: the one place that composes a control tick.
//!
//! `(t, q, q̇) => Solution`: forward kinematics, J and J̇q̇ (`singular_kinematics::update_kinematics`),
//! the singularity analysis of the controller's task rows (`singular_analysis::analyze`), then
//! [`Controller::step`]. Everything the tick reads is owned here and sized once for the model,
//! so a tick neither allocates nor panics. The runner, the benches, the tests and the rapier
//! plugin all tick through this type; nothing else builds a [`StepContext`].
//!
//! ```
//! use singular_control::{stack::ControlStack, spec::ControllerSpec, goal::GoalSpec};
//! use nalgebra::DVector;
//! let model = singular_model::sample::planar(&[1.0, 1.0, 1.0]);
//! let spec: ControllerSpec = toml::from_str("kind = \"dls\"\ntask = \"planar\"").unwrap();
//! let goal: GoalSpec = toml::from_str("kind = \"line\"\nto = [1.5, 1.5, 0.0]\nduration = 1.0").unwrap();
//! let q = DVector::from_vec(vec![0.3, 0.8, 0.5]);
//! let mut stack = ControlStack::from_specs(&model, &spec, &goal, &q, 1e-3).unwrap();
//! let sol = stack.tick(0.0, &q, &DVector::zeros(3));
//! assert_eq!(sol.command.len(), 3);
//! ```

use nalgebra::{DVector, Isometry3, Vector3};
use singular_analysis::{analyze, AnalysisParams, SingularityData};
use singular_kinematics::{update_kinematics, KinematicsData};
use singular_model::RobotModel;

use crate::controller::{Controller, StepContext};
use crate::error::ControllerError;
use crate::goal::goal_spec::GoalSpec;
use crate::goal::trajectory::{Goal, Reference, Trajectory};
use crate::orientation::orientation_error;
use crate::solution::Solution;
use crate::spec::ControllerSpec;

/// Why a [`ControlStack`] could not be built; each variant names the part at fault.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum StackError {
    /// The controller spec did not build for this model.
    #[error("controller: {0}")]
    Controller(ControllerError),
    /// The goal spec did not build from the start pose.
    #[error("goal: {0}")]
    Goal(ControllerError),
    /// A start state or the period has the wrong size or value.
    #[error("{field}: {reason}")]
    Invalid {
        /// `q0` or `dt`.
        field: &'static str,
        /// What is wrong.
        reason: String,
    },
}

/// The tool pose `world_from_tip` at `q` (forward kinematics; allocates a kinematics buffer,
/// for set-up code, not the loop). `q` must have `model.dof()` entries.
pub fn world_from_tip_at(model: &RobotModel, q: &DVector<f64>) -> Isometry3<f64> {
    let mut kin = KinematicsData::new(model);
    update_kinematics(model, &mut kin, q, &DVector::zeros(model.dof()));
    kin.world_from_tip
}

/// A controller with its goal and every buffer its tick reads, built for one model.
///
/// `G` is the goal: a built [`Goal`] by default, or any [`Trajectory`].
pub struct ControlStack<G: Trajectory = Goal> {
    model: RobotModel,
    kin: KinematicsData,
    analysis: SingularityData,
    params: AnalysisParams,
    controller: Box<dyn Controller>,
    goal: G,
    dt: f64,
    /// The solution of a tick whose state had the wrong length (zero command, invalid input).
    rejected: Solution,
}

impl ControlStack<Goal> {
    /// Builds the controller from `spec` and the goal from `goal`, whose start pose is the tool
    /// pose at `q0` (the stack does that forward kinematics itself); `dt` is the control period.
    pub fn from_specs(
        model: &RobotModel,
        spec: &ControllerSpec,
        goal: &GoalSpec,
        q0: &DVector<f64>,
        dt: f64,
    ) -> Result<Self, StackError> {
        check_len("q0", q0.len(), model.dof())?;
        let controller = spec.build(model).map_err(StackError::Controller)?;
        let goal = goal
            .build(model, &world_from_tip_at(model, q0))
            .map_err(StackError::Goal)?;
        ControlStack::new(model, controller, goal, dt)
    }
}

impl<G: Trajectory> ControlStack<G> {
    /// Wraps a built controller and goal; sizes the kinematics and analysis buffers for `model`
    /// and the controller's task rows. The model is cloned once.
    pub fn new(
        model: &RobotModel,
        controller: Box<dyn Controller>,
        goal: G,
        dt: f64,
    ) -> Result<Self, StackError> {
        if !(dt.is_finite() && dt > 0.0) {
            return Err(StackError::Invalid {
                field: "dt",
                reason: format!("must be finite and > 0 (got {dt})"),
            });
        }
        let task = controller.task();
        check_len(
            "controller command",
            controller.solution().command.len(),
            model.dof(),
        )?;
        let rejected = Solution::new(model.dof(), controller.command_kind());
        Ok(ControlStack {
            rejected,
            model: model.clone(),
            kin: KinematicsData::new(model),
            analysis: SingularityData::new(model, task),
            params: AnalysisParams::for_model(model),
            controller,
            goal,
            dt,
        })
    }

    /// One control tick, `(t, q, q̇) => Solution`: FK, J, J̇q̇, the singularity analysis and
    /// the controller step at the measured state. `q` and `q̇` have `dof` entries (model
    /// joint order); the returned command is a joint velocity or a joint torque (see
    /// [`Solution::kind`]). A state of the wrong length is not ticked: the solution is then
    /// a zero command with [`crate::solution::Status::InvalidInput`], and the kinematics keep the last
    /// good state.
    pub fn tick(&mut self, t: f64, q: &DVector<f64>, qd: &DVector<f64>) -> &Solution {
        let n = self.model.dof();
        if q.len() != n || qd.len() != n {
            self.rejected.set_invalid();
            return &self.rejected;
        }
        update_kinematics(&self.model, &mut self.kin, q, qd);
        analyze(&self.model, &self.kin, &self.params, &mut self.analysis);
        self.step_controller(t)
    }

    /// Only the controller step of a tick, on the kinematics and analysis of the last
    /// [`ControlStack::tick`] (benchmarks time the controller alone with it).
    pub fn step_controller(&mut self, t: f64) -> &Solution {
        let ctx = StepContext {
            model: &self.model,
            kin: &self.kin,
            analysis: &self.analysis,
            analysis_params: &self.params,
            goal: &self.goal,
            t,
            dt: self.dt,
        };
        self.controller.step(&ctx)
    }

    /// The tool pose error of the last tick against `reference`, world frame:
    /// `(p_d − p, e_o)` in (m, rad), `e_o` as in [`crate::orientation::orientation_error`].
    pub fn pose_error(&self, reference: &Reference) -> (Vector3<f64>, Vector3<f64>) {
        let pose = &self.kin.world_from_tip;
        (
            reference.position - pose.translation.vector,
            orientation_error(&pose.rotation.to_rotation_matrix(), &reference.rotation),
        )
    }

    /// The controller's last solution (a tick rejected for its state's length leaves it as it
    /// was).
    pub fn solution(&self) -> &Solution {
        self.controller.solution()
    }

    /// The model the stack was built for.
    pub fn model(&self) -> &RobotModel {
        &self.model
    }

    /// Kinematics of the last tick's state (poses, J, J̇q̇).
    pub fn kinematics(&self) -> &KinematicsData {
        &self.kin
    }

    /// Singularity analysis of the last tick.
    pub fn analysis(&self) -> &SingularityData {
        &self.analysis
    }

    /// The analysis parameters (characteristic length of the task scaling).
    pub fn analysis_params(&self) -> &AnalysisParams {
        &self.params
    }

    /// The controller.
    pub fn controller(&self) -> &dyn Controller {
        self.controller.as_ref()
    }

    /// The goal.
    pub fn goal(&self) -> &G {
        &self.goal
    }

    /// The goal, to replace or retarget between ticks.
    pub fn goal_mut(&mut self) -> &mut G {
        &mut self.goal
    }

    /// The control period (s).
    pub fn dt(&self) -> f64 {
        self.dt
    }

    /// Forgets the controller's internal state (modes, held signs, stored Jacobians).
    pub fn reset(&mut self) {
        self.controller.reset();
    }
}

fn check_len(field: &'static str, got: usize, dof: usize) -> Result<(), StackError> {
    if got == dof {
        Ok(())
    } else {
        Err(StackError::Invalid {
            field,
            reason: format!("expected {dof} values (one per joint), got {got}"),
        })
    }
}
