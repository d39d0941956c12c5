//! Per-stage data, sized once from the model. Nothing here allocates after `new`.

use nalgebra::{DMatrix, DVector, Isometry3, Matrix3, Matrix6xX, Vector3, Vector6};
use singular_model::RobotModel;

use crate::forward::{ChainJoint, Coeffs};
use crate::spatial::{Inertia, Motion};

/// Model constants in the form the hot loop wants (rotation matrices instead of quaternions).
#[derive(Debug, Clone)]
pub(crate) struct Compiled {
    /// The joints as the chain walk wants them (origins and axes as product coefficients).
    pub chain: Vec<ChainJoint>,
    pub rotational: Vec<bool>,
    /// Body the tip is fixed to (`None`: the root) and the tip pose in that body (the rotation
    /// by its columns).
    pub tip_body: Option<usize>,
    pub body_from_tip_rot: [Coeffs; 3],
    pub body_from_tip_pos: Coeffs,
    /// Whether `body_from_tip_rot` is exactly the identity (then FK skips the product).
    pub body_from_tip_rot_identity: bool,
    pub com: Vec<Vector3<f64>>,
    pub inertia: Vec<Matrix3<f64>>,
    pub mass: Vec<f64>,
}

impl Compiled {
    fn new(model: &RobotModel) -> Self {
        let j = model.joints();
        let tip = model.link(model.tip());
        Compiled {
            chain: j.iter().map(ChainJoint::new).collect(),
            rotational: j.iter().map(|j| j.kind.is_rotational()).collect(),
            tip_body: tip.body.map(|b| b.index()),
            body_from_tip_rot: Coeffs::columns(
                tip.body_from_link.rotation.to_rotation_matrix().matrix(),
            ),
            body_from_tip_pos: Coeffs::new(&tip.body_from_link.translation.vector),
            body_from_tip_rot_identity: *tip.body_from_link.rotation.to_rotation_matrix().matrix()
                == Matrix3::identity(),
            com: model.bodies().iter().map(|b| b.com).collect(),
            inertia: model.bodies().iter().map(|b| b.inertia_about_com).collect(),
            mass: model.bodies().iter().map(|b| b.mass).collect(),
        }
    }
}

/// Kinematic data of one state: poses, axes, the tip Jacobian, velocities and J̇q̇.
///
/// Layout by stage (MuJoCo's `mjData` style):
/// - position stage ([`crate::forward_kinematics`]): `body_rot`, `body_pos`, `axis_world`,
///   `world_from_tip`, then [`crate::tip_jacobian`]: `jacobian`;
/// - velocity stage ([`crate::bias_acceleration`]): body spatial velocities, `tip_twist`,
///   `bias_acceleration`.
#[derive(Debug, Clone)]
pub struct KinematicsData {
    pub(crate) c: Compiled,
    /// Joint positions of the last position update.
    pub q: DVector<f64>,
    /// Joint velocities of the last velocity update.
    pub qd: DVector<f64>,
    /// World rotation of each body frame (body i = child link of joint i).
    pub body_rot: Vec<Matrix3<f64>>,
    /// World position of each body frame origin, which is also the origin of joint i (m).
    pub body_pos: Vec<Vector3<f64>>,
    /// Unit axis of each joint in the world frame.
    pub axis_world: Vec<Vector3<f64>>,
    /// Pose of the tip link in the world (root) frame.
    pub world_from_tip: Isometry3<f64>,
    /// Geometric Jacobian of the tip origin in the world frame, 6×n, rows `(v; ω)` linear first.
    pub jacobian: Matrix6xX<f64>,
    /// Tip twist `J q̇` in the world frame, `(v; ω)`.
    pub tip_twist: Vector6<f64>,
    /// Bias acceleration `J̇ q̇` of the tip origin, world frame, `(a; α)` linear first.
    pub bias_acceleration: Vector6<f64>,
    pub(crate) vel: Vec<Motion>,
    pub(crate) tip_pos: Vector3<f64>,
    /// `(sin q_i, cos q_i)` of the rotational joints, scratch of the position stage.
    pub(crate) sin_cos: Vec<(f64, f64)>,
}

impl KinematicsData {
    /// Allocates every buffer for `model`.
    pub fn new(model: &RobotModel) -> Self {
        let n = model.dof();
        KinematicsData {
            c: Compiled::new(model),
            q: DVector::zeros(n),
            qd: DVector::zeros(n),
            body_rot: vec![Matrix3::identity(); n],
            body_pos: vec![Vector3::zeros(); n],
            axis_world: vec![Vector3::zeros(); n],
            world_from_tip: Isometry3::identity(),
            jacobian: Matrix6xX::zeros(n),
            tip_twist: Vector6::zeros(),
            bias_acceleration: Vector6::zeros(),
            vel: vec![Motion::default(); n],
            tip_pos: Vector3::zeros(),
            sin_cos: vec![(0.0, 1.0); n],
        }
    }

    /// Number of degrees of freedom this data was sized for.
    pub fn dof(&self) -> usize {
        self.q.len()
    }

    /// Tip position in the world frame (m).
    pub fn tip_position(&self) -> Vector3<f64> {
        self.tip_pos
    }
}

/// Joint-space dynamics of one state: M, b, g, the Cholesky factor of M, and the per-body
/// inertias and forces of the recursive passes.
#[derive(Debug, Clone)]
pub struct DynamicsData {
    /// Joint-space mass matrix M(q), n×n, symmetric positive definite.
    pub mass_matrix: DMatrix<f64>,
    /// Coriolis and centrifugal torque b(q, q̇) (n).
    pub coriolis: DVector<f64>,
    /// Gravity torque g(q) = ∂V/∂q (n): the torque that holds the arm still.
    pub gravity: DVector<f64>,
    /// Output of [`crate::rnea`] (n).
    pub tau: DVector<f64>,
    /// Output of [`crate::forward_dynamics`] (n).
    pub qdd: DVector<f64>,
    /// Lower-triangular Cholesky factor of M (valid after [`crate::cholesky_factor`]).
    pub chol: DMatrix<f64>,
    pub(crate) inertia: Vec<Inertia>,
    pub(crate) composite: Vec<Inertia>,
    pub(crate) force: Vec<crate::spatial::Force>,
}

impl DynamicsData {
    /// Allocates every buffer for `model`.
    pub fn new(model: &RobotModel) -> Self {
        let n = model.dof();
        DynamicsData {
            mass_matrix: DMatrix::zeros(n, n),
            coriolis: DVector::zeros(n),
            gravity: DVector::zeros(n),
            tau: DVector::zeros(n),
            qdd: DVector::zeros(n),
            chol: DMatrix::zeros(n, n),
            inertia: vec![Inertia::default(); n],
            composite: vec![Inertia::default(); n],
            force: vec![Default::default(); n],
        }
    }
}
