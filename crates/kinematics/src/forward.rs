//! Forward kinematics: `(q) => (world_from_body, axis_world, world_from_tip)`.

use nalgebra::{
    ArrayStorage, DVector, Isometry3, Matrix3, Point3, Rotation3, Translation3, UnitQuaternion,
    Vector3,
};
use singular_model::{LinkId, RobotModel};

use crate::KinematicsData;

/// Rotation by `angle` about the unit `axis` (Rodrigues).
#[inline]
pub(crate) fn axis_angle(axis: &Vector3<f64>, angle: f64) -> Matrix3<f64> {
    let (s, c) = angle.sin_cos();
    let t = 1.0 - c;
    let (x, y, z) = (axis.x, axis.y, axis.z);
    Matrix3::new(
        c + t * x * x,
        t * x * y - s * z,
        t * x * z + s * y,
        t * x * y + s * z,
        c + t * y * y,
        t * y * z - s * x,
        t * x * z - s * y,
        t * y * z + s * x,
        c + t * z * z,
    )
}

/// A 3 × 3 matrix as its columns (nalgebra's storage order): `m[c][r]`.
type Cols = [[f64; 3]; 3];

/// `a · b`, each entry summed as nalgebra's product sums it (`(a_r0 b_0c + a_r1 b_1c) + a_r2
/// b_2c`, one rounding per operation), so the same bits, without its per-column dispatch.
#[inline(always)]
fn mul_mat(a: &Cols, b: &Cols) -> Cols {
    let mut m = [[0.0; 3]; 3];
    for (mc, bc) in m.iter_mut().zip(b) {
        *mc = mul_vec(a, bc);
    }
    m
}

/// `a · v`, summed as nalgebra's product sums it.
#[inline(always)]
fn mul_vec(a: &Cols, v: &[f64; 3]) -> [f64; 3] {
    let mut out = [0.0; 3];
    for (r, o) in out.iter_mut().enumerate() {
        *o = a[0][r] * v[0] + a[1][r] * v[1] + a[2][r] * v[2];
    }
    out
}

/// `r · Rot(axis, angle)`, with the column-mixing shortcut for the coordinate axes.
#[inline]
fn rotate_about(r: &Cols, kind: u8, axis: &Vector3<f64>, angle: f64) -> Cols {
    let (a, b) = match kind {
        0 => (1, 2),
        1 => (2, 0),
        2 => (0, 1),
        _ => return mul_mat(r, &axis_angle(axis, angle).data.0),
    };
    // rotating about e_k mixes the other two columns: (c_a, c_b) -> (c c_a + s c_b, -s c_a + c c_b)
    let (s, c) = angle.sin_cos();
    let mut out = *r;
    let (ca, cb) = (r[a], r[b]);
    for k in 0..3 {
        out[a][k] = ca[k] * c + cb[k] * s;
        out[b][k] = cb[k] * c - ca[k] * s;
    }
    out
}

/// `(q) => (body_rot, body_pos, axis_world, world_from_tip)`.
///
/// Updates the position stage of `kin` for joint positions `q` (model joint order). Never
/// allocates.
///
/// # Panics
/// If `q` does not have `model.dof()` entries (a wrong-size state must not become a pose).
pub fn forward_kinematics(model: &RobotModel, kin: &mut KinematicsData, q: &DVector<f64>) {
    let n = model.dof();
    debug_assert_eq!(kin.dof(), n, "kinematics data built for another model");
    assert_eq!(q.len(), n, "q: expected {n} entries (the model's dof)");
    chain_poses(kin, q, n);
    let c = &kin.c;
    let (r, p) = match c.tip_body {
        Some(b) => (kin.body_rot[b], kin.body_pos[b]),
        None => (Matrix3::identity(), Vector3::zeros()),
    };
    let tip_rot = r * c.body_from_tip_rot;
    kin.tip_pos = p + r * c.body_from_tip_pos;
    kin.world_from_tip = Isometry3::from_parts(
        Translation3::from(kin.tip_pos),
        UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(tip_rot)),
    );
}

