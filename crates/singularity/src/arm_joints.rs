//! The shoulder, elbow and wrist of an arm as the joints whose origins mark them, for laws that
//! need the arm's reach triangle (the type-II boundary law's elbow indicator and fold-back).
//!
//! Two index conventions meet here, and only here:
//! * [`ArmJoints`] names joints by their **origin**: the joint whose frame origin is the
//!   shoulder centre S, the elbow, the wrist centre W;
//! * [`SHOULDER_JOINT`](crate::SHOULDER_JOINT), [`ELBOW_JOINT`](crate::ELBOW_JOINT) and
//!   [`WRIST_JOINT`](crate::WRIST_JOINT) name the joint whose **angle** a 3-1-2 determinant
//!   factor depends on (q2, q4, q5).
//!
//! On a detected 3-1-2 arm ([`ArmStructure`]) the origins are read from its geometry; on other
//! arms they follow the usual layout of published arms by the number of joints.

use nalgebra::{DVector, Vector3};
use singular_kinematics::{forward_kinematics, KinematicsData};
use singular_model::RobotModel;

use crate::structure312::ArmStructure;

/// Joints (0-based, in the model's joint order) whose origins are the shoulder, the elbow and
/// the wrist of an arm.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ArmJoints {
    /// Joint whose origin is the shoulder centre S.
    pub shoulder: usize,
    /// Joint whose origin is the elbow.
    pub elbow: usize,
    /// Joint whose origin is the wrist centre W.
    pub wrist: usize,
}

impl ArmJoints {
    /// The layout of published arms with `dof` joints:
    /// - 6 joints (the stand-in arm, UR): 0, 3, 5;
    /// - 7 joints (Panda, xArm 7, iiwa: a roll joint between shoulder and elbow): 0, 3, 5;
    /// - more than 7 (torso joints in front of a 7-joint arm: PR2, TIAGo, TALOS, iCub):
    ///   dof − 7, dof − 4, dof − 2;
    /// - fewer than 6 (SO-101, planar arms): 1 (0 for 3 joints or fewer), the middle, and
    ///   dof − 2 (dof − 1 for 4 joints or fewer).
    ///
    /// Every index is < `dof` (all 0 when `dof` = 0).
    pub fn by_dof(dof: usize) -> Self {
        let [shoulder, elbow, wrist] = match dof {
            0 => [0, 0, 0],
            6 | 7 => [0, 3, 5],
            n if n > 7 => [n - 7, n - 4, n - 2],
            n => {
                let s = if n <= 3 { 0 } else { 1 };
                let w = if n <= 4 { n - 1 } else { n - 2 };
                [s, (s + w).div_ceil(2).min(w), w]
            }
        };
        ArmJoints {
            shoulder,
            elbow,
            wrist,
        }
    }

    /// `(model geometry at q = 0) => joints`. A 3-1-2 arm ([`ArmStructure::detect`]): of
    /// joints 0–2 the one whose origin is nearest the shoulder centre S, the elbow joint 3, and
    /// of joints 4–5 the one whose origin is nearest the wrist centre W (where axes 4 and 5
    /// meet). Any other arm: [`ArmJoints::by_dof`]. Allocates (construction time).
    pub fn for_model(model: &RobotModel) -> Self {
        match ArmStructure::detect(model) {
            Some(arm) => Self::of_structure(model, &arm),
            None => Self::by_dof(model.dof()),
        }
    }

    /// The joints of a detected 3-1-2 arm (see [`ArmJoints::for_model`]).
    pub fn of_structure(model: &RobotModel, arm: &ArmStructure) -> Self {
        let mut kin = KinematicsData::new(model);
        forward_kinematics(model, &mut kin, &DVector::zeros(model.dof()));
        let nearest = |range: std::ops::RangeInclusive<usize>, point: &Vector3<f64>| {
            range
                .filter_map(|j| kin.body_pos.get(j).map(|o| (j, (o - point).norm())))
                .min_by(|a, b| a.1.total_cmp(&b.1))
                .map(|(j, _)| j)
        };
        let fallback = Self::by_dof(model.dof());
        ArmJoints {
            shoulder: nearest(0..=2, &arm.shoulder_centre).unwrap_or(fallback.shoulder),
            elbow: 3,
            wrist: nearest(4..=5, &arm.wrist_centre).unwrap_or(fallback.wrist),
        }
    }

    /// `[shoulder, elbow, wrist]`.
    pub fn as_array(&self) -> [usize; 3] {
        [self.shoulder, self.elbow, self.wrist]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn by_dof_indices_are_in_range_and_ordered() {
        for dof in 1..40 {
            let j = ArmJoints::by_dof(dof);
            assert!(j.shoulder <= j.elbow && j.elbow <= j.wrist, "{dof}: {j:?}");
            assert!(j.wrist < dof, "{dof}: {j:?}");
        }
    }
}
