//! Forward kinematics: `(q) => (world_from_body, axis_world, world_from_tip)`.

use nalgebra::{
    ArrayStorage, DVector, Isometry3, Matrix3, Point3, Rotation3, Translation3, UnitQuaternion,
    Vector3,
};
use singular_model::{LinkId, RobotModel};

use crate::KinematicsData;

/// Rotation by the angle of sine `s` and cosine `c` about the unit `axis` (Rodrigues).
#[inline]
pub(crate) fn axis_angle(axis: &Vector3<f64>, s: f64, c: f64) -> Matrix3<f64> {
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
pub(crate) type Cols = [[f64; 3]; 3];

/// A constant vector that FK multiplies a rotation by (a column of a joint origin's rotation, a
/// joint origin, a joint axis), with the terms the product can drop: `code` 0..=7 is the set of
/// entries that are not exactly zero (bit k: entry k), `8 + k` says the vector is exactly `e_k`.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Coeffs {
    pub v: [f64; 3],
    pub code: u8,
}

impl Coeffs {
    pub(crate) fn new(v: &Vector3<f64>) -> Self {
        let v = v.data.0[0];
        let mask: u8 = (0..3u8)
            .filter(|&k| v[k as usize] != 0.0)
            .fold(0, |m, k| m | 1 << k);
        let k = mask.trailing_zeros() as u8;
        let code = match mask {
            1 | 2 | 4 if v[k as usize] == 1.0 => 8 + k,
            m => m,
        };
        Coeffs { v, code }
    }

    /// The three columns of `m`.
    pub(crate) fn columns(m: &Matrix3<f64>) -> [Coeffs; 3] {
        [0, 1, 2].map(|c| Coeffs::new(&m.column(c).into_owned()))
    }
}

/// `a · v`, the terms of `v`'s exactly-zero entries dropped and `a · e_k` read as column k: the
/// other terms summed as nalgebra's product sums them (`(a_0 v_0 + a_1 v_1) + a_2 v_2`, one
/// rounding per operation), so a nonzero entry has the same bits (a zero term adds nothing to a
/// nonzero sum) and an exactly-zero one may differ in sign.
#[inline(always)]
fn mul_coeffs(a: &Cols, v: &Coeffs) -> [f64; 3] {
    let [x, y, z] = v.v;
    let [a0, a1, a2] = a;
    let t1 = |u: &[f64; 3], s: f64| [u[0] * s, u[1] * s, u[2] * s];
    let t2 = |u: &[f64; 3], s: f64, w: &[f64; 3], t: f64| {
        [
            u[0] * s + w[0] * t,
            u[1] * s + w[1] * t,
            u[2] * s + w[2] * t,
        ]
    };
    match v.code {
        0b001 => t1(a0, x),
        0b010 => t1(a1, y),
        0b100 => t1(a2, z),
        0b011 => t2(a0, x, a1, y),
        0b101 => t2(a0, x, a2, z),
        0b110 => t2(a1, y, a2, z),
        0b111 => {
            let mut out = [0.0; 3];
            for (r, o) in out.iter_mut().enumerate() {
                *o = a0[r] * x + a1[r] * y + a2[r] * z;
            }
            out
        }
        8 => *a0,
        9 => *a1,
        10 => *a2,
        _ => [0.0; 3],
    }
}

/// `a · m` for `m` given by its columns, each as [`mul_coeffs`] computes it.
#[inline(always)]
fn mul_cols(a: &Cols, m: &[Coeffs; 3]) -> Cols {
    [
        mul_coeffs(a, &m[0]),
        mul_coeffs(a, &m[1]),
        mul_coeffs(a, &m[2]),
    ]
}

/// `p + a · v`; `p` as it is when `v` is zero.
#[inline(always)]
fn add_mul(p: &[f64; 3], a: &Cols, v: &Coeffs) -> [f64; 3] {
    if v.code == 0 {
        return *p;
    }
    let d = mul_coeffs(a, v);
    [p[0] + d[0], p[1] + d[1], p[2] + d[2]]
}

