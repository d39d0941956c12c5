//! Building the rapier arm from the URDF, the first steps of [`crate::ArmHandles::insert`]:
//! walk the chain (and the welded links off it), accumulate the body masses, insert the
//! bodies. The colliders and joints follow in `arm_attach`.

use std::collections::HashMap;

use crate::rapier::dynamics::{MassProperties, RigidBodyBuilder, RigidBodyHandle, RigidBodySet};
use crate::rapier::math::{Pose, Rotation, Vector};
use nalgebra::{Matrix3, Rotation3, UnitQuaternion, Vector3};
use singular_model::urdf_rs::{self, JointType};
use singular_model::{JointKind, RobotModel};

use crate::arm::ArmOptions;
use crate::convert::{
    pose_from_na, pose_from_urdf, pose_to_na, real, rotation_from_na, vector_from_na,
};
use crate::SimError;

/// Mass, first moment and inertia about the body origin, accumulated over the links of a body.
#[derive(Debug, Clone, Copy)]
pub(crate) struct MassAcc {
    mass: f64,
    first_moment: Vector3<f64>,
    inertia_about_origin: Matrix3<f64>,
}

impl MassAcc {
    fn new() -> Self {
        MassAcc {
            mass: 0.0,
            first_moment: Vector3::zeros(),
            inertia_about_origin: Matrix3::zeros(),
        }
    }

    /// Adds a piece of `mass` at `com` with inertia `inertia_about_com` (body axes).
    fn add(&mut self, mass: f64, com: Vector3<f64>, inertia_about_com: Matrix3<f64>) {
        self.mass += mass;
        self.first_moment += com * mass;
        self.inertia_about_origin += inertia_about_com
            + (Matrix3::identity() * com.dot(&com) - com * com.transpose()) * mass;
    }

    /// Rapier mass properties: principal axes from nalgebra's (accurate) symmetric
    /// eigen-decomposition rather than parry's closed-form 3×3 solver.
    fn to_mass_properties(self) -> MassProperties {
        if self.mass <= 0.0 {
            return MassProperties::default();
        }
        let com = self.first_moment / self.mass;
        let mut i = self.inertia_about_origin
            - (Matrix3::identity() * com.dot(&com) - com * com.transpose()) * self.mass;
        i = (i + i.transpose()) * 0.5;
        let eig = i.symmetric_eigen();
        let mut v = eig.eigenvectors;
        if v.determinant() < 0.0 {
            v.set_column(2, &(-v.column(2)));
        }
        let r = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(v));
        let principal = eig.eigenvalues.map(|e| e.max(0.0));
        MassProperties::with_principal_inertia_frame(
            vector_from_na(&com),
            real(self.mass),
            vector_from_na(&principal),
            rotation_from_na(&r),
        )
    }
}

/// A joint as read from the URDF: frames for rapier's generic joint.
pub(crate) struct JointFrames {
    pub parent_body: usize,
    /// Joint frame in the parent body: `body_from_parent_link · origin · R_a`, where `R_a` takes
    /// rapier's joint x axis to the URDF axis.
    pub frame1: Pose,
    /// Joint frame in the child body: `R_a` (the child body frame is the child link frame).
    pub frame2: Pose,
    pub axis: Vector,
    pub kind: JointKind,
}

/// Where every link sits: per model link and per welded link, the body index (0 = root) and
/// the link pose in that body; plus the frames of the actuated joints.
pub(crate) struct Layout {
    pub link_body: Vec<usize>,
    pub link_pose: Vec<Pose>,
    /// Welded links (model order): name, body index, pose in the body.
    pub welded: Vec<(String, usize, Pose)>,
    pub frames: Vec<JointFrames>,
}

pub(crate) fn unsupported(element: String, message: impl Into<String>) -> SimError {
    SimError::Unsupported {
        element,
        message: message.into(),
    }
}

pub(crate) fn link_el(name: &str) -> String {
    format!("link \"{name}\"")
}

pub(crate) fn joint_el(name: &str) -> String {
    format!("joint \"{name}\"")
}

fn has_inertial(i: &urdf_rs::Inertial) -> bool {
    let t = &i.inertia;
    i.mass.value != 0.0
        || [t.ixx, t.ixy, t.ixz, t.iyy, t.iyz, t.izz]
            .iter()
            .any(|&v| v != 0.0)
}

