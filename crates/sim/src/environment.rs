//! The engine-independent interface: [`Environment`] and the plain data it exchanges.

use nalgebra::{DVector, Isometry3, Point3, Vector3};
use singular_model::LinkId;

use crate::{ObjectId, ObstacleId, SimError};

/// A command for the arm's actuators, in the model's joint order.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Command<'a> {
    /// Joint torques (N·m, or N for prismatic joints), clamped to the model's effort limits.
    Torques(&'a [f64]),
    /// Joint velocity targets (rad/s or m/s), clamped to the model's velocity limits.
    Velocities(&'a [f64]),
    /// Keep the previous command (zero-order hold).
    Hold,
}

/// What happened to a command on its way to the actuators.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Actuation {
    /// Number of joints whose command exceeded its limit and was clamped.
    pub clamped: usize,
    /// Number of non-finite entries, replaced by 0.
    pub non_finite: usize,
    /// Largest `|command| − limit` over the clamped joints (0 when nothing was clamped).
    pub max_excess: f64,
}

impl Actuation {
    /// Clamps `value` to `[-limit, limit]` (non-finite values become 0) and counts it.
    pub(crate) fn clamp(&mut self, value: f64, limit: f64) -> f64 {
        if !value.is_finite() {
            self.non_finite += 1;
            return 0.0;
        }
        if value.abs() > limit {
            self.clamped += 1;
            self.max_excess = self.max_excess.max(value.abs() - limit);
            return value.clamp(-limit, limit);
        }
        value
    }
}

/// The outcome of one [`Environment::step`].
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct StepReport {
    /// Simulation time after the step (s).
    pub time: f64,
    /// Clamping of the command that was held during this step.
    pub actuation: Actuation,
    /// Number of contact points reported by [`Environment::contacts`] after the step.
    pub contacts: usize,
    /// Deepest penetration among them (m, 0 without contact).
    pub max_depth: f64,
}

/// What a contact point's collider belongs to.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum ContactBody {
    /// A link of the arm (model link order; the link whose URDF `<collision>` it is).
    Link(LinkId),
    /// A static obstacle.
    Obstacle(ObstacleId),
    /// A loose object.
    Object(ObjectId),
    /// A collider the environment did not create (plugin mode: the user's own scene).
    External,
}

/// One contact point after a step.
///
/// `body` is the arm link when one is involved (otherwise a loose object); `normal_world` is
/// the direction of the normal force that `other` exerts on `body`, and `force` its magnitude,
/// so `Σ force · normal_world` over `body`'s contacts is the total normal force on it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Contact {
    /// The body the force acts on.
    pub body: ContactBody,
    /// The body it touches.
    pub other: ContactBody,
    /// Contact point in the world frame (m): midway between the two surface points.
    pub point_world: Point3<f64>,
    /// Unit normal in the world frame, pointing from `other` into `body`.
    pub normal_world: Vector3<f64>,
    /// Penetration depth (m, > 0 when the shapes overlap; ≤ 0 for a speculative contact that
    /// still carried an impulse).
    pub depth: f64,
    /// Normal force magnitude on `body` (N): the step's normal impulse divided by dt.
    pub force: f64,
}

impl Contact {
    /// The arm link this contact acts on, if any.
    pub fn link(&self) -> Option<LinkId> {
        match self.body {
            ContactBody::Link(l) => Some(l),
            _ => None,
        }
    }
}

/// A simulated arm: read the state, command the actuators, advance time.
///
/// Object safe: the runner holds a `Box<dyn Environment>`. Vectors are in the model's joint
/// order (`model.joints()`), whatever the engine's own ordering.
///
/// A command holds until replaced (zero-order hold): call [`Environment::apply_torques`] or
/// [`Environment::apply_velocities`] before [`Environment::step`] in every tick, or once.
pub trait Environment {
    /// Number of degrees of freedom (the model's dof).
    fn dof(&self) -> usize;

    /// `() => (q, q̇)`: joint positions and velocities, model order. Resizes the vectors to
    /// [`Environment::dof`] if needed (allocates only then).
    fn read_state(&self, q: &mut DVector<f64>, qd: &mut DVector<f64>);

    /// Sets joint positions and velocities (model order) and updates every pose.
    fn set_state(&mut self, q: &DVector<f64>, qd: &DVector<f64>) -> Result<(), SimError>;

    /// Holds joint torques (N·m / N), clamped to the model's effort limits; see [`Actuation`].
    fn apply_torques(&mut self, tau: &[f64]) -> Result<Actuation, SimError>;

    /// Holds joint velocity commands (rad/s / m/s), clamped to the model's velocity limits.
    fn apply_velocities(&mut self, qd_cmd: &[f64]) -> Result<Actuation, SimError>;

    /// Applies a [`Command`] (`Hold` keeps the previous one).
    fn apply(&mut self, command: Command<'_>) -> Result<Actuation, SimError> {
        match command {
            Command::Torques(t) => self.apply_torques(t),
            Command::Velocities(v) => self.apply_velocities(v),
            Command::Hold => Ok(Actuation::default()),
        }
    }

    /// Advances the simulation by [`Environment::dt`]. Never panics; a state that would become
    /// non-finite is rejected (the last finite state is kept) and reported as
    /// [`SimError::NonFiniteState`].
    fn step(&mut self) -> Result<StepReport, SimError>;

    /// Simulation time (s).
    fn time(&self) -> f64;

    /// Time step (s).
    fn dt(&self) -> f64;

    /// Contact points after the last step (empty for contact-free engines).
    fn contacts(&self) -> &[Contact];

    /// World pose of every link on the model's chain, in model link order
    /// (`out.len()` must be `model.links().len()`; extra entries are left alone).
    fn world_from_links(&self, out: &mut [Isometry3<f64>]);

    /// The torques being held, after clamping (model order); `None` in velocity mode, where the
    /// motor torque is solved for by the engine and not reported.
    fn applied_torques(&self) -> Option<&[f64]>;
}

/// Resizes `v` to `n` (allocating only on a size change).
pub(crate) fn fit(v: &mut DVector<f64>, n: usize) {
    if v.len() != n {
        *v = DVector::zeros(n);
    }
}

/// Checks a state vector's length and finiteness.
pub(crate) fn check_state(what: &'static str, v: &DVector<f64>, n: usize) -> Result<(), SimError> {
    if v.len() != n {
        return Err(SimError::DimensionMismatch {
            what,
            expected: n,
            got: v.len(),
        });
    }
    match v.iter().position(|x| !x.is_finite()) {
        Some(joint) => Err(SimError::NonFiniteInput { what, joint }),
        None => Ok(()),
    }
}

/// Checks a command's length.
pub(crate) fn check_len(what: &'static str, len: usize, n: usize) -> Result<(), SimError> {
    if len == n {
        Ok(())
    } else {
        Err(SimError::DimensionMismatch {
            what,
            expected: n,
            got: len,
        })
    }
}