/// `a · b`, each entry summed as nalgebra's product sums it.
#[inline(always)]
fn mul_mat(a: &Cols, b: &Cols) -> Cols {
    let mut m = [[0.0; 3]; 3];
    for (mc, bc) in m.iter_mut().zip(b) {
        for (r, o) in mc.iter_mut().enumerate() {
            *o = a[0][r] * bc[0] + a[1][r] * bc[1] + a[2][r] * bc[2];
        }
    }
    m
}

/// `(r · Rot(axis, angle), r · axis)` for `(s, c) = angle.sin_cos()`, with the column-mixing
/// shortcut for the coordinate axes (whose image is a column of `r`).
#[inline(always)]
fn rotate_about(r: &Cols, axis: &Coeffs, (s, c): (f64, f64)) -> (Cols, [f64; 3]) {
    // rotating about e_k mixes the other two columns: (c_a, c_b) -> (c c_a + s c_b, -s c_a + c c_b)
    let mix = |ca: &[f64; 3], cb: &[f64; 3]| {
        let mut out = [[0.0; 3]; 2];
        for k in 0..3 {
            out[0][k] = ca[k] * c + cb[k] * s;
            out[1][k] = cb[k] * c - ca[k] * s;
        }
        out
    };
    let [c0, c1, c2] = r;
    match axis.code {
        8 => {
            let [n1, n2] = mix(c1, c2);
            ([*c0, n1, n2], *c0)
        }
        9 => {
            let [n2, n0] = mix(c2, c0);
            ([n0, *c1, n2], *c1)
        }
        10 => {
            let [n0, n1] = mix(c0, c1);
            ([n0, n1, *c2], *c2)
        }
        _ => (
            mul_mat(r, &axis_angle(&Vector3::from(axis.v), s, c).data.0),
            mul_coeffs(r, axis),
        ),
    }
}

/// One joint as the chain walk wants it: its `parent_from_joint` origin and its axis.
#[derive(Debug, Clone)]
pub(crate) struct ChainJoint {
    /// Columns of the origin's rotation: `world_from_joint = world_from_parent · this`.
    pub origin_rot: [Coeffs; 3],
    /// The origin's translation, in the parent body's frame.
    pub origin_pos: Coeffs,
    /// Unit axis in the joint frame.
    pub axis: Coeffs,
    pub rotational: bool,
    /// A revolute joint about z on an origin rotated about x (the first column exactly `e_0`,
    /// the others without an x entry): the shape of a Denavit-Hartenberg link, walked by fixed
    /// code.
    pub x_origin_z_axis: bool,
    /// That origin's `(a, c, b, d)` for its columns `(e_0, (0, a, b), (0, c, d))`, in the order
    /// the walk pairs them.
    pub x_origin: [f64; 4],
}