fn unit_axis(uj: &urdf_rs::Joint) -> Result<Vector, SimError> {
    let [ax, ay, az] = uj.axis.xyz.0.map(real);
    let axis = Vector::new(ax, ay, az);
    if !(axis.is_finite() && axis.length() > 1e-9) {
        return Err(unsupported(joint_el(&uj.name), "zero or non-finite <axis>"));
    }
    Ok(axis.normalize())
}

/// Step 1: `(URDF, model) => Layout`. Walks the model's chain through the URDF joints
/// (checking that both agree), then places every welded link off the chain on the body it
/// hangs from, its joint displaced by the model's lock value (rapier math, from the URDF).
pub(crate) fn walk_chain(robot: &urdf_rs::Robot, model: &RobotModel) -> Result<Layout, SimError> {
    let n = model.dof();
    let links = model.links();
    let joint_by_child: HashMap<&str, &urdf_rs::Joint> = robot
        .joints
        .iter()
        .map(|j| (j.child.link.as_str(), j))
        .collect();
    let mut link_body: Vec<usize> = vec![0];
    let mut link_pose: Vec<Pose> = vec![Pose::IDENTITY];
    let mut frames: Vec<JointFrames> = Vec::with_capacity(n);
    for k in 1..links.len() {
        let name = links[k].name.as_str();
        let uj = joint_by_child
            .get(name)
            .ok_or_else(|| unsupported(link_el(name), "no parent joint in the URDF"))?;
        let prev = links[k - 1].name.as_str();
        if uj.parent.link != prev {
            return Err(unsupported(
                joint_el(&uj.name),
                format!(
                    "parent is \"{}\" but the model's chain has \"{prev}\" there",
                    uj.parent.link
                ),
            ));
        }
        let origin = pose_from_urdf(&uj.origin);
        let (parent_body, parent_pose) = (link_body[k - 1], link_pose[k - 1]);
        match &uj.joint_type {
            JointType::Fixed => {
                link_body.push(parent_body);
                link_pose.push(parent_pose * origin);
            }
            JointType::Revolute | JointType::Continuous | JointType::Prismatic => {
                let i = frames.len();
                let mj = model.joints().get(i).ok_or_else(|| {
                    unsupported(joint_el(&uj.name), "more actuated joints than the model")
                })?;
                if mj.name != uj.name {
                    return Err(unsupported(
                        joint_el(&uj.name),
                        format!("the model's joint {i} is \"{}\"", mj.name),
                    ));
                }
                let axis = unit_axis(uj)?;
                let r_a = Pose::from_rotation(Rotation::from_rotation_arc(Vector::X, axis));
                frames.push(JointFrames {
                    parent_body,
                    frame1: parent_pose * origin * r_a,
                    frame2: r_a,
                    axis,
                    kind: mj.kind,
                });
                link_body.push(i + 1);
                link_pose.push(Pose::IDENTITY);
            }
            other => {
                return Err(unsupported(
                    joint_el(&uj.name),
                    format!("joint type {other:?} is not supported on the chain"),
                ))
            }
        }
        let model_body = links[k].body.map(|b| b.index() + 1).unwrap_or(0);
        if model_body != link_body[k] {
            return Err(unsupported(
                link_el(name),
                "the model attaches this link to another body than the URDF does",
            ));
        }
    }
    if frames.len() != n {
        return Err(unsupported(
            format!("robot \"{}\"", robot.name),
            format!(
                "{} actuated joints on the chain, the model has {n}",
                frames.len()
            ),
        ));
    }

    // welded links: parents come first in the model's list
    let lock: HashMap<&str, f64> = model
        .locked_joints()
        .iter()
        .map(|l| (l.name.as_str(), l.value))
        .collect();
    let mut placed: HashMap<&str, (usize, Pose)> = links
        .iter()
        .zip(link_body.iter().zip(&link_pose))
        .map(|(l, (&b, &p))| (l.name.as_str(), (b, p)))
        .collect();
    let mut welded = Vec::with_capacity(model.welded_links().len());
    for w in model.welded_links() {
        let uj = joint_by_child
            .get(w.name.as_str())
            .filter(|j| j.name == w.joint && j.parent.link == w.parent_link)
            .ok_or_else(|| unsupported(link_el(&w.name), "its URDF parent joint differs"))?;
        let &(body, parent_pose) = placed
            .get(uj.parent.link.as_str())
            .ok_or_else(|| unsupported(link_el(&w.name), "its parent link is not placed"))?;
        let value = lock.get(uj.name.as_str()).copied().unwrap_or(0.0);
        let motion = match uj.joint_type {
            JointType::Revolute | JointType::Continuous => {
                Pose::from_rotation(Rotation::from_axis_angle(unit_axis(uj)?, real(value)))
            }
            JointType::Prismatic => Pose::from_translation(unit_axis(uj)? * real(value)),
            _ => Pose::IDENTITY,
        };
        let pose = parent_pose * pose_from_urdf(&uj.origin) * motion;
        placed.insert(w.name.as_str(), (body, pose));
        welded.push((w.name.clone(), body, pose));
    }
    Ok(Layout {
        link_body,
        link_pose,
        welded,
        frames,
    })
}

