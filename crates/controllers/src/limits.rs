//! Joint velocity and torque limits from the model, always enforced after a method's core.
//!
//! Velocities are scaled as a whole vector (direction preserved: the task direction of a
//! resolved-rate command and the SC direction stay exact); torques are clipped per joint
//! (gravity compensation of the unsaturated joints is kept).
//!
//! A joint whose velocity limit is *tight*, below [`TIGHT_VELOCITY_RATIO`] of the median limit
//! (a PR2 or TIAGo torso at 0.013 or 0.07 m/s beside arm joints at 2–3 rad/s), would make that
//! whole-vector scale stop the arm. It is saturated on its own instead, before the scale, the
//! way the joint-stop law holds a joint at its stop: the velocity laws clamp it to its limit and
//! re-solve the task motion it loses in the other joints. An arm without a tight joint is
//! unchanged. (The torque laws do not do this yet: bounding a tight joint's acceleration made
//! them track the PR2 worse, not better.)

pub(crate) mod joint_stops;

pub use joint_stops::{STOP_ACCEL_RATE, STOP_DAMPING, STOP_MARGIN, STOP_RATE};

use nalgebra::DVector;
use singular_model::RobotModel;

/// A velocity limit below this share of the arm's median limit is tight (saturated per joint).
/// [STAND-IN]
pub const TIGHT_VELOCITY_RATIO: f64 = 0.2;

/// Per-joint limits copied from the model at build time.
#[derive(Debug, Clone, PartialEq)]
pub struct JointLimitSet {
    /// Velocity limits (rad/s or m/s), > 0, may be `inf`.
    pub velocity: Vec<f64>,
    /// Effort limits (N·m or N), > 0, may be `inf`.
    pub effort: Vec<f64>,
    /// The velocity limit of each tight joint, `inf` for the others.
    pub tight_velocity: Vec<f64>,
}

impl JointLimitSet {
    /// From the model.
    pub fn from_model(model: &RobotModel) -> Self {
        let velocity: Vec<f64> = model.joints().iter().map(|j| j.limits.velocity).collect();
        let mut finite: Vec<f64> = velocity.iter().copied().filter(|v| v.is_finite()).collect();
        finite.sort_by(f64::total_cmp);
        let median = finite
            .get(finite.len() / 2)
            .copied()
            .unwrap_or(f64::INFINITY);
        let tight_velocity = velocity
            .iter()
            .map(|&v| {
                if v < TIGHT_VELOCITY_RATIO * median {
                    v
                } else {
                    f64::INFINITY
                }
            })
            .collect();
        JointLimitSet {
            effort: model.joints().iter().map(|j| j.limits.effort).collect(),
            velocity,
            tight_velocity,
        }
    }

    /// Whether some joint has a tight velocity limit.
    pub fn any_tight(&self) -> bool {
        self.tight_velocity.iter().any(|v| v.is_finite())
    }

    /// The smallest velocity limit (rad/s).
    pub fn min_velocity(&self) -> f64 {
        self.velocity.iter().copied().fold(f64::INFINITY, f64::min)
    }
}

/// `q̇ => s·q̇` with the largest `s ∈ (0, 1]` meeting every `|q̇_i| ≤ limit_i`. Returns `s`.
pub fn scale_to_limits(qd: &mut DVector<f64>, limits: &[f64]) -> f64 {
    let mut s = 1.0f64;
    for (x, l) in qd.iter().zip(limits) {
        let a = x.abs();
        if a > *l && a > 0.0 {
            s = s.min(l / a);
        }
    }
    if s < 1.0 {
        *qd *= s;
    }
    s
}

/// `τ => clip(τ, ±limit)` per joint. Returns the smallest ratio limit/|τ_i| below 1 (1 when
/// nothing was clipped).
pub fn clip_to_limits(tau: &mut DVector<f64>, limits: &[f64]) -> f64 {
    let mut s = 1.0f64;
    for (x, l) in tau.iter_mut().zip(limits) {
        let a = x.abs();
        if a > *l {
            s = s.min(l / a);
            *x = x.signum() * l;
        }
    }
    s
}

/// True when every entry is finite.
pub(crate) fn all_finite(v: &DVector<f64>) -> bool {
    v.as_slice().iter().all(|x| x.is_finite())
}
