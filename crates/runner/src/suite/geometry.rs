//! Arm geometry the generator needs: forward kinematics at a q, the shoulder centre and reach
//! of a 3-1-2 arm, joint angles that zero a named determinant factor, and the unavoidable
//! position error of a goal (its distance to the reachable workspace). Setup only: allocates.

use nalgebra::{DVector, Isometry3, Matrix3, Vector3};
use singular_analysis::{ArmStructure, Sinusoid};
use singular_control::goal::{Goal, Trajectory};
use singular_kinematics::{forward_kinematics, tip_jacobian, KinematicsData};
use singular_model::RobotModel;

/// What the generator knows about one arm.
pub struct ArmGeometry {
    /// The 3-1-2 structure (shoulder centre, closed-form factors).
    pub structure: ArmStructure,
    /// Upper bound of ‖tip − S‖ over all q in the limits (m): max ‖W − S‖ + ‖W → tip‖.
    pub tip_reach: f64,
    /// Largest ‖W − S‖ over the elbow's range (m).
    pub wrist_reach: f64,
}

/// `(model, q) => (world_from_tip, linear 3×n and full 6×n Jacobian in KinematicsData)`.
pub fn tip_pose(model: &RobotModel, kin: &mut KinematicsData, q: &DVector<f64>) -> Isometry3<f64> {
    forward_kinematics(model, kin, q);
    tip_jacobian(model, kin);
    kin.world_from_tip
}

/// Least-squares point of the lines `(o_i, z_i)`.
fn closest_point(lines: &[(Vector3<f64>, Vector3<f64>)]) -> Option<Vector3<f64>> {
    let mut m = Matrix3::zeros();
    let mut rhs = Vector3::zeros();
    for (o, z) in lines {
        let z = z.normalize();
        let p = Matrix3::identity() - z * z.transpose();
        m += p;
        rhs += p * o;
    }
    Some(m.try_inverse()? * rhs)
}

impl ArmGeometry {
    /// `model => Some(geometry)` for a 3-1-2 arm, `None` otherwise.
    pub fn new(model: &RobotModel) -> Option<Self> {
        let structure = ArmStructure::detect(model)?;
        let n = model.dof();
        let mut kin = KinematicsData::new(model);
        let s = structure.shoulder_centre;
        let limits = &model.joints()[3].limits;
        let (lo, hi) = (
            limits.lower.max(-std::f64::consts::PI),
            limits.upper.min(std::f64::consts::PI),
        );
        let mut wrist_reach: f64 = 0.0;
        let mut hand: f64 = 0.0;
        for k in 0..=4000 {
            let mut q = DVector::zeros(n);
            q[3] = lo + (hi - lo) * k as f64 / 4000.0;
            let tip = tip_pose(model, &mut kin, &q);
            let w = closest_point(&[
                (kin.body_pos[4], kin.axis_world[4]),
                (kin.body_pos[5], kin.axis_world[5]),
            ])?;
            wrist_reach = wrist_reach.max((w - s).norm());
            hand = hand.max((tip.translation.vector - w).norm());
        }
        Some(ArmGeometry {
            structure,
            tip_reach: wrist_reach + hand,
            wrist_reach,
        })
    }

    /// The reachable workspace's bounding ball ‖p − S‖ ≤ `tip_reach`.
    pub fn ball(&self) -> ReachBall {
        ReachBall {
            centre: self.structure.shoulder_centre,
            radius: self.tip_reach,
        }
    }
}

/// A ball that holds every reachable tip position.
#[derive(Debug, Clone, Copy)]
pub struct ReachBall {
    /// Centre (world, m).
    pub centre: Vector3<f64>,
    /// Radius (m).
    pub radius: f64,
}

impl ReachBall {
    /// Distance from `p` (world) to the ball (m), a lower bound of its distance to the
    /// reachable workspace.
    pub fn outside(&self, p: &Vector3<f64>) -> f64 {
        ((p - self.centre).norm() - self.radius).max(0.0)
    }

    /// RMS over `[0, duration)` at step `dt` of [`ReachBall::outside`] along the goal: no
    /// controller's RMS position error can be smaller.
    pub fn unavoidable_rms(&self, goal: &Goal, dt: f64, steps: usize) -> f64 {
        let mut sum = 0.0;
        for k in 0..steps {
            let d = self.outside(&goal.sample(k as f64 * dt).position);
            sum += d * d;
        }
        (sum / steps.max(1) as f64).sqrt()
    }
}

/// The angles in `[lower, upper]` where `f` vanishes (at most two).
pub fn zeros_in(f: &Sinusoid, lower: f64, upper: f64) -> Vec<f64> {
    let r = f.cos.hypot(f.sin);
    if r == 0.0 || f.constant.abs() > r {
        return Vec::new();
    }
    let phase = f.sin.atan2(f.cos);
    let a = (-f.constant / r).acos();
    let mut out = Vec::new();
    for base in [phase + a, phase - a] {
        for k in -2..=2 {
            let x = base + k as f64 * std::f64::consts::TAU;
            if x >= lower && x <= upper && !out.iter().any(|y: &f64| (y - x).abs() < 1e-9) {
                out.push(x);
            }
        }
    }
    out.sort_by(f64::total_cmp);
    out
}
