//! Singularity-handling controllers for serial arms: the DLS family, singular value filtering,
//! the singularity-consistent adjoint method, Mamunuzzaman and Mareczek's (2023) virtual control, and operational-space
//! control with the type-II paper's type-II handling.
//!
//! Layered API (house style P5):
//! * a **core function per method over plain matrices** (`dls::solve(J̃, ẋ̃, params, q̇)`,
//!   `svf::solve(svd, ẋ̃, ν, σ0, q̇)`, `sc_adjoint::solve(..)`, `osc::solve(J, chol M, b+g, F*,
//!   ..)`, …);
//! * a thin [`Controller`] over `(model, kinematics, analysis, goal, t)` ([`StepContext`]),
//!   returning a [`Solution`]: the command (joint velocity or torque, preallocated), a
//!   [`Status`] (reaching a singularity is a status, never an error) and [`Diagnostics`];
//! * controllers and goals as serde data: [`ControllerSpec`] (`kind = "dls"`, …) and
//!   [`GoalSpec`] (`kind = "line"`, …), validated at build time into [`ControllerError`].
//!
//! One step, after `kinematics::update_kinematics` and `singularity::analyze` at the same
//! state: `(q, q̇, J, J̇q̇, SVD of J̃ = W J, x_d(t)) => command`. Velocity methods compute
//! `q̇ = J̃# W (ẋ_d + K e)` (thresholds on the scaled σ̃ of the analysis); torque methods compute
//! M, b, g and the Cholesky factor of M themselves. Joint velocity and torque limits of the
//! model are always enforced. No step allocates or panics.
//!
//! ```
//! use controllers::{ControlStack, ControllerSpec, GoalSpec, Trajectory};
//! use nalgebra::DVector;
//! let model = robot_model::sample::planar(&[1.0, 1.0, 1.0]);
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
pub mod dls;
pub mod dls_selective;
pub mod dls_variable;
mod error;
mod fold_rate;
mod frames;
mod gains;
mod goal_spec;
mod limits;
pub mod linalg;
mod orientation;
pub mod osc;
pub mod osc_dls;
pub mod osc_svf;
pub mod osc_type2;
pub mod osc_type2_need;
pub mod path;
pub mod pinv;
pub mod potential;
mod resolved_rate;
pub mod sc_adjoint;
mod solution;
mod spec;
pub mod sr_inverse;
mod stack;
pub mod svf;
mod task;
mod trajectory;
pub mod virtual_control;

pub use controller::{Controller, StepContext};
pub use dls::{Dls, DlsParams};
pub use dls_selective::{DlsSelective, DlsSelectiveParams};
pub use dls_variable::{DlsVariable, DlsVariableParams};
pub use error::ControllerError;
pub use frames::{point_in_world, rotation_in_world, world_from_fixed_link, FixedFrame};
pub use gains::OscGains;
pub use goal_spec::{CircleSpec, GoalSpec, HoldSpec, LineSpec, OrientationSpec, WaypointsSpec};
pub use limits::{clip_to_limits, scale_to_limits, JointLimitSet};
pub use orientation::{log_map, orientation_error, orientation_error_cross};
pub use osc::{LambdaInverse, Osc, OscInfo, OscParams, OscWorkspace};
pub use osc_dls::{OscDls, OscDlsParams};
pub use osc_svf::{OscSvf, OscSvfParams};
pub use osc_type2::{BoundaryJacobian, OscType2, OscType2Params, Type2Mode, Type2Variant};
pub use path::{saturated_goal_law, LinePath};
pub use pinv::{Pinv, PinvParams};
pub use resolved_rate::{ResolvedRate, VelocityInput, VelocityMethod};
pub use sc_adjoint::{ScAdjoint, ScAdjointParams, ScBranch, ScState};
pub use solution::{CommandKind, Diagnostics, ModeTracker, Solution, Status, Transition};
pub use spec::ControllerSpec;
pub use sr_inverse::{SrInverse, SrInverseParams};
pub use stack::{world_from_tip_at, ControlStack, StackError};
pub use svf::{Svf, SvfParams};
pub use task::{TaskMap, TaskSelection, TrackingError};
pub use trajectory::{
    Circle, Goal, Hold, Line, MinJerk, OrientationProfile, Reference, Segment, Trajectory,
    Waypoints,
};
pub use virtual_control::{NullInput, VirtualControl, VirtualControlParams};
