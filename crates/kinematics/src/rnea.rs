//! Recursive Newton–Euler: `(q, q̇, q̈) => τ = M q̈ + b + g`.

use nalgebra::{DVector, Vector3};
use robot_model::RobotModel;

use crate::bias::joint_motion;
use crate::crba::world_inertias;
use crate::spatial::{Force, Motion};
use crate::{DynamicsData, KinematicsData};

/// `(body poses, q̇, q̈) => tau`.
///
/// Inverse dynamics by the recursive Newton–Euler algorithm in world coordinates: the torque
/// that produces `qdd` at velocity `qd`, including gravity when `with_gravity` (the model's
/// gravity vector, world frame). Prerequisite: [`crate::forward_kinematics`] at the same q.
/// Stored in `dyn_.tau`. Never allocates.
pub fn rnea(
    model: &RobotModel,
    kin: &KinematicsData,
    dyn_: &mut DynamicsData,
    qd: &DVector<f64>,
    qdd: &DVector<f64>,
    with_gravity: bool,
) {
    let n = model.dof().min(kin.dof());
    world_inertias(model, kin, dyn_);
    let g = if with_gravity {
        model.gravity()
    } else {
        Vector3::zeros()
    };
    let mut v = Motion::default();
    let mut a = Motion {
        ang: Vector3::zeros(),
        lin: -g,
    };
    // forward pass: velocities, accelerations, body forces
    for i in 0..n {
        let s = joint_motion(kin, i);
        let qdi = qd.get(i).copied().unwrap_or(0.0);
        let qddi = qdd.get(i).copied().unwrap_or(0.0);
        v = v.add(s.scale(qdi));
        a = a.add(s.scale(qddi)).add(v.cross_motion(s).scale(qdi));
        let inertia = dyn_.inertia[i];
        dyn_.acc[i] = a;
        dyn_.force[i] = inertia.apply(a).add(v.cross_force(inertia.apply(v)));
    }
    // backward pass: accumulate forces, project on joint axes
    let mut f = Force::default();
    for i in (0..n).rev() {
        f = f.add(dyn_.force[i]);
        dyn_.tau[i] = joint_motion(kin, i).dot(f);
    }
}

/// `(body poses, q̇) => (coriolis, gravity)`: b(q, q̇) and g(q) by two RNEA passes.
/// Prerequisite: [`crate::forward_kinematics`]. Never allocates.
pub fn coriolis_and_gravity(
    model: &RobotModel,
    kin: &KinematicsData,
    dyn_: &mut DynamicsData,
    qd: &DVector<f64>,
) {
    let n = model.dof().min(kin.dof());
    dyn_.scratch.fill(0.0);
    let zeros = std::mem::replace(&mut dyn_.scratch, DVector::zeros(0));
    rnea(model, kin, dyn_, qd, &zeros, false);
    dyn_.coriolis.rows_mut(0, n).copy_from(&dyn_.tau.rows(0, n));
    rnea(model, kin, dyn_, &zeros, &zeros, true);
    dyn_.gravity.rows_mut(0, n).copy_from(&dyn_.tau.rows(0, n));
    dyn_.scratch = zeros;
}
