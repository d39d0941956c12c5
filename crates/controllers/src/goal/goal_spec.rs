//! Goals as data: a serde tagged enum a scenario TOML deserialises, built into a [`Goal`].
//!
//! ```
//! use singular_control::goal::GoalSpec;
//! let spec: GoalSpec = toml::from_str(r#"
//!     kind = "line"
//!     to = [0.3, 0.0, 0.2]
//!     duration = 1.5
//!     frame = "base"
//!     orientation = { rpy = [0.0, 0.0, 0.0] }
//! "#).unwrap();
//! assert!(matches!(spec, GoalSpec::Line(_)));
//! ```

use nalgebra::{Isometry3, Matrix3, Quaternion, Rotation3, Unit, UnitQuaternion, Vector3};
use serde::{Deserialize, Serialize};
use singular_model::RobotModel;

use crate::error::ControllerError;
use crate::frames::FixedFrame;
use crate::goal::trajectory::{
    Circle, Goal, Hold, Line, MinJerk, OrientationProfile, Reference, Waypoints,
};

/// An orientation in the spec's frame.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum OrientationSpec {
    /// Roll, pitch, yaw (rad), URDF convention `R = Rz(y) Ry(p) Rx(r)`.
    Rpy([f64; 3]),
    /// Rotation matrix, rows.
    Matrix([[f64; 3]; 3]),
    /// Unit quaternion `[w, x, y, z]` (normalised on build).
    Quaternion([f64; 4]),
}

impl OrientationSpec {
    /// As a rotation (in the spec's frame).
    pub fn to_rotation(&self) -> Result<Rotation3<f64>, ControllerError> {
        let bad = |reason: &str| ControllerError::InvalidGoal {
            reason: reason.to_string(),
        };
        match self {
            OrientationSpec::Rpy([r, p, y]) => {
                if ![r, p, y].iter().all(|v| v.is_finite()) {
                    return Err(bad("rpy must be finite"));
                }
                Ok(Rotation3::from_euler_angles(*r, *p, *y))
            }
            OrientationSpec::Matrix(m) => {
                let mat = Matrix3::from_fn(|i, j| m[i][j]);
                let orth = (mat.transpose() * mat - Matrix3::identity()).norm();
                if !orth.is_finite() || orth > 1e-6 || mat.determinant() < 0.0 {
                    return Err(bad("matrix must be a rotation (orthonormal, det +1)"));
                }
                // Not `Rotation3::from_matrix`: its iterative polar decomposition never returns
                // on some exact or near rotations (e.g. [[-1,0,0],[0,1e-8,1],[0,1,0]], found
                // by the scenario fuzzer) and returns a wrong rotation on others (diag(-1,1,-1);
                // nalgebra issues 1078, 1177, 1583). The quaternion of the matrix (closed form)
                // is the nearest rotation to first order, and the check above bounds the rest.
                // (renormalised: on a matrix that is not exactly orthonormal the closed form's
                // quaternion is not exactly a unit one)
                let q =
                    UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(mat));
                Ok(UnitQuaternion::from_quaternion(q.into_inner()).to_rotation_matrix())
            }
            OrientationSpec::Quaternion([w, x, y, z]) => {
                let q = Quaternion::new(*w, *x, *y, *z);
                let n = q.norm();
                if !n.is_finite() || n < 1e-9 {
                    return Err(bad("quaternion must be finite and non-zero"));
                }
                Ok(UnitQuaternion::from_quaternion(q).to_rotation_matrix())
            }
        }
    }
}

fn default_zero() -> f64 {
    0.0
}
fn default_one() -> f64 {
    1.0
}
fn default_normal() -> [f64; 3] {
    [0.0, 0.0, 1.0]
}
fn default_ref_dir() -> [f64; 3] {
    [1.0, 0.0, 0.0]
}
fn default_true() -> bool {
    true
}

