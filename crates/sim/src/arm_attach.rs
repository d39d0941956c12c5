//! Attaching the rapier arm's colliders and multibody joints, the last steps of
//! [`crate::ArmHandles::insert`] after `arm_build`.

use std::collections::HashMap;

use crate::rapier::dynamics::{
    GenericJointBuilder, JointAxesMask, JointAxis, MultibodyJointSet, RigidBodyHandle, RigidBodySet,
};
use crate::rapier::geometry::{ColliderBuilder, ColliderHandle, ColliderSet, SharedShape};
use crate::rapier::math::Pose;
use nalgebra::Vector3;
use singular_model::urdf_rs::{self, Geometry};
use singular_model::{JointKind, LinkId, PackagePath, RobotModel};

use crate::arm::{ArmOptions, JointMap};
use crate::arm_build::{all_links, joint_el, link_el, unsupported, Layout};
use crate::convert::{pose_from_urdf, real};
use crate::mesh::mesh_shape;
use crate::{Shape, SimError};

/// URDF collision geometry → our [`Shape`] (`None` for a mesh).
fn urdf_shape(g: &Geometry) -> Option<Shape> {
    match g {
        Geometry::Box { size } => Some(Shape::Box {
            half_extents: Vector3::new(size.0[0], size.0[1], size.0[2]) * 0.5,
        }),
        Geometry::Cylinder { radius, length } => Some(Shape::Cylinder {
            radius: *radius,
            half_height: length * 0.5,
        }),
        Geometry::Capsule { radius, length } => Some(Shape::Capsule {
            radius: *radius,
            half_height: length * 0.5,
        }),
        Geometry::Sphere { radius } => Some(Shape::Sphere { radius: *radius }),
        Geometry::Mesh { .. } => None,
    }
}

/// The arm's colliders and the link each reports its contacts on.
pub(crate) type ArmColliders = (
    Vec<(ColliderHandle, LinkId)>,
    HashMap<ColliderHandle, LinkId>,
);

/// Step 3: colliders from `<collision>` (primitives and meshes), density 0, on the body of
/// their link. A welded link's contacts are reported on the chain link whose frame is its
/// body's frame (the root link for bodies on the root).
pub(crate) fn insert_colliders(
    robot: &urdf_rs::Robot,
    model: &RobotModel,
    layout: &Layout,
    body_handles: &[RigidBodyHandle],
    (bodies, colliders): (&mut RigidBodySet, &mut ColliderSet),
    options: &ArmOptions,
    friction: f64,
) -> Result<ArmColliders, SimError> {
    let urdf_links: HashMap<&str, &urdf_rs::Link> =
        robot.links.iter().map(|l| (l.name.as_str(), l)).collect();
    let body_link = |b: usize| match b {
        0 => model.root(),
        b => model.joints()[b - 1].child_link,
    };
    let mut meshes: HashMap<(String, [u64; 3]), SharedShape> = HashMap::new();
    let no_search = PackagePath::new(Vec::new());
    let mut list = Vec::new();
    let mut by_handle = HashMap::new();
    for (name, b, link_pose) in all_links(model, layout) {
        let Some(ul) = urdf_links.get(name) else {
            continue;
        };
        let link_id = model.link_id(name).unwrap_or_else(|| body_link(b));
        for col in &ul.collision {
            let (shape, shape_fix) = match (&col.geometry, urdf_shape(&col.geometry)) {
                (_, Some(s)) => s
                    .to_rapier("link collision")
                    .map_err(|e| unsupported(link_el(name), e.to_string()))?,
                (Geometry::Mesh { .. }, None) if options.skip_mesh_collisions => continue,
                (Geometry::Mesh { filename, scale }, None) => {
                    let scale = scale.as_ref().map(|s| s.0).unwrap_or([1.0; 3]);
                    let key = (filename.clone(), scale.map(f64::to_bits));
                    let shape = match meshes.get(&key) {
                        Some(s) => s.clone(),
                        None => {
                            let mesh_err = |m: String| {
                                unsupported(
                                    link_el(name),
                                    format!("collision mesh \"{filename}\": {m}"),
                                )
                            };
                            let path = singular_model::resolve_uri(filename, None, &no_search)
                                .map_err(mesh_err)?;
                            let s = mesh_shape(&path, scale, options.mesh_collision)
                                .map_err(mesh_err)?;
                            meshes.insert(key, s.clone());
                            s
                        }
                    };
                    (shape, Pose::IDENTITY)
                }
                (_, None) => continue,
            };
            let pose = link_pose * pose_from_urdf(&col.origin) * shape_fix;
            let co = ColliderBuilder::new(shape)
                .position(pose)
                .density(0.0)
                .friction(real(friction))
                .build();
            let h = colliders.insert_with_parent(co, body_handles[b], bodies);
            list.push((h, link_id));
            by_handle.insert(h, link_id);
        }
    }
    Ok((list, by_handle))
}

