//! Kinematics and joint-space dynamics of a [`singular_model::RobotModel`].
//!
//! Free functions over the model and small per-stage data ([`KinematicsData`],
//! [`DynamicsData`]), allocated once; no function here allocates or panics after `new`.
//!
//! Conventions: the root link frame is the world frame; Jacobians are geometric, of the tip
//! origin, expressed in the world frame, 6×n with rows `(v; ω)`: **linear first**.
//!
//! One control step's kinematic stages:
//! 1. [`forward_kinematics`] `(q) => (poses, axes, world_from_tip)`
//! 2. [`tip_jacobian`] `(poses) => J`
//! 3. [`bias_acceleration`] `(q̇) => (J q̇, J̇ q̇)`
//! 4. [`mass_matrix`] `(poses) => M`; [`coriolis_and_gravity`] `(q̇) => (b, g)`; both at once
//!    with the body inertias computed once, [`dynamics_terms`] `(q̇) => (M, b, g)`
//!
//! Searches that only move the joints near the root (the singularity analysis' reach model)
//! can run stage 1 up to one body with [`body_poses_upto`], the same bits for those bodies.
//!
//! ```
//! use singular_kinematics::{forward_kinematics, tip_jacobian, KinematicsData};
//! use nalgebra::DVector;
//! let model = singular_model::sample::planar_2r();
//! let mut kin = KinematicsData::new(&model);
//! forward_kinematics(&model, &mut kin, &DVector::from_vec(vec![0.0, 0.0]));
//! tip_jacobian(&model, &mut kin);
//! assert!((kin.world_from_tip.translation.x - 2.0).abs() < 1e-12);
//! ```
#![warn(missing_docs)]

mod bias;
mod cholesky;
mod crba;
mod data;
mod forward;
mod forward_dynamics;
mod inverse;
mod jacobian;
mod jacobian_derivative;
mod rnea;
mod spatial;

pub use bias::{bias_acceleration, update_kinematics};
pub use cholesky::{
    cholesky_factor, cholesky_in_place, cholesky_lower, cholesky_solve_in_place,
    cholesky_solve_lower, NotPositiveDefinite,
};
pub use crba::mass_matrix;
pub use data::{DynamicsData, KinematicsData};
pub use forward::{
    body_poses_upto, forward_kinematics, point_in_world, world_from_body, world_from_link,
};
pub use forward_dynamics::forward_dynamics;
pub use inverse::{solve_ik, solve_ik_multistart};
pub use jacobian::{point_jacobian, tip_jacobian};
pub use jacobian_derivative::{jacobian_derivative, jacobian_directional, jacobian_partial};
pub use rnea::{coriolis_and_gravity, dynamics_terms, rnea};
pub use spatial::{Twist, Wrench};

/// The names a kinematics and dynamics loop uses: `use singular_kinematics::prelude::*;`.
pub mod prelude {
    pub use crate::{
        dynamics_terms, mass_matrix, tip_jacobian, update_kinematics, DynamicsData, KinematicsData,
    };
}
