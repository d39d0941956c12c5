//! The immutable model: typed ids, joints, bodies, links.

use nalgebra::{Isometry3, Matrix3, Unit, Vector3};

/// Index of an actuated joint (a degree of freedom) in chain order, root to tip.
///
/// Joint `i` moves body `i`; `q[i]` is its coordinate.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
#[repr(transparent)]
pub struct JointId(pub(crate) usize);

impl JointId {
    /// The position of this joint in `q`.
    pub fn index(self) -> usize {
        self.0
    }
}

/// Index of a link on the chain, root first (`LinkId(0)` is the root link).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
#[repr(transparent)]
pub struct LinkId(pub(crate) usize);

impl LinkId {
    /// The position of this link in [`RobotModel::links`].
    pub fn index(self) -> usize {
        self.0
    }
}

/// The kinds of actuated joint the model supports.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum JointKind {
    /// Rotation about `axis`, with position limits.
    Revolute,
    /// Rotation about `axis` without position limits.
    Continuous,
    /// Translation along `axis`.
    Prismatic,
}

impl JointKind {
    /// True for revolute and continuous joints.
    pub fn is_rotational(self) -> bool {
        !matches!(self, JointKind::Prismatic)
    }
}

/// Position, velocity and effort limits of one joint (SI units: rad or m, rad/s or m/s, N·m or N).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointLimits {
    /// Lower position limit (`-inf` for continuous joints).
    pub lower: f64,
    /// Upper position limit (`+inf` for continuous joints).
    pub upper: f64,
    /// Velocity limit, > 0 (`+inf` when the URDF gives none for a continuous joint).
    pub velocity: f64,
    /// Effort limit, > 0 (`+inf` when the URDF gives none for a continuous joint).
    pub effort: f64,
}

/// One actuated joint.
#[derive(Debug, Clone)]
pub struct Joint {
    /// URDF name.
    pub name: String,
    /// Revolute, continuous or prismatic.
    pub kind: JointKind,
    /// Pose of the joint frame at zero displacement, in the frame of the parent body (the root
    /// link frame for the first joint). Fixed joints between two actuated joints are folded in.
    pub parent_from_joint: Isometry3<f64>,
    /// Unit axis in the joint frame.
    pub axis: Unit<Vector3<f64>>,
    /// Limits.
    pub limits: JointLimits,
    /// Viscous damping from `<dynamics damping>` (N·m·s/rad), 0 when absent.
    pub damping: f64,
    /// Coulomb friction from `<dynamics friction>` (N·m), 0 when absent.
    pub friction: f64,
    /// The link this joint moves (its frame is the body frame).
    pub child_link: LinkId,
}

/// The rigid body moved by one joint: the joint's child link plus every link fixed to it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Body {
    /// Total mass (kg), ≥ 0.
    pub mass: f64,
    /// Centre of mass in the body frame (m).
    pub com: Vector3<f64>,
    /// Rotational inertia about the centre of mass, in body-frame axes (kg·m²).
    pub inertia_about_com: Matrix3<f64>,
}

impl Body {
    pub(crate) fn empty() -> Self {
        Body {
            mass: 0.0,
            com: Vector3::zeros(),
            inertia_about_com: Matrix3::zeros(),
        }
    }

    /// Adds a rigid piece with `mass`, centre `com` and inertia `inertia_about_com`, all
    /// expressed in this body's frame (parallel-axis theorem).
    pub(crate) fn add(&mut self, mass: f64, com: Vector3<f64>, inertia_about_com: Matrix3<f64>) {
        let total = self.mass + mass;
        if total <= 0.0 {
            self.inertia_about_com += inertia_about_com;
            return;
        }
        let new_com = (self.com * self.mass + com * mass) / total;
        let shift = |m: f64, c: Vector3<f64>| {
            let d = c - new_com;
            (Matrix3::identity() * d.dot(&d) - d * d.transpose()) * m
        };
        self.inertia_about_com = self.inertia_about_com
            + shift(self.mass, self.com)
            + inertia_about_com
            + shift(mass, com);
        self.mass = total;
        self.com = new_com;
    }
}

/// A link on the chain from the root to the tip.
#[derive(Debug, Clone)]
pub struct Link {
    /// URDF name.
    pub name: String,
    /// The actuated joint whose body this link is fixed to; `None` for links fixed to the root.
    pub body: Option<JointId>,
    /// Pose of the link frame in the body frame (in the root frame when `body` is `None`).
    pub body_from_link: Isometry3<f64>,
}

/// A link off the chain, welded to the chain body it hangs from at the lock configuration.
#[derive(Debug, Clone)]
pub struct WeldedLink {
    /// URDF name.
    pub name: String,
    /// The URDF parent link (on the chain or itself welded).
    pub parent_link: String,
    /// The URDF joint between `parent_link` and this link.
    pub joint: String,
    /// The actuated joint whose body carries this link; `None` when it hangs from the root.
    pub body: Option<JointId>,
    /// Pose of this link in its parent link's frame, joint locked.
    pub parent_from_link: Isometry3<f64>,
    /// Pose of this link in the body frame (the root frame when `body` is `None`).
    pub body_from_link: Isometry3<f64>,
}

