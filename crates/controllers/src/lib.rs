//! Singularity-handling controllers for serial arms: the DLS family, singular value filtering,
//! the singularity-consistent adjoint method, Mamunuzzaman and Mareczek's (2023) virtual control, and operational-space
//! control with the type-II paper's type-II handling.
//!
//! Layered API (house style P5); every item is exported once, flat, from the crate root (the
//! modules are private, one file per algorithm):
//! * a **core function per method over plain matrices** ([`dls_solve`]`(J̃, ẋ̃, params, q̇)`,
//!   [`svf_solve`]`(svd, ẋ̃, ν, σ0, q̇)`, [`sc_adjoint_solve`], [`osc_solve`]`(J, chol M, b+g,
//!   F*, ..)`, …);
//! * a thin [`Controller`] over `(model, kinematics, analysis, goal, t)` ([`StepContext`]),
//!   returning a [`Solution`]: the command (joint velocity or torque, preallocated), a
//!   [`Status`] (reaching a singularity is a status, never an error) and [`Diagnostics`];
//! * controllers and goals as serde data: [`ControllerSpec`] (`kind = "dls"`, …) and
//!   [`GoalSpec`] (`kind = "line"`, …), validated at build time into [`ControllerError`].
//!
//! One step, after `singular_kinematics::update_kinematics` and `singular_analysis::analyze` at the same
//! state: `(q, q̇, J, J̇q̇, SVD of J̃ = W J, x_d(t)) => command`. Velocity methods compute
//! `q̇ = J̃# W (ẋ_d + K e)` (thresholds on the scaled σ̃ of the analysis); torque methods compute
//! M, b, g and the Cholesky factor of M themselves. Joint velocity and torque limits of the
//! model are always enforced. No step allocates or panics.
//!
//! ```
//! use singular_control::{ControlStack, ControllerSpec, GoalSpec, Trajectory};
//! use nalgebra::DVector;
//! let model = singular_model::sample::planar(&[1.0, 1.0, 1.0]);
//! let spec: ControllerSpec = toml::from_str("kind = \"dls\"\ntask = \"planar\"").unwrap();
//! let goal: GoalSpec = toml::from_str("kind = \"line\"\nto = [1.5, 1.5, 0.0]\nduration = 1.0").unwrap();
//! let (mut q, qd) = (DVector::from_vec(vec![0.3, 0.8, 0.5]), DVector::zeros(3));
//! let mut stack = ControlStack::from_specs(&model, &spec, &goal, &q, 1e-3).unwrap();
//! // an ideal velocity plant, q ← q + dt q̇_cmd (a physics engine goes here)
//! for k in 0..=1200 {
//!     let t = k as f64 * 1e-3;
//!     let qd_cmd = &stack.tick(t, &q, &qd).command;
//!     q.axpy(1e-3, qd_cmd, 1.0);
//! }
//! let (e, _) = stack.pose_error(&stack.goal().sample(1.2));
//! assert!(e.norm() < 1e-3);
//! ```
#![warn(missing_docs)]
#![deny(bare_trait_objects)]

mod controller;
mod dls;
mod dls_selective;
mod dls_variable;
mod error;
mod fold_rate;
mod frames;
mod gains;
mod goal_spec;
mod joint_stops;
mod limits;
mod linalg;
mod orientation;
mod osc;
mod osc_dls;
mod osc_svf;
mod osc_type2;
mod osc_type2_need;
mod path;
mod pinv;
mod potential;
mod resolved_rate;
mod sc_adjoint;
mod solution;
mod spec;
mod sr_inverse;
mod stack;
mod svf;
mod task;
mod trajectory;
mod virtual_control;

pub use controller::{Controller, StepContext};
pub use dls::{damped_solve, solve as dls_solve};
pub use dls::{Dls, DlsParams};
pub use dls_selective::solve as dls_selective_solve;
pub use dls_selective::{DlsSelective, DlsSelectiveParams};
pub use dls_variable::{damping_squared as variable_damping_squared, solve as dls_variable_solve};
pub use dls_variable::{DlsVariable, DlsVariableParams};
pub use error::ControllerError;
pub use frames::{point_in_world, rotation_in_world, world_from_fixed_link, FixedFrame};
pub use gains::OscGains;
pub use goal_spec::{CircleSpec, GoalSpec, HoldSpec, LineSpec, OrientationSpec, WaypointsSpec};
pub use joint_stops::{STOP_ACCEL_RATE, STOP_DAMPING, STOP_MARGIN, STOP_RATE};
pub use limits::{clip_to_limits, scale_to_limits, JointLimitSet};
pub use orientation::{log_map, orientation_error, orientation_error_cross};
pub use osc::{solve as osc_solve, task_acceleration, VELOCITY_GUARD_GAIN};
pub use osc::{LambdaInverse, Osc, OscInfo, OscParams, OscWorkspace};
pub use osc_dls::{OscDls, OscDlsParams};
pub use osc_svf::filtered_jacobian;
pub use osc_svf::{OscSvf, OscSvfParams};
pub use osc_type2::{BoundaryJacobian, OscType2, OscType2Params, Type2Mode, Type2Variant};
pub use path::{saturated_goal_law, LinePath};
pub use pinv::solve as pinv_solve;
pub use pinv::{Pinv, PinvParams};
pub use potential::{alignment_potential, symmetry_breaking, PotentialWorkspace};
pub use resolved_rate::{ResolvedRate, VelocityInput, VelocityMethod};
pub use sc_adjoint::{solve as sc_adjoint_solve, ScInput, ScOutput};
pub use sc_adjoint::{ScAdjoint, ScAdjointParams, ScBranch, ScState};
pub use solution::{CommandKind, Diagnostics, ModeTracker, Solution, Status, Transition};
pub use spec::ControllerSpec;
pub use sr_inverse::{damping as sr_damping, solve as sr_inverse_solve};
pub use sr_inverse::{SrInverse, SrInverseParams};
pub use stack::{world_from_tip_at, ControlStack, StackError};
pub use svf::{filter as svf_filter, solve as svf_solve};
pub use svf::{Svf, SvfParams};
pub use task::{TaskMap, TaskSelection, TrackingError};
pub use trajectory::{
    Circle, Goal, Hold, Line, MinJerk, OrientationProfile, Reference, Segment, Trajectory,
    Waypoints,
};
pub use virtual_control::{
    solve as virtual_control_solve, solve_rank as virtual_control_solve_rank,
};
pub use virtual_control::{NullInput, VirtualControl, VirtualControlParams};
