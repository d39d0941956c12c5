//! Analytic partial derivatives of the geometric tip Jacobian: `(poses) => ∂J/∂q_k`.

use kinematics::KinematicsData;
use nalgebra::{Matrix6xX, Vector3};
use robot_model::RobotModel;

/// `(body_pos, axis_world, tip) => ∂J/∂q_k`: the derivative of the 6×n geometric tip Jacobian
/// (world frame, linear rows first, as [`kinematics::tip_jacobian`]) with respect to joint `k`,
/// into `out` (6×n). Prerequisite: [`kinematics::forward_kinematics`] at the same q.
///
/// With z_i the joint axes, o_i their origins and p the tip, joint k moves everything after
/// it: `∂z_i/∂q_k = z_k × z_i` (k < i, revolute k), `∂p/∂q_k = z_k × (p − o_k)` (revolute) or
/// `z_k` (prismatic), and `∂o_i/∂q_k` likewise for k < i; column i is `(z_i × (p − o_i); z_i)`
/// (revolute) or `(z_i; 0)` (prismatic). No allocation, no panic (`out` of another shape is
/// filled as far as it goes; `k` out of range gives zeros).
pub fn jacobian_derivative(
    model: &RobotModel,
    kin: &KinematicsData,
    k: usize,
    out: &mut Matrix6xX<f64>,
) {
    out.fill(0.0);
    let n = model.dof().min(kin.dof()).min(out.ncols());
    let tip_body = model.link(model.tip()).body.map(|b| b.index());
    let moves_tip = |i: usize| tip_body.is_some_and(|b| i <= b);
    if k >= n || !moves_tip(k) {
        return;
    }
    let joints = model.joints();
    let rotational = |i: usize| joints.get(i).is_some_and(|j| j.kind.is_rotational());
    let axis = |i: usize| {
        kin.axis_world
            .get(i)
            .copied()
            .unwrap_or_else(Vector3::zeros)
    };
    let origin = |i: usize| kin.body_pos.get(i).copied().unwrap_or_else(Vector3::zeros);
    let p = kin.tip_position();
    let zk = axis(k);
    let ok = origin(k);
    let rot_k = rotational(k);
    // derivative of a point moved by joint k
    let d_point = |x: &Vector3<f64>| if rot_k { zk.cross(&(x - ok)) } else { zk };
    let dp = d_point(&p);
    for i in 0..n {
        if !moves_tip(i) {
            continue;
        }
        let zi = axis(i);
        let oi = origin(i);
        let after = k < i;
        let dz = if after && rot_k {
            zk.cross(&zi)
        } else {
            Vector3::zeros()
        };
        let (dv, dw) = if rotational(i) {
            let doi = if after {
                d_point(&oi)
            } else {
                Vector3::zeros()
            };
            (dz.cross(&(p - oi)) + zi.cross(&(dp - doi)), dz)
        } else {
            (dz, Vector3::zeros())
        };
        let mut col = out.column_mut(i);
        for (r, x) in dv.iter().chain(dw.iter()).enumerate() {
            if let Some(c) = col.get_mut(r) {
                *c = *x;
            }
        }
    }
}