/// `kind = "line"`: minimum-jerk straight line.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LineSpec {
    /// Start position (m, in `frame`); default: the tip position at build time.
    #[serde(default)]
    pub from: Option<[f64; 3]>,
    /// End position (m, in `frame`).
    pub to: [f64; 3],
    /// Duration (s), > 0.
    pub duration: f64,
    /// Start time (s), default 0: the start pose is held before.
    #[serde(default = "default_zero")]
    pub start_time: f64,
    /// Orientation (in `frame`); default: the tip orientation at build time.
    #[serde(default)]
    pub orientation: Option<OrientationSpec>,
    /// End orientation: when given, the orientation is slerped from `orientation` to it.
    #[serde(default)]
    pub to_orientation: Option<OrientationSpec>,
    /// Root-fixed link the positions and orientations are given in (default: world).
    #[serde(default)]
    pub frame: Option<String>,
}

/// `kind = "waypoints"`: piecewise minimum-jerk lines, dwell, optional out-and-back.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WaypointsSpec {
    /// Waypoints (m, in `frame`).
    pub points: Vec<[f64; 3]>,
    /// Prepend the tip position at build time as the first point (default true).
    #[serde(default = "default_true")]
    pub from_start: bool,
    /// Duration of each leg (s); one value applies to every leg, otherwise one per leg.
    pub durations: Vec<f64>,
    /// Dwell after each leg (s), default 0.
    #[serde(default = "default_zero")]
    pub dwell: f64,
    /// Append the reversed legs (out and back), default false.
    #[serde(default)]
    pub back_and_forth: bool,
    /// Start time (s), default 0.
    #[serde(default = "default_zero")]
    pub start_time: f64,
    /// Fixed orientation (in `frame`); default: the tip orientation at build time.
    #[serde(default)]
    pub orientation: Option<OrientationSpec>,
    /// Root-fixed link the points are given in (default: world).
    #[serde(default)]
    pub frame: Option<String>,
}

/// `kind = "circle"`: circle with minimum-jerk angle timing.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CircleSpec {
    /// Centre (m, in `frame`).
    pub center: [f64; 3],
    /// Radius (m), > 0.
    pub radius: f64,
    /// Plane normal (in `frame`), default z.
    #[serde(default = "default_normal")]
    pub normal: [f64; 3],
    /// Direction of θ = 0 (projected into the plane), default x.
    #[serde(default = "default_ref_dir")]
    pub reference_direction: [f64; 3],
    /// Start angle θ0 (rad), default 0.
    #[serde(default = "default_zero")]
    pub start_angle: f64,
    /// Revolutions, default 1.
    #[serde(default = "default_one")]
    pub revolutions: f64,
    /// Duration (s), > 0.
    pub duration: f64,
    /// Start time (s), default 0.
    #[serde(default = "default_zero")]
    pub start_time: f64,
    /// Fixed orientation (in `frame`); default: the tip orientation at build time.
    #[serde(default)]
    pub orientation: Option<OrientationSpec>,
    /// Root-fixed link the centre and normal are given in (default: world).
    #[serde(default)]
    pub frame: Option<String>,
}

/// `kind = "hold"`: a constant pose.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HoldSpec {
    /// Position (m, in `frame`); default: the tip position at build time.
    #[serde(default)]
    pub position: Option<[f64; 3]>,
    /// Orientation; default: the tip orientation at build time.
    #[serde(default)]
    pub orientation: Option<OrientationSpec>,
    /// Root-fixed link (default: world).
    #[serde(default)]
    pub frame: Option<String>,
}

/// A goal as scenario data. Positions are in the world frame unless `frame` names a link
/// fixed to the root (e.g. `"base"`, the NTU arm's D-H frame 0).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum GoalSpec {
    /// Minimum-jerk line.
    Line(LineSpec),
    /// Waypoints.
    Waypoints(WaypointsSpec),
    /// Circle.
    Circle(CircleSpec),
    /// Constant pose.
    Hold(HoldSpec),
}

fn v3(a: &[f64; 3]) -> Vector3<f64> {
    Vector3::new(a[0], a[1], a[2])
}

fn finite3(what: &str, a: &[f64; 3]) -> Result<Vector3<f64>, ControllerError> {
    if a.iter().all(|x| x.is_finite()) {
        Ok(v3(a))
    } else {
        Err(ControllerError::InvalidGoal {
            reason: format!("{what} must be finite"),
        })
    }
}

