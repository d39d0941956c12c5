//! Pins the numbers of `forward_kinematics` + `tip_jacobian` against the same chain written with
//! plain nalgebra products (`world_from_joint = world_from_body · parent_from_joint`, then the
//! joint's rotation or slide), on every test robot at random states: the fast path may skip
//! products by exact zeros and ones, but every entry must be the reference's value, bit for bit
//! (`==`, so an exactly-zero entry may differ in sign only).

mod common;
use common::*;
use nalgebra::{Isometry3, Matrix3, Matrix6xX, Rotation3, Translation3, UnitQuaternion, Vector3};
use singular_kinematics::*;
use singular_model::RobotModel;

/// The joint rotation as a matrix: the coordinate axes with their exact entries, any other axis
/// by Rodrigues.
fn joint_rotation(axis: &Vector3<f64>, q: f64) -> Matrix3<f64> {
    let (s, c) = q.sin_cos();
    if *axis == Vector3::x() {
        Matrix3::new(1.0, 0.0, 0.0, 0.0, c, -s, 0.0, s, c)
    } else if *axis == Vector3::y() {
        Matrix3::new(c, 0.0, s, 0.0, 1.0, 0.0, -s, 0.0, c)
    } else if *axis == Vector3::z() {
        Matrix3::new(c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0)
    } else {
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
}

struct Reference {
    body_rot: Vec<Matrix3<f64>>,
    body_pos: Vec<Vector3<f64>>,
    axis_world: Vec<Vector3<f64>>,
    world_from_tip: Isometry3<f64>,
    jacobian: Matrix6xX<f64>,
}

fn reference(model: &RobotModel, q: &[f64]) -> Reference {
    let n = model.dof();
    let (mut rot, mut pos) = (Matrix3::identity(), Vector3::zeros());
    let (mut body_rot, mut body_pos, mut axis_world) = (vec![], vec![], vec![]);
    for (j, &qi) in model.joints().iter().zip(q) {
        let tree_rot = *j.parent_from_joint.rotation.to_rotation_matrix().matrix();
        let joint_pos = pos + rot * j.parent_from_joint.translation.vector;
        let joint_rot = rot * tree_rot;
        let axis = joint_rot * j.axis.into_inner();
        if j.kind.is_rotational() {
            rot = joint_rot * joint_rotation(&j.axis, qi);
            pos = joint_pos;
        } else {
            rot = joint_rot;
            pos = joint_pos + axis * qi;
        }
        body_rot.push(rot);
        body_pos.push(pos);
        axis_world.push(axis);
    }
    let tip = model.link(model.tip());
    let (r, p) = match tip.body {
        Some(b) => (body_rot[b.index()], body_pos[b.index()]),
        None => (Matrix3::identity(), Vector3::zeros()),
    };
    let tip_rot = r * *tip.body_from_link.rotation.to_rotation_matrix().matrix();
    let tip_pos = p + r * tip.body_from_link.translation.vector;
    let mut jacobian = Matrix6xX::zeros(n);
    let moving = tip.body.map_or(0, |b| b.index() + 1);
    for i in 0..moving {
        let z = axis_world[i];
        let (lin, ang) = if model.joints()[i].kind.is_rotational() {
            (z.cross(&(tip_pos - body_pos[i])), z)
        } else {
            (z, Vector3::zeros())
        };
        jacobian.fixed_view_mut::<3, 1>(0, i).copy_from(&lin);
        jacobian.fixed_view_mut::<3, 1>(3, i).copy_from(&ang);
    }
    Reference {
        body_rot,
        body_pos,
        axis_world,
        world_from_tip: Isometry3::from_parts(
            Translation3::from(tip_pos),
            UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(tip_rot)),
        ),
        jacobian,
    }
}

#[test]
fn forward_kinematics_and_tip_jacobian_are_the_plain_products_value_for_value() {
    let mut rng = Rng(0x0f0a_11ed_5eed);
    for (name, model) in all_robots() {
        let mut kin = KinematicsData::new(&model);
        for k in 0..200 {
            // random states, and a few with exact zeros and right angles (exactly-zero entries)
            let q = match k {
                0 => nalgebra::DVector::zeros(model.dof()),
                1 => nalgebra::DVector::from_element(model.dof(), std::f64::consts::FRAC_PI_2),
                _ => rng.q(&model),
            };
            forward_kinematics(&model, &mut kin, &q);
            tip_jacobian(&model, &mut kin);
            let r = reference(&model, q.as_slice());
            for i in 0..model.dof() {
                assert_eq!(
                    kin.body_rot[i], r.body_rot[i],
                    "{name} q {q:?} body {i} rot"
                );
                assert_eq!(
                    kin.body_pos[i], r.body_pos[i],
                    "{name} q {q:?} body {i} pos"
                );
                assert_eq!(
                    kin.axis_world[i], r.axis_world[i],
                    "{name} q {q:?} axis {i}"
                );
            }
            assert_eq!(kin.world_from_tip, r.world_from_tip, "{name} q {q:?} tip");
            assert_eq!(kin.tip_position(), r.world_from_tip.translation.vector);
            assert_eq!(kin.jacobian, r.jacobian, "{name} q {q:?} jacobian");
            assert_eq!(kin.q, q);
        }
    }
}
