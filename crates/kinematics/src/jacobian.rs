//! Geometric Jacobians: `(body_pos, axis_world, tip) => J` (6×n, rows `(v; ω)`, linear first).

use nalgebra::{Matrix6xX, Vector3};
use singular_model::{LinkId, RobotModel};

use crate::KinematicsData;

/// `(body_pos, axis_world, world_from_tip) => jacobian`.
///
/// Geometric Jacobian of the tip-link origin, expressed in the world (root) frame, linear rows
/// first: column i is `(z_i × (p_tip − o_i); z_i)` for rotational joints and `(z_i; 0)` for
/// prismatic ones. Prerequisite: [`crate::forward_kinematics`]. Stored in `kin.jacobian`.
pub fn tip_jacobian(model: &RobotModel, kin: &mut KinematicsData) {
    let p = kin.tip_pos;
    let last = kin.c.tip_body;
    fill_point_jacobian(model, kin, last, &p);
}

fn fill_point_jacobian(
    model: &RobotModel,
    kin: &mut KinematicsData,
    body: Option<usize>,
    p: &Vector3<f64>,
) {
    let n = model.dof();
    debug_assert_eq!(kin.dof(), n, "kinematics data built for another model");
    // the columns past the body do not move it; the others by joint kind
    let moving = body.map_or(0, |b| b + 1).min(n);
    let joints = kin
        .axis_world
        .iter()
        .zip(&kin.body_pos)
        .zip(&kin.c.rotational);
    let jd = kin.jacobian.as_mut_slice();
    let (moved, still) = jd.split_at_mut(6 * moving);
    for (col, ((z, o), &rotational)) in moved.chunks_exact_mut(6).zip(joints) {
        if rotational {
            let lin = z.cross(&(p - o));
            col.copy_from_slice(&[lin.x, lin.y, lin.z, z.x, z.y, z.z]);
        } else {
            col.copy_from_slice(&[z.x, z.y, z.z, 0.0, 0.0, 0.0]);
        }
    }
    still.fill(0.0);
}

/// `(body_pos, axis_world) => out`: the geometric Jacobian (world frame, linear first) of a
/// point fixed on `link`, given in the link's frame. `out` must be 6×n; it is written in place.
/// Prerequisite: [`crate::forward_kinematics`]. Panics if `out` does not have `model.dof()`
/// columns.
pub fn point_jacobian(
    model: &RobotModel,
    kin: &KinematicsData,
    link: LinkId,
    point_in_link: &Vector3<f64>,
    out: &mut Matrix6xX<f64>,
) {
    let body = model.link(link).body.map(|b| b.index());
    let p = crate::point_in_world(model, kin, link, point_in_link);
    let n = model.dof();
    debug_assert_eq!(kin.dof(), n, "kinematics data built for another model");
    assert_eq!(
        out.ncols(),
        n,
        "out: expected {n} columns (the model's dof)"
    );
    for i in 0..n {
        let moves = body.is_some_and(|b| i <= b);
        let z = kin.axis_world[i];
        let (lin, ang) = if !moves {
            (Vector3::zeros(), Vector3::zeros())
        } else if kin.c.rotational[i] {
            (z.cross(&(p - kin.body_pos[i])), z)
        } else {
            (z, Vector3::zeros())
        };
        let mut col = out.column_mut(i);
        col.fixed_rows_mut::<3>(0).copy_from(&lin);
        col.fixed_rows_mut::<3>(3).copy_from(&ang);
    }
}
