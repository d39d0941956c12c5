//! The arm as a rapier multibody: URDF → bodies, colliders and multibody joints, inserted into
//! anybody's rapier sets; state I/O in model order; the actuation recipe.
//!
//! This is the plugin API: [`ArmHandles::insert`] works on the caller's own `RigidBodySet`,
//! `ColliderSet` and `MultibodyJointSet`, and [`ArmHandles::step`] runs one control tick
//! (read state → controller → actuators) while the physics step stays the caller's.
//! [`crate::RapierEnv`] is a thin owner of a whole world built on the same calls.
//!
//! About 640 lines: the handles, their state I/O and the actuation recipe work on the same
//! handle tables; building the arm (chain walk, masses, colliders, joints) is in
//! `arm_build.rs` and `arm_attach.rs`.

use std::collections::HashMap;

use crate::rapier::dynamics::{
    JointAxesMask, JointAxis, MotorModel, Multibody, MultibodyJoint, MultibodyJointHandle,
    MultibodyJointSet, RigidBodyHandle, RigidBodySet,
};
use crate::rapier::geometry::{ColliderHandle, ColliderSet, NarrowPhase};
use crate::rapier::math::{Pose, Vector};
use nalgebra::{DMatrix, DVector, Isometry3, Vector3};
use singular_model::urdf_rs;
use singular_model::{LinkId, RobotModel};

use crate::arm_attach::{finish_multibody, insert_colliders, insert_joints};
use crate::arm_build::{body_masses, insert_bodies, walk_chain, Layout};
use crate::contacts::collect_contacts;
use crate::convert::{pose_to_na, real, vector_to_na, wide};
use crate::environment::{check_len, check_state, fit};
use crate::mesh::MeshCollision;
use crate::plugin::ArmController;
use crate::shapes::check_friction;
use crate::{Actuation, Command, Contact, ContactBody, SimError};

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
    /// Skip `<collision>` meshes instead of loading them (default `false`).
    pub skip_mesh_collisions: bool,
    /// How collision meshes become shapes (default: the convex hull). Mesh filenames are
    /// resolved with [`singular_model::resolve_uri`] (absolute paths, `file://`, and `package://`
    /// through `ROS_PACKAGE_PATH`); call [`singular_model::UrdfSource::resolve_collision_meshes`]
    /// first for the full search path.
    pub mesh_collision: MeshCollision,
}

impl Default for ArmOptions {
    fn default() -> Self {
        ArmOptions {
            world_from_root: Isometry3::identity(),
            joint_limits: true,
            link_friction: crate::shapes::DEFAULT_FRICTION,
            velocity_gain: 1e5,
            skip_mesh_collisions: false,
            mesh_collision: MeshCollision::ConvexHull,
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
pub(crate) struct JointMap {
    pub(crate) handle: MultibodyJointHandle,
    /// Link index inside the multibody (validated against `child` on every access).
    pub(crate) link_id: usize,
    pub(crate) parent: RigidBodyHandle,
    pub(crate) parent_is_root: bool,
    pub(crate) child: RigidBodyHandle,
    /// Joint axis in the child body frame (unit).
    pub(crate) axis_in_child: Vector,
    pub(crate) rotational: bool,
    /// `coords()` index: 3 (AngX) for rotational joints, 0 (LinX) for prismatic.
    pub(crate) coord: usize,
    pub(crate) rapier_axis: JointAxis,
    pub(crate) effort: f64,
    pub(crate) velocity: f64,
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
    disp: Vec<crate::Real>,
    q: DVector<f64>,
    qd: DVector<f64>,
}

impl ArmHandles {
    /// Builds the arm of `model` from the same parsed `robot` and inserts it into the caller's
    /// sets.
    ///
    /// - One rapier body per model body: the root link (a **fixed** body at
    ///   `options.world_from_root`) and the child link of each actuated joint; links attached by
    ///   fixed joints are merged into their body, exactly as the model does. Links off the
    ///   chain are welded the same way, their joints displaced by the model's lock values
    ///   ([`RobotModel::locked_joints`]), with their inertia and colliders (a gripper touches
    ///   things; its contacts are reported on the chain link of its body).
    /// - Joint frames, inertials and collision geometry come from the URDF (`robot`), composed
    ///   here with rapier's f64 math, so the rapier arm is an independent rendering of the URDF
    ///   that tests compare against the model. `<inertial><origin rpy>` is honoured
    ///   (`I_body = R I Rᵀ`); colliders have density 0 so they add no mass.
    /// - Multibody joints: revolute/continuous free about rapier's joint x axis, rotated onto the
    ///   URDF axis; prismatic free along it. Damping and dry friction from `<dynamics>` (rapier's
    ///   default damping of 0.1 is replaced), armature 0, self-contacts off, bodies never sleep.
    ///
    /// - Collision meshes become convex hulls (or triangle meshes, [`ArmOptions::mesh_collision`]).
    ///
    /// Steps: walk the chain, masses, bodies, colliders, joints, finish (`arm_build`).
    /// Errors if the URDF and the model disagree, or on anything unsupported (a mesh that
    /// cannot be found or read, floating/planar joints on the chain).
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
        let layout = walk_chain(robot, model)?;
        let mass = body_masses(robot, model, &layout)?;
        let body_handles = insert_bodies(&layout, &mass, bodies, options);
        let (arm_colliders, collider_links) = insert_colliders(
            robot,
            model,
            &layout,
            &body_handles,
            (&mut *bodies, &mut *colliders),
            options,
            link_friction,
        )?;
        let mut joints = insert_joints(model, &layout, &body_handles, multibody_joints, options)?;
        finish_multibody(
            robot,
            model,
            bodies,
            colliders,
            multibody_joints,
            &body_handles,
            &mut joints,
        )?;
        let Layout {
            link_body,
            link_pose,
            ..
        } = layout;
        Ok(ArmHandles {
            root: body_handles[0],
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
    ) -> Result<&'a crate::rapier::dynamics::MultibodyLink, SimError> {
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
            q[i] = wide(link.joint().coords()[j.coord]);
            qd[i] = v.get(link.assembly_id()).copied().map_or(f64::NAN, wide);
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
                *d = real(q[i]);
            }
        }
        mb.apply_displacements(disp);
        for (i, j) in joints.iter().enumerate() {
            let a = Self::link(j, mb)?.assembly_id();
            if let Some(v) = mb.generalized_velocity_mut().get_mut(a) {
                *v = real(qd[i]);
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
                    rb.add_torque(axis * real(tau), false);
                }
                if !j.parent_is_root {
                    if let Some(rb) = bodies.get_mut(j.parent) {
                        rb.add_torque(-axis * real(tau), false);
                    }
                }
            } else {
                // the joint origin is the child body's frame origin
                let point = pose.translation;
                if let Some(rb) = bodies.get_mut(j.child) {
                    rb.add_force_at_point(axis * real(tau), point, false);
                }
                if !j.parent_is_root {
                    if let Some(rb) = bodies.get_mut(j.parent) {
                        rb.add_force_at_point(-axis * real(tau), point, false);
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
                    .set_motor_velocity(j.rapier_axis, real(v), real(gain))
                    .set_motor_max_force(j.rapier_axis, real(j.effort));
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
        let mut e = DVector::<crate::Real>::zeros(nd);
        for (c, &ac) in assembly.iter().enumerate() {
            e.fill(0.0);
            e[ac] = 1.0;
            mb.inv_augmented_mass().solve_mut(&mut e);
            for (r, &ar) in assembly.iter().enumerate() {
                minv[(r, c)] = wide(e[ar]);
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
