//! The arm as a rapier multibody: URDF → bodies, colliders and multibody joints, inserted into
//! anybody's rapier sets; state I/O in model order; the actuation recipe.
//!
//! This is the plugin API: [`ArmHandles::insert`] works on the caller's own `RigidBodySet`,
//! `ColliderSet` and `MultibodyJointSet`, and [`ArmHandles::step`] runs one control tick
//! (read state → controller → actuators) while the physics step stays the caller's.
//! [`crate::RapierEnv`] is a thin owner of a whole world built on the same calls.

use std::collections::HashMap;

use nalgebra::{DMatrix, DVector, Isometry3, Matrix3, Rotation3, UnitQuaternion, Vector3};
use rapier3d_f64::dynamics::{
    GenericJointBuilder, JointAxesMask, JointAxis, MassProperties, MotorModel, Multibody,
    MultibodyJoint, MultibodyJointHandle, MultibodyJointSet, RigidBodyBuilder, RigidBodyHandle,
    RigidBodySet,
};
use rapier3d_f64::geometry::{ColliderBuilder, ColliderHandle, ColliderSet, NarrowPhase};
use rapier3d_f64::math::{Pose, Rotation, Vector};
use robot_model::urdf_rs::{self, Geometry, JointType};
use robot_model::{JointKind, LinkId, RobotModel};

use crate::contacts::collect_contacts;
use crate::convert::{
    pose_from_na, pose_from_urdf, pose_to_na, rotation_from_na, vector_from_na, vector_to_na,
};
use crate::environment::{check_len, check_state, fit};
use crate::plugin::ArmController;
use crate::shapes::check_friction;
use crate::{Actuation, Command, Contact, ContactBody, Shape, SimError};

/// How the arm is built into a rapier scene.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ArmOptions {
    /// World pose of the root link (the model's world frame). Default identity. The model's
    /// gravity is expressed in the root frame, so a rotated root needs a matching scene gravity.
    pub world_from_root: Isometry3<f64>,
    /// Enforce the URDF position limits of revolute and prismatic joints with rapier's joint
    /// limit constraints (default `true`). Limits are one-sided, inelastic constraints.
    pub joint_limits: bool,
    /// Coulomb friction coefficient of the arm's colliders (default 0.5).
    pub link_friction: f64,
    /// Gain of the velocity servo used for [`Command::Velocities`], N·m·s/rad (N·s/m for
    /// prismatic joints): the motor delivers `gain · (q̇_cmd − q̇)` up to the effort limit,
    /// solved implicitly (so any gain is stable). Default 1e5: stiff next to the links'
    /// inertia (a 1e-3 kg·m² wrist settles in 1e-8 s, a 1 kg·m² shoulder in 1e-5 s), so the
    /// servo behaves as ideal velocity tracking limited only by the effort limit.
    pub velocity_gain: f64,
    /// Skip `<collision>` meshes instead of rejecting the URDF (default `false`). Only
    /// primitive geometry (box, cylinder, sphere, capsule) is supported.
    pub skip_mesh_collisions: bool,
}

impl Default for ArmOptions {
    fn default() -> Self {
        ArmOptions {
            world_from_root: Isometry3::identity(),
            joint_limits: true,
            link_friction: crate::shapes::DEFAULT_FRICTION,
            velocity_gain: 1e5,
            skip_mesh_collisions: false,
        }
    }
}

/// The actuation mode currently held.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Mode {
    Torque,
    Velocity,
}

/// One actuated joint, resolved once at insertion.
#[derive(Debug, Clone, Copy)]
struct JointMap {
    handle: MultibodyJointHandle,
    /// Link index inside the multibody (validated against `child` on every access).
    link_id: usize,
    parent: RigidBodyHandle,
    parent_is_root: bool,
    child: RigidBodyHandle,
    /// Joint axis in the child body frame (unit).
    axis_in_child: Vector,
    rotational: bool,
    /// `coords()` index: 3 (AngX) for rotational joints, 0 (LinX) for prismatic.
    coord: usize,
    rapier_axis: JointAxis,
    effort: f64,
    velocity: f64,
}

