//! The thin layer over the matrix-level cores: the [`Controller`] trait and what a step reads.

use singular_analysis::{AnalysisParams, SingularityData, TaskSpace};
use singular_kinematics::KinematicsData;
use singular_model::RobotModel;

use crate::goal::trajectory::Trajectory;
use crate::solution::{CommandKind, Solution};

/// Everything one step reads. Prerequisites, at the same state (q, q̇):
/// `singular_kinematics::update_kinematics` (poses, J, J̇q̇) and `singular_analysis::analyze` with a
/// [`SingularityData`] built for the controller's [`Controller::task`].
pub struct StepContext<'a> {
    /// The model.
    pub model: &'a RobotModel,
    /// Kinematics of the current state (J in the world frame, linear rows first).
    pub kin: &'a KinematicsData,
    /// Singularity analysis of the current task Jacobian.
    pub analysis: &'a SingularityData,
    /// The parameters the analysis ran with (the characteristic length L = `length()` of the scaling
    /// W = diag(1/L, 1/L, 1/L, 1, 1, 1) is taken from here, so controller and analysis agree).
    pub analysis_params: &'a AnalysisParams,
    /// The goal (controllers may look ahead, e.g. the type-II fold-back).
    pub goal: &'a dyn Trajectory,
    /// Time of this step (s).
    pub t: f64,
    /// Control period (s), > 0.
    pub dt: f64,
}

impl<'a> StepContext<'a> {
    /// A context put together by hand, for driving a controller on data of your choosing
    /// (tests, replays). In a control loop, [`crate::stack::ControlStack::tick`] builds it.
    pub fn new(
        model: &'a RobotModel,
        kin: &'a KinematicsData,
        analysis: &'a SingularityData,
        analysis_params: &'a AnalysisParams,
        goal: &'a dyn Trajectory,
        t: f64,
        dt: f64,
    ) -> Self {
        Self {
            model,
            kin,
            analysis,
            analysis_params,
            goal,
            t,
            dt,
        }
    }
}

/// A singularity-handling controller: `(model, kinematics, analysis, goal, t) => Solution`.
///
/// Built once (all buffers sized from the model), then stepped; a step neither allocates nor
/// panics, and reaching a singularity shows up as a [`crate::solution::Status`].
pub trait Controller {
    /// The controller kind as in the scenario TOML (`"dls"`, `"osc_type2"`, …).
    fn kind(&self) -> &'static str;
    /// Joint velocity or joint torque.
    fn command_kind(&self) -> CommandKind;
    /// The task rows this controller works on (build the analysis with the same).
    fn task(&self) -> TaskSpace;
    /// Forgets all internal state (modes, held signs, stored Jacobians).
    fn reset(&mut self);
    /// `(q, q̇, J, J̇q̇, analysis, x_d(t)) => command`: one control step.
    fn step(&mut self, ctx: &StepContext<'_>) -> &Solution;
    /// The last solution.
    fn solution(&self) -> &Solution;
}
