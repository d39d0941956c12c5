//! Expressing points and rotations given in a named link frame in the world frame.
//!
//! Goal specs may give positions in a link fixed to the root (e.g. the NTU arm's D-H frame 0,
//! link `base`, which hangs from the z-up world with rpy (−π/2, 0, 0)); they are resolved once
//! at build time. For links that move, use [`point_in_world`] with the current kinematics.

use nalgebra::{Isometry3, Point3, Rotation3, Vector3};
use singular_model::{LinkId, RobotModel};

use crate::error::ControllerError;

/// `(name) => world_from_link` of a link fixed to the root, resolved by name at build time.
pub fn world_from_fixed_link(
    model: &RobotModel,
    name: &str,
) -> Result<Isometry3<f64>, ControllerError> {
    let id = model
        .link_id(name)
        .ok_or_else(|| ControllerError::UnknownLink {
            name: name.to_string(),
        })?;
    let link = model.link(id);
    match link.body {
        None => Ok(link.body_from_link),
        Some(_) => Err(ControllerError::MovingFrame {
            name: name.to_string(),
        }),
    }
}

/// A root-fixed frame: maps points and rotations given in it to the world frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FixedFrame {
    /// `world_from_frame`.
    pub world_from_frame: Isometry3<f64>,
}

impl FixedFrame {
    /// The world frame itself.
    pub fn world() -> Self {
        FixedFrame {
            world_from_frame: Isometry3::identity(),
        }
    }

    /// The frame of a root-fixed link, by name (`None` or `"world"` = world).
    pub fn resolve(model: &RobotModel, name: Option<&str>) -> Result<Self, ControllerError> {
        match name {
            None => Ok(Self::world()),
            Some(n) if n == "world" && model.link_id(n).is_none() => Ok(Self::world()),
            Some(n) => Ok(FixedFrame {
                world_from_frame: world_from_fixed_link(model, n)?,
            }),
        }
    }

    /// `p_in_frame => p_in_world`.
    pub fn point(&self, p: &Vector3<f64>) -> Vector3<f64> {
        (self.world_from_frame * Point3::from(*p)).coords
    }

    /// `v_in_frame => v_in_world` (directions, velocities).
    pub fn vector(&self, v: &Vector3<f64>) -> Vector3<f64> {
        self.world_from_frame.rotation * v
    }

    /// `frame_from_x => world_from_x`.
    pub fn rotation(&self, r: &Rotation3<f64>) -> Rotation3<f64> {
        self.world_from_frame.rotation.to_rotation_matrix() * r
    }
}

/// `(link, p_in_link) => p_in_world` for a (possibly moving) link at the state of `kin`. Prerequisite: `singular_kinematics::forward_kinematics`.
pub fn point_in_world(
    model: &RobotModel,
    kin: &singular_kinematics::KinematicsData,
    link: LinkId,
    point_in_link: &Vector3<f64>,
) -> Vector3<f64> {
    singular_kinematics::point_in_world(model, kin, link, point_in_link)
}

/// `(link, link_from_x) => world_from_x` at the state of `kin`.
pub fn rotation_in_world(
    model: &RobotModel,
    kin: &singular_kinematics::KinematicsData,
    link: LinkId,
    link_from_x: &Rotation3<f64>,
) -> Rotation3<f64> {
    singular_kinematics::world_from_link(model, kin, link)
        .rotation
        .to_rotation_matrix()
        * link_from_x
}