/// Handles of an arm inserted into a rapier scene, with everything needed to map between the
/// model's joint order and rapier's multibody, and to actuate it.
#[derive(Debug, Clone)]
pub struct ArmHandles {
    root: RigidBodyHandle,
    /// Body handles: `[root, body of joint 0, body of joint 1, ...]`.
    bodies: Vec<RigidBodyHandle>,
    joints: Vec<JointMap>,
    /// Per model link: (index into `bodies`, pose of the link frame in that body's frame).
    links: Vec<(usize, Pose)>,
    colliders: Vec<(ColliderHandle, LinkId)>,
    collider_links: HashMap<ColliderHandle, LinkId>,
    velocity_gain: f64,
    mode: Mode,
    /// Held torques (clamped), model order.
    tau: Vec<f64>,
    /// Held velocity targets (clamped), model order.
    qd_cmd: Vec<f64>,
    /// Scratch: displacement in rapier's DoF order, and the state read in `step`.
    disp: Vec<f64>,
    q: DVector<f64>,
    qd: DVector<f64>,
}

/// Mass, first moment and inertia about the body origin, accumulated over the links of a body.
#[derive(Debug, Clone, Copy)]
struct MassAcc {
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
            self.mass,
            vector_from_na(&principal),
            rotation_from_na(&r),
        )
    }
}

/// A joint as read from the URDF: frames for rapier's generic joint.
struct JointFrames {
    parent_body: usize,
    /// Joint frame in the parent body: `body_from_parent_link · origin · R_a`, where `R_a` takes
    /// rapier's joint x axis to the URDF axis.
    frame1: Pose,
    /// Joint frame in the child body: `R_a` (the child body frame is the child link frame).
    frame2: Pose,
    axis: Vector,
    kind: JointKind,
}

fn unsupported(element: String, message: impl Into<String>) -> SimError {
    SimError::Unsupported {
        element,
        message: message.into(),
    }
}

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

fn has_inertial(i: &urdf_rs::Inertial) -> bool {
    let t = &i.inertia;
    i.mass.value != 0.0
        || [t.ixx, t.ixy, t.ixz, t.iyy, t.iyz, t.izz]
            .iter()
            .any(|&v| v != 0.0)
}

fn finite_limit(v: f64) -> f64 {
    if v.is_finite() {
        v
    } else {
        f64::MAX
    }
}