/// A movable joint off the chain and the value it is locked at (rad or m).
#[derive(Debug, Clone, PartialEq)]
pub struct LockedJoint {
    /// URDF name.
    pub name: String,
    /// Lock value (0 unless set through [`crate::ModelOptions::lock`]).
    pub value: f64,
}

/// A serial chain compiled from URDF, immutable after construction.
///
/// Frames: the root link's frame is the world frame. Joint `i` (a [`JointId`]) moves body `i`,
/// whose frame is the frame of the joint's child link. Every per-step quantity lives in data
/// structs of the `kinematics` crate, sized from this model.
#[derive(Debug, Clone)]
pub struct RobotModel {
    pub(crate) name: String,
    pub(crate) source: String,
    pub(crate) joints: Vec<Joint>,
    pub(crate) bodies: Vec<Body>,
    pub(crate) links: Vec<Link>,
    pub(crate) welded: Vec<WeldedLink>,
    pub(crate) locked: Vec<LockedJoint>,
    pub(crate) tip: LinkId,
    pub(crate) gravity: Vector3<f64>,
    pub(crate) reach: f64,
    pub(crate) notes: Vec<String>,
}

impl RobotModel {
    /// What the loader accepted with a remark (for example a link whose own inertia is
    /// unphysical inside a physical composite body); `singular validate` prints them.
    pub fn notes(&self) -> &[String] {
        &self.notes
    }
    /// The robot's URDF name.
    pub fn name(&self) -> &str {
        &self.name
    }
    /// Where the model came from (a file path or `<string>`).
    pub fn source(&self) -> &str {
        &self.source
    }
    /// Number of degrees of freedom (`nq = nv`).
    pub fn dof(&self) -> usize {
        self.joints.len()
    }
    /// Actuated joints in chain order.
    pub fn joints(&self) -> &[Joint] {
        &self.joints
    }
    /// One joint.
    pub fn joint(&self, id: JointId) -> &Joint {
        &self.joints[id.0]
    }
    /// Joint ids in order.
    pub fn joint_ids(&self) -> impl Iterator<Item = JointId> + '_ {
        (0..self.joints.len()).map(JointId)
    }
    /// Bodies, one per joint, in chain order.
    pub fn bodies(&self) -> &[Body] {
        &self.bodies
    }
    /// Links on the chain, root first, tip last (tip included).
    pub fn links(&self) -> &[Link] {
        &self.links
    }
    /// Links off the chain, welded to chain bodies (their inertia is in [`Self::bodies`]),
    /// parents before children.
    pub fn welded_links(&self) -> &[WeldedLink] {
        &self.welded
    }
    /// Every movable joint off the chain with the value it is locked at, in the order the
    /// welded links are listed.
    pub fn locked_joints(&self) -> &[LockedJoint] {
        &self.locked
    }
    /// One link.
    pub fn link(&self, id: LinkId) -> &Link {
        &self.links[id.0]
    }
    /// Link ids in chain order (root first).
    pub fn link_ids(&self) -> impl Iterator<Item = LinkId> + '_ {
        (0..self.links.len()).map(LinkId)
    }
    /// The root link (its frame is the world frame).
    pub fn root(&self) -> LinkId {
        LinkId(0)
    }
    /// The tip link whose origin the Jacobian refers to.
    pub fn tip(&self) -> LinkId {
        self.tip
    }
    /// Resolves a link name once, at build time (never call this in a control step).
    pub fn link_id(&self, name: &str) -> Option<LinkId> {
        self.links.iter().position(|l| l.name == name).map(LinkId)
    }
    /// Resolves a joint name once, at build time.
    pub fn joint_id(&self, name: &str) -> Option<JointId> {
        self.joints.iter().position(|j| j.name == name).map(JointId)
    }
    /// Joint names in order.
    pub fn joint_names(&self) -> impl Iterator<Item = &str> + '_ {
        self.joints.iter().map(|j| j.name.as_str())
    }
    /// Gravity acceleration in the world (root) frame, m/s². Default `(0, 0, -9.81)`.
    pub fn gravity(&self) -> Vector3<f64> {
        self.gravity
    }
    /// A copy of this model with another gravity vector (world frame).
    pub fn with_gravity(mut self, gravity: Vector3<f64>) -> Self {
        self.gravity = gravity;
        self
    }
    /// Characteristic length L (m) used to unit-scale the Jacobian: the length of the chain of
    /// joint origins at q = 0, from the first joint to the last (the NTU arm: 0.55 m, the reach of
    /// its wrist centre). Never below 1e-3 m.
    pub fn reach(&self) -> f64 {
        self.reach
    }
    /// Lower position limits, one per joint.
    pub fn lower_limits(&self) -> impl Iterator<Item = f64> + '_ {
        self.joints.iter().map(|j| j.limits.lower)
    }
    /// Upper position limits, one per joint.
    pub fn upper_limits(&self) -> impl Iterator<Item = f64> + '_ {
        self.joints.iter().map(|j| j.limits.upper)
    }
}
