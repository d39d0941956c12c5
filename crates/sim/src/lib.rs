//! The simulator adapter: the arm of a [`singular_model::RobotModel`] as an f64 rapier multibody
//! ([`RapierEnv`]), the model's own dynamics integrated with RK4 ([`IdealEnv`]), and a plugin
//! API that embeds the arm and a controller in somebody else's rapier scene ([`ArmHandles`]).
//!
//! This is the only crate that names rapier types (style P13). Everything rapier-specific
//! lives here: the glam ↔ nalgebra conversions ([`convert`]), the URDF → multibody loader,
//! rapier's DoF re-indexing, the torque emulation, contact extraction, FTZ/DAZ.
//!
//! One control tick, engine independent:
//!
//! ```
//! use nalgebra::DVector;
//! use singular_model::{ModelOptions, UrdfSource};
//! use singular_sim::{Environment, RapierEnv, RapierOptions};
//!
//! let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../robots/ntu_arm/ntu_arm.urdf");
//! let src = UrdfSource::from_file(path).unwrap();
//! let model = src.compile(&ModelOptions::default()).unwrap();
//! let mut env: Box<dyn Environment> =
//!     Box::new(RapierEnv::new(&src.robot, &model, &RapierOptions::default()).unwrap());
//! let (mut q, mut qd) = (DVector::zeros(6), DVector::zeros(6));
//! env.read_state(&mut q, &mut qd);                  // sense
//! env.apply_torques(&[0.0; 6]).unwrap();            // actuate (held until replaced)
//! let report = env.step().unwrap();                 // advance dt
//! assert!((report.time - 1e-3).abs() < 1e-9);
//! ```
#![warn(missing_docs)]

mod arm;
mod arm_attach;
mod arm_build;
mod contacts;
pub mod convert;
mod environment;
mod error;
mod ftz;
mod ideal;
mod limit_rows;
mod mesh;
mod pair_filter;
mod plugin;
mod rapier_env;
mod scene;
mod shapes;
#[cfg(feature = "controllers")]
mod stack_adapter;

pub use arm::{ArmHandles, ArmOptions};
pub use environment::{Actuation, Command, Contact, ContactBody, Environment, StepReport};
pub use error::SimError;
pub use ftz::FlushDenormals;
pub use ideal::{IdealEnv, IdealOptions};
pub use mesh::{mesh_shape, mesh_triangles, MeshCollision};
pub use pair_filter::{filter_arm_self_pairs, ARM_GROUP};
pub use plugin::{ArmController, FnController};
pub use rapier_env::{RapierEnv, RapierOptions};
pub use scene::{check_world, configure_world, insert_arm, insert_arm_with, step_world, world_dt};
pub use shapes::{DynamicObject, ObjectId, Obstacle, ObstacleId, Shape, DEFAULT_FRICTION};
#[cfg(feature = "controllers")]
pub use stack_adapter::solution_command;

#[cfg(not(any(feature = "f64", feature = "f32")))]
compile_error!("singular-sim needs one engine precision: the feature `f64` (default) or `f32`");
#[cfg(all(feature = "f64", feature = "f32"))]
compile_error!(
    "singular-sim's features `f64` and `f32` exclude each other: one rapier per build \
     (`default-features = false, features = [\"f32\"]` for the f32 engine)"
);

/// The exact rapier this crate is built on, for plugin users who build their own scene around
/// [`ArmHandles`]: `rapier3d-f64` with the feature `f64` (default), `rapier3d` with `f32`.
#[cfg(all(feature = "f32", not(feature = "f64")))]
pub use rapier3d as rapier;
/// The exact rapier this crate is built on, for plugin users who build their own scene around
/// [`ArmHandles`]: `rapier3d-f64` with the feature `f64` (default), `rapier3d` with `f32`.
#[cfg(feature = "f64")]
pub use rapier3d_f64 as rapier;

/// The engine's scalar (`f64` or `f32`, by feature). The model, the kinematics and the
/// controllers are f64 throughout; values cross into the engine's precision only in
/// `convert.rs` and where a builder takes a scalar.
pub type Real = rapier::math::Real;

/// The names a simulation uses: `use singular_sim::prelude::*;`.
pub mod prelude {
    pub use crate::{
        insert_arm, step_world, world_dt, ArmController, ArmOptions, Environment, IdealEnv,
        IdealOptions, RapierEnv, RapierOptions, Real, SimError,
    };
}