impl ArmHandles {
    /// Builds the arm of `model` from the same parsed `robot` and inserts it into the caller's
    /// sets.
    ///
    /// - One rapier body per model body: the root link (a **fixed** body at
    ///   `options.world_from_root`) and the child link of each actuated joint; links attached by
    ///   fixed joints are merged into their body, exactly as the model does.
    /// - Joint frames, inertials and collision geometry come from the URDF (`robot`), composed
    ///   here with rapier's f64 math, so the rapier arm is an independent rendering of the URDF
    ///   that tests compare against the model. `<inertial><origin rpy>` is honoured
    ///   (`I_body = R I Rᵀ`); colliders have density 0 so they add no mass.
    /// - Multibody joints: revolute/continuous free about rapier's joint x axis, rotated onto the
    ///   URDF axis; prismatic free along it. Damping and dry friction from `<dynamics>` (rapier's
    ///   default damping of 0.1 is replaced), armature 0, self-contacts off, bodies never sleep.
    ///
    /// Errors if the URDF and the model disagree, or on anything unsupported (mesh collisions
    /// unless `skip_mesh_collisions`, floating/planar joints on the chain).
    pub fn insert(
        robot: &urdf_rs::Robot,
        model: &RobotModel,
        bodies: &mut RigidBodySet,
        colliders: &mut ColliderSet,
        multibody_joints: &mut MultibodyJointSet,
        options: &ArmOptions,
    ) -> Result<Self, SimError> {
        if !(options.velocity_gain.is_finite() && options.velocity_gain > 0.0) {
            return Err(SimError::InvalidOption {
                name: "velocity_gain",
                message: format!("must be finite and > 0 (got {})", options.velocity_gain),
            });
        }
        let link_friction = check_friction("arm link", options.link_friction)?;
        let n = model.dof();
        let links = model.links();
        let urdf_links: HashMap<&str, &urdf_rs::Link> =
            robot.links.iter().map(|l| (l.name.as_str(), l)).collect();
        let joint_by_child: HashMap<&str, &urdf_rs::Joint> = robot
            .joints
            .iter()
            .map(|j| (j.child.link.as_str(), j))
            .collect();
        let link_el = |name: &str| format!("link \"{name}\"");
        let joint_el = |name: &str| format!("joint \"{name}\"");

        // walk the chain: which body each link is on, and the link pose in that body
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
                    let [ax, ay, az] = uj.axis.xyz.0;
                    let axis = Vector::new(ax, ay, az);
                    if !(axis.is_finite() && axis.length() > 1e-9) {
                        return Err(unsupported(joint_el(&uj.name), "zero or non-finite <axis>"));
                    }
                    let axis = axis.normalize();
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

        // mass properties per body, from each link's <inertial> (rotation honoured)
        let mut mass = vec![MassAcc::new(); n + 1];
        for (k, link) in links.iter().enumerate() {
            let ul = urdf_links
                .get(link.name.as_str())
                .ok_or_else(|| unsupported(link_el(&link.name), "not in the URDF"))?;
            let b = link_body[k];
            if b == 0 || !has_inertial(&ul.inertial) {
                continue;
            }
            let body_from_inertial =
                pose_to_na(&(link_pose[k] * pose_from_urdf(&ul.inertial.origin)));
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

        // bodies, placed at q = 0
        let world_from_root = pose_from_na(&options.world_from_root);
        let mut world_from_body = vec![world_from_root];
        for f in &frames {
            let p = world_from_body[f.parent_body] * f.frame1 * f.frame2.inverse();
            world_from_body.push(p);
        }
        let root = bodies.insert(
            RigidBodyBuilder::fixed()
                .pose(world_from_root)
                .can_sleep(false),
        );
        let mut body_handles = vec![root];
        for (b, pose) in world_from_body.iter().enumerate().skip(1) {
            body_handles.push(
                bodies.insert(
                    RigidBodyBuilder::dynamic()
                        .pose(*pose)
                        .can_sleep(false)
                        .additional_mass_properties(mass[b].to_mass_properties()),
                ),
            );
        }

        // colliders from <collision>, tagged with their link
        let mut arm_colliders = Vec::new();
        let mut collider_links = HashMap::new();
        for (k, link) in links.iter().enumerate() {
            let Some(ul) = urdf_links.get(link.name.as_str()) else {
                continue;
            };
            let link_id = model
                .link_id(&link.name)
                .ok_or_else(|| unsupported(link_el(&link.name), "not in the model"))?;
            for col in &ul.collision {
                let Some(shape) = urdf_shape(&col.geometry) else {
                    if options.skip_mesh_collisions {
                        continue;
                    }
                    return Err(unsupported(
                        link_el(&link.name),
                        "mesh collision geometry is not supported (set skip_mesh_collisions)",
                    ));
                };
                let (shape, shape_fix) = shape
                    .to_rapier("link collision")
                    .map_err(|e| unsupported(link_el(&link.name), e.to_string()))?;
                let pose = link_pose[k] * pose_from_urdf(&col.origin) * shape_fix;
                let co = ColliderBuilder::new(shape)
                    .position(pose)
                    .density(0.0)
                    .friction(link_friction)
                    .build();
                let h = colliders.insert_with_parent(co, body_handles[link_body[k]], bodies);
                arm_colliders.push((h, link_id));
                collider_links.insert(h, link_id);
            }
        }

        // multibody joints, root to tip
        let mut joints = Vec::with_capacity(n);
        for (i, f) in frames.iter().enumerate() {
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
                jb = jb.limits(rapier_axis, [mj.limits.lower, mj.limits.upper]);
            }
            let parent = body_handles[f.parent_body];
            let child = body_handles[i + 1];
            let handle = multibody_joints
                .insert(parent, child, jb.build(), true)
                .ok_or_else(|| {
                    unsupported(joint_el(&mj.name), "rapier refused the multibody joint")
                })?;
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

        // mass properties land on the bodies, then FK collapses the fixed root (12 → n DoFs)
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
        let mb =
            multibody_joints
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
            mb.damping_mut()[a] = model.joints()[i].damping;
            mb.frictions_mut()[a] = model.joints()[i].friction;
        }
        mb.update_rigid_bodies(bodies, true);

        Ok(ArmHandles {
            root,
            bodies: body_handles,
            joints,
            links: link_body.into_iter().zip(link_pose).collect(),
            colliders: arm_colliders,
            collider_links,
            velocity_gain: options.velocity_gain,
            mode: Mode::Torque,
            tau: vec![0.0; n],
            qd_cmd: vec![0.0; n],
            disp: vec![0.0; n],
            q: DVector::zeros(n),
            qd: DVector::zeros(n),
        })
    }