/// Step 4: the multibody joints, root to tip: revolute/continuous free about rapier's joint
/// x axis rotated onto the URDF axis, prismatic free along it, limits from the model.
pub(crate) fn insert_joints(
    model: &RobotModel,
    layout: &Layout,
    body_handles: &[RigidBodyHandle],
    multibody_joints: &mut MultibodyJointSet,
    options: &ArmOptions,
) -> Result<Vec<JointMap>, SimError> {
    let mut joints = Vec::with_capacity(model.dof());
    for (i, f) in layout.frames.iter().enumerate() {
        let mj = &model.joints()[i];
        let rotational = f.kind.is_rotational();
        let (locked, rapier_axis, coord) = if rotational {
            (JointAxesMask::LOCKED_REVOLUTE_AXES, JointAxis::AngX, 3)
        } else {
            (JointAxesMask::LOCKED_PRISMATIC_AXES, JointAxis::LinX, 0)
        };
        let mut jb = GenericJointBuilder::new(locked)
            .local_frame1(f.frame1)
            .local_frame2(f.frame2)
            .contacts_enabled(false);
        if options.joint_limits && f.kind != JointKind::Continuous {
            jb = jb.limits(rapier_axis, [real(mj.limits.lower), real(mj.limits.upper)]);
        }
        let parent = body_handles[f.parent_body];
        let child = body_handles[i + 1];
        let handle = multibody_joints
            .insert(parent, child, jb.build(), true)
            .ok_or_else(|| unsupported(joint_el(&mj.name), "rapier refused the multibody joint"))?;
        joints.push(JointMap {
            handle,
            link_id: 0,
            parent,
            parent_is_root: f.parent_body == 0,
            child,
            axis_in_child: f.axis,
            rotational,
            coord,
            rapier_axis,
            effort: finite_limit(mj.limits.effort),
            velocity: mj.limits.velocity,
        });
    }
    Ok(joints)
}

fn finite_limit(v: f64) -> f64 {
    if v.is_finite() {
        v
    } else {
        f64::MAX
    }
}

/// The last step of [`ArmHandles::insert`]: mass properties land on the bodies, FK collapses
/// the fixed root (12 → n DoFs), self-contacts off, armature 0, `<dynamics>` damping and
/// friction in rapier's DoF order; checks every joint is a 1-DoF link.
pub(crate) fn finish_multibody(
    robot: &urdf_rs::Robot,
    model: &RobotModel,
    bodies: &mut RigidBodySet,
    colliders: &ColliderSet,
    multibody_joints: &mut MultibodyJointSet,
    body_handles: &[RigidBodyHandle],
    joints: &mut [JointMap],
) -> Result<(), SimError> {
    let n = model.dof();
    for h in &body_handles[1..] {
        if let Some(rb) = bodies.get_mut(*h) {
            rb.recompute_mass_properties_from_colliders(colliders);
        }
    }
    let first = joints
        .first()
        .map(|j| j.handle)
        .ok_or_else(|| unsupported(format!("robot \"{}\"", robot.name), "no actuated joint"))?;
    for j in joints.iter_mut() {
        let (_, link_id) = multibody_joints
            .get(j.handle)
            .ok_or(SimError::MissingHandle {
                what: "multibody joint",
            })?;
        j.link_id = link_id;
    }
    let mb = multibody_joints
        .get_mut(first)
        .map(|(mb, _)| mb)
        .ok_or(SimError::MissingHandle {
            what: "multibody joint",
        })?;
    mb.set_self_contacts_enabled(false);
    mb.forward_kinematics(bodies, true);
    if mb.ndofs() != n {
        return Err(unsupported(
            format!("robot \"{}\"", robot.name),
            format!(
                "the multibody has {} DoFs after FK, expected {n}",
                mb.ndofs()
            ),
        ));
    }
    mb.armature_mut().fill(0.0);
    mb.damping_mut().fill(0.0);
    mb.frictions_mut().fill(0.0);
    for (i, j) in joints.iter().enumerate() {
        let link = mb.link(j.link_id).ok_or(SimError::MissingHandle {
            what: "multibody link",
        })?;
        if link.joint().ndofs() != 1 {
            return Err(unsupported(
                joint_el(&model.joints()[i].name),
                "not a 1-DoF link",
            ));
        }
        let a = link.assembly_id();
        mb.damping_mut()[a] = real(model.joints()[i].damping);
        mb.frictions_mut()[a] = real(model.joints()[i].friction);
    }
    mb.update_rigid_bodies(bodies, true);
    Ok(())
}