/// Every link with its body index and pose: the chain links (with their id), then the welded.
pub(crate) fn all_links<'a>(
    model: &'a RobotModel,
    layout: &'a Layout,
) -> impl Iterator<Item = (&'a str, usize, Pose)> + 'a {
    model
        .links()
        .iter()
        .enumerate()
        .map(|(k, l)| (l.name.as_str(), layout.link_body[k], layout.link_pose[k]))
        .chain(layout.welded.iter().map(|(n, b, p)| (n.as_str(), *b, *p)))
}

/// Step 2: `(URDF, layout) => mass per body` from each link's `<inertial>` (rotation
/// honoured), chain and welded links alike; links on the fixed root carry nothing.
pub(crate) fn body_masses(
    robot: &urdf_rs::Robot,
    model: &RobotModel,
    layout: &Layout,
) -> Result<Vec<MassAcc>, SimError> {
    let urdf_links: HashMap<&str, &urdf_rs::Link> =
        robot.links.iter().map(|l| (l.name.as_str(), l)).collect();
    let mut mass = vec![MassAcc::new(); model.dof() + 1];
    for (name, b, pose) in all_links(model, layout) {
        let ul = urdf_links
            .get(name)
            .ok_or_else(|| unsupported(link_el(name), "not in the URDF"))?;
        if b == 0 || !has_inertial(&ul.inertial) {
            continue;
        }
        let body_from_inertial = pose_to_na(&(pose * pose_from_urdf(&ul.inertial.origin)));
        let t = &ul.inertial.inertia;
        let i = Matrix3::new(
            t.ixx, t.ixy, t.ixz, t.ixy, t.iyy, t.iyz, t.ixz, t.iyz, t.izz,
        );
        let r = body_from_inertial.rotation.to_rotation_matrix();
        mass[b].add(
            ul.inertial.mass.value,
            body_from_inertial.translation.vector,
            r.matrix() * i * r.matrix().transpose(),
        );
    }
    Ok(mass)
}

/// Inserts the bodies at q = 0: the fixed root at `world_from_root`, one dynamic body per
/// joint with its mass properties. Returns `[root, body 1, ...]`.
pub(crate) fn insert_bodies(
    layout: &Layout,
    mass: &[MassAcc],
    bodies: &mut RigidBodySet,
    options: &ArmOptions,
) -> Vec<RigidBodyHandle> {
    let world_from_root = pose_from_na(&options.world_from_root);
    let mut world_from_body = vec![world_from_root];
    for f in &layout.frames {
        let p = world_from_body[f.parent_body] * f.frame1 * f.frame2.inverse();
        world_from_body.push(p);
    }
    let root = bodies.insert(
        RigidBodyBuilder::fixed()
            .pose(world_from_root)
            .can_sleep(false),
    );
    let mut handles = vec![root];
    for (b, pose) in world_from_body.iter().enumerate().skip(1) {
        handles.push(
            bodies.insert(
                RigidBodyBuilder::dynamic()
                    .pose(*pose)
                    .can_sleep(false)
                    .additional_mass_properties(mass[b].to_mass_properties()),
            ),
        );
    }
    handles
}