fn orientation_or(
    frame: &FixedFrame,
    spec: &Option<OrientationSpec>,
    start: &Isometry3<f64>,
) -> Result<Rotation3<f64>, ControllerError> {
    match spec {
        Some(o) => Ok(frame.rotation(&o.to_rotation()?)),
        None => Ok(start.rotation.to_rotation_matrix()),
    }
}

fn duration(field: &'static str, d: f64) -> Result<f64, ControllerError> {
    crate::error::positive(field, d)
}

impl GoalSpec {
    /// Builds the trajectory. `start` is the tip pose at t = 0 (world), used for omitted
    /// start positions and orientations.
    pub fn build(
        &self,
        model: &RobotModel,
        start: &Isometry3<f64>,
    ) -> Result<Goal, ControllerError> {
        let p_start = start.translation.vector;
        match self {
            GoalSpec::Line(s) => {
                let f = FixedFrame::resolve(model, s.frame.as_deref())?;
                let from = match &s.from {
                    Some(p) => f.point(&finite3("from", p)?),
                    None => p_start,
                };
                let to = f.point(&finite3("to", &s.to)?);
                let r0 = orientation_or(&f, &s.orientation, start)?;
                let orientation = match &s.to_orientation {
                    Some(o) => OrientationProfile::slerp(r0, f.rotation(&o.to_rotation()?)),
                    None => OrientationProfile::Fixed(r0),
                };
                Ok(Goal::Line(Line {
                    from,
                    to,
                    timing: MinJerk {
                        start: crate::error::non_negative("start_time", s.start_time)?,
                        duration: duration("duration", s.duration)?,
                    },
                    orientation,
                }))
            }
            GoalSpec::Waypoints(s) => {
                let f = FixedFrame::resolve(model, s.frame.as_deref())?;
                let mut pts = Vec::with_capacity(s.points.len() + 1);
                if s.from_start {
                    pts.push(p_start);
                }
                for p in &s.points {
                    pts.push(f.point(&finite3("points", p)?));
                }
                if pts.len() < 2 {
                    return Err(ControllerError::InvalidGoal {
                        reason: "waypoints need at least two points (including the start)".into(),
                    });
                }
                let legs = pts.len() - 1;
                if s.durations.len() != 1 && s.durations.len() != legs {
                    return Err(ControllerError::InvalidGoal {
                        reason: format!(
                            "durations: give 1 value or one per leg ({legs}), got {}",
                            s.durations.len()
                        ),
                    });
                }
                for d in &s.durations {
                    duration("durations", *d)?;
                }
                let r = orientation_or(&f, &s.orientation, start)?;
                Ok(Goal::Waypoints(Waypoints::new(
                    &pts,
                    &s.durations,
                    crate::error::non_negative("dwell", s.dwell)?,
                    s.back_and_forth,
                    crate::error::non_negative("start_time", s.start_time)?,
                    r,
                )))
            }
            GoalSpec::Circle(s) => {
                let f = FixedFrame::resolve(model, s.frame.as_deref())?;
                let n = f.vector(&finite3("normal", &s.normal)?);
                let normal =
                    Unit::try_new(n, 1e-9).ok_or_else(|| ControllerError::InvalidGoal {
                        reason: "normal must be non-zero".into(),
                    })?;
                if !s.start_angle.is_finite() || !s.revolutions.is_finite() {
                    return Err(ControllerError::InvalidGoal {
                        reason: "start_angle and revolutions must be finite".into(),
                    });
                }
                Ok(Goal::Circle(Circle::new(
                    f.point(&finite3("center", &s.center)?),
                    crate::error::positive("radius", s.radius)?,
                    normal,
                    f.vector(&finite3("reference_direction", &s.reference_direction)?),
                    s.start_angle,
                    s.revolutions,
                    MinJerk {
                        start: crate::error::non_negative("start_time", s.start_time)?,
                        duration: duration("duration", s.duration)?,
                    },
                    orientation_or(&f, &s.orientation, start)?,
                )))
            }
            GoalSpec::Hold(s) => {
                let f = FixedFrame::resolve(model, s.frame.as_deref())?;
                let p = match &s.position {
                    Some(p) => f.point(&finite3("position", p)?),
                    None => p_start,
                };
                Ok(Goal::Hold(Hold {
                    reference: Reference::at_rest(p, orientation_or(&f, &s.orientation, start)?),
                }))
            }
        }
    }
}