impl ChainJoint {
    pub(crate) fn new(joint: &singular_model::Joint) -> Self {
        let origin_rot = Coeffs::columns(
            joint
                .parent_from_joint
                .rotation
                .to_rotation_matrix()
                .matrix(),
        );
        let axis = Coeffs::new(&joint.axis);
        let rotational = joint.kind.is_rotational();
        ChainJoint {
            origin_rot,
            origin_pos: Coeffs::new(&joint.parent_from_joint.translation.vector),
            axis,
            rotational,
            x_origin_z_axis: rotational
                && axis.code == 10
                && origin_rot[0].code == 8
                && origin_rot[1].code & 1 == 0
                && origin_rot[2].code & 1 == 0,
            x_origin: [
                origin_rot[1].v[1],
                origin_rot[2].v[1],
                origin_rot[1].v[2],
                origin_rot[2].v[2],
            ],
        }
    }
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
    let (r, p) = match c
        .tip_body
        .and_then(|b| kin.body_rot.get(b).zip(kin.body_pos.get(b)))
    {
        Some((r, p)) => (r.data.0, p.data.0[0]),
        None => (Matrix3::identity().data.0, [0.0; 3]),
    };
    let tip_rot = if c.body_from_tip_rot_identity {
        r
    } else {
        mul_cols(&r, &c.body_from_tip_rot)
    };
    kin.tip_pos = Vector3::from(add_mul(&p, &r, &c.body_from_tip_pos));
    kin.world_from_tip = Isometry3::from_parts(
        Translation3::from(kin.tip_pos),
        UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(
            Matrix3::from_data(ArrayStorage(tip_rot)),
        )),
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

/// The position stage of joints and bodies `0..count` (shapes checked by the callers), in one
/// pass that keeps the running rotation and position in locals. The same operations as
/// nalgebra's products on `Matrix3`/`Vector3`, on plain column arrays, less the terms that only
/// add exact zeros; the first joint's origin is its own world pose (the root is the identity).
#[inline(always)]
fn chain_poses(kin: &mut KinematicsData, q: &DVector<f64>, count: usize) {
    let joints = &kin.c.chain[..count];
    let q = &q.as_slice()[..count];
    // the sines and cosines first, so that no call splits the walk (the running pose stays in
    // registers from joint to joint)
    let sin_cos = &mut kin.sin_cos[..count];
    for ((sc, j), &qi) in sin_cos.iter_mut().zip(joints).zip(q) {
        if j.rotational {
            *sc = qi.sin_cos();
        }
    }
    let outputs = kin.q.as_mut_slice()[..count]
        .iter_mut()
        .zip(&mut kin.body_rot[..count])
        .zip(&mut kin.body_pos[..count])
        .zip(&mut kin.axis_world[..count]);
    let mut rot: Cols = Matrix3::identity().data.0;
    let mut pos = [0.0; 3];
    for (i, (((j, &qi), &sc), (((q_out, rot_out), pos_out), axis_out))) in
        joints.iter().zip(q).zip(&*sin_cos).zip(outputs).enumerate()
    {
        *q_out = qi;
        if j.x_origin_z_axis {
            // joint_rot = (r_0, a r_1 + b r_2, c r_1 + d r_2) for the origin's columns
            // (e_0, (0, a, b), (0, c, d)); the axis is its last column
            let [r0, r1, r2] = rot;
            let [a, c, b, d] = j.x_origin;
            let mut jr1 = [0.0; 3];
            let mut jr2 = [0.0; 3];
            for k in 0..3 {
                jr1[k] = r1[k] * a + r2[k] * b;
                jr2[k] = r1[k] * c + r2[k] * d;
            }
            pos = add_mul(&pos, &rot, &j.origin_pos);
            let (sin, cos) = sc;
            for k in 0..3 {
                rot[0][k] = r0[k] * cos + jr1[k] * sin;
                rot[1][k] = jr1[k] * cos - r0[k] * sin;
            }
            rot[2] = jr2;
            *rot_out = Matrix3::from_data(ArrayStorage(rot));
            *pos_out = Vector3::from(pos);
            *axis_out = Vector3::from(jr2);
            continue;
        }
        let (joint_rot, joint_pos) = if i == 0 {
            (j.origin_rot.map(|c| c.v), j.origin_pos.v)
        } else {
            (
                mul_cols(&rot, &j.origin_rot),
                add_mul(&pos, &rot, &j.origin_pos),
            )
        };
        let axis;
        if j.rotational {
            (rot, axis) = rotate_about(&joint_rot, &j.axis, sc);
            pos = joint_pos;
        } else {
            axis = mul_coeffs(&joint_rot, &j.axis);
            rot = joint_rot;
            pos = [
                joint_pos[0] + axis[0] * qi,
                joint_pos[1] + axis[1] * qi,
                joint_pos[2] + axis[2] * qi,
            ];
        }
        *rot_out = Matrix3::from_data(ArrayStorage(rot));
        *pos_out = Vector3::from(pos);
        *axis_out = Vector3::from(axis);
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