/// `(q) => (body_rot, body_pos, axis_world)` of bodies `0..=last` only: the same arithmetic as
/// [`forward_kinematics`] for those bodies (so the same bits), for searches that need one body
/// near the root. The other bodies, `q`'s entries past `last` and the tip pose keep their
/// previous values. Never allocates.
///
/// # Panics
/// If `q` does not have `model.dof()` entries or `last` is not below it.
pub fn body_poses_upto(
    model: &RobotModel,
    kin: &mut KinematicsData,
    q: &DVector<f64>,
    last: usize,
) {
    let n = model.dof();
    debug_assert_eq!(kin.dof(), n, "kinematics data built for another model");
    assert_eq!(q.len(), n, "q: expected {n} entries (the model's dof)");
    assert!(last < n, "last: body {last} of a {n}-joint chain");
    chain_poses(kin, q, last + 1);
}

/// The position stage of joints and bodies `0..count` (shapes checked by the callers). The
/// same operations as nalgebra's products on `Matrix3`/`Vector3`, on plain column arrays.
#[inline]
fn chain_poses(kin: &mut KinematicsData, q: &DVector<f64>, count: usize) {
    let c = &kin.c;
    let mut rot: Cols = Matrix3::identity().data.0;
    let mut pos = [0.0; 3];
    for i in 0..count {
        let qi = q[i];
        kin.q[i] = qi;
        let rp = mul_vec(&rot, &c.tree_pos[i].data.0[0]);
        let joint_pos = [pos[0] + rp[0], pos[1] + rp[1], pos[2] + rp[2]];
        // an identity joint origin leaves the rotation as it is, and a coordinate axis is a
        // column of it (the products would add only zeros)
        let joint_rot = if c.tree_rot_identity[i] {
            rot
        } else {
            mul_mat(&rot, &c.tree_rot[i].data.0)
        };
        let axis = match c.axis_kind[i] {
            k @ 0..=2 => joint_rot[k as usize],
            _ => mul_vec(&joint_rot, &c.axis[i].data.0[0]),
        };
        if c.rotational[i] {
            rot = rotate_about(&joint_rot, c.axis_kind[i], &c.axis[i], qi);
            pos = joint_pos;
        } else {
            rot = joint_rot;
            pos = [
                joint_pos[0] + axis[0] * qi,
                joint_pos[1] + axis[1] * qi,
                joint_pos[2] + axis[2] * qi,
            ];
        }
        kin.body_rot[i] = Matrix3::from_data(ArrayStorage(rot));
        kin.body_pos[i] = Vector3::from(pos);
        kin.axis_world[i] = Vector3::from(axis);
    }
}

/// `(body_rot, body_pos) => world_from_link` for any link on the chain. Prerequisite:
/// [`forward_kinematics`].
pub fn world_from_link(model: &RobotModel, kin: &KinematicsData, link: LinkId) -> Isometry3<f64> {
    let l = model.link(link);
    match l.body {
        None => l.body_from_link,
        Some(b) => world_from_body(kin, b.index()) * l.body_from_link,
    }
}

/// Pose of body `i` (the child link of joint `i`) in the world frame.
pub fn world_from_body(kin: &KinematicsData, i: usize) -> Isometry3<f64> {
    match (kin.body_rot.get(i), kin.body_pos.get(i)) {
        (Some(r), Some(p)) => Isometry3::from_parts(
            Translation3::from(*p),
            UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(*r)),
        ),
        _ => Isometry3::identity(),
    }
}

/// World position of a point given in the frame of `link`. Prerequisite: [`forward_kinematics`].
pub fn point_in_world(
    model: &RobotModel,
    kin: &KinematicsData,
    link: LinkId,
    point_in_link: &Vector3<f64>,
) -> Vector3<f64> {
    (world_from_link(model, kin, link) * Point3::from(*point_in_link)).coords
}
