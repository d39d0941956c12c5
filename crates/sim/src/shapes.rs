//! Shapes of the things the arm can touch: static obstacles and loose (dynamic) objects.

use crate::rapier::geometry::SharedShape;
use crate::rapier::math::{Pose, Rotation};
use nalgebra::{Isometry3, Unit, Vector3};

use crate::convert::{real, vector_from_na};
use crate::SimError;

/// A primitive shape, in its own frame. Cylinders and capsules are along **z**, as in URDF
/// (rapier's own are along y; the conversion rotates them).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Shape {
    /// A box centred on the origin with these half extents (m).
    Box {
        /// Half extents along x, y, z (m), each > 0.
        half_extents: Vector3<f64>,
    },
    /// A cylinder along z centred on the origin.
    Cylinder {
        /// Radius (m), > 0.
        radius: f64,
        /// Half the length along z (m), > 0.
        half_height: f64,
    },
    /// A sphere centred on the origin.
    Sphere {
        /// Radius (m), > 0.
        radius: f64,
    },
    /// A capsule along z: the segment from `-half_height` to `+half_height` swept by `radius`.
    Capsule {
        /// Radius (m), > 0.
        radius: f64,
        /// Half the length of the inner segment (m), ≥ 0.
        half_height: f64,
    },
    /// The solid half-space `{p : normal · p ≤ 0}` in the shape frame (its boundary plane passes
    /// through the frame origin). Static obstacles only. A floor at height `h` is
    /// `HalfSpace { normal: +z }` placed at `Isometry3::translation(0, 0, h)`; see
    /// [`Obstacle::plane`].
    HalfSpace {
        /// Outward unit normal (pointing out of the solid).
        normal: Unit<Vector3<f64>>,
    },
}

impl Shape {
    /// Validates the dimensions and builds the rapier shape plus the pose of the rapier shape in
    /// our shape frame (identity except for the z-axis cylinder and capsule).
    pub(crate) fn to_rapier(self, what: &'static str) -> Result<(SharedShape, Pose), SimError> {
        let bad = |m: String| SimError::InvalidObject { what, message: m };
        let positive = |name: &str, v: f64| {
            if v.is_finite() && v > 0.0 {
                Ok(real(v))
            } else {
                Err(bad(format!("{name} must be finite and > 0 (got {v})")))
            }
        };
        // rapier's cylinder is along y; Rx(+90°) takes y to z.
        let y_to_z =
            Pose::from_rotation(Rotation::from_rotation_x(real(std::f64::consts::FRAC_PI_2)));
        Ok(match self {
            Shape::Box { half_extents: h } => (
                SharedShape::cuboid(
                    positive("half_extents.x", h.x)?,
                    positive("half_extents.y", h.y)?,
                    positive("half_extents.z", h.z)?,
                ),
                Pose::IDENTITY,
            ),
            Shape::Cylinder {
                radius,
                half_height,
            } => (
                SharedShape::cylinder(
                    positive("half_height", half_height)?,
                    positive("radius", radius)?,
                ),
                y_to_z,
            ),
            Shape::Sphere { radius } => (
                SharedShape::ball(positive("radius", radius)?),
                Pose::IDENTITY,
            ),
            Shape::Capsule {
                radius,
                half_height,
            } => {
                if !(half_height.is_finite() && half_height >= 0.0) {
                    return Err(bad(format!(
                        "half_height must be finite and ≥ 0 (got {half_height})"
                    )));
                }
                (
                    SharedShape::capsule_z(real(half_height), positive("radius", radius)?),
                    Pose::IDENTITY,
                )
            }
            Shape::HalfSpace { normal } => {
                let n = vector_from_na(normal.as_ref());
                if !n.is_finite() {
                    return Err(bad("half-space normal is not finite".into()));
                }
                (SharedShape::halfspace(n.normalize()), Pose::IDENTITY)
            }
        })
    }
}

/// A static obstacle placed by the caller.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Obstacle {
    /// Its shape, in the obstacle frame.
    pub shape: Shape,
    /// World pose of the obstacle frame.
    pub pose: Isometry3<f64>,
    /// Coulomb friction coefficient (≥ 0). Rapier combines the two colliders' coefficients by
    /// their average.
    pub friction: f64,
}

impl Obstacle {
    /// A box obstacle with friction 0.5.
    pub fn cuboid(half_extents: Vector3<f64>, pose: Isometry3<f64>) -> Self {
        Obstacle {
            shape: Shape::Box { half_extents },
            pose,
            friction: DEFAULT_FRICTION,
        }
    }

    /// The plane `{p : normal · p = offset}` with the solid on the side opposite to `normal`
    /// (a floor for `normal = +z`), friction 0.5.
    pub fn plane(normal: Unit<Vector3<f64>>, offset: f64) -> Self {
        Obstacle {
            shape: Shape::HalfSpace { normal },
            pose: Isometry3::translation(normal.x * offset, normal.y * offset, normal.z * offset),
            friction: DEFAULT_FRICTION,
        }
    }
}

/// A loose rigid object that the arm can push around.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DynamicObject {
    /// Its shape, in the object frame (the centre of mass is the frame origin).
    pub shape: Shape,
    /// Initial world pose.
    pub pose: Isometry3<f64>,
    /// Mass (kg, > 0); the inertia follows from a uniform density.
    pub mass: f64,
    /// Coulomb friction coefficient (≥ 0).
    pub friction: f64,
}

impl DynamicObject {
    /// An object with friction 0.5.
    pub fn new(shape: Shape, pose: Isometry3<f64>, mass: f64) -> Self {
        DynamicObject {
            shape,
            pose,
            mass,
            friction: DEFAULT_FRICTION,
        }
    }
}

/// Friction coefficient used when none is given.
pub const DEFAULT_FRICTION: f64 = 0.5;

/// Index of an obstacle added with `add_obstacle`, in order of addition.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
#[repr(transparent)]
pub struct ObstacleId(pub(crate) usize);

impl ObstacleId {
    /// Position in order of addition.
    pub fn index(self) -> usize {
        self.0
    }
}

/// Index of a loose object added with `add_dynamic_object`, in order of addition.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
#[repr(transparent)]
pub struct ObjectId(pub(crate) usize);

impl ObjectId {
    /// Position in order of addition.
    pub fn index(self) -> usize {
        self.0
    }
}

pub(crate) fn check_friction(what: &'static str, f: f64) -> Result<f64, SimError> {
    if f.is_finite() && f >= 0.0 {
        Ok(f)
    } else {
        Err(SimError::InvalidObject {
            what,
            message: format!("friction must be finite and ≥ 0 (got {f})"),
        })
    }
}
