//! The published-arm families: the UR5 through its wrist, and the UR5, the Panda and the
//! xArm 7 out past their stretched elbows. Each arm is described by the joints that name its
//! shoulder point S, its wrist point W and its elbow, and by the ranges its regular
//! configurations are drawn from; the geometry is measured on the loaded model, never typed in.

use nalgebra::{DVector, Vector3};
use singular_kinematics::{forward_kinematics, KinematicsData};
use singular_model::RobotModel;

use super::families::{CaseDraft, Draw};
use super::geometry::ReachBall;
use super::rng::SplitMix64;

/// What the generator knows of a published arm, by joint index along its chain.
pub(super) struct PublishedArm {
    /// Ranges its regular configurations are drawn from (rad), one per joint.
    ranges: &'static [(f64, f64)],
    /// Whether the elbow's sign is drawn too (elbow up or down).
    elbow_either_sign: bool,
    /// The joint whose origin is the shoulder point S.
    shoulder: usize,
    /// The elbow joint.
    elbow: usize,
    /// The joint whose origin is the wrist point W.
    wrist_point: usize,
    /// The wrist joint whose zero is the wrist singularity (its drawn range keeps it away).
    wrist_zero: usize,
    /// Whether that wrist joint's sign is drawn too.
    wrist_either_sign: bool,
}

/// UR5: S at shoulder_lift, W at wrist_1, the elbow joint 3, the wrist singularity wrist_2 = 0.
pub(super) const UR5: PublishedArm = PublishedArm {
    ranges: &[
        (-1.5, 1.5),
        (-2.2, -0.9),
        (0.5, 2.2),
        (-2.6, -0.6),
        (0.3, 2.6),
        (-1.5, 1.5),
    ],
    elbow_either_sign: true,
    shoulder: 1,
    elbow: 2,
    wrist_point: 3,
    wrist_zero: 4,
    wrist_either_sign: true,
};

/// Panda: S at joint 2, W at joint 6, the elbow joint 4 (offset: its fold, the largest ‖W − S‖,
/// lies near q4 = −0.5 rad, inside the range; the stop at −0.07 rad comes after it).
pub(super) const PANDA: PublishedArm = PublishedArm {
    ranges: &[
        (-1.2, 1.2),
        (-0.8, 0.8),
        (-1.2, 1.2),
        (-2.4, -0.8),
        (-1.2, 1.2),
        (1.0, 2.8),
        (-1.5, 1.5),
    ],
    elbow_either_sign: false,
    shoulder: 1,
    elbow: 3,
    wrist_point: 5,
    wrist_zero: 5,
    wrist_either_sign: false,
};

/// xArm 7: S at joint 2, W at joint 6, the elbow joint 4 (straight at 0, inside its range).
pub(super) const XARM7: PublishedArm = PublishedArm {
    ranges: &[
        (-1.2, 1.2),
        (-0.8, 0.8),
        (-1.2, 1.2),
        (0.6, 2.0),
        (-1.2, 1.2),
        (0.3, 1.5),
        (-1.5, 1.5),
    ],
    elbow_either_sign: false,
    shoulder: 1,
    elbow: 3,
    wrist_point: 5,
    wrist_zero: 5,
    wrist_either_sign: false,
};

/// `arm`, if its joint count matches the model's.
fn checked<'a>(arm: &'a PublishedArm, model: &RobotModel) -> Option<&'a PublishedArm> {
    (arm.ranges.len() == model.dof()).then_some(arm)
}

/// `(model, arm) => largest ‖W − S‖ over the elbow's range, others at 0 (m)`. Setup only.
fn stretched_reach(model: &RobotModel, arm: &PublishedArm) -> f64 {
    let mut kin = KinematicsData::new(model);
    let l = &model.joints()[arm.elbow].limits;
    let (lo, hi) = (
        l.lower.max(-std::f64::consts::PI),
        l.upper.min(std::f64::consts::PI),
    );
    let mut best: f64 = 0.0;
    for k in 0..=2000 {
        let mut q = DVector::zeros(model.dof());
        q[arm.elbow] = lo + (hi - lo) * k as f64 / 2000.0;
        forward_kinematics(model, &mut kin, &q);
        best = best.max((kin.body_pos[arm.wrist_point] - kin.body_pos[arm.shoulder]).norm());
    }
    best
}

/// `(model, arm) => a ball holding every tip position`: centred on the first joint's axis at
/// the shoulder point's foot, radius the foot-to-S offset + the stretched reach + the largest
/// ‖tip − W‖ of 4000 random wrists, + 2 mm for the sampling. Setup only.
pub(super) fn reach_ball(model: &RobotModel, arm: &PublishedArm) -> ReachBall {
    let mut kin = KinematicsData::new(model);
    let n = model.dof();
    forward_kinematics(model, &mut kin, &DVector::zeros(n));
    let (o0, z0) = (kin.body_pos[0], kin.axis_world[0].normalize());
    let s = kin.body_pos[arm.shoulder];
    let foot = o0 + z0 * (s - o0).dot(&z0);
    let mut rng = SplitMix64::new(0, 0x5eed);
    let mut hand: f64 = 0.0;
    for _ in 0..4000 {
        let q = DVector::from_fn(n, |i, _| {
            let l = &model.joints()[i].limits;
            let (lo, hi) = (l.lower.max(-3.2), l.upper.min(3.2));
            rng.range(lo, hi)
        });
        forward_kinematics(model, &mut kin, &q);
        hand = hand
            .max((kin.world_from_tip.translation.vector - kin.body_pos[arm.wrist_point]).norm());
    }
    ReachBall {
        centre: foot,
        radius: (s - foot).norm() + stretched_reach(model, arm) + hand + 0.002,
    }
}

impl Draw<'_> {
    /// A regular configuration of `arm`.
    fn published_q(&mut self, arm: &PublishedArm) -> DVector<f64> {
        let mut q = DVector::from_fn(arm.ranges.len(), |i, _| {
            let (lo, hi) = arm.ranges[i];
            self.rng.range(lo, hi)
        });
        if arm.elbow_either_sign {
            q[arm.elbow] *= self.sign();
        }
        if arm.wrist_either_sign {
            q[arm.wrist_zero] *= self.sign();
        }
        q
    }

    /// A chord at 0.1–0.4 m/s through a wrist-singular pose (`q[wrist_zero] = 0`), orientation
    /// held.
    pub(super) fn published_wrist(&mut self, arm: &PublishedArm) -> Option<CaseDraft> {
        let arm = checked(arm, self.model)?;
        let mut q = self.published_q(arm);
        q[arm.wrist_zero] = 0.0;
        let t = self.pose(&q);
        let dir = self.rng.unit3();
        Some(self.line_through(&q, t.translation.vector, dir, (0.1, 0.4), t.rotation))
    }

    /// Out along S → W past the stretched elbow by 0–6 cm and back, orientation held.
    pub(super) fn published_stretch(&mut self, arm: &PublishedArm) -> Option<CaseDraft> {
        let arm = checked(arm, self.model)?;
        let q = self.published_q(arm);
        let t = self.pose(&q);
        let (p0, s, w) = (
            t.translation.vector,
            self.body_pos(arm.shoulder),
            self.body_pos(arm.wrist_point),
        );
        let u: Vector3<f64> = (w - s).try_normalize(1e-9)?;
        let reach = stretched_reach(self.model, arm);
        let overshoot = self.rng.range(0.0, 0.06);
        let p_out = p0 + (s + u * (reach + overshoot) - w);
        Some(self.out_and_back(&q, t.rotation, p0, p_out))
    }
}
