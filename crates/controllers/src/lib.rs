//! Singularity-handling controllers for serial arms: the DLS family, singular value filtering,
//! the singularity-consistent adjoint method, Mamunuzzaman and Mareczek's (2023) virtual control, and operational-space
//! control with the type-II paper's type-II handling.
//!
//! Layered API (house style P5), one file per algorithm, modules named for what they hold:
//! * [`velocity`] and [`torque`]: a **core function per method over plain matrices**
//!   ([`velocity::dls::solve`]`(J̃, ẋ̃, params, q̇)`, [`velocity::svf::solve`]`(svd, ẋ̃, ν, σ0,
//!   q̇)`, [`velocity::sc_adjoint::solve`], [`torque::osc::solve`]`(J, chol M, b+g, F*, ..)`, …)
//!   next to the method's parameters and its controller;
//! * a thin [`Controller`](controller::Controller) over `(model, kinematics, analysis, goal,
//!   t)` ([`StepContext`](controller::StepContext)), returning a
//!   [`Solution`](solution::Solution): the command (joint velocity or torque, preallocated), a
//!   [`Status`](solution::Status) (reaching a singularity is a status, never an error) and
//!   [`Diagnostics`](solution::Diagnostics);
//! * controllers and goals as serde data: [`ControllerSpec`](spec::ControllerSpec)
//!   (`kind = "dls"`, …) and [`GoalSpec`](goal::GoalSpec) (`kind = "line"`, …), validated at
//!   build time into [`ControllerError`](error::ControllerError);
//! * [`ControlStack`](stack::ControlStack), the library-owned tick that composes kinematics →
//!   analysis → controller; [`prelude`] holds it and the types a loop names.
//!
//! One step, after `singular_kinematics::update_kinematics` and `singular_analysis::analyze` at the same
//! state: `(q, q̇, J, J̇q̇, SVD of J̃ = W J, x_d(t)) => command`. Velocity methods compute
//! `q̇ = J̃# W (ẋ_d + K e)` (thresholds on the scaled σ̃ of the analysis); torque methods compute
//! M, b, g and the Cholesky factor of M themselves. Joint velocity, torque and position limits of
//! the model are always enforced ([`limits`]). No step allocates or panics.
//!
//! ```
//! use singular_control::prelude::*;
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

pub mod controller;
pub mod error;
mod fold_rate;
pub mod frames;
pub mod goal;
pub mod limits;
mod linalg;
pub mod orientation;
pub mod potential;
pub mod solution;
pub mod spec;
pub mod stack;
pub mod task;
pub mod torque;
pub mod velocity;

/// The types a control loop names: `use singular_control::prelude::*;`.
pub mod prelude {
    pub use crate::controller::{Controller, StepContext};
    pub use crate::error::ControllerError;
    pub use crate::goal::{Goal, GoalSpec, Reference, Trajectory};
    pub use crate::solution::{CommandKind, Diagnostics, Solution, Status};
    pub use crate::spec::ControllerSpec;
    pub use crate::stack::{ControlStack, StackError};
    pub use crate::task::TaskSelection;
}
