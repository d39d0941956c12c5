//! Composite rigid body algorithm: `(body poses) => M(q)`.

use nalgebra::{Matrix3, Vector3};
use singular_model::RobotModel;

use crate::bias::joint_motion;
use crate::spatial::Inertia;
use crate::{DynamicsData, KinematicsData};

/// `(body poses) => inertia`: each body's spatial inertia about the world origin, world axes.
pub(crate) fn world_inertias(model: &RobotModel, kin: &KinematicsData, dyn_: &mut DynamicsData) {
    let n = model.dof();
    debug_assert_eq!(kin.dof(), n, "kinematics data built for another model");
    for i in 0..n {
        let r = kin.body_rot[i];
        let m = kin.c.mass[i];
        let c = kin.body_pos[i] + r * kin.c.com[i];
        let ic = r * kin.c.inertia[i] * r.transpose();
        let rot = ic + (Matrix3::identity() * c.dot(&c) - c * c.transpose()) * m;
        dyn_.inertia[i] = Inertia {
            mass: m,
            h: c * m,
            rot,
        };
    }
}

/// `(body poses) => mass_matrix`.
///
/// Joint-space mass matrix by the composite rigid body algorithm in world coordinates: with the
/// composite inertia `Ic_j` of bodies j..n and the joint motion vectors `s_i`,
/// `M_ij = s_iᵀ Ic_j s_j` for i ≤ j. O(n²). Prerequisite: [`crate::forward_kinematics`].
/// Stored in `dyn_.mass_matrix` (n×n, symmetric). Never allocates.
pub fn mass_matrix(model: &RobotModel, kin: &KinematicsData, dyn_: &mut DynamicsData) {
    let n = model.dof();
    debug_assert_eq!(kin.dof(), n, "kinematics data built for another model");
    world_inertias(model, kin, dyn_);
    let mut acc = Inertia {
        mass: 0.0,
        h: Vector3::zeros(),
        rot: Matrix3::zeros(),
    };
    for j in (0..n).rev() {
        acc = acc.add(dyn_.inertia[j]);
        dyn_.composite[j] = acc;
    }
    for j in 0..n {
        let f = dyn_.composite[j].apply(joint_motion(kin, j));
        for i in 0..=j {
            let mij = joint_motion(kin, i).dot(f);
            dyn_.mass_matrix[(i, j)] = mij;
            dyn_.mass_matrix[(j, i)] = mij;
        }
    }
}
