//! Recursive Newton–Euler: `(q, q̇, q̈) => τ = M q̈ + b + g`.

use nalgebra::{DVector, Vector3};
use singular_model::RobotModel;

use crate::bias::joint_motion;
use crate::crba::world_inertias;
use crate::spatial::{Force, Motion};
use crate::{DynamicsData, KinematicsData};

/// `(body poses, q̇, q̈) => tau`.
///
/// Inverse dynamics by the recursive Newton–Euler algorithm in world coordinates: the torque
/// that produces `qdd` at velocity `qd`, including gravity when `with_gravity` (the model's
/// gravity vector, world frame). Prerequisite: [`crate::forward_kinematics`] at the same q.
/// Stored in `dyn_.tau`. Never allocates. Panics if `qd` or `qdd` does not have `model.dof()`
/// entries.
pub fn rnea(
    model: &RobotModel,
    kin: &KinematicsData,
    dyn_: &mut DynamicsData,
    qd: &DVector<f64>,
    qdd: &DVector<f64>,
    with_gravity: bool,
) {
    let n = model.dof();
    debug_assert_eq!(kin.dof(), n, "kinematics data built for another model");
    assert_eq!(qd.len(), n, "qd: expected {n} entries (the model's dof)");
    assert_eq!(qdd.len(), n, "qdd: expected {n} entries (the model's dof)");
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
        let qdi = qd[i];
        let qddi = qdd[i];
        v = v.add(s.scale(qdi));
        a = a.add(s.scale(qddi)).add(v.cross_motion(s).scale(qdi));
        let inertia = dyn_.inertia[i];
        dyn_.force[i] = inertia.apply(a).add(v.cross_force(inertia.apply(v)));
    }
    project_forces(kin, dyn_, n);
}

/// `(body poses, q̇) => (coriolis, gravity)`: b(q, q̇) and g(q) by two RNEA passes, each
/// without the terms that are exactly zero in it (q̈ = 0 and no gravity for b; q̇ = q̈ = 0 for
/// g), on one computation of the bodies' world inertias. Equal to [`rnea`]`(q̇, 0, false)` and
/// `rnea(0, 0, true)` (`==` on every entry: only the sign of a zero can differ).
/// Prerequisite: [`crate::forward_kinematics`]. Never allocates. Panics if `qd` does not have
/// `model.dof()` entries.
pub fn coriolis_and_gravity(
    model: &RobotModel,
    kin: &KinematicsData,
    dyn_: &mut DynamicsData,
    qd: &DVector<f64>,
) {
    world_inertias(model, kin, dyn_);
    coriolis_and_gravity_passes(model, kin, dyn_, qd);
}

/// `(body poses, q̇) => (mass_matrix, coriolis, gravity)`: [`crate::mass_matrix`] and
/// [`coriolis_and_gravity`] with the bodies' world inertias computed once for both (the same
/// numbers, bit for bit). What a torque controller and the ideal engine's forward dynamics need.
/// Prerequisite: [`crate::forward_kinematics`]. Never allocates. Panics if `qd` does not have
/// `model.dof()` entries.
pub fn dynamics_terms(
    model: &RobotModel,
    kin: &KinematicsData,
    dyn_: &mut DynamicsData,
    qd: &DVector<f64>,
) {
    crate::mass_matrix(model, kin, dyn_);
    coriolis_and_gravity_passes(model, kin, dyn_, qd);
}

/// The two RNEA passes of [`coriolis_and_gravity`] on `dyn_.inertia` (at the same q).
fn coriolis_and_gravity_passes(
    model: &RobotModel,
    kin: &KinematicsData,
    dyn_: &mut DynamicsData,
    qd: &DVector<f64>,
) {
    let n = model.dof();
    debug_assert_eq!(kin.dof(), n, "kinematics data built for another model");
    assert_eq!(qd.len(), n, "qd: expected {n} entries (the model's dof)");
    // b: q̈ = 0 and no gravity, so each body's acceleration is the sum of its velocity products
    let mut v = Motion::default();
    let mut a = Motion::default();
    for i in 0..n {
        let s = joint_motion(kin, i);
        let qdi = qd[i];
        v = v.add(s.scale(qdi));
        a = a.add(v.cross_motion(s).scale(qdi));
        let inertia = dyn_.inertia[i];
        dyn_.force[i] = inertia.apply(a).add(v.cross_force(inertia.apply(v)));
    }
    project_forces(kin, dyn_, n);
    dyn_.coriolis.copy_from(&dyn_.tau);
    // g: at rest every body accelerates at −g (the terms of the general pass that are exactly
    // zero when q̇ = q̈ = 0 are left out; the sums are the same but for the sign of a zero)
    let a = Motion {
        ang: Vector3::zeros(),
        lin: -model.gravity(),
    };
    for i in 0..n {
        dyn_.force[i] = dyn_.inertia[i].apply(a);
    }
    project_forces(kin, dyn_, n);
    dyn_.gravity.copy_from(&dyn_.tau);
}

/// The backward pass of RNEA: `tau_i = s_i · Σ_{j ≥ i} f_j` from the body forces in `dyn_.force`.
#[inline(always)]
fn project_forces(kin: &KinematicsData, dyn_: &mut DynamicsData, n: usize) {
    let mut f = Force::default();
    for i in (0..n).rev() {
        f = f.add(dyn_.force[i]);
        dyn_.tau[i] = joint_motion(kin, i).dot(f);
    }
}
