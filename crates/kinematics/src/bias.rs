//! Velocity stage: `(q̇, body poses) => (body twists, tip twist, J̇q̇)`.

use nalgebra::{DVector, Vector3};
use singular_model::RobotModel;

use crate::spatial::Motion;
use crate::KinematicsData;

/// Plücker motion subspace of joint `i` at the world origin: `(z, o × z)` or `(0, z)`.
#[inline]
pub(crate) fn joint_motion(kin: &KinematicsData, i: usize) -> Motion {
    let z = kin.axis_world[i];
    if kin.c.rotational[i] {
        Motion {
            ang: z,
            lin: kin.body_pos[i].cross(&z),
        }
    } else {
        Motion {
            ang: Vector3::zeros(),
            lin: z,
        }
    }
}

/// `(q̇, body poses) => (tip_twist, bias_acceleration)`.
///
/// Computes the body velocities recursively and the bias acceleration `J̇ q̇` of the tip origin
/// exactly (the classical acceleration of the tip point when q̈ = 0): with the spatial
/// acceleration `A = Σ (V_i ×m s_i) q̇_i` at the world origin, `a_tip = A_lin + A_ang × p +
/// ω × v_tip`. World frame, linear first. Prerequisite: [`crate::forward_kinematics`] (the
/// Jacobian is not needed). Never allocates. Panics if `qd` does not have `model.dof()`
/// entries.
pub fn bias_acceleration(model: &RobotModel, kin: &mut KinematicsData, qd: &DVector<f64>) {
    let n = model.dof();
    debug_assert_eq!(kin.dof(), n, "kinematics data built for another model");
    assert_eq!(qd.len(), n, "qd: expected {n} entries (the model's dof)");
    let mut v = Motion::default();
    let mut a = Motion::default();
    let last = kin.c.tip_body;
    let mut v_tip_body = Motion::default();
    let mut a_tip_body = Motion::default();
    for i in 0..n {
        let qdi = qd[i];
        kin.qd[i] = qdi;
        let s = joint_motion(kin, i);
        v = v.add(s.scale(qdi));
        a = a.add(v.cross_motion(s).scale(qdi));
        kin.vel[i] = v;
        if last == Some(i) {
            v_tip_body = v;
            a_tip_body = a;
        }
    }
    let p = kin.tip_pos;
    let w = v_tip_body.ang;
    let v_tip = v_tip_body.lin + w.cross(&p);
    let a_tip = a_tip_body.lin + a_tip_body.ang.cross(&p) + w.cross(&v_tip);
    kin.tip_twist = nalgebra::Vector6::new(v_tip.x, v_tip.y, v_tip.z, w.x, w.y, w.z);
    kin.bias_acceleration = nalgebra::Vector6::new(
        a_tip.x,
        a_tip.y,
        a_tip.z,
        a_tip_body.ang.x,
        a_tip_body.ang.y,
        a_tip_body.ang.z,
    );
}

/// The whole kinematic update of one state, in stage order:
/// `(q, q̇) => (poses, J, tip twist, J̇q̇)`.
pub fn update_kinematics(
    model: &RobotModel,
    kin: &mut KinematicsData,
    q: &DVector<f64>,
    qd: &DVector<f64>,
) {
    crate::forward_kinematics(model, kin, q);
    crate::tip_jacobian(model, kin);
    bias_acceleration(model, kin, qd);
}