    /// Number of actuated joints.
    pub fn dof(&self) -> usize {
        self.joints.len()
    }

    /// The fixed body of the root link.
    pub fn root_body(&self) -> RigidBodyHandle {
        self.root
    }

    /// The rapier body carrying a model link (links fixed to a moving body share its body).
    pub fn link_body(&self, link: LinkId) -> Option<RigidBodyHandle> {
        self.links
            .get(link.index())
            .and_then(|(b, _)| self.bodies.get(*b))
            .copied()
    }

    /// Every body of the arm: the root first, then one per joint in model order.
    pub fn bodies(&self) -> &[RigidBodyHandle] {
        &self.bodies
    }

    /// The multibody joint handle of each actuated joint, model order.
    pub fn joint_handles(&self) -> impl Iterator<Item = MultibodyJointHandle> + '_ {
        self.joints.iter().map(|j| j.handle)
    }

    /// The arm's colliders and the link each belongs to.
    pub fn colliders(&self) -> &[(ColliderHandle, LinkId)] {
        &self.colliders
    }

    /// The link a collider belongs to, if it is one of the arm's.
    pub fn collider_link(&self, collider: ColliderHandle) -> Option<LinkId> {
        self.collider_links.get(&collider).copied()
    }

    fn multibody<'a>(&self, mbj: &'a MultibodyJointSet) -> Result<&'a Multibody, SimError> {
        let h = self.joints.first().ok_or(SimError::MissingHandle {
            what: "multibody joint",
        })?;
        mbj.get(h.handle)
            .map(|(mb, _)| mb)
            .ok_or(SimError::MissingHandle {
                what: "multibody joint",
            })
    }

    pub(crate) fn multibody_mut<'a>(
        &self,
        mbj: &'a mut MultibodyJointSet,
    ) -> Result<&'a mut Multibody, SimError> {
        let h = self.joints.first().ok_or(SimError::MissingHandle {
            what: "multibody joint",
        })?;
        mbj.get_mut(h.handle)
            .map(|(mb, _)| mb)
            .ok_or(SimError::MissingHandle {
                what: "multibody joint",
            })
    }

    /// Per joint (model order): its multibody link id, its rapier axis and its velocity limit
    /// (for [`crate::limit_rows`]).
    pub(crate) fn joint_axes(&self) -> impl Iterator<Item = (usize, JointAxis, f64)> + '_ {
        self.joints
            .iter()
            .map(|j| (j.link_id, j.rapier_axis, j.velocity))
    }

    /// The multibody link of joint `j`, checked to still be the one we inserted.
    fn link<'a>(
        j: &JointMap,
        mb: &'a Multibody,
    ) -> Result<&'a rapier3d_f64::dynamics::MultibodyLink, SimError> {
        mb.link(j.link_id)
            .filter(|l| l.rigid_body_handle() == j.child)
            .ok_or(SimError::MissingHandle {
                what: "multibody link (topology changed?)",
            })
    }

    /// `(rapier) => (q, q̇)`: joint positions from the multibody joint coordinates, velocities
    /// from the generalized velocity at each link's `assembly_id` (rapier's DoF order, which it
    /// re-indexes when the fixed root collapses: mapped here on every read).
    pub fn read_state(
        &self,
        multibody_joints: &MultibodyJointSet,
        q: &mut DVector<f64>,
        qd: &mut DVector<f64>,
    ) -> Result<(), SimError> {
        let n = self.dof();
        fit(q, n);
        fit(qd, n);
        let mb = self.multibody(multibody_joints)?;
        let v = mb.generalized_velocity();
        for (i, j) in self.joints.iter().enumerate() {
            let link = Self::link(j, mb)?;
            q[i] = link.joint().coords()[j.coord];
            qd[i] = v.get(link.assembly_id()).copied().unwrap_or(f64::NAN);
        }
        Ok(())
    }

    /// Sets joint positions and velocities (model order): resets each multibody joint to zero
    /// displacement and displaces it by `q` (rapier has no absolute setter; this is the
    /// workaround of rapier#942), sets the generalized velocities, and runs rapier's forward
    /// kinematics so every body pose follows. Body velocities are refreshed by the next
    /// physics step.
    pub fn set_state(
        &mut self,
        bodies: &mut RigidBodySet,
        multibody_joints: &mut MultibodyJointSet,
        q: &DVector<f64>,
        qd: &DVector<f64>,
    ) -> Result<(), SimError> {
        let n = self.dof();
        check_state("q", q, n)?;
        check_state("qd", qd, n)?;
        let joints = &self.joints;
        let disp = &mut self.disp;
        let mb = {
            let h = joints.first().ok_or(SimError::MissingHandle {
                what: "multibody joint",
            })?;
            multibody_joints
                .get_mut(h.handle)
                .map(|(mb, _)| mb)
                .ok_or(SimError::MissingHandle {
                    what: "multibody joint",
                })?
        };
        // absolute coordinates: rebuild each joint at zero displacement (keeping its frames,
        // limits and motors), then displace by q — exact, and it also recovers from NaN
        disp.clear();
        disp.resize(mb.ndofs(), 0.0);
        for (i, j) in joints.iter().enumerate() {
            let a = Self::link(j, mb)?.assembly_id();
            let link = mb.link_mut(j.link_id).ok_or(SimError::MissingHandle {
                what: "multibody link",
            })?;
            link.joint = MultibodyJoint::new(link.joint.data, link.joint.kinematic);
            if let Some(d) = disp.get_mut(a) {
                *d = q[i];
            }
        }
        mb.apply_displacements(disp);
        for (i, j) in joints.iter().enumerate() {
            let a = Self::link(j, mb)?.assembly_id();
            if let Some(v) = mb.generalized_velocity_mut().get_mut(a) {
                *v = qd[i];
            }
        }
        mb.forward_kinematics(bodies, true);
        mb.update_rigid_bodies(bodies, true);
        Ok(())
    }

    fn clear_body_forces(&self, bodies: &mut RigidBodySet) {
        for h in &self.bodies[1..] {
            if let Some(rb) = bodies.get_mut(*h) {
                rb.reset_forces(false);
                rb.reset_torques(false);
            }
        }
    }

    /// The actuation recipe for joint torques (ecosystem.md §3b): rapier multibodies have no
    /// generalized-force input, but `Multibody::update_acceleration` maps each body's applied
    /// wrench through its body Jacobianᵀ. An equal and opposite pair — torque `+τ·a` on the
    /// child body and `−τ·a` on the parent, `a` the joint's current world axis — cancels on
    /// every ancestor DoF and injects exactly `τ` on this joint. Prismatic joints get an
    /// equal-and-opposite force pair at the same point (the joint origin), so it exerts no
    /// moment either. The root is fixed, so its half of the pair is dropped.
    ///
    /// User forces persist in rapier until reset, and the axes move with the arm, so all arm
    /// body forces and torques are cleared and the pairs rebuilt on every call: call this (or
    /// [`ArmHandles::step`]) before every physics step.
    fn push_torque_pairs(
        &self,
        bodies: &mut RigidBodySet,
        multibody_joints: &MultibodyJointSet,
    ) -> Result<(), SimError> {
        self.clear_body_forces(bodies);
        let mb = self.multibody(multibody_joints)?;
        for (j, &tau) in self.joints.iter().zip(&self.tau) {
            if tau == 0.0 {
                continue;
            }
            let pose = *Self::link(j, mb)?.local_to_world();
            let axis = pose.rotation * j.axis_in_child;
            if j.rotational {
                if let Some(rb) = bodies.get_mut(j.child) {
                    rb.add_torque(axis * tau, false);
                }
                if !j.parent_is_root {
                    if let Some(rb) = bodies.get_mut(j.parent) {
                        rb.add_torque(-axis * tau, false);
                    }
                }
            } else {
                // the joint origin is the child body's frame origin
                let point = pose.translation;
                if let Some(rb) = bodies.get_mut(j.child) {
                    rb.add_force_at_point(axis * tau, point, false);
                }
                if !j.parent_is_root {
                    if let Some(rb) = bodies.get_mut(j.parent) {
                        rb.add_force_at_point(-axis * tau, point, false);
                    }
                }
            }
        }
        Ok(())
    }

    fn set_motors(
        &self,
        multibody_joints: &mut MultibodyJointSet,
        on: bool,
    ) -> Result<(), SimError> {
        let gain = self.velocity_gain;
        let mb = self.multibody_mut(multibody_joints)?;
        for (j, &v) in self.joints.iter().zip(&self.qd_cmd) {
            let valid = mb.link(j.link_id).map(|l| l.rigid_body_handle() == j.child) == Some(true);
            let link = mb
                .link_mut(j.link_id)
                .filter(|_| valid)
                .ok_or(SimError::MissingHandle {
                    what: "multibody link (topology changed?)",
                })?;
            let data = &mut link.joint.data;
            if on {
                data.set_motor_model(j.rapier_axis, MotorModel::ForceBased)
                    .set_motor_velocity(j.rapier_axis, v, gain)
                    .set_motor_max_force(j.rapier_axis, j.effort);
            } else {
                data.motor_axes.remove(JointAxesMask::from(j.rapier_axis));
            }
        }
        Ok(())
    }

    /// Holds joint torques `tau` (model order), clamped to the effort limits (non-finite
    /// entries become 0), switches the velocity motors off and applies the torque pairs now.
    pub fn apply_torques(
        &mut self,
        bodies: &mut RigidBodySet,
        multibody_joints: &mut MultibodyJointSet,
        tau: &[f64],
    ) -> Result<Actuation, SimError> {
        check_len("tau", tau.len(), self.dof())?;
        let mut report = Actuation::default();
        for ((out, &t), j) in self.tau.iter_mut().zip(tau).zip(&self.joints) {
            *out = report.clamp(t, j.effort);
        }
        if self.mode != Mode::Torque {
            self.set_motors(multibody_joints, false)?;
            self.mode = Mode::Torque;
        }
        self.push_torque_pairs(bodies, multibody_joints)?;
        Ok(report)
    }

    /// Holds joint velocity targets `qd_cmd` (model order), clamped to the velocity limits, as
    /// rapier multibody joint motors: `ForceBased` velocity servos with gain
    /// [`ArmOptions::velocity_gain`] and `max_force` = the effort limit. Clears the torque pairs.
    pub fn apply_velocities(
        &mut self,
        bodies: &mut RigidBodySet,
        multibody_joints: &mut MultibodyJointSet,
        qd_cmd: &[f64],
    ) -> Result<Actuation, SimError> {
        check_len("qd_cmd", qd_cmd.len(), self.dof())?;
        let mut report = Actuation::default();
        for ((out, &v), j) in self.qd_cmd.iter_mut().zip(qd_cmd).zip(&self.joints) {
            *out = report.clamp(v, j.velocity);
        }
        self.tau.iter_mut().for_each(|t| *t = 0.0);
        self.clear_body_forces(bodies);
        self.set_motors(multibody_joints, true)?;
        self.mode = Mode::Velocity;
        Ok(report)
    }

    /// Applies a [`Command`]; `Hold` re-applies the held one (the torque pairs follow the
    /// current joint axes).
    pub fn apply(
        &mut self,
        bodies: &mut RigidBodySet,
        multibody_joints: &mut MultibodyJointSet,
        command: Command<'_>,
    ) -> Result<Actuation, SimError> {
        match command {
            Command::Torques(t) => self.apply_torques(bodies, multibody_joints, t),
            Command::Velocities(v) => self.apply_velocities(bodies, multibody_joints, v),
            Command::Hold => {
                self.refresh(bodies, multibody_joints)?;
                Ok(Actuation::default())
            }
        }
    }

    /// Re-applies the held command for the coming physics step (torque pairs about the current
    /// axes; motors keep their targets by themselves).
    pub fn refresh(
        &self,
        bodies: &mut RigidBodySet,
        multibody_joints: &MultibodyJointSet,
    ) -> Result<(), SimError> {
        match self.mode {
            Mode::Torque => self.push_torque_pairs(bodies, multibody_joints),
            Mode::Velocity => Ok(()),
        }
    }

    /// The held torques after clamping, or `None` in velocity mode.
    pub fn applied_torques(&self) -> Option<&[f64]> {
        match self.mode {
            Mode::Torque => Some(&self.tau),
            Mode::Velocity => None,
        }
    }

    /// One control tick inside the caller's scene: `read state → controller → actuators`.
    ///
    /// Reads (q, q̇) in model order, asks `controller` for a [`Command`] at time `t`, and
    /// applies it (clamped). The physics step is left to the caller's own
    /// `PhysicsPipeline::step`, which must follow before the next call; call this once per
    /// physics step, since the torque pairs are rebuilt about the current axes each time.
    pub fn step<C: ArmController + ?Sized>(
        &mut self,
        bodies: &mut RigidBodySet,
        multibody_joints: &mut MultibodyJointSet,
        t: f64,
        controller: &mut C,
    ) -> Result<Actuation, SimError> {
        let mut q = std::mem::replace(&mut self.q, DVector::zeros(0));
        let mut qd = std::mem::replace(&mut self.qd, DVector::zeros(0));
        let result = self
            .read_state(multibody_joints, &mut q, &mut qd)
            .and_then(|()| {
                let command = controller.command(t, &q, &qd);
                self.apply(bodies, multibody_joints, command)
            });
        self.q = q;
        self.qd = qd;
        result
    }

    /// World pose of every model link, from the rapier body poses:
    /// `world_from_body · body_from_link` (model link order).
    pub fn world_from_links(&self, bodies: &RigidBodySet, out: &mut [Isometry3<f64>]) {
        for ((b, body_from_link), o) in self.links.iter().zip(out.iter_mut()) {
            if let Some(rb) = self.bodies.get(*b).and_then(|h| bodies.get(*h)) {
                *o = pose_to_na(&(*rb.position() * *body_from_link));
            }
        }
    }

    /// The joint-space mass matrix as rapier sees it, in model order (n×n, resized if needed).
    ///
    /// Rapier exposes only the LU factor of its augmented mass `M + armature + dt·damping`, in
    /// its own DoF order. `Multibody::dof_inverse_inertia` rebuilds it with dt = 0 (armature is
    /// 0 here), so solving against unit vectors gives M⁻¹ column by column; the columns are
    /// permuted by `assembly_id` into model order and inverted. For tests and diagnostics (it
    /// allocates), not the control loop.
    pub fn mass_matrix(
        &self,
        bodies: &RigidBodySet,
        multibody_joints: &mut MultibodyJointSet,
        out: &mut DMatrix<f64>,
    ) -> Result<(), SimError> {
        let n = self.dof();
        let mb = self.multibody_mut(multibody_joints)?;
        let _ = mb.dof_inverse_inertia(bodies);
        let nd = mb.ndofs();
        let mut assembly = Vec::with_capacity(n);
        for j in &self.joints {
            assembly.push(Self::link(j, mb)?.assembly_id());
        }
        let mut minv = DMatrix::<f64>::zeros(n, n);
        let mut e = DVector::<f64>::zeros(nd);
        for (c, &ac) in assembly.iter().enumerate() {
            e.fill(0.0);
            e[ac] = 1.0;
            mb.inv_augmented_mass().solve_mut(&mut e);
            for (r, &ar) in assembly.iter().enumerate() {
                minv[(r, c)] = e[ar];
            }
        }
        let minv = (&minv + minv.transpose()) * 0.5;
        let m = minv
            .cholesky()
            .map(|c| c.inverse())
            .ok_or(SimError::SingularMassMatrix {
                time: f64::NAN,
                pivot: 0,
            })?;
        if out.shape() != (n, n) {
            *out = DMatrix::zeros(n, n);
        }
        out.copy_from(&m);
        Ok(())
    }

    /// Contact points involving the arm after the caller's physics step (see [`Contact`]);
    /// colliders that are not the arm's are reported as [`ContactBody::External`]. `dt` is the
    /// step's `IntegrationParameters::dt` (impulse → force). `out` is cleared first.
    pub fn contacts(
        &self,
        narrow_phase: &NarrowPhase,
        colliders: &ColliderSet,
        dt: f64,
        out: &mut Vec<Contact>,
    ) {
        collect_contacts(
            narrow_phase,
            colliders,
            dt,
            |h| self.collider_links.get(&h).map(|l| ContactBody::Link(*l)),
            out,
        );
    }

    /// World axis of each joint from the rapier link poses (model order), for diagnostics.
    pub fn joint_axes_in_world(
        &self,
        multibody_joints: &MultibodyJointSet,
        out: &mut [Vector3<f64>],
    ) -> Result<(), SimError> {
        let mb = self.multibody(multibody_joints)?;
        for (j, o) in self.joints.iter().zip(out.iter_mut()) {
            let pose = Self::link(j, mb)?.local_to_world();
            *o = vector_to_na(pose.rotation * j.axis_in_child);
        }
        Ok(())
    }
}
