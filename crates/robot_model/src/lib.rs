//! Immutable serial-arm model compiled from URDF.
//!
//! `URDF text → UrdfSource (parsed once) → RobotModel (validated, typed ids)`. Every per-step
//! quantity lives in data structs of the `kinematics` crate, sized from the model.
//!
//! ```
//! use singular_model::{sample, RobotModel};
//! let model: RobotModel = sample::planar_2r();
//! assert_eq!(model.dof(), 2);
//! assert_eq!(model.link(model.tip()).name, "tool");
//! ```
#![warn(missing_docs)]

mod compile;
mod error;
mod inertial;
mod limits;
mod model;
mod off_chain;
mod package;
pub mod sample;
mod urdf;
mod xml_scan;

pub use error::{Element, ModelError, Position};
pub use model::{
    Body, Joint, JointId, JointKind, JointLimits, Link, LinkId, LockedJoint, RobotModel, WeldedLink,
};
pub use package::{resolve_uri, PackagePath};
pub use urdf::{ModelOptions, UrdfSource, MAX_MAGNITUDE, MAX_URDF_BYTES};
pub use urdf_rs;
pub use xml_scan::{MAX_DEPTH, MAX_LINKS};

/// The names a model uses: `use singular_model::prelude::*;`.
pub mod prelude {
    pub use crate::{
        JointId, JointKind, LinkId, ModelError, ModelOptions, PackagePath, RobotModel, UrdfSource,
    };
}
